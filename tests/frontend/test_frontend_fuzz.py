"""Fuzzing the front end: random token streams from the grammar's vocabulary, and random
mutations of the examples. The compiler must never fail internally (the CLI never exits 3),
and every diagnostic must point inside the text, at the line and column of its offset."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.cli import main
from abpl.diagnostics.render_json import render_json
from abpl.diagnostics.render_text import render_all
from abpl.driver import compile_text
from abpl.syntax.grammar import lalr_parser
from abpl.syntax.lexer import tokenize

from .helpers import EXAMPLES

BLUEPRINT = (EXAMPLES / "blueprint.abpl").read_text(encoding="utf-8")
RECIPE = (EXAMPLES / "recipe.abpl").read_text(encoding="utf-8")
PROGRAM = BLUEPRINT + "\n" + RECIPE


def _vocabulary() -> list[str]:
    words = [t.pattern.value for t in lalr_parser().terminals if t.pattern.type == "str"]
    return sorted(set(words)) + ["==", "!=", "leg", "robot", "hole", "Leg", "Robot", "x", "0", "1", "3", "4",
                                 "99999999", '"f.abpl"', "// c", "/* c */", "/*", "&", "!", "#"]


VOCAB = _vocabulary()
SPACE = st.sampled_from([" ", " ", " ", "\n", "\t", ""])
TOKEN_STREAM = st.lists(st.tuples(st.sampled_from(VOCAB), SPACE), max_size=60).map(
    lambda pairs: "".join(w + s for w, s in pairs))

EXAMPLE_TOKENS = [str(t) for t in tokenize(PROGRAM).tokens]


@st.composite
def mutated_example(draw):
    if draw(st.booleans()):
        # token level: delete, insert or swap tokens of the examples
        tokens = list(EXAMPLE_TOKENS)
        for _ in range(draw(st.integers(1, 4))):
            if not tokens:
                break
            i = draw(st.integers(0, len(tokens) - 1))
            op = draw(st.sampled_from(["delete", "insert", "swap", "duplicate"]))
            if op == "delete":
                del tokens[i]
            elif op == "insert":
                tokens.insert(i, draw(st.sampled_from(VOCAB)))
            elif op == "swap":
                j = draw(st.integers(0, len(tokens) - 1))
                tokens[i], tokens[j] = tokens[j], tokens[i]
            else:
                tokens.insert(i, tokens[i])
        return " ".join(tokens)
    # character level
    text = list(PROGRAM)
    for _ in range(draw(st.integers(1, 4))):
        if not text:
            break
        i = draw(st.integers(0, len(text) - 1))
        op = draw(st.sampled_from(["delete", "insert", "swap", "truncate"]))
        if op == "delete":
            del text[i:i + draw(st.integers(1, 8))]
        elif op == "insert":
            text.insert(i, draw(st.sampled_from(list("{}()[];.,=!:/*#\"0 \n") + ["x", "é", "\x00"])))
        elif op == "swap":
            j = draw(st.integers(0, len(text) - 1))
            text[i], text[j] = text[j], text[i]
        else:
            del text[i:]
    return "".join(text)


def _check(text: str) -> None:
    result = compile_text(text, "fuzz.abpl")
    source = result.sources.get("fuzz.abpl")
    for d in result.diagnostics:
        for label in (d.primary, *d.secondary):
            span = label.span
            if span.file != "fuzz.abpl":
                continue
            assert 0 <= span.start <= span.end <= len(text), d
            assert source.position(span.start) == (span.line, span.col), d
            assert source.position(span.end) == (span.end_line, span.end_col), d
    render_all(result.diagnostics, result.sources)
    render_json(result.diagnostics)
    if result.ok:
        assert result.program is not None
        result.program.dumps()


FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(TOKEN_STREAM)
def test_random_token_streams_never_crash(text):
    _check(text)


@FAST
@given(mutated_example())
def test_mutated_examples_never_crash(text):
    _check(text)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.one_of(TOKEN_STREAM, mutated_example()))
def test_cli_never_exits_3(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "f.abpl"
    path.write_text(text, encoding="utf-8")
    for argv in (["check", str(path), "--color", "never"], [str(path), "--emit", "ir"], ["check", str(path), "--format", "json"]):
        assert main(argv) in (0, 1)


_REFERENCE = []


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(TOKEN_STREAM, mutated_example()))
def test_fast_tree_building_matches_lark_on_random_input(text):
    from lark.exceptions import UnexpectedInput

    from .test_frontend_parser import reference_lark_parser, _parse_with, _tree_dump

    if not _REFERENCE:
        _REFERENCE.append(reference_lark_parser())
    try:
        expected = _tree_dump(_parse_with(_REFERENCE[0], text))
    except UnexpectedInput:
        return
    assert _tree_dump(_parse_with(lalr_parser(), text)) == expected
