"""End to end through pytest-lsp: requests whose parameters do not have the protocol's
types are answered with InvalidParams naming the field; positions and ranges of the right
type but outside the text are valid and get ordinary (clamped or empty) answers; requests
before `initialize` get ServerNotInitialized. After each one the server still answers."""

from __future__ import annotations

import pytest
import pytest_lsp
from lsprotocol import types as lsp
from pygls.exceptions import JsonRpcException
from pytest_lsp import LanguageClient

from conftest import SERVER

pytestmark = pytest.mark.asyncio

INVALID_PARAMS, NOT_INITIALIZED = -32602, -32002
MAX = 2**31 - 1  # the largest uinteger


def at(line, character, uri="BP"):
    return {"textDocument": {"uri": uri}, "position": {"line": line, "character": character}}


def lsp_range(a, b, c, d):
    return {"start": {"line": a, "character": b}, "end": {"line": c, "character": d}}


INVALID = [
    ("textDocument/hover", at(-1, 0), "params.position: Position.line should be in range [0:2147483647], but was -1."),
    ("textDocument/hover", at(0, -5), "params.position: Position.character should be in range"),
    ("textDocument/hover", at(MAX + 1, 0), "but was 2147483648"),
    ("textDocument/hover", at(2**64, 2**64), "but was 18446744073709551616"),
    ("textDocument/hover", at("3", 0), "params.position.line: expected an integer, got a string"),
    ("textDocument/hover", at(True, 0), "params.position.line: expected an integer, got a boolean"),
    ("textDocument/hover", at(1.5, 0), "params.position.line: expected an integer, got the number 1.5"),
    ("textDocument/hover", at(None, 0), "params.position.line: expected an integer, got null"),
    ("textDocument/hover", {"textDocument": {"uri": "BP"}}, "params.position: missing"),
    ("textDocument/hover", {"position": {"line": 0, "character": 0}}, "params.textDocument: missing"),
    ("textDocument/hover", {"textDocument": {"uri": 5}, "position": {"line": 0, "character": 0}},
     "params.textDocument.uri: expected a string, got the number 5"),
    ("textDocument/hover", {"textDocument": "BP", "position": 3},
     "params.textDocument: expected an object; params.position: expected an object"),
    ("textDocument/hover", None, "params: missing"),
    ("textDocument/definition", at(0, None), "params.position.character: expected an integer, got null"),
    ("textDocument/references", at(0, 0), "params.context: missing"),
    ("textDocument/completion", {**at(0, 0), "context": {"triggerKind": "x"}}, "params.context.triggerKind"),
    ("textDocument/signatureHelp", at(0, -1), "params.position: Position.character"),
    ("textDocument/prepareRename", at(-3, 0), "params.position: Position.line"),
    ("textDocument/rename", {**at(0, 0), "newName": 5}, "params.newName: expected a string, got the number 5"),
    ("textDocument/codeAction", {"textDocument": {"uri": "BP"}, "range": lsp_range(-1, 0, 0, 0), "context": {"diagnostics": []}},
     "params.range.start: Position.line"),
    ("textDocument/codeAction", {"textDocument": {"uri": "BP"}, "range": lsp_range(0, 0, 0, 0)}, "params.context: missing"),
    ("textDocument/formatting", {"textDocument": {"uri": "BP"}}, "params.options: missing"),
    ("textDocument/documentSymbol", {"textDocument": {}}, "params.textDocument.uri: missing"),
    ("textDocument/semanticTokens/full", {"textDocument": ["BP"]}, "params.textDocument: expected an object"),
    ("textDocument/foldingRange", {"textDocument": {"uri": None}}, "params.textDocument.uri: expected a string, got null"),
    ("textDocument/documentHighlight", at(0, 2**53), "params.position: Position.character"),
    ("workspace/symbol", {"query": 5}, "params.query: expected a string, got the number 5"),
]


def fill(value, uri):
    if isinstance(value, dict):
        return {k: fill(v, uri) for k, v in value.items()}
    if isinstance(value, list):
        return [fill(v, uri) for v in value]
    return uri if value == "BP" else value


async def alive(session) -> None:
    hover = await session.client.text_document_hover_async(lsp.HoverParams(
        text_document=session.doc("blueprint.abpl"), position=session.position("blueprint.abpl", "holding")))
    assert "holding" in hover.contents.value


async def test_invalid_params_are_answered_with_invalid_params(session):
    await session.open("blueprint.abpl")
    uri = session.uri("blueprint.abpl")
    for method, params, expected in INVALID:
        with pytest.raises(JsonRpcException) as caught:
            await session.client.protocol.send_request_async(method, fill(params, uri))
        assert caught.value.code == INVALID_PARAMS, (method, params, caught.value)
        assert caught.value.message.startswith(f"invalid params for {method}: ")
        assert expected in caught.value.message, (method, params, caught.value.message)
    await alive(session)


async def test_positions_outside_the_text_are_clamped(session):
    await session.open("blueprint.abpl")
    doc, name = session.doc("blueprint.abpl"), "blueprint.abpl"
    far = lsp.Position(line=MAX, character=MAX)
    assert await session.client.text_document_hover_async(lsp.HoverParams(text_document=doc, position=far)) is None
    assert list(await session.client.text_document_definition_async(lsp.DefinitionParams(text_document=doc, position=far))) == []
    assert await session.client.text_document_signature_help_async(lsp.SignatureHelpParams(text_document=doc, position=far)) is None
    # past the end of a line: the end of that line (the spec's rule)
    line = session.position(name, "robot.arm.holding == None;").line
    text = session.texts[session.uri(name)].splitlines()[line]
    hover = await session.client.text_document_hover_async(lsp.HoverParams(
        text_document=doc, position=lsp.Position(line=line, character=MAX)))
    assert hover is None and text.endswith(";")
    # a range given end first, from past the end of the text: the whole text, with the fixes of its one error
    broken = session.texts[session.uri(name)].replace("robot.arm.holding == None;", "robot.arm.holdin == None;", 1)
    (diag,) = await session.replace_all(name, broken)
    actions = await session.client.text_document_code_action_async(lsp.CodeActionParams(
        text_document=doc, range=lsp.Range(start=far, end=lsp.Position(line=0, character=0)),
        context=lsp.CodeActionContext(diagnostics=[diag])))
    assert [a.title for a in actions] == ["Change to `holding`", "Declare `property(Object) holdin = None` in `Robot.arm`"]


async def test_edits_outside_the_text_are_clamped(session):
    await session.open("blueprint.abpl")
    name = "blueprint.abpl"
    end = lsp.Position(line=MAX, character=MAX)
    # an insertion past the end appends; a reversed range is the same range
    version = session.edit(name, [lsp.TextDocumentContentChangePartial(range=lsp.Range(start=end, end=end), text="\ntype Tail {}\n")])
    assert await session.diagnostics(session.uri(name), version) == []
    symbols = await session.client.text_document_document_symbol_async(lsp.DocumentSymbolParams(text_document=session.doc(name)))
    assert symbols[-1].name == "Tail"
    first = lsp.Position(line=0, character=0)
    after_type = lsp.Position(line=0, character=len("type"))
    version = session.edit(name, [lsp.TextDocumentContentChangePartial(range=lsp.Range(start=after_type, end=first), text="")])
    diags = await session.diagnostics(session.uri(name), version)
    assert diags and diags[0].range.start.line == 0  # ` Robot {` alone does not parse
    # a change to a document that is not open is ignored
    ghost = lsp.VersionedTextDocumentIdentifier(uri=session.uri("ghost.abpl"), version=3)
    session.client.text_document_did_change(lsp.DidChangeTextDocumentParams(
        text_document=ghost, content_changes=[lsp.TextDocumentContentChangeWholeDocument(text="x")]))
    assert await session.client.text_document_hover_async(lsp.HoverParams(
        text_document=lsp.TextDocumentIdentifier(uri=ghost.uri), position=first)) is None


async def test_invalid_notifications_are_dropped_and_the_document_is_unchanged(session):
    await session.open("blueprint.abpl")
    uri = session.uri("blueprint.abpl")
    session.client.protocol.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": 2},
                                                             "contentChanges": [{"range": lsp_range(-1, 0, 0, 0), "text": "x"}]})
    session.client.protocol.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": 2},
                                                             "contentChanges": [{"text": 5}]})
    await alive(session)  # the hover at `holding` still finds it where it was


@pytest_lsp.fixture(config=SERVER)
async def uninitialized(lsp_client: LanguageClient):
    lsp_client.capabilities = lsp.ClientCapabilities()  # pytest-lsp sends nothing before it knows them
    yield


async def test_requests_before_initialize(uninitialized, tmp_path):
    client = uninitialized
    doc = lsp.TextDocumentIdentifier(uri=(tmp_path / "a.abpl").as_uri())
    for send in [
        client.text_document_hover_async(lsp.HoverParams(text_document=doc, position=lsp.Position(line=0, character=0))),
        client.text_document_formatting_async(lsp.DocumentFormattingParams(
            text_document=doc, options=lsp.FormattingOptions(tab_size=2, insert_spaces=True))),
        client.workspace_symbol_async(lsp.WorkspaceSymbolParams(query="")),
        client.shutdown_async(None),
    ]:
        with pytest.raises(JsonRpcException) as caught:
            await send
        assert caught.value.code == NOT_INITIALIZED and "before `initialize`" in caught.value.message
    result = await client.initialize_session(lsp.InitializeParams(capabilities=lsp.ClientCapabilities(
        general=lsp.GeneralClientCapabilities(position_encodings=[lsp.PositionEncodingKind.Utf8, lsp.PositionEncodingKind.Utf32]))))
    assert result.capabilities.position_encoding == lsp.PositionEncodingKind.Utf16  # the one encoding it counts in
    assert await client.text_document_hover_async(lsp.HoverParams(text_document=doc, position=lsp.Position(line=0, character=0))) is None
    await client.shutdown_session()
