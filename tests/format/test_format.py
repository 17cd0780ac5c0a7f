"""The canonical formatter: golden files, its properties (idempotence, IR and
comment preservation) on the examples and on random mutations of them, and the
`fmt` subcommand."""

from __future__ import annotations

import argparse
import io
import json
import random
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.commands import fmt
from abpl.driver import compile_paths, compile_text
from abpl.syntax.format import format_source
from abpl.syntax.lexer import tokenize
from abpl.syntax.parser import parse

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
INPUTS = sorted(p for p in DATA.glob("*.abpl") if not p.name.endswith(".expected.abpl"))
EXAMPLES = [
    ROOT / "examples" / "lack_table" / "blueprint.abpl",
    ROOT / "examples" / "lack_table" / "recipe.abpl",
    ROOT / "stdlib" / "assembly.abpl",
]
SPAN = re.compile(r"^.*:\d+:\d+$")


# ------------------------------------------------------------------------ helpers
def fmt_text(text: str, path: str = "<input>") -> str:
    result = format_source(text, path)
    assert result.text is not None, [d.message for d in result.diagnostics]
    return result.text


def _strip(value, docs: bool):
    if isinstance(value, dict):
        return {k: _strip(v, docs) for k, v in value.items() if docs or k != "doc"}
    if isinstance(value, list):
        return [_strip(v, docs) for v in value]
    if isinstance(value, str) and SPAN.match(value):
        return "<span>"
    return value


def ir_signature(result, docs: bool = True):
    """The IR and the diagnostics of a compilation, without spans (and without doc comments if not `docs`)."""
    program = None if result.program is None else _strip(json.loads(result.program.dumps()), docs)
    diagnostics = sorted((d.code.code, d.message) for d in result.diagnostics)
    return program, diagnostics


def ir_of(text: str, path: str = "main.abpl", docs: bool = True):
    return ir_signature(compile_text(text, path), docs)


def comment_texts(text: str) -> list[str]:
    return [c.text for c in parse(text).module.comments]


# --------------------------------------------------------------------- golden files
def test_there_are_enough_golden_cases():
    assert len(INPUTS) >= 12


@pytest.mark.parametrize("path", INPUTS, ids=lambda p: p.stem)
def test_golden(path: Path, request):
    expected_path = path.with_name(path.name[: -len(".abpl")] + ".expected.abpl")
    actual = fmt_text(path.read_text(encoding="utf-8"), str(path))
    if request.config.getoption("--update-goldens"):
        expected_path.write_text(actual, encoding="utf-8")
        return
    assert expected_path.exists(), f"{expected_path} is missing: run pytest --update-goldens and review it"
    assert actual == expected_path.read_text(encoding="utf-8")


@pytest.mark.parametrize("path", INPUTS + EXAMPLES, ids=lambda p: p.stem)
def test_properties_on_files(path: Path):
    text = path.read_text(encoding="utf-8")
    once = fmt_text(text)
    assert fmt_text(once) == once, "not idempotent"
    assert comment_texts(once) == comment_texts(text), "comments lost or reordered"
    # the same program, doc comments included (the file name is kept, only spans change)
    assert ir_of(once, path.name) == ir_of(text, path.name)


def test_expected_files_are_canonical():
    for path in DATA.glob("*.expected.abpl"):
        text = path.read_text(encoding="utf-8")
        assert fmt_text(text) == text, path


def test_listing2_is_nearly_unchanged():
    text = EXAMPLES[0].read_text(encoding="utf-8")
    out = fmt_text(text)
    # the only change: a blank line between the multi-line type declarations
    assert [l for l in out.splitlines() if l] == [l for l in text.splitlines() if l]
    assert len(out.splitlines()) - len(text.splitlines()) <= 3


def test_blueprint_and_recipe_compile_to_the_same_program_after_formatting():
    files = {str(p): p.read_text(encoding="utf-8") for p in EXAMPLES[:2]}
    formatted = {p: fmt_text(t) for p, t in files.items()}
    before = compile_paths(list(files), read=files.__getitem__)
    after = compile_paths(list(formatted), read=formatted.__getitem__)
    assert before.ok and before.program.steps
    assert ir_signature(after) == ir_signature(before)


# ------------------------------------------------------------------- specific layout
def test_refuses_text_with_syntax_errors():
    text = "type A {\n  property(bool) x = True\n  object o(A) {}\n"
    result = format_source(text, "bad.abpl")
    assert result.text is None
    assert result.diagnostics == parse(text, "bad.abpl").diagnostics
    assert {d.code.code for d in result.diagnostics} >= {"E0004"}


def test_canonical_spelling_of_every_construct():
    text = (
        'import   assembly ; import"x.abpl";'
        "type A:B{property(bool)b=True;property(Object)r;object o{}group g(B)[2]{r=None;}}"
        "action a(p(A),q(A)[2]){pre{p!=q[0];p.b==True;}post{p.b=False;}}"
        "goal g(p(A)){p.b==False;}"
        "step L1:a(x,[y,z])with{p.r=c.d[1];q[0]=e;}after L0,L;"
    )
    assert fmt_text(text) == (
        "import assembly;\n"
        'import "x.abpl";\n'
        "\n"
        "type A : B {\n"
        "  property(bool) b = True;\n"
        "  property(Object) r;\n"
        "  object o {}\n"
        "  group g(B) [2] {\n"
        "    r = None;\n"
        "  }\n"
        "}\n"
        "\n"
        "action a(p(A), q(A) [2]) {\n"
        "  pre {\n"
        "    p != q[0];\n"
        "    p.b == True;\n"
        "  }\n"
        "  post {\n"
        "    p.b = False;\n"
        "  }\n"
        "}\n"
        "\n"
        "goal g(p(A)) {\n"
        "  p.b == False;\n"
        "}\n"
        "\n"
        "step L1: a(x, [y, z]) with { p.r = c.d[1]; q[0] = e; } after L0, L;\n"
    )


def test_blank_lines_between_members_are_kept_but_collapsed():
    text = "type A {\n\n  property(bool) x = True;\n\n\n\n  property(bool) y = True;\n\n}\n"
    assert fmt_text(text) == "type A {\n  property(bool) x = True;\n\n  property(bool) y = True;\n}\n"


def test_top_level_blank_lines_by_kind():
    text = "object a(A) {}\ngroup b(A) [2] {}\nstep s(a);\nstep t(a);\ntype A {}\ntype B {}\n"
    assert fmt_text(text) == "object a(A) {}\ngroup b(A) [2] {}\n\nstep s(a);\nstep t(a);\n\ntype A {}\ntype B {}\n"


def test_comment_placement():
    text = (
        "type A /* head */ { // open\n"
        "  x = y; // trail\n"
        "  z /* mid */ = w;\n"
        "  // last\n"
        "}\n"
    )
    assert fmt_text(text) == (
        "type A { /* head */ // open\n"
        "  x = y; // trail\n"
        "  z = w; /* mid */\n"
        "  // last\n"
        "}\n"
    )


def test_nothing_follows_a_line_comment_on_its_line():
    text = "step s(a, // one\n b /* two */);\nstep t();\n"
    out = fmt_text(text)
    assert out == "step s(a, b); // one\n/* two */\nstep t();\n"
    assert fmt_text(out) == out


def test_a_trailing_comment_stays_with_the_statement_it_follows():
    assert fmt_text("step a(); step b(); # after b\n") == "step a();\nstep b(); # after b\n"
    assert fmt_text("type A { x = y; /* after x */ z = w; }") == "type A {\n  x = y; /* after x */\n  z = w;\n}\n"


def test_crlf_line_ends_become_lf():
    text = "type A { // c\r\n  property(bool) x = True;\r\n}\r\n"
    assert fmt_text(text) == "type A { // c\n  property(bool) x = True;\n}\n"


def test_empty_and_comment_only_input():
    assert fmt_text("") == ""
    assert fmt_text("  \n\n") == ""
    assert fmt_text("\n  // a\n\n\n# b\n") == "// a\n\n# b\n"


# --------------------------------------------------------------- random mutations
SEPARATORS = [" ", "  ", "\n", "\t", " \n", "\n    ", "\n\n", "\n\n\n  "]
NO_BLANK = [" ", "  ", "\n", "\t", " \n", "\n    "]


def pieces(text: str) -> list[tuple[str, str]]:
    """The tokens and comments of a text, in order, as (type, text)."""
    lexed = tokenize(text)
    assert not lexed.bad_chars
    items = sorted(list(lexed.tokens) + list(lexed.comments), key=lambda t: t.start_pos)
    return [(t.type, str(t)) for t in items]


def rebuild(items: list[tuple[str, str]], rnd: random.Random, seps: list[str], inserts: dict[int, str]) -> str:
    out = []
    for i, (kind, text) in enumerate(items):
        if i in inserts:
            out.append(inserts[i])
            out.append("\n" if inserts[i].startswith(("//", "#")) else rnd.choice(seps))
        out.append(text)
        sep = rnd.choice(seps)
        if kind == "LINE_COMMENT" and "\n" not in sep:
            sep += "\n"
        out.append(sep)
    return "".join(out)


SOURCES = {p.name: p.read_text(encoding="utf-8") for p in EXAMPLES + INPUTS if p.name != "08_imports.abpl"}
COMMENT_STYLES = ["/* c{} */", "// c{}", "# c{}", "/* c{}\n   more {} */"]


@st.composite
def mutations(draw, comments: bool):
    name = draw(st.sampled_from(sorted(SOURCES)))
    items = pieces(SOURCES[name])
    rnd = random.Random(draw(st.integers(0, 2**32)))
    inserts = {}
    if comments:
        for n, (at, style) in enumerate(
            draw(st.lists(st.tuples(st.integers(0, len(items) - 1), st.sampled_from(COMMENT_STYLES)), max_size=12))
        ):
            inserts[at] = style.format(n, n)
    return name, rebuild(items, rnd, SEPARATORS, inserts)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutations(comments=False))
def test_respacing_preserves_program_and_is_idempotent(case):
    name, text = case
    once = fmt_text(text)
    assert fmt_text(once) == once
    assert comment_texts(once) == comment_texts(text)
    assert ir_of(once, name, docs=False) == ir_of(text, name, docs=False)
    # spacing does not matter, except for blank lines and where comments are
    assert ir_of(once, name, docs=False) == ir_of(SOURCES[name], name, docs=False)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutations(comments=True))
def test_comment_insertion_keeps_every_comment(case):
    name, text = case
    once = fmt_text(text)
    assert fmt_text(once) == once
    assert comment_texts(once) == comment_texts(text)
    assert ir_of(once, name, docs=False) == ir_of(text, name, docs=False)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32))
def test_layout_of_comment_free_listing2_does_not_depend_on_spacing(seed):
    text = SOURCES["blueprint.abpl"]
    assert not comment_texts(text)
    mutated = rebuild(pieces(text), random.Random(seed), NO_BLANK, {})
    assert fmt_text(mutated) == fmt_text(text)


# ---------------------------------------------------------------------- subcommand
def run_fmt(*argv: str, stdin: str = "") -> tuple[int, str, str]:
    parser = argparse.ArgumentParser(prog="abplc")
    fmt.register(parser.add_subparsers())
    args = parser.parse_args(["fmt", *argv])
    out, err = io.StringIO(), io.StringIO()
    code = fmt.run(args, stdin=io.StringIO(stdin), stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


UGLY = "type A{property(bool) x=True;}\n"
PRETTY = "type A {\n  property(bool) x = True;\n}\n"


def test_cli_rewrites_in_place(tmp_path: Path):
    ugly, pretty = tmp_path / "ugly.abpl", tmp_path / "pretty.abpl"
    ugly.write_text(UGLY)
    pretty.write_text(PRETTY)
    code, out, err = run_fmt(str(ugly), str(pretty))
    assert (code, out, err) == (0, f"reformatted {ugly}\n", "")
    assert ugly.read_text() == PRETTY and pretty.read_text() == PRETTY


def test_cli_check_and_diff_change_nothing(tmp_path: Path):
    ugly, pretty = tmp_path / "ugly.abpl", tmp_path / "pretty.abpl"
    ugly.write_text(UGLY)
    pretty.write_text(PRETTY)
    assert run_fmt("--check", str(ugly), str(pretty)) == (1, f"would reformat {ugly}\n", "")
    assert run_fmt("--check", str(pretty)) == (0, "", "")
    code, out, _ = run_fmt("--diff", str(ugly))
    assert code == 0
    assert "-type A{property(bool) x=True;}" in out and "+  property(bool) x = True;" in out
    assert ugly.read_text() == UGLY


def test_cli_stdin_to_stdout():
    assert run_fmt("-", stdin=UGLY) == (0, PRETTY, "")
    assert run_fmt("--check", "-", stdin=UGLY) == (1, "would reformat <stdin>\n", "")


def test_cli_syntax_errors_leave_the_file_alone(tmp_path: Path):
    bad = tmp_path / "bad.abpl"
    bad.write_text("type A { property(bool) x = True }\n")
    code, out, err = run_fmt(str(bad))
    assert code == 1 and out == ""
    assert "error[E0004]" in err and f"{bad}:1:" in err
    assert bad.read_text() == "type A { property(bool) x = True }\n"


def test_cli_missing_file(tmp_path: Path):
    code, out, err = run_fmt(str(tmp_path / "nope.abpl"))
    assert code == 1 and "error[E0603]" in err
