"""The parser: AST shapes and spans, and recovery (several errors in one run, right positions)."""

from __future__ import annotations

from abpl.diagnostics import codes
from abpl.syntax import ast
from abpl.syntax.parser import parse

from .helpers import EXAMPLES


def _codes(result):
    return [(d.code.code, d.span.line, d.span.col) for d in result.diagnostics]


def test_listing_2_parses_without_errors():
    result = parse((EXAMPLES / "blueprint.abpl").read_text(encoding="utf-8"), "blueprint.abpl")
    assert result.diagnostics == ()
    kinds = [type(i).__name__ for i in result.module.items]
    assert kinds.count("TypeDecl") == 4 and kinds.count("ActionDecl") == 3 and kinds.count("GoalDecl") == 1
    flip = next(i for i in result.module.items if isinstance(i, ast.ActionDecl) and i.name.name == "flip_table")
    assert [(p.name.name, p.type.name, p.size.value if p.size else None) for p in flip.params] == [
        ("robot", "Robot", 2), ("leg", "Leg", 4), ("table_top", "TableTop", None)]
    first = flip.pre[0]
    assert first.op == "==" and first.left.text() == "leg[2].hole.attached_to" and first.right.text() == "table_top.hole[1]"
    assert (first.left.span.line, first.left.span.col) == (45, 5)
    assert (first.right.segments[1].index.span.line, first.right.segments[1].index.span.col) == (45, 47)


def test_listing_3_parses_as_steps():
    result = parse((EXAMPLES / "recipe.abpl").read_text(encoding="utf-8"), "recipe.abpl")
    assert result.diagnostics == ()
    steps = result.module.items
    assert len(steps) == 9 and all(isinstance(s, ast.StepDecl) for s in steps)
    assert steps[-1].action.name == "flip_table" and [a.text() for a in steps[-1].args] == ["robot", "leg", "table_top"]


def test_spans_of_declarations():
    text = "type Robot {\n  object arm {\n    property(Object) holding = None;\n  }\n}\n"
    module = parse(text).module
    robot = module.items[0]
    arm = robot.body.items[0]
    holding = arm.body.items[0]
    assert (robot.span.line, robot.span.col, robot.span.end_line) == (1, 1, 5)
    assert (arm.name.span.line, arm.name.span.col) == (2, 10) and arm.type is None
    assert (holding.name.span.line, holding.name.span.col, holding.name.span.end_col) == (3, 22, 29)
    assert isinstance(holding.default, ast.Literal) and holding.default.value == "None"
    assert text[holding.span.start:holding.span.end] == "property(Object) holding = None;"


def test_step_extensions():
    step = parse("step a0: attach(r[0], [leg[1], leg[2]]) with { t.hole[0] = top.hole[2]; } after p0, p1;").module.items[0]
    assert step.label.name == "a0" and step.action.name == "attach"
    assert isinstance(step.args[1], ast.ListArg) and [p.text() for p in step.args[1].items] == ["leg[1]", "leg[2]"]
    assert [(b.target.text(), b.value.text()) for b in step.bindings] == [("t.hole[0]", "top.hole[2]")]
    assert [a.name for a in step.after] == ["p0", "p1"]


def test_imports():
    items = parse('import assembly;\nimport "parts/leg.abpl";').module.items
    assert [(i.target, i.is_path) for i in items] == [("assembly", False), ("parts/leg.abpl", True)]


def test_empty_text_and_comments_only():
    assert parse("").module.items == () and parse("").diagnostics == ()
    result = parse("// nothing\n/* here */\n# at all\n")
    assert result.module.items == () and result.diagnostics == () and len(result.module.comments) == 3


def test_recovery_reports_several_errors_in_one_run():
    text = ("type Arm {\n"
            "  property(Object) holding = None\n"        # 2: missing `;`
            "  property(bool) busy = False;\n"
            "}\n"
            "object arm(Arm) { holding = ; }\n"          # 5: missing value
            "action a(x(Arm)) { pre { x.busy = True; } }\n"  # 6: `=` in pre
            "obejct b(Arm) {}\n"                         # 7: misspelt keyword
            "type B { property(bool) on = False; }\n")
    result = parse(text)
    assert _codes(result) == [("E0004", 2, 34), ("E0001", 5, 29), ("E0001", 6, 33), ("E0001", 7, 1)]
    # what could be parsed is kept, in order
    names = [i.name.name for i in result.module.items]
    assert names == ["Arm", "arm", "a", "B"]
    assert result.diagnostics[3].help == "did you mean `object`?"


def test_recovery_skips_a_broken_block_statement_whole():
    text = ("type T { property(bool) on = False; }\n"
            "acton a(t(T)) {\n  pre { t.on == False; }\n  post { t.on = True; }\n}\n"
            "action b(t(T)) { post { t.on = False; } }\n")
    result = parse(text)
    assert _codes(result) == [("E0001", 2, 1)]
    assert [i.name.name for i in result.module.items] == ["T", "b"]


def test_recovery_does_not_duplicate_declarations():
    # regression: lark extends left-recursive lists in place; restoring after an error
    # used to leave the first action twice in the module
    text = ("type T { property(bool) on = False; }\n"
            "action a(t(T)) { post { t.on = True; } }\n"
            "acton b(t(T)) { pre { t.on == False; } }\n")
    names = [i.name.name for i in parse(text).module.items]
    assert names == ["T", "a"]


def test_missing_semicolon_points_after_the_statement():
    result = parse("type T {\n  property(bool) on = False\n}\n")
    (d,) = result.diagnostics
    assert d.code is codes.SYNTAX_MISSING_SEMICOLON
    assert (d.span.line, d.span.col) == (2, 28) and d.span.start == d.span.end
    assert len(result.module.items[0].body.items) == 1  # the property is still there


def test_unclosed_block_before_a_declaration():
    result = parse("type T {\n  property(bool) on = False;\n\naction a(t(T)) {}\n")
    (d,) = result.diagnostics
    assert (d.code.code, d.span.line, d.span.col) == ("E0001", 4, 1)
    assert d.secondary and d.secondary[0].span.line == 2
    assert [type(i).__name__ for i in result.module.items] == ["TypeDecl", "ActionDecl"]


def test_end_of_file_inside_a_block():
    result = parse("type T {\n  group g(T) [")
    assert [d.code.code for d in result.diagnostics] == ["E0003"]
    assert result.diagnostics[0].primary.message == "expected an integer"


def test_stray_characters_are_reported_once():
    result = parse("type T { property(bool) a = False; property(bool) b = False; }\n"
                   "action x(t(T)) { pre { t.a == True && t.b == True; } }\n")
    assert _codes(result) == [("E0002", 2, 36)]
    assert result.diagnostics[0].message == "unexpected characters `&&`"


def test_expected_tokens_are_exact():
    # after `stpe` at the top level only `.`, `[` or `=` can follow an identifier
    (d,) = parse("x y;").diagnostics
    assert d.message == "expected a declaration, found identifier `x`"
    (d,) = parse("type T {} T.;").diagnostics
    assert d.message == "expected an identifier, found `;`"


def test_reserved_word_as_a_name():
    (d,) = parse("type T {}\nobject step(T) {}").diagnostics
    assert (d.span.line, d.span.col) == (2, 8)
    assert d.help == "`step` is a reserved word and cannot be used as a name"


def test_unterminated_comment():
    result = parse("type T {}\n/* open\ntype U {}\n")
    assert _codes(result) == [("E0005", 2, 1)]
    assert [i.name.name for i in result.module.items] == ["T"]


def test_ast_to_json_is_plain_data():
    import json

    module = parse((EXAMPLES / "blueprint.abpl").read_text(encoding="utf-8"), "b.abpl").module
    data = module.to_json()
    assert json.loads(json.dumps(data)) == data
    assert data["items"][0]["node"] == "TypeDecl" and data["items"][0]["name"]["name"] == "Robot"


# ---------------------------------------------------------------- fast tree building
def reference_lark_parser():
    import lark

    from abpl.syntax.grammar import grammar_text

    return lark.Lark(grammar_text(), parser="lalr", lexer="basic", propagate_positions=True,
                     maybe_placeholders=True, cache=False)


def _tree_dump(t):
    import lark

    if isinstance(t, lark.Tree):
        m = t._meta
        pos = None if m is None or m.empty else (m.line, m.column, m.start_pos, m.end_line, m.end_column, m.end_pos)
        return (t.data, pos, [_tree_dump(c) for c in t.children])
    if isinstance(t, lark.Token):
        return (t.type, str(t), t.start_pos, t.end_pos)
    return t


def _parse_with(parser, text):
    from abpl.syntax.lexer import tokenize

    ip = parser.parse_interactive("")
    for tok in tokenize(text).tokens:
        ip.feed_token(tok)
    return ip.feed_eof()


def test_fast_callbacks_build_the_same_trees_as_lark():
    from lark.exceptions import UnexpectedInput

    from abpl.syntax.grammar import lalr_parser

    from .helpers import ERRORS, PROGRAMS, ROOT

    reference = reference_lark_parser()
    files = [EXAMPLES / "blueprint.abpl", EXAMPLES / "recipe.abpl", ROOT / "stdlib" / "assembly.abpl",
             *PROGRAMS.glob("*.abpl"), *ERRORS.rglob("*.abpl")]
    compared = 0
    for path in files:
        text = path.read_text(encoding="utf-8")
        try:
            expected = _tree_dump(_parse_with(reference, text))
        except UnexpectedInput:
            continue  # a syntax error case
        assert _tree_dump(_parse_with(lalr_parser(), text)) == expected, path
        compared += 1
    assert compared >= 60


def test_doc_comments_are_the_comment_block_right_above_and_never_a_trailing_comment():
    module = parse("""type A {
    property(bool) a = True; // about a
    property(bool) b = True;
    // about c,
    /* on two lines */
    property(bool) c = True;
    property(bool) d = True; /* after d */ // and more
    // about e
    property(bool) e = True;

    property(bool) f = True;
} // the end of A
type B {}
type C { // after the brace
    object g(B) {}
}
""").module
    a_type, b_type, c_type = module.items
    docs = {m.name.name: ast.doc_comment(module, m) for m in a_type.body.items}
    assert docs == {"a": None, "b": None, "c": "about c,\non two lines", "d": None, "e": "about e", "f": None}
    assert ast.doc_comment(module, b_type) is None
    assert ast.doc_comment(module, c_type.body.items[0]) is None
