"""The scanner: same tokens as lark's own lexer on the grammar, comments kept aside, bad characters."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from abpl.syntax.grammar import lalr_parser
from abpl.syntax.lexer import tokenize

from .helpers import EXAMPLES, PROGRAMS, ROOT


def reference_lark_tokens(text):
    return [(t.type, str(t), t.start_pos, t.line, t.column, t.end_line, t.end_column, t.end_pos)
            for t in lalr_parser().lex(text, dont_ignore=True) if t.type != "WS"]


def _ours(text):
    lexed = tokenize(text)
    every = sorted(lexed.tokens + lexed.comments + lexed.bad_chars, key=lambda t: t.start_pos)
    return [(t.type, str(t), t.start_pos, t.line, t.column, t.end_line, t.end_column, t.end_pos) for t in every]


def test_same_tokens_as_lark_on_the_examples():
    for path in [EXAMPLES / "blueprint.abpl", EXAMPLES / "recipe.abpl", ROOT / "stdlib" / "assembly.abpl",
                 *sorted(PROGRAMS.glob("*.abpl"))]:
        text = path.read_text(encoding="utf-8")
        assert _ours(text) == reference_lark_tokens(text), path


ALPHABET = st.sampled_from(list("ab_Z09 \t\n\r=!;:{}()[].,/*#\"'&|-") + ["type", "True", "None", "pre", "post", "step", "==", "/*", "*/", "//"])


@settings(max_examples=300, deadline=None)
@given(st.lists(ALPHABET, max_size=40).map("".join))
def test_same_tokens_as_lark_on_random_text(text):
    ours = _ours(text)
    stop = next((t[2] for t in ours if t[0] == "BAD_CHAR" and text.startswith("/*", t[2])), None)
    theirs = reference_lark_tokens(text)
    if stop is not None:
        # an unterminated comment: we stop there (the rest is commented out), lark goes on
        assert ours[-1][2] == stop
        theirs = [t for t in theirs if t[2] <= stop]
    assert ours == theirs


def test_keywords_punctuation_and_positions():
    lexed = tokenize("type Leg : Part {\n  group hole(Spot) [4] {}\n}")
    kinds = [t.type for t in lexed.tokens]
    assert kinds == ["TYPE", "NAME", "COLON", "NAME", "LBRACE", "GROUP", "NAME", "LPAR", "NAME", "RPAR",
                     "LSQB", "INT", "RSQB", "LBRACE", "RBRACE", "RBRACE"]
    hole = lexed.tokens[6]
    assert (str(hole), hole.line, hole.column, hole.end_column) == ("hole", 2, 9, 13)
    assert lexed.tokens[-1].line == 3 and lexed.tokens[-1].column == 1


def test_keyword_prefixes_are_names():
    assert [t.type for t in tokenize("types objects pre_ post1 Truex").tokens] == ["NAME"] * 5


def test_comments_are_kept_aside_with_positions():
    text = "// one\ntype A {} # two\n/* three\n   lines */ type B {}"
    lexed = tokenize(text)
    assert [str(c) for c in lexed.comments] == ["// one", "# two", "/* three\n   lines */"]
    block = lexed.comments[2]
    assert (block.line, block.column, block.end_line, block.end_column) == (3, 1, 4, 12)
    after = lexed.tokens[-4]  # `type` after the block comment
    assert (str(after), after.line, after.column) == ("type", 4, 13)


def test_compare_and_equal():
    assert [str(t) for t in tokenize("a == b != c = d =!= e").tokens] == ["a", "==", "b", "!=", "c", "=", "d", "=", "!=", "e"]


def test_bad_characters_and_unterminated_comment():
    lexed = tokenize("a & b\n/* never closed\ntype")
    assert [(str(t), t.line, t.column) for t in lexed.bad_chars] == [("&", 1, 3), ("/", 2, 1)]
    assert [str(t) for t in lexed.tokens] == ["a", "b"]  # nothing after the open comment
