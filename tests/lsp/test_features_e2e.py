"""End to end over stdio: every language feature on the Lack example."""

from __future__ import annotations

import pytest
from lsprotocol import types as lsp

from abpl.lsp.features.semantic_tokens import TOKEN_TYPES

pytestmark = pytest.mark.asyncio
BP = "blueprint.abpl"
RC = "recipe.abpl"


def _text_at(text: str, rng: lsp.Range) -> str:
    line = text.splitlines()[rng.start.line]
    return line[rng.start.character:rng.end.character]


async def test_hover_shows_declaration_type_default_and_doc(session):
    text = "// Whether the top lies face down.\n" + (session.root / BP).read_text()
    await session.open(BP, text)
    hover = await session.client.text_document_hover_async(lsp.HoverParams(
        text_document=session.doc(BP), position=session.position(BP, "upside_down == True", 3)))
    value = hover.contents.value
    assert "property(bool) upside_down = True" in value
    assert "type `bool`, default `True`" in value
    assert "of `TableTop`" in value
    assert _text_at(text, hover.range) == "upside_down"
    # the doc comment belongs to the first type
    hover = await session.client.text_document_hover_async(lsp.HoverParams(
        text_document=session.doc(BP), position=session.position(BP, "Robot", 1)))
    assert "Whether the top lies face down." in hover.contents.value


async def test_definition_and_references(session):
    await session.open(BP)
    text = session.texts[session.uri(BP)]
    pos = session.position(BP, "robot.arm.holding == leg", len("robot.arm."))
    locs = await session.client.text_document_definition_async(lsp.DefinitionParams(text_document=session.doc(BP), position=pos))
    assert len(locs) == 1 and locs[0].range.start == session.position(BP, "holding")
    refs = await session.client.text_document_references_async(lsp.ReferenceParams(
        text_document=session.doc(BP), position=pos, context=lsp.ReferenceContext(include_declaration=True)))
    assert len(refs) == text.count("holding")
    assert all(_text_at(text, r.range) == "holding" for r in refs)
    # a parameter: its uses inside its action only
    pos = session.position(BP, "flip_table(robot(Robot) [2], leg", len("flip_table(robot(Robot) [2], "))
    refs = await session.client.text_document_references_async(lsp.ReferenceParams(
        text_document=session.doc(BP), position=pos, context=lsp.ReferenceContext(include_declaration=False)))
    assert len(refs) == 4 and all(r.range.start.line > pos.line for r in refs)
    # a type, used as a parameter type, from the recipe's program too
    await session.open(RC)
    pos = session.position(RC, "leg[1]")
    locs = await session.client.text_document_definition_async(lsp.DefinitionParams(text_document=session.doc(RC), position=pos))
    assert locs[0].uri == session.uri(BP) and locs[0].range.start == session.position(BP, "leg(Leg) [4]")


async def test_rename_across_files(session):
    await session.open(BP)
    await session.open(RC)
    pos = session.position(RC, "pick_up_leg")
    prep = await session.client.text_document_prepare_rename_async(lsp.PrepareRenameParams(text_document=session.doc(RC), position=pos))
    assert prep.placeholder == "pick_up_leg"
    edit = await session.client.text_document_rename_async(lsp.RenameParams(
        text_document=session.doc(RC), position=pos, new_name="fetch_leg"))
    bp, rc = session.texts[session.uri(BP)], session.texts[session.uri(RC)]
    assert set(edit.changes) == {session.uri(BP), session.uri(RC)}
    assert len(edit.changes[session.uri(RC)]) == rc.count("pick_up_leg") == 4
    assert len(edit.changes[session.uri(BP)]) == bp.count("pick_up_leg") == 1
    # a keyword is refused: no edit
    edit = await session.client.text_document_rename_async(lsp.RenameParams(
        text_document=session.doc(RC), position=pos, new_name="action"))
    assert edit is None
    # nothing to rename on a keyword
    prep = await session.client.text_document_prepare_rename_async(lsp.PrepareRenameParams(
        text_document=session.doc(RC), position=lsp.Position(line=0, character=1)))
    assert prep is None


async def _labels(session, name, pos):
    result = await session.client.text_document_completion_async(lsp.CompletionParams(text_document=session.doc(name), position=pos))
    items = result.items if isinstance(result, lsp.CompletionList) else result
    return [i.label for i in items]


async def test_completion_members_types_keywords(session):
    await session.open(BP)
    # members after a dot, for the static type of the path (a half-typed statement)
    text = session.texts[session.uri(BP)].replace("robot.arm.holding == None;", "robot.arm.", 1)
    await session.replace_all(BP, text)
    assert await _labels(session, BP, session.position(BP, "robot.arm.", len("robot.arm."))) == ["holding"]
    assert await _labels(session, BP, session.position(BP, "robot.arm.", len("robot."))) == ["arm"]
    assert sorted(await _labels(session, BP, session.position(BP, "table_top.hole[0]", len("table_top."), nth=0))) == ["hole", "upside_down"]
    # types inside ( )
    labels = await _labels(session, BP, session.position(BP, "(Robot), leg", 1))
    assert "Leg" in labels and "TableTop" in labels and "bool" not in labels
    labels = await _labels(session, BP, session.position(BP, "(bool)", 1))
    assert "bool" in labels and "AttachmentSpot" in labels
    # keywords at the start of a statement in an action body
    assert await _labels(session, BP, session.position(BP, "  pre {", 2)) == ["pre", "post"]


async def test_completion_and_signature_in_recipe_steps(session):
    await session.open(BP)
    text = (session.root / RC).read_text() + "step attach_leg_to_top(robot[1], "
    await session.open(RC, text)
    end = session.position(RC, "robot[1], ", len("robot[1], "), nth=text.count("robot[1], ") - 1)
    # the second parameter is a Leg: only `leg` fits
    assert await _labels(session, RC, end) == ["leg"]
    sig = await session.client.text_document_signature_help_async(lsp.SignatureHelpParams(text_document=session.doc(RC), position=end))
    assert sig.signatures[0].label == "attach_leg_to_top(robot(Robot), leg(Leg), table_top(TableTop))"
    assert sig.active_parameter == 1
    # actions after `step`
    labels = await _labels(session, RC, lsp.Position(line=1, character=5))
    assert labels == ["attach_leg_to_top", "flip_table", "pick_up_leg"]


async def test_document_and_workspace_symbols(session):
    await session.open(BP)
    syms = await session.client.text_document_document_symbol_async(lsp.DocumentSymbolParams(text_document=session.doc(BP)))
    names = [s.name for s in syms]
    assert names[:4] == ["Robot", "AttachmentSpot", "TableTop", "Leg"]
    table_top = syms[2]
    assert table_top.kind == lsp.SymbolKind.Class and [c.name for c in table_top.children] == ["hole", "upside_down"]
    ws = await session.client.workspace_symbol_async(lsp.WorkspaceSymbolParams(query="attach"))
    assert {s.name for s in ws} >= {"attach_leg_to_top", "attached_to"}
    # half-typed: the outline still has what parses
    await session.replace_all(BP, session.texts[session.uri(BP)] + "\ntype Half {\n  property(bool) ok = True;\n  object x(")
    syms = await session.client.text_document_document_symbol_async(lsp.DocumentSymbolParams(text_document=session.doc(BP)))
    assert "Half" in [s.name for s in syms]


async def test_semantic_tokens_and_folding(session):
    await session.open(BP)
    tokens = await session.client.text_document_semantic_tokens_full_async(lsp.SemanticTokensParams(text_document=session.doc(BP)))
    data = tokens.data
    assert len(data) % 5 == 0 and data
    # decode: the first token is `type` (a keyword), then `Robot` (a type, declared)
    assert TOKEN_TYPES[data[3]] == "keyword" and data[2] == 4
    assert TOKEN_TYPES[data[8]] == "type" and data[7] == 5 and data[9] & 1
    folds = await session.client.text_document_folding_range_async(lsp.FoldingRangeParams(text_document=session.doc(BP)))
    assert lsp.FoldingRange(start_line=0, end_line=4) in [lsp.FoldingRange(start_line=f.start_line, end_line=f.end_line) for f in folds]


async def test_formatting_is_abplc_fmt(session):
    from abpl.syntax.format import format_source

    text = "type  A{property(bool) x=True;}\n"
    await session.open(BP, text)
    edits = await session.client.text_document_formatting_async(lsp.DocumentFormattingParams(
        text_document=session.doc(BP), options=lsp.FormattingOptions(tab_size=2, insert_spaces=True)))
    assert len(edits) == 1 and edits[0].new_text == format_source(text, "x").text
    await session.replace_all(BP, "type A {")
    edits = await session.client.text_document_formatting_async(lsp.DocumentFormattingParams(
        text_document=session.doc(BP), options=lsp.FormattingOptions(tab_size=2, insert_spaces=True)))
    assert not edits  # syntax errors: never touched


async def test_code_actions_quick_fixes(session):
    text = (session.root / BP).read_text()
    text = text.replace("robot.arm.holding == None;", "robot.arm.holdin == None;", 1).replace(
        "table_top.upside_down == False;", "table_top.flipped == True;")
    diags = await session.open(BP, text)
    assert len(diags) == 2
    actions = await session.client.text_document_code_action_async(lsp.CodeActionParams(
        text_document=session.doc(BP), range=diags[0].range, context=lsp.CodeActionContext(diagnostics=diags[:1])))
    fix = next(a for a in actions if a.title == "Change to `holding`")
    (edit,) = fix.edit.changes[session.uri(BP)]
    assert edit.new_text == "holding" and _text_at(text, edit.range) == "holdin"
    actions = await session.client.text_document_code_action_async(lsp.CodeActionParams(
        text_document=session.doc(BP), range=diags[1].range, context=lsp.CodeActionContext(diagnostics=diags[1:])))
    add = next(a for a in actions if "flipped" in a.title)
    (edit,) = add.edit.changes[session.uri(BP)]
    assert edit.new_text.strip() == "property(bool) flipped = False;"
    # applying it makes that error go away
    lines = text.splitlines(keepends=True)
    lines.insert(edit.range.start.line, edit.new_text)
    diags = await session.replace_all(BP, "".join(lines))
    assert [d.code for d in diags] == ["E0103"] and "holdin" in diags[0].message
