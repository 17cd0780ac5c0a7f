"""Go to definition and find references."""

from __future__ import annotations

from lsprotocol import types as lsp

from ..convert import location
from ..document import Document
from .common import decl_at, occurrences


def definition(doc: Document, offset: int) -> list[lsp.Location]:
    decl = decl_at(doc, offset)
    if decl is None:
        return []
    loc = location(doc.result.sources, decl.span)
    return [loc] if loc else []


def references(doc: Document, offset: int, include_declaration: bool) -> list[lsp.Location]:
    decl = decl_at(doc, offset)
    if decl is None:
        return []
    locs = (location(doc.result.sources, s) for s in occurrences(doc, decl, include_declaration))
    return [l for l in locs if l is not None]


def highlights(doc: Document, offset: int) -> list[lsp.DocumentHighlight]:
    decl = decl_at(doc, offset)
    if decl is None:
        return []
    from ..convert import to_range

    return [lsp.DocumentHighlight(range=to_range(doc.source, s)) for s in occurrences(doc, decl) if s.file == doc.path]
