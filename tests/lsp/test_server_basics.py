"""End to end over stdio: diagnostics on open and on change, never for an older version; the server survives."""

from __future__ import annotations

import pytest
from lsprotocol import types as lsp

from abpl.driver import compile_paths

pytestmark = pytest.mark.asyncio


async def test_clean_blueprint_has_no_diagnostics(session):
    assert await session.open("blueprint.abpl") == []


async def test_recipe_is_checked_against_its_blueprint(session):
    # alone it would say "unknown action": the blueprint next to it is part of its program
    assert await session.open("recipe.abpl") == []


async def test_diagnostics_on_change_match_the_compiler(session, project):
    await session.open("blueprint.abpl")
    text = (project / "blueprint.abpl").read_text().replace("robot.arm.holding == None;", "robot.arm.holdin == None;", 1)
    diags = await session.replace_all("blueprint.abpl", text)
    (project / "broken.abpl").write_text(text)
    expected = compile_paths([str(project / "broken.abpl")]).diagnostics
    assert [d.code for d in diags] == [e.code.code for e in expected] == ["E0103"]
    d = diags[0]
    line = text.splitlines()[d.range.start.line]
    assert line[d.range.start.character:d.range.end.character] == "holdin"
    assert "did you mean `holding`?" in d.message
    assert d.severity == lsp.DiagnosticSeverity.Error and d.source == "abplc"


async def test_incremental_edits_and_only_latest_version_published(session):
    await session.open("blueprint.abpl")
    pos = session.position("blueprint.abpl", "upside_down = True")
    # three quick edits: type `xyz` one character at a time after `upside_down`
    end = lsp.Position(line=pos.line, character=pos.character + len("upside_down"))
    last = 0
    for i, ch in enumerate("xyz"):
        at = lsp.Position(line=end.line, character=end.character + i)
        last = session.edit("blueprint.abpl", [lsp.TextDocumentContentChangePartial(range=lsp.Range(start=at, end=at), text=ch)])
    diags = await session.diagnostics(session.uri("blueprint.abpl"), last)
    uri = session.uri("blueprint.abpl")
    versions = [p.version for p in session.published if p.uri == uri]
    assert versions == sorted(versions), "never a result for an older version after a newer one"
    assert all(v in (1, last) for v in versions), versions  # debounced: the intermediate versions are skipped
    # `upside_downxyz` is now unknown where `upside_down` is used
    assert {d.code for d in diags} == {"E0103"}
    assert all(d.message.splitlines()[0] == "no member `upside_down` in type `TableTop`" for d in diags)


async def test_syntax_errors_are_reported_with_positions(session):
    diags = await session.open("blueprint.abpl", "type A {\n  property(bool) x = True\n}\n")
    assert [d.code for d in diags] == ["E0004"]
    assert diags[0].range.start == lsp.Position(line=1, character=25)


async def test_server_survives_garbage_and_keeps_answering(session):
    await session.open("blueprint.abpl")
    for text in ["", "}}}}", "type", "/* unterminated", "step (((", "\x00\u00e9\U0001F600 ;;", "object x(", "type A : A {}"]:
        diags = await session.replace_all("blueprint.abpl", text)
        assert isinstance(diags, list)
        hover = await session.client.text_document_hover_async(lsp.HoverParams(
            text_document=session.doc("blueprint.abpl"), position=lsp.Position(line=0, character=2)))
        assert hover is None or hover.contents
        items = await session.client.text_document_completion_async(lsp.CompletionParams(
            text_document=session.doc("blueprint.abpl"), position=lsp.Position(line=0, character=len(text))))
        assert items is not None
    # still alive and correct afterwards
    assert await session.replace_all("blueprint.abpl", "type A {}\n") == []


async def test_utf16_columns(session):
    # an astral character (two UTF-16 units) before the error moves the LSP column by 2
    text = "// \U0001F600\ntype A { property(bool) x = True; }\nobject a(A) { y\U0001F600 = True; }\n"
    diags = await session.open("blueprint.abpl", text)
    assert diags, "an unexpected character is reported"
    d = next(d for d in diags if d.code == "E0002")
    assert d.range.start.line == 2
    assert d.range.start.character == len("object a(A) { y")
    assert d.range.end.character == len("object a(A) { y") + 2


async def test_editing_a_blueprint_rechecks_the_open_recipe(session):
    await session.open("blueprint.abpl")
    assert await session.open("recipe.abpl") == []
    mark = len(session.published)
    text = session.texts[session.uri("blueprint.abpl")].replace("action pick_up_leg(", "action pick_leg(")
    assert await session.replace_all("blueprint.abpl", text) == []
    diags = await session.next_diagnostics(session.uri("recipe.abpl"), mark)
    assert {d.code for d in diags} == {"E0106"} and len(diags) == 4
    assert all("unknown action `pick_up_leg`" in d.message for d in diags)
    # and a request on the recipe sees the new blueprint too
    hover = await session.client.text_document_hover_async(lsp.HoverParams(
        text_document=session.doc("recipe.abpl"), position=session.position("recipe.abpl", "flip_table")))
    assert "flip_table(robot(Robot) [2]" in hover.contents.value


async def test_requests_on_unknown_documents_and_positions_are_empty(session):
    ghost = lsp.TextDocumentIdentifier(uri=session.uri("never-opened.abpl"))
    far = lsp.Position(line=10_000, character=10_000)
    assert await session.client.text_document_hover_async(lsp.HoverParams(text_document=ghost, position=far)) is None
    assert list(await session.client.text_document_definition_async(lsp.DefinitionParams(text_document=ghost, position=far))) == []
    await session.open("blueprint.abpl")
    doc = session.doc("blueprint.abpl")
    assert await session.client.text_document_hover_async(lsp.HoverParams(text_document=doc, position=far)) is None
    result = await session.client.text_document_completion_async(lsp.CompletionParams(text_document=doc, position=far))
    assert {"type", "action", "robot"} <= {i.label for i in result.items}  # clamped to the end: a new top-level statement
