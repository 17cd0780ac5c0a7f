"""What several features share: the declaration at a position, and where a declaration lives."""

from __future__ import annotations

from ...semantics.index import Decl
from ..document import Document


def decl_at(doc: Document, offset: int) -> Decl | None:
    index = doc.index
    if index is None:
        return None
    return index.at(doc.path, offset)


def occurrences(doc: Document, decl: Decl, include_declaration: bool = True):
    """Every span naming `decl` in the document's program: the uses, and the declaration itself."""
    spans = list(doc.index.references(decl)) if doc.index is not None else []
    if include_declaration:
        spans.append(decl.span)
    seen, out = set(), []
    for s in sorted(spans):
        key = (s.file, s.start, s.end)
        if key not in seen:
            seen.add(key)
            out.append(s)
    return out
