"""End to end, raw bytes on the server's stdin: every malformed body, header or request is
answered as JSON-RPC says (or dropped, for a notification), and the server goes on.

Each case sends its input and then a request every live server answers: the messages
that arrive before that answer are exactly what the input caused (the server handles
one message after another), so the tests neither sleep nor miss an extra reply.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from wire import Wire

PARSE_ERROR, INVALID_REQUEST, METHOD_NOT_FOUND, INVALID_PARAMS = -32700, -32600, -32601, -32602
NOT_INITIALIZED = -32002


@pytest.fixture(scope="module")
def wire(tmp_path_factory):
    root = tmp_path_factory.mktemp("project")
    with Wire.start() as w:
        reply = w.initialize(root)
        assert reply["result"]["serverInfo"]["name"] == "abpl-lsp"
        yield w
        assert "Traceback" not in w.log(), w.log()


@pytest.fixture
def fresh():
    with Wire.start() as w:
        yield w


def errors_after(wire: Wire, *bodies: bytes) -> list[dict]:
    for body in bodies:
        wire.send_body(body)
    return wire.errors_before(wire.ping())


def one_error(wire: Wire, body: bytes) -> dict:
    (reply,) = errors_after(wire, body)
    return reply


# ----------------------------------------------------------------- bodies
@pytest.mark.parametrize("body, code, words", [
    (b"{not json", PARSE_ERROR, "not JSON"),
    (b"", PARSE_ERROR, "not JSON"),
    (b'{"jsonrpc": "2.0", "id": 1, "method": "x"', PARSE_ERROR, "not JSON"),
    (b'\xff\xfe{"jsonrpc": "2.0"}', PARSE_ERROR, "not UTF-8: byte 0xff at offset 0"),
    (b"[" * 100_000 + b"]" * 100_000, PARSE_ERROR, "nested too deeply"),
    (b'{"jsonrpc": "2.0", "id": ' + b"9" * 5000 + b', "method": "x"}', PARSE_ERROR, "not JSON"),
    (b"[]", INVALID_REQUEST, "empty array"),
    (b"42", INVALID_REQUEST, "not a number"),
    (b'"hover"', INVALID_REQUEST, "JSON object"),
    (b"null", INVALID_REQUEST, "JSON object"),
    (b'{"jsonrpc": "2.0"}', INVALID_REQUEST, "must have a method"),
    (b'{"jsonrpc": "2.0", "id": {"a": 1}, "method": "textDocument/hover"}', INVALID_REQUEST, "id must be an integer or a string"),
    (b'{"jsonrpc": "2.0", "id": true, "method": "textDocument/hover"}', INVALID_REQUEST, "not a boolean"),
])
def test_unreadable_bodies_are_answered_with_id_null(wire, body, code, words):
    reply = one_error(wire, body)
    assert reply["id"] is None and reply["error"]["code"] == code
    assert words in reply["error"]["message"]


@pytest.mark.parametrize("message, code, words", [
    ({"id": 5, "method": "textDocument/hover", "params": {}}, INVALID_REQUEST, '"jsonrpc": "2.0"'),
    ({"jsonrpc": "1.0", "id": 5, "method": "textDocument/hover"}, INVALID_REQUEST, '"jsonrpc": "2.0"'),
    ({"jsonrpc": "2.0", "id": 5, "method": 17}, INVALID_REQUEST, "method must be a string"),
    ({"jsonrpc": "2.0", "id": 5, "method": "textDocument/hover", "params": "x"}, INVALID_PARAMS, "object or an array"),
    ({"jsonrpc": "2.0", "id": "five", "method": "no/suchMethod", "params": {}}, METHOD_NOT_FOUND, "no/suchMethod"),
    ({"jsonrpc": "2.0", "id": 5}, INVALID_REQUEST, "must have a method"),
])
def test_bad_envelopes_are_answered_with_their_id(wire, message, code, words):
    reply = one_error(wire, json.dumps(message).encode())
    assert reply["id"] == message["id"] and reply["error"]["code"] == code
    assert words in reply["error"]["message"]


def test_a_batch_is_answered_request_by_request(wire):
    batch = [
        {"jsonrpc": "2.0", "id": 7, "method": "textDocument/hover", "params": {}},
        {"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {}},  # a notification: no answer
        {"jsonrpc": "2.0", "id": "eight", "method": "shutdown"},  # refused, not run: the server goes on
        3,
    ]
    replies = errors_after(wire, json.dumps(batch).encode())
    assert [(r["id"], r["error"]["code"]) for r in replies] == [(7, INVALID_REQUEST), ("eight", INVALID_REQUEST),
                                                                (None, INVALID_REQUEST)]
    assert "batches are not supported" in replies[0]["error"]["message"]


def test_malformed_notifications_are_dropped_silently(wire):
    notes = [
        {"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {"textDocument": {"uri": 3}}},
        {"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": "x"},
        {"jsonrpc": "1.0", "method": "textDocument/didOpen"},
        {"jsonrpc": "2.0", "method": "$/unknownNotification", "params": {}},
        {"jsonrpc": "2.0", "method": "textDocument/didClose", "params": {"textDocument": {"uri": "file:///never-opened.abpl"}}},
    ]
    assert errors_after(wire, *(json.dumps(n).encode() for n in notes)) == []


# ---------------------------------------------------------------- framing
def test_a_header_block_without_content_length(wire):
    wire.send_raw(b"Content-Type: application/vscode-jsonrpc; charset=utf-8\r\n\r\n")
    (reply,) = wire.errors_before(wire.ping())
    assert reply["id"] is None and reply["error"]["code"] == PARSE_ERROR and "Content-Length" in reply["error"]["message"]


def test_a_body_without_headers_does_not_take_the_next_message_with_it(wire):
    wire.send_raw(b'{"jsonrpc": "2.0", "id": 1, "method": "shutdown"}')  # no header: never read as a message
    assert wire.errors_before(wire.ping()) == []


def test_junk_lines_and_lowercase_headers_and_bare_newlines(wire):
    wire.send_raw(b"hello\r\n\r\n\r\n")
    body = json.dumps({"jsonrpc": "2.0", "id": 77, "method": "textDocument/hover", "params": {
        "textDocument": {"uri": "file:///x.abpl"}, "position": {"line": 0, "character": 0}}}).encode()
    wire.send_raw(b"content-length: %d\n\n" % len(body) + body)
    (reply,) = wire.until_response(77)
    assert reply == {"jsonrpc": "2.0", "id": 77, "result": None}


def test_an_oversized_length_is_refused_without_reading_it(wire):
    wire.send_raw(b"Content-Length: 999999999999\r\n\r\n")
    (reply,) = wire.errors_before(wire.ping())  # the ping after it is still read as a message
    assert reply["id"] is None and reply["error"]["code"] == INVALID_REQUEST
    assert "999999999999 bytes is over the limit" in reply["error"]["message"]


def test_a_very_long_line_without_an_end_is_skipped(wire):
    wire.send_raw(b"x" * 3_000_000 + b"\r\n")
    assert wire.errors_before(wire.ping()) == []


def test_input_split_into_single_bytes(wire):
    body = json.dumps({"jsonrpc": "2.0", "id": 78, "method": "textDocument/hover", "params": {
        "textDocument": {"uri": "file:///x.abpl"}, "position": {"line": 0, "character": 0}}}).encode()
    for byte in b"Content-Length: %d\r\n\r\n" % len(body) + body:
        wire.send_raw(bytes([byte]))
    assert wire.until_response(78) == [{"jsonrpc": "2.0", "id": 78, "result": None}]


# -------------------------------------------------------------- lifecycle
def test_requests_before_initialize_get_server_not_initialized(fresh, tmp_path):
    ident = fresh.ping()
    (reply,) = fresh.until_response(ident)
    assert reply["error"]["code"] == NOT_INITIALIZED and "before `initialize`" in reply["error"]["message"]
    # a notification before initialize is dropped: the document is not open afterwards
    uri = (tmp_path / "a.abpl").as_uri()
    fresh.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "abpl", "version": 1,
                                                           "text": "type A {}\n"}})
    fresh.initialize(tmp_path)
    ident = fresh.request("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
    assert fresh.until_response(ident)[-1]["result"] == []
    # a second initialize is refused; the session goes on
    ident = fresh.request("initialize", {"processId": None, "rootUri": None, "capabilities": {}})
    (reply,) = fresh.until_response(ident)
    assert reply["error"]["code"] == INVALID_REQUEST and "only once" in reply["error"]["message"]
    assert fresh.errors_before(fresh.ping()) == []


def test_after_shutdown_requests_are_refused_and_exit_ends_with_0(fresh):
    fresh.initialize()
    ident = fresh.request("shutdown")
    assert fresh.until_response(ident) == [{"jsonrpc": "2.0", "id": ident, "result": None}]
    ident = fresh.ping()
    (reply,) = fresh.until_response(ident)
    assert reply["error"]["code"] == INVALID_REQUEST and "after `shutdown`" in reply["error"]["message"]
    fresh.notify("exit")
    assert fresh.wait() == 0
    assert "Traceback" not in fresh.log()


def test_exit_without_shutdown_ends_with_1(fresh):
    fresh.initialize()
    fresh.notify("exit")
    assert fresh.wait() == 1


def test_the_end_of_the_input_ends_the_server(fresh):
    fresh.initialize()
    fresh.send_raw(b"Content-Length: 100\r\n\r\n{\"jsonrpc\"")  # cut off in the middle of a body
    fresh.proc.stdin.close()
    assert fresh.wait() == 0
    assert "Traceback" not in fresh.log()


# ------------------------------------------------------------ random input
METHODS = ["textDocument/hover", "textDocument/definition", "textDocument/references", "textDocument/documentHighlight",
           "textDocument/prepareRename", "textDocument/rename", "textDocument/completion", "textDocument/signatureHelp",
           "textDocument/documentSymbol", "workspace/symbol", "textDocument/semanticTokens/full",
           "textDocument/foldingRange", "textDocument/formatting", "textDocument/codeAction"]
NOTIFICATIONS = ["textDocument/didOpen", "textDocument/didChange", "textDocument/didClose", "workspace/didChangeWatchedFiles"]
KEYS = ["textDocument", "position", "uri", "line", "character", "range", "start", "end", "context", "newName", "query",
        "options", "tabSize", "insertSpaces", "text", "version", "languageId", "contentChanges", "diagnostics",
        "includeDeclaration", "changes", "type"]


def random_messages(n: int, uri: str) -> list[dict]:
    """`n` messages drawn by hypothesis (derandomized): known methods with parameters that are
    partly right (the open document, numbers around the edges) and partly anything."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    leaves = st.one_of(st.none(), st.booleans(), st.sampled_from([0, 1, -1, 2**31 - 1, 2**31, 2**63, 3]),
                       st.floats(allow_nan=False), st.sampled_from([uri, "", "file:///", "untitled:x", "a.abpl"]),
                       st.text(max_size=8))
    values = st.recursive(leaves, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                          st.dictionaries(st.sampled_from(KEYS), inner, max_size=4)),
                          max_leaves=12)
    position = st.fixed_dictionaries({"line": st.integers(-2, 80), "character": st.integers(-2, 60)})
    plausible = st.fixed_dictionaries({"textDocument": st.just({"uri": uri}), "position": position},
                                      optional={"newName": values, "context": values, "range": values, "query": values,
                                                "options": values})
    change = st.fixed_dictionaries({"textDocument": st.just({"uri": uri, "version": 7}),
                                    "contentChanges": st.lists(st.one_of(
                                        st.fixed_dictionaries({"range": st.fixed_dictionaries({"start": position,
                                                                                              "end": position}),
                                                               "text": st.sampled_from(["", "x", "}", "\n", "é"])}),
                                        values), max_size=2)})
    message = st.one_of(
        st.tuples(st.sampled_from(METHODS), st.one_of(plausible, values), st.just(True)),
        st.tuples(st.just("textDocument/didChange"), st.one_of(change, values), st.just(False)),
        st.tuples(st.sampled_from(NOTIFICATIONS), values, st.just(False)),
    )
    drawn = []

    @settings(max_examples=n, deadline=None, derandomize=True, database=None, suppress_health_check=list(HealthCheck))
    @given(message)
    def draw(m):
        drawn.append(m)

    draw()
    out = []
    for i, (method, params, is_request) in enumerate(drawn):
        m = {"jsonrpc": "2.0", "method": method, "params": params}
        if is_request:
            m["id"] = f"r{i}"
        out.append(m)
    return out


def test_random_requests_are_each_answered_once_and_never_break_the_server(wire, tmp_path_factory):
    root = tmp_path_factory.mktemp("random")
    uri = (root / "doc.abpl").as_uri()
    text = (Path(__file__).resolve().parents[2] / "examples" / "lack_table" / "blueprint.abpl").read_text()
    wire.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "abpl", "version": 1, "text": text}})
    messages = random_messages(300, uri)
    for m in messages:
        if m["method"] in ("textDocument/didClose",):
            continue  # keep the document open
        wire.send(m)
    replies = wire.until_response(wire.ping())
    answered = [r["id"] for r in replies if "id" in r and "method" not in r][:-1]
    sent = [m["id"] for m in messages if "id" in m]
    assert answered == sent, "every request answered once, in order"
    internal = [r for r in replies if r.get("error", {}).get("code") == -32603]
    assert not internal, internal[:3]
    codes = {r.get("error", {}).get("code") for r in replies if "id" in r}
    assert codes <= {None, -32602}, codes


def test_a_document_over_the_size_limit_gets_its_diagnostic_and_empty_answers(wire, tmp_path_factory):
    from abpl.syntax.source_text import MAX_SOURCE_BYTES

    uri = (tmp_path_factory.mktemp("big") / "big.abpl").as_uri()
    text = ("// " + "x" * 97 + "\n") * (MAX_SOURCE_BYTES // 100 + 1)
    wire.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "abpl", "version": 1, "text": text}})
    doc = {"textDocument": {"uri": uri}}
    ident = wire.request("textDocument/formatting", {**doc, "options": {"tabSize": 2, "insertSpaces": True}})
    replies = wire.until_response(ident)
    (published,) = [m["params"] for m in replies
                    if m.get("method") == "textDocument/publishDiagnostics" and m["params"]["uri"] == uri]
    (diag,) = published["diagnostics"]
    assert diag["code"] == "E0604" and "larger than 32 MiB" in diag["message"]
    assert replies[-1]["result"] == []  # never formatted (a parse of the whole text)
    for method, params, empty in [("textDocument/semanticTokens/full", doc, {"data": []}),
                                  ("textDocument/hover", {**doc, "position": {"line": 5, "character": 3}}, None),
                                  ("textDocument/completion", {**doc, "position": {"line": 5, "character": 3}}, []),
                                  ("textDocument/documentSymbol", doc, [])]:
        ident = wire.request(method, params)
        assert wire.until_response(ident)[-1]["result"] == empty, method
    wire.notify("textDocument/didClose", doc)
