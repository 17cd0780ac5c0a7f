"""Formatting: the same as `abplc fmt` (abpl.syntax.format), as one edit of the whole document."""

from __future__ import annotations

from lsprotocol import types as lsp

from ...syntax.format import format_source
from ..convert import position
from ..document import Document


def formatted(text: str, path: str) -> str | None:
    """The formatted text, or None if the text has syntax errors (the formatter refuses it)."""
    return format_source(text, path).text


def format_document(doc: Document) -> list[lsp.TextEdit]:
    new = formatted(doc.text, doc.path)
    if new is None or new == doc.text:
        return []
    source = doc.source
    return [lsp.TextEdit(range=lsp.Range(start=lsp.Position(line=0, character=0),
                                         end=position(source, len(doc.text))), new_text=new)]
