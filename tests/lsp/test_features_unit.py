"""Unit tests of the feature functions on `Document` snapshots (no server)."""

from __future__ import annotations

from pathlib import Path

import pytest
from lsprotocol import types as lsp

from abpl.diagnostics.span import SourceFile
from abpl.lsp.convert import offset, position, to_range, uri_of
from abpl.lsp.document import analyse, is_recipe
from abpl.lsp.features import code_actions, completion, definition, folding, hover, rename, semantic_tokens, signature, symbols
from abpl.lsp.features.context import context_at, open_call, trailing_path
from abpl.lsp.workspace import Workspace, apply_change

ROOT = Path(__file__).resolve().parents[2]
BLUEPRINT = (ROOT / "examples" / "lack_table" / "blueprint.abpl").read_text()


def doc_of(text: str, tmp_path: Path, name: str = "bp.abpl", version: int = 1):
    path = str(tmp_path / name)
    return analyse(uri_of(path), path, version, text)


def labels(doc, at: int) -> list[str]:
    return [i.label for i in completion.complete(doc, at)]


# ------------------------------------------------------------------ convert
def test_utf16_positions_round_trip():
    text = "a\U0001F600b\né\n"
    source = SourceFile("x", text)
    assert position(source, 2) == lsp.Position(line=0, character=3)  # after the astral character: 1 + 2 units
    for off in range(len(text) + 1):
        assert offset(source, position(source, off)) == off
    assert offset(source, lsp.Position(line=9, character=0)) == len(text)
    assert offset(source, lsp.Position(line=0, character=99)) == 3  # clamped to the line


def test_untitled_documents_keep_their_uri():
    from abpl.lsp.convert import path_of

    assert path_of("untitled:Untitled-1") == "untitled:Untitled-1"
    assert uri_of(path_of("untitled:Untitled-1")) == "untitled:Untitled-1"
    assert uri_of(path_of("file:///tmp/a%20b.abpl")) == "file:///tmp/a%20b.abpl"
    doc = analyse("untitled:Untitled-1", "untitled:Untitled-1", 1, "type A {}\nobject a(A) {}\n")
    assert doc.result.diagnostics == ()
    (loc,) = definition.definition(doc, doc.text.index("(A)") + 1)
    assert loc.uri == "untitled:Untitled-1" and loc.range.start == lsp.Position(line=0, character=5)


def test_apply_incremental_changes():
    text = "type A {}\n\U0001F600 x\n"
    change = lsp.TextDocumentContentChangePartial(
        range=lsp.Range(start=lsp.Position(line=1, character=2), end=lsp.Position(line=1, character=4)), text="yz")
    assert apply_change(text, change) == "type A {}\n\U0001F600yz\n"
    assert apply_change(text, lsp.TextDocumentContentChangeWholeDocument(text="new")) == "new"


def test_workspace_snapshot_is_never_stale(tmp_path):
    ws = Workspace()
    uri = uri_of(str(tmp_path / "a.abpl"))
    ws.open(uri, 1, "type A {}\n")
    first = ws.snapshot(uri)
    assert ws.snapshot(uri) is first  # cached while the version is the same
    ws.change(uri, 2, [lsp.TextDocumentContentChangeWholeDocument(text="type B {}\n")])
    second = ws.snapshot(uri)
    assert second.version == 2 and second.text == "type B {}\n"


# ------------------------------------------------------------------ context
def test_context_reads_half_typed_text(tmp_path):
    text = "action a(r(Robot)) {\n  pre { r.arm."
    doc = doc_of(text, tmp_path)
    ctx = context_at(doc, len(text))
    assert [h.keyword for h in ctx.headers] == ["ACTION", "PRE"]
    assert trailing_path(ctx.statement) == [("r", None), ("arm", None)]
    ctx = context_at(doc_of("step s: go(a[1], b", tmp_path), len("step s: go(a[1], b"))
    assert ctx.partial == "b" and open_call(ctx.statement) == (3, 1)


# ---------------------------------------------------------------- completion
def test_members_after_dot_follow_the_static_type(tmp_path):
    text = BLUEPRINT.replace("leg.hole.attached_to == None;", "leg.hole.", 1)
    doc = doc_of(text, tmp_path)
    at = text.index("leg.hole.") + len("leg.hole.")
    assert labels(doc, at) == ["attached_to"]
    at = text.index("leg.hole.") + len("leg.")
    assert labels(doc, at) == ["hole"]
    # in a body: members of the type the body belongs to
    text2 = BLUEPRINT.replace("object table_top(TableTop) {}", "object table_top(TableTop) { hole[1]. }")
    doc2 = doc_of(text2, tmp_path)
    assert labels(doc2, text2.index("hole[1].") + len("hole[1].")) == ["attached_to"]


def test_no_members_after_a_property(tmp_path):
    text = BLUEPRINT.replace("robot.arm.holding == None;", "robot.arm.holding.", 1)
    doc = doc_of(text, tmp_path)
    assert labels(doc, text.index("holding.") + len("holding.")) == []


def test_completion_in_comments_is_empty(tmp_path):
    text = "// robot.\n" + BLUEPRINT
    assert labels(doc_of(text, tmp_path), len("// robot.")) == []


def test_top_level_keywords_and_objects(tmp_path):
    doc = doc_of(BLUEPRINT + "\n", tmp_path)
    got = labels(doc, len(BLUEPRINT) + 1)
    assert got[:8] == list(completion.TOP_KEYWORDS)
    assert {"table_top", "leg", "robot"} <= set(got)


def test_import_offers_standard_modules(tmp_path):
    doc = doc_of("import ", tmp_path)
    assert "assembly" in labels(doc, len("import "))
    assert labels(doc_of("import assembly", tmp_path), len("import assembly")) == labels(doc, len("import "))


def test_values_after_comparison(tmp_path):
    text = BLUEPRINT.replace("robot.arm.holding == None;", "robot.arm.holding == ", 1)
    got = labels(doc_of(text, tmp_path), text.index("holding == ") + len("holding == "))
    assert {"robot", "leg", "None", "True"} <= set(got)


def test_step_arguments_are_filtered_by_parameter_type(tmp_path):
    recipe = "step pick_up_leg("
    (tmp_path / "bp.abpl").write_text(BLUEPRINT)
    doc = doc_of(recipe, tmp_path, "recipe.abpl")
    assert is_recipe(recipe) and doc.companions == (str(tmp_path / "bp.abpl"),)
    assert labels(doc, len(recipe)) == ["robot"]
    sig = signature.signature_help(doc, len(recipe))
    assert sig.signatures[0].label == "pick_up_leg(robot(Robot), leg(Leg))" and sig.active_parameter == 0
    (p0, p1) = sig.signatures[0].parameters
    assert sig.signatures[0].label[p1.label[0]:p1.label[1]] == "leg(Leg)"


# ------------------------------------------------------------------- hover
def test_hover_on_object_and_type(tmp_path):
    doc = doc_of(BLUEPRINT, tmp_path)
    h = hover.hover(doc, BLUEPRINT.index("object table_top") + len("object "))
    assert "object table_top(TableTop)" in h.contents.value and "type `TableTop`" in h.contents.value
    h = hover.hover(doc, BLUEPRINT.index("table_top.upside_down"))
    assert h.contents.value.startswith("```abpl\ntable_top(TableTop)\n```") and "*parameter* of `flip_table`" in h.contents.value
    assert "type `TableTop`; members `hole`, `upside_down`" in h.contents.value
    h = hover.hover(doc, BLUEPRINT.index("TableTop {"))
    assert "members `hole`, `upside_down`" in h.contents.value
    assert hover.hover(doc, 0) is None  # the keyword `type`


# ------------------------------------------------------------------ rename
def test_rename_refuses_stdlib_and_bad_names(tmp_path):
    text = "import assembly;\ntype Leg : Part {}\n"
    doc = doc_of(text, tmp_path)
    with pytest.raises(rename.RenameError):
        rename.prepare_rename(doc, text.index("Part"))
    with pytest.raises(rename.RenameError):
        rename.rename(doc, text.index("Leg"), "9x")
    edit = rename.rename(doc, text.index("Leg"), "Leg2")
    assert [e.new_text for e in edit.changes[doc.uri]] == ["Leg2"]


# ------------------------------------------------------------- code actions
def test_quick_fix_inserts_property_into_inline_type(tmp_path):
    text = BLUEPRINT.replace("robot.arm.holding = leg;", "robot.arm.grip = leg;", 1)
    doc = doc_of(text, tmp_path)
    actions = code_actions.code_actions(doc, 0, len(text))
    add = next(a for a in actions if "grip" in a.title)
    (edit,) = add.edit.changes[doc.uri]
    assert edit.new_text == "    property(Object) grip = None;\n"
    assert edit.range.start.line == 3  # above the `}` closing `object arm {`
    fixed = text.splitlines(keepends=True)
    fixed.insert(edit.range.start.line, edit.new_text)
    assert analyse(doc.uri, doc.path, 2, "".join(fixed)).result.diagnostics == ()


def test_quick_fix_declares_property_in_a_top_level_inline_object(tmp_path):
    text = "object box {\n  property(bool) open = False;\n}\ngoal g() {\n  box.closed == True;\n}\n"
    doc = doc_of(text, tmp_path)
    add = next(a for a in code_actions.code_actions(doc, 0, len(text)) if "closed" in a.title)
    (edit,) = add.edit.changes[doc.uri]
    assert edit.new_text == "  property(bool) closed = False;\n" and edit.range.start.line == 2
    fixed = text.splitlines(keepends=True)
    fixed.insert(edit.range.start.line, edit.new_text)
    assert analyse(doc.uri, doc.path, 2, "".join(fixed)).result.diagnostics == ()


def test_did_you_mean_for_unknown_type(tmp_path):
    text = "type Robot {}\naction a(r(Robt)) {}\ngoal g() {}\n"
    doc = doc_of(text, tmp_path)
    fixes = [a for a in code_actions.code_actions(doc, 0, len(text)) if a.title.startswith("Change to")]
    assert [a.title for a in fixes] == ["Change to `Robot`"]
    (edit,) = fixes[0].edit.changes[doc.uri]
    assert edit.range == to_range(doc.source, doc.result.diagnostics[0].span)


# ------------------------------------------------- symbols, folding, tokens
def test_symbols_folding_tokens_on_broken_text(tmp_path):
    text = "/* a\n   b */\ntype A {\n  property(bool) x = True;\n}\naction go(a(A)) {\n  pre { a.x == True; \n"
    doc = doc_of(text, tmp_path)
    assert doc.result.diagnostics  # it does not parse completely
    syms = symbols.document_symbols(doc.module, doc.source)
    assert [s.name for s in syms] == ["A", "go"] and [c.name for c in syms[1].children] == ["a"]
    folds = {(f.start_line, f.end_line, f.kind) for f in folding.folding_ranges(doc.module)}
    assert (0, 1, lsp.FoldingRangeKind.Comment) in folds and (2, 4, None) in folds
    data = semantic_tokens.semantic_tokens(doc)
    kinds = [semantic_tokens.TOKEN_TYPES[data[i + 3]] for i in range(0, len(data), 5)]
    assert kinds[:4] == ["comment", "comment", "keyword", "type"]
    assert "parameter" in kinds and "property" in kinds


def test_workspace_symbol_query_is_fuzzy(tmp_path):
    doc = doc_of(BLUEPRINT, tmp_path)
    found = symbols.workspace_symbols([(doc.path, doc.module, doc.source)], "atltt")
    assert [s.name for s in found] == ["attach_leg_to_top"]


def test_rename_and_references_across_an_import(tmp_path):
    (tmp_path / "parts.abpl").write_text("// A leg.\ntype Leg {\n  property(bool) fixed = False;\n}\n")
    text = 'import "parts.abpl";\nobject leg(Leg) {}\naction fix(l(Leg)) {\n  pre { l.fixed == False; }\n  post { l.fixed = True; }\n}\ngoal g() {}\n'
    doc = doc_of(text, tmp_path, "main.abpl")
    assert doc.result.diagnostics == ()
    h = hover.hover(doc, text.index("Leg"))
    assert "A leg." in h.contents.value
    edit = rename.rename(doc, text.index("fixed"), "done")
    parts_uri = uri_of(str(tmp_path / "parts.abpl"))
    assert set(edit.changes) == {doc.uri, parts_uri}
    assert len(edit.changes[doc.uri]) == 2 and len(edit.changes[parts_uri]) == 1
    assert edit.changes[parts_uri][0].range == lsp.Range(start=lsp.Position(line=2, character=17),
                                                         end=lsp.Position(line=2, character=22))


# a column counted by walking its line, as convert did before it used the astral offsets
def _reference_position(source: SourceFile, off: int) -> lsp.Position:
    line, col = source.position(off)
    return lsp.Position(line=line - 1, character=len(source.line_text(line)[: col - 1].encode("utf-16-le")) // 2)


def _reference_offset(source: SourceFile, pos: lsp.Position) -> int:
    line = pos.line + 1
    if line > len(source.line_starts):
        return len(source.text)
    units = col = 0
    for ch in source.line_text(line):
        if units >= pos.character:
            break
        units += 2 if ord(ch) > 0xFFFF else 1
        col += 1
    return source.line_starts[line - 1] + col


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(["a", "\n", "\r\n", "é", "\U0001F600", "\U00010000", " ", "x\U0001F600y"]), max_size=15)
       .map("".join))
def test_positions_equal_walking_the_line(text):
    source = SourceFile("x", text)
    for off in range(-1, len(text) + 2):
        assert position(source, off) == _reference_position(source, off)
    for line in range(text.count("\n") + 3):
        for ch in range(12):
            pos = lsp.Position(line=line, character=ch)
            assert offset(source, pos) == _reference_offset(source, pos)
