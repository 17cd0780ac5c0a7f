"""Unit tests of the server's input side without a process: framing (any split of the
stream gives the same messages; junk, missing or oversized lengths resynchronise),
envelope decoding, parameter descriptions, failing handlers, and the files the server
reads on its own (companion blueprints, workspace symbols) when they are not plain files."""

from __future__ import annotations

import json
import os

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from lsprotocol import types as lsp
from pygls.exceptions import JsonRpcInternalError

from abpl.lsp.document import analyse
from abpl.lsp.framing import Body, FrameParser, MissingLength, Skipped, TooLarge
from abpl.lsp.messages import Dropped, Message, Reply, decode
from abpl.lsp.protocol import describe, strict_converter
from abpl.lsp.server import _handler
from abpl.lsp.workspace import FileIndex


def frame(body: bytes, header: bytes = b"Content-Length") -> bytes:
    return header + b": %d\r\n\r\n" % len(body) + body


def bodies(frames) -> list[bytes]:
    return [f.data for f in frames if isinstance(f, Body)]


def feed_in_pieces(data: bytes, cuts: list[int], parser: FrameParser | None = None) -> list:
    parser = parser or FrameParser()
    out, last = [], 0
    for cut in sorted(set(cuts)) + [len(data)]:
        out += parser.feed(data[last:cut])
        last = cut
    return out


MESSAGES = [b'{"a": 1}', b"", b"\r\n\r\nContent-Length: 3\r\n\r\n", "é\U0001F600".encode(), b"x" * 70_000]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(MESSAGES), min_size=1, max_size=5), st.lists(st.integers(0, 80_000), max_size=12))
def test_any_split_of_a_stream_gives_the_same_bodies(messages, cuts):
    data = b"".join(frame(m) for m in messages)
    assert bodies(feed_in_pieces(data, [c for c in cuts if c <= len(data)])) == messages


def test_headers_are_case_insensitive_and_lines_may_end_with_lf():
    data = b"content-type: x\ncontent-length:2\n\n{}" + frame(b"[]", b"CONTENT-LENGTH")
    assert bodies(FrameParser().feed(data)) == [b"{}", b"[]"]


def test_a_body_without_headers_is_skipped_and_the_next_message_read():
    out = FrameParser().feed(b'{"id": 1, "method": "shutdown"}' + frame(b"{}"))
    assert out == [Skipped(len(b'{"id": 1, "method": "shutdown"}')), Body(b"{}")]


def test_missing_and_oversized_lengths():
    parser = FrameParser(max_body=10)
    assert parser.feed(b"Content-Type: x\r\n\r\n") == [MissingLength((b"Content-Type: x",))]
    assert parser.feed(b"Content-Length: 11\r\n\r\n" + frame(b"{}")) == [TooLarge(11, 10), Body(b"{}")]
    assert parser.feed(b"\r\n\r\n") == []  # blank lines between messages


def test_memory_stays_bounded_on_a_line_without_end():
    parser = FrameParser(max_line=100)
    for _ in range(1000):
        assert parser.feed(b"y" * 1000) == []
    assert len(parser._buffer) <= 100
    out = parser.feed(b"\r\n" + frame(b"{}"))
    assert out[-1] == Body(b"{}") and isinstance(out[0], Skipped)


def test_finish_reports_what_was_left():
    parser = FrameParser()
    assert parser.feed(b"Content-Length: 10\r\n\r\nabc") == []
    assert parser.finish() == [Skipped(3)]


# ------------------------------------------------------------- envelopes
def test_decode_sorts_messages_replies_and_drops():
    request = {"jsonrpc": "2.0", "id": 3, "method": "textDocument/hover", "params": {}}
    assert decode(json.dumps(request).encode()) == [Message("request", request)]
    note = {"jsonrpc": "2.0", "method": "initialized", "params": {}}
    assert decode(json.dumps(note).encode()) == [Message("notification", note)]
    response = {"jsonrpc": "2.0", "id": "s1", "result": None}
    assert decode(json.dumps(response).encode()) == [Message("response", response)]
    assert decode(b'{"jsonrpc": "2.0", "method": 5}') == [Dropped("the method must be a string, not a number")]
    assert decode(b'{"jsonrpc": "2.0", "id": 3.5, "method": "x"}') == [
        Reply(None, -32600, "the id must be an integer or a string, not a number")]
    assert decode(b'{"jsonrpc": "2.0", "id": null, "method": "x"}') == [
        Reply(None, -32600, "the id must be an integer or a string, not null")]


def test_a_batch_answers_each_request_and_drops_the_rest():
    batch = [{"jsonrpc": "2.0", "id": 1, "method": "a"}, {"jsonrpc": "2.0", "method": "b"}, "x",
             {"jsonrpc": "2.0", "id": 2, "result": 0}]
    out = decode(json.dumps(batch).encode())
    assert [type(o).__name__ for o in out] == ["Reply", "Dropped", "Reply", "Dropped"]
    assert out[0].id == 1 and out[2].id is None


@pytest.mark.parametrize("params, expected", [
    ({"textDocument": {"uri": "u"}, "position": {"line": -1, "character": 0}},
     "params.position: Position.line should be in range [0:2147483647], but was -1."),
    ({"textDocument": {"uri": "u"}, "position": {"line": 0, "character": False}},
     "params.position.character: expected an integer, got a boolean"),
    ({"textDocument": {"uri": "u"}}, "params.position: missing"),
    ({"textDocument": 7, "position": {"line": 0, "character": 0}}, "params.textDocument: expected an object"),
])
def test_describe_names_the_json_field(params, expected):
    with pytest.raises(Exception) as caught:
        strict_converter().structure({"jsonrpc": "2.0", "id": 1, "method": "textDocument/hover", "params": params},
                                     lsp.HoverRequest)
    assert describe(caught.value) == expected


def test_the_strict_converter_reads_valid_messages_as_before():
    converter = strict_converter()
    note = converter.structure({"jsonrpc": "2.0", "method": "textDocument/publishDiagnostics", "params": {
        "uri": "file:///a", "version": 3, "diagnostics": [{"range": {"start": {"line": 0, "character": 0},
                                                                     "end": {"line": 0, "character": 1}},
                                                           "message": "m", "code": "E0103", "severity": 1,
                                                           "data": {"help": "x"}}]}},
                               lsp.PublishDiagnosticsNotification)
    (d,) = note.params.diagnostics
    assert d.code == "E0103" and d.severity == lsp.DiagnosticSeverity.Error and d.data == {"help": "x"}
    assert converter.structure({"line": 2, "character": 3}, lsp.Position) == lsp.Position(line=2, character=3)


def test_a_failing_handler_is_an_internal_error_with_its_cause():
    def broken(ls, params):
        raise KeyError("oops")

    with pytest.raises(JsonRpcInternalError) as caught:
        _handler("textDocument/hover", broken)(None, None)
    assert "internal error in abplc lsp while handling `textDocument/hover`: KeyError: 'oops'" in caught.value.message


def test_errors_outside_requests_go_to_the_clients_log_not_a_pop_up():
    from pygls.exceptions import FeatureNotificationError, FeatureRequestError

    from abpl.lsp.server import create_server

    server = create_server()
    logged, shown = [], []
    server.window_log_message = logged.append
    server.window_show_message = shown.append
    server.report_server_error(ValueError("bad"), FeatureNotificationError)
    server.report_server_error(ValueError("answered already"), FeatureRequestError)  # its request got -32603
    assert [(m.type, m.message) for m in logged] == [(lsp.MessageType.Error, "abplc lsp: bad")] and shown == []


# ------------------------------------------------------ files on the disk
def test_companions_skip_files_that_are_not_utf8_or_not_regular(tmp_path):
    (tmp_path / "bad.abpl").write_bytes(b"\xff\xfe action")
    os.mkfifo(tmp_path / "fifo.abpl")
    (tmp_path / "blueprint.abpl").write_text("type R {}\nobject r(R) {}\naction go(x(R)) { pre { } post { } }\n")
    recipe = tmp_path / "recipe.abpl"
    doc = analyse(recipe.as_uri(), str(recipe), 1, "step go(r);\n")
    assert doc.companions == (str(tmp_path / "blueprint.abpl"),)


def test_the_workspace_walk_is_bounded_and_skips_fifos(tmp_path):
    for i in range(30):
        (tmp_path / f"d{i:02}").mkdir()
        (tmp_path / f"d{i:02}" / "a.abpl").write_text("type A {}\n")
    os.mkfifo(tmp_path / "d00" / "fifo.abpl")
    index = FileIndex(max_folders=11)
    found = index.files([str(tmp_path)])
    # the root, then ten folders: d00 … d09
    assert found == [str(tmp_path / "d00" / "a.abpl"), str(tmp_path / "d00" / "fifo.abpl")] + [
        str(tmp_path / f"d{i:02}" / "a.abpl") for i in range(1, 10)]
    assert index.parsed(found[1]) is None  # the FIFO: not opened
    assert index.parsed(found[0]) is not None


@settings(max_examples=500, deadline=None)
@given(st.lists(st.sampled_from(["step", "action", " ", "\n", "\t", "\r", "x", "_", "1", "(", "é", "//"]), max_size=14).map("".join))
def test_recipe_detection_equals_the_multiline_regex(text):
    import re

    from abpl.lsp.document import _starts_a_line

    for word in ("step", "action"):
        assert _starts_a_line(text, word) == bool(re.search(rf"^\s*{word}\b", text, re.MULTILINE))
