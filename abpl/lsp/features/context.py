"""Where the cursor is, read from the text before it: the enclosing blocks and the statement being typed.

Completion and signature help must work on half-typed text, which the parser
may have dropped; so this reads tokens, not the syntax tree, and only from the
start of the enclosing top-level declaration (found in the tree when it is
there) to the cursor, which keeps it short.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lark import Token

from ...syntax.lexer import tokenize
from ..document import Document

_SEPARATORS = frozenset({"SEMICOLON", "LBRACE", "RBRACE"})
_TOP_KEYWORDS = frozenset({"TYPE", "OBJECT", "GROUP", "PROPERTY", "ACTION", "GOAL", "STEP", "IMPORT"})


@dataclass(frozen=True)
class Header:
    """The statement that opened a block, e.g. `type Robot`, `object arm`, `action pick(...)`, `pre`."""

    tokens: tuple[Token, ...]

    @property
    def keyword(self) -> str:
        return self.tokens[0].type if self.tokens else ""

    @property
    def name(self) -> str | None:
        if len(self.tokens) > 1 and self.tokens[1].type == "NAME":
            return str(self.tokens[1])
        return None


@dataclass(frozen=True)
class Context:
    headers: tuple[Header, ...]  # outermost first
    statement: tuple[Token, ...]  # the tokens of the statement being typed, before the partial word
    partial: str  # the identifier being typed (may be empty)
    partial_start: int  # its offset
    offset: int = field(default=0)

    def in_kind(self, *keywords: str) -> Header | None:
        return next((h for h in reversed(self.headers) if h.keyword in keywords), None)


def _region_start(doc: Document, offset: int) -> int:
    """Where to start reading: the start of the last top-level item that starts before the cursor."""
    module = doc.module
    start = 0
    if module is None:
        return 0
    for item in module.items:
        if item.span.start < offset:
            start = item.span.start
        else:
            break
    return start


def context_at(doc: Document, offset: int) -> Context:
    text = doc.text
    offset = max(0, min(offset, len(text)))
    base = _region_start(doc, offset)
    lexed = tokenize(text[base:offset])
    tokens = list(lexed.tokens)
    partial, partial_start = "", offset
    if tokens and tokens[-1].end_pos + base == offset and str(tokens[-1])[:1].isalpha() or \
            tokens and tokens[-1].end_pos + base == offset and str(tokens[-1]).startswith("_"):
        last = tokens.pop()
        partial, partial_start = str(last), last.start_pos + base
    # a comment or string at the cursor: no context
    headers: list[Header] = []
    statement: list[Token] = []
    for tok in tokens:
        if tok.type == "LBRACE":
            headers.append(Header(tuple(statement)))
            statement = []
        elif tok.type == "RBRACE":
            if headers:
                headers.pop()
            statement = []
        elif tok.type == "SEMICOLON":
            statement = []
        else:
            if tok.type in _TOP_KEYWORDS and statement and tok.type != "OBJECT":
                statement = []  # a new declaration starts: the one before was left unfinished
            statement.append(tok)
    return Context(tuple(headers), tuple(statement), partial, partial_start, offset)


def inside_comment(doc: Document, offset: int) -> bool:
    module = doc.module
    if module is None:
        return False
    for c in module.comments:
        block = c.text.startswith("/*")
        if c.span.start < offset < c.span.end or (not block and offset == c.span.end and c.span.start < offset):
            return True
    return False


def open_call(statement: tuple[Token, ...]) -> tuple[int, int] | None:
    """For a statement with an unclosed `(`: (index of the token before it, active argument index)."""
    depth, opener, arg, square = 0, None, 0, 0
    for i, tok in enumerate(statement):
        if tok.type == "LPAR":
            depth += 1
            if depth == 1:
                opener, arg = i, 0
        elif tok.type == "RPAR":
            depth -= 1
            if depth == 0:
                opener = None
        elif tok.type == "LSQB":
            square += 1
        elif tok.type == "RSQB":
            square -= 1
        elif tok.type == "COMMA" and depth == 1 and square <= 0:
            arg += 1
    if opener is None or depth < 1:
        return None
    return opener - 1, arg


def trailing_path(statement: tuple[Token, ...]) -> list[tuple[str, int | None]] | None:
    """`a.b[0].` at the end of the statement → [("a", None), ("b", 0)]; None if the statement does not end with a dot."""
    toks = list(statement)
    if not toks or toks[-1].type != "DOT":
        return None
    segments: list[tuple[str, int | None]] = []
    i = len(toks) - 1
    while i >= 0 and toks[i].type == "DOT":
        i -= 1
        index = None
        if i >= 2 and toks[i].type == "RSQB" and toks[i - 1].type == "INT" and toks[i - 2].type == "LSQB":
            index = int(str(toks[i - 1]))
            i -= 3
        if i < 0 or toks[i].type != "NAME":
            return None
        segments.insert(0, (str(toks[i]), index))
        i -= 1
    return segments
