"""Formatting: the same as `abplc fmt` (abpl.syntax.format), as one edit of the whole document."""

from __future__ import annotations

from lsprotocol import types as lsp

from ...syntax.format import format_source
from ...syntax.source_text import BOM
from ..convert import position
from ..document import Document


def formatted(text: str, path: str) -> str | None:
    """The formatted text, or None if the text has syntax errors (the formatter refuses it).
    A byte-order mark is kept as it was, as `abplc fmt` keeps it."""
    bom = text.startswith(BOM)
    new = format_source(text[1:] if bom else text, path).text
    if new is None:
        return None
    return BOM + new if bom else new


def format_document(doc: Document) -> list[lsp.TextEdit]:
    new = formatted(doc.text, doc.path)
    if new is None or new == doc.text:
        return []
    source = doc.source
    return [lsp.TextEdit(range=lsp.Range(start=lsp.Position(line=0, character=0),
                                         end=position(source, len(doc.text))), new_text=new)]
