"""Formatting: the same as `abplc fmt` (abpl.syntax.format), as one edit of the whole document."""

from __future__ import annotations

import importlib

from lsprotocol import types as lsp

from ..convert import position
from ..document import Document


class FormatterUnavailable(RuntimeError):
    pass


def _formatter():
    try:
        module = importlib.import_module("abpl.syntax.format")
    except ImportError as exc:
        raise FormatterUnavailable("the formatter (abpl.syntax.format) is not available") from exc
    fn = getattr(module, "format_source", None)
    if fn is None:
        raise FormatterUnavailable("abpl.syntax.format has no format_source")
    return fn


def formatted(text: str, path: str) -> str | None:
    """The formatted text, or None if the text has syntax errors (the formatter refuses it)."""
    fn = _formatter()
    try:
        out = fn(text, path)
    except Exception:  # a syntax error: nothing to format
        return None
    if isinstance(out, str):
        return out
    text_out = getattr(out, "text", None)  # FormatResult: text None when there are syntax errors
    return text_out if isinstance(text_out, str) else None


def format_document(doc: Document) -> list[lsp.TextEdit]:
    new = formatted(doc.text, doc.path)
    if new is None or new == doc.text:
        return []
    source = doc.source
    return [lsp.TextEdit(range=lsp.Range(start=lsp.Position(line=0, character=0),
                                         end=position(source, len(doc.text))), new_text=new)]
