"""Tokens: the lark lexer, keeping comments aside (for the formatter, hover docs and the LSP)."""

from __future__ import annotations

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


def tokenize(text: str) -> Lexed:
    tokens: list[Token] = []
    comments: list[Token] = []
    bad: list[Token] = []
    for tok in _raw_tokens(text):
        if tok.type in SKIP_TYPES:
            continue
        if tok.type == "BAD_CHAR":
            bad.append(tok)
            if text.startswith("/*", tok.start_pos):
                break  # an unterminated block comment runs to the end of the file
            continue
        if tok.type in COMMENT_TYPES:
            comments.append(tok)
        else:
            tokens.append(tok)
    return Lexed(tuple(tokens), tuple(comments), tuple(bad))


def _raw_tokens(text: str) -> Iterator[Token]:
    # BAD_CHAR matches any single character, so the lexer itself never fails;
    # an unterminated `/*` lexes as `/`, `*`, … and is diagnosed by the parser.
    # (BAD_CHAR is %ignore'd in the grammar so that lark keeps it in the lexer.)
    return lalr_parser().lex(text, dont_ignore=True)
