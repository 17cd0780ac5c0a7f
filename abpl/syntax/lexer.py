"""Tokens: a hand-written scanner producing lark tokens, keeping comments aside
(for the formatter, hover docs and the LSP).

The scanner is equivalent to lark's basic lexer on grammars/abpl.lark (the
test suite checks this on the examples and on random text) but about three
times faster, because it builds no tokens for white space and matches one
master regular expression. Keyword and punctuation token names come from the
grammar itself, so the two cannot drift apart.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterator
from dataclasses import dataclass

from lark import Token

from .grammar import lalr_parser

COMMENT_TYPES = frozenset({"LINE_COMMENT", "BLOCK_COMMENT"})
SKIP_TYPES = frozenset({"WS"})


@dataclass(frozen=True)
class Lexed:
    tokens: tuple[Token, ...]
    comments: tuple[Token, ...]
    bad_chars: tuple[Token, ...]  # characters no token starts with, in order


@functools.lru_cache(maxsize=1)
def _tables() -> tuple[re.Pattern, dict[str, str], dict[str, str]]:
    keywords: dict[str, str] = {}
    punctuation: dict[str, str] = {}
    for term in lalr_parser().terminals:
        if term.pattern.type != "str":
            continue
        text = term.pattern.value
        (keywords if re.fullmatch(r"[A-Za-z_]\w*", text) else punctuation)[text] = term.name
    punct = "|".join(re.escape(p) for p in sorted(punctuation, key=len, reverse=True))
    master = re.compile(
        r"(?P<WS>[ \t\f\r\n]+)"
        r"|(?P<LINE_COMMENT>(?://|\#)[^\n]*)"
        r"|(?P<BLOCK_COMMENT>/\*[\s\S]*?\*/)"
        r"|(?P<STRING>\"[^\"\n]*\")"
        r"|(?P<NAME>[A-Za-z_][A-Za-z0-9_]*)"
        r"|(?P<INT>[0-9]+)"
        r"|(?P<COMPARE>==|!=)"
        rf"|(?P<PUNCT>{punct})"
        r"|(?P<BAD_CHAR>[\s\S])"
    )
    return master, keywords, punctuation


def tokenize(text: str) -> Lexed:
    tokens: list[Token] = []
    comments: list[Token] = []
    bad: list[Token] = []
    for tok in _raw_tokens(text):
        kind = tok.type
        if kind == "BAD_CHAR":
            bad.append(tok)
            if text.startswith("/*", tok.start_pos):
                break  # an unterminated block comment runs to the end of the file
        elif kind in COMMENT_TYPES:
            comments.append(tok)
        else:
            tokens.append(tok)
    return Lexed(tuple(tokens), tuple(comments), tuple(bad))


def tokenize_range(text: str, start: int, end: int, line: int, line_start: int) -> Lexed | None:
    """The tokens of `text[start:end]` as `tokenize(text)` would find them, for a `start`
    where a token of the whole text starts or ends (on line `line`, which starts at offset
    `line_start`); None unless `end` is also a token boundary in the whole text (a token
    crossing it, an unterminated comment or string or any stray character make it None)."""
    tokens: list[Token] = []
    comments: list[Token] = []
    for tok in _raw_tokens(text, start, line, line_start):
        if tok.start_pos >= end:
            if tok.start_pos != end:
                return None
            break
        if tok.end_pos > end:
            return None
        kind = tok.type
        if kind == "BAD_CHAR":
            return None
        (comments if kind in COMMENT_TYPES else tokens).append(tok)
    else:
        if end != len(text):
            return None  # only white space after `end`? then it's not where a token starts
    return Lexed(tuple(tokens), tuple(comments), ())


def _raw_tokens(text: str, pos: int = 0, line: int = 1, line_start: int = 0) -> Iterator[Token]:
    """Every token but white space, with lark's positions (1-based line and column;
    end_column is the column just after the token), from offset `pos` (on line `line`,
    which starts at offset `line_start`)."""
    master, keywords, punctuation = _tables()
    new = Token.__new__
    if pos == 0 and text.startswith("\ufeff"):
        pos = 1  # a byte-order mark (in a text given directly, e.g. by an editor) is not a character of the program
    for m in master.finditer(text, pos):
        kind = m.lastgroup
        start, end = m.span()
        if kind == "WS":
            nl = text.count("\n", start, end)
            if nl:
                line += nl
                line_start = text.rindex("\n", start, end) + 1
            continue
        value = m.group()
        if kind == "NAME":
            kind = keywords.get(value, "NAME")
        elif kind == "PUNCT":
            kind = punctuation[value]
        col = start - line_start + 1
        if kind == "BLOCK_COMMENT" and "\n" in value:
            end_line = line + value.count("\n")
            end_col = end - (text.rindex("\n", start, end) + 1) + 1
            tok = new(Token, kind, value, start, line, col, end_line, end_col, end)
            line, line_start = end_line, text.rindex("\n", start, end) + 1
        else:
            tok = new(Token, kind, value, start, line, col, line, col + (end - start), end)
        yield tok
