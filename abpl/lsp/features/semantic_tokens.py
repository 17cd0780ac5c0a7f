"""Semantic tokens: keywords and literals from the lexer, names classified by the symbol index."""

from __future__ import annotations

from ...diagnostics.span import SourceFile
from ...semantics.imports import stdlib_dir
from ...syntax.lexer import tokenize
from ..convert import position
from ..document import Document

TOKEN_TYPES = ["keyword", "type", "property", "variable", "function", "parameter", "number", "string", "comment",
               "operator", "event", "label", "enumMember"]
TOKEN_MODIFIERS = ["declaration", "readonly", "defaultLibrary"]

_T = {name: i for i, name in enumerate(TOKEN_TYPES)}
_M = {name: 1 << i for i, name in enumerate(TOKEN_MODIFIERS)}
_KIND = {"type": "type", "property": "property", "object": "variable", "group": "variable", "action": "function",
         "goal": "event", "param": "parameter", "step": "label"}
_KEYWORDS = frozenset("TYPE OBJECT GROUP PROPERTY ACTION PRE POST GOAL STEP IMPORT WITH AFTER".split())
_LITERALS = frozenset({"TRUE", "FALSE", "NONE"})
_OPERATORS = frozenset({"COMPARE", "EQUAL"})
_BUILTIN_TYPES = frozenset({"bool", "Object"})


def _classify(doc: Document) -> dict[int, tuple[str, int]]:
    """Start offset of each name in this file → (token type, modifiers)."""
    out: dict[int, tuple[str, int]] = {}
    index = doc.index
    if index is None:
        return out
    try:
        lib = str(stdlib_dir())
    except Exception:
        lib = None

    def mods(decl, is_decl: bool) -> int:
        m = _M["declaration"] if is_decl else 0
        if decl.kind in ("object", "group"):
            m |= _M["readonly"]
        if lib and decl.span.file.startswith(lib):
            m |= _M["defaultLibrary"]
        return m

    for decl in index.decls:
        if decl.span.file == doc.path:
            out[decl.span.start] = (_KIND.get(decl.kind, "variable"), mods(decl, True))
    for ref in index.refs:
        if ref.span.file == doc.path:
            out.setdefault(ref.span.start, (_KIND.get(ref.decl.kind, "variable"), mods(ref.decl, False)))
    return out


def _pieces(source: SourceFile, start: int, end: int):
    """A token as (line, utf-16 column, utf-16 length) pieces, one per line it covers."""
    text = source.text
    while start < end:
        nl = text.find("\n", start, end)
        stop = end if nl == -1 else nl
        if stop > start:
            p = position(source, start)
            yield p.line, p.character, len(text[start:stop].encode("utf-16-le")) // 2
        start = stop + 1


def semantic_tokens(doc: Document) -> list[int]:
    source = doc.source
    lexed = tokenize(doc.text)
    names = _classify(doc)
    items: list[tuple[int, int, int, int, int]] = []  # line, col, length, type, modifiers
    for tok in lexed.tokens:
        kind, mods = None, 0
        if tok.type == "NAME":
            found = names.get(tok.start_pos)
            if found is not None:
                kind, mods = found
            elif str(tok) in _BUILTIN_TYPES:
                kind, mods = "type", _M["defaultLibrary"]
        elif tok.type in _KEYWORDS:
            kind = "keyword"
        elif tok.type in _LITERALS:
            kind, mods = "enumMember", _M["defaultLibrary"]
        elif tok.type == "INT":
            kind = "number"
        elif tok.type == "STRING":
            kind = "string"
        elif tok.type in _OPERATORS:
            kind = "operator"
        if kind is None:
            continue
        for line, col, length in _pieces(source, tok.start_pos, tok.end_pos):
            items.append((line, col, length, _T[kind], mods))
    for c in lexed.comments:
        for line, col, length in _pieces(source, c.start_pos, c.end_pos):
            items.append((line, col, length, _T["comment"], 0))
    items.sort()
    data: list[int] = []
    prev_line, prev_col = 0, 0
    for line, col, length, kind, mods in items:
        delta_line = line - prev_line
        delta_col = col - prev_col if delta_line == 0 else col
        data.extend((delta_line, delta_col, length, kind, mods))
        prev_line, prev_col = line, col
    return data
