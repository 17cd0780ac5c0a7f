"""Rename (with prepareRename): every occurrence of a declaration, in every file of the program."""

from __future__ import annotations

import os
import re

from lsprotocol import types as lsp

from ...semantics.imports import stdlib_dir
from ...semantics.index import Decl
from ..convert import to_range, uri_of
from ..document import Document
from .common import decl_at, occurrences

KEYWORDS = frozenset("type object group property action pre post goal step import with after True False None bool Object".split())
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


class RenameError(ValueError):
    """Why a rename cannot be done, in the user's words."""


def _in_stdlib(path: str) -> bool:
    try:
        root = os.path.normpath(str(stdlib_dir()))
    except Exception:
        return False
    return os.path.normpath(os.path.abspath(path)).startswith(root + os.sep)


def _target(doc: Document, offset: int) -> tuple[Decl, lsp.Range] | None:
    decl = decl_at(doc, offset)
    if decl is None:
        return None
    for span in occurrences(doc, decl):
        if span.file == doc.path and span.start <= offset <= span.end:
            return decl, to_range(doc.source, span)
    return None


def prepare_rename(doc: Document, offset: int) -> lsp.PrepareRenamePlaceholder | None:
    found = _target(doc, offset)
    if found is None:
        return None
    decl, rng = found
    if _in_stdlib(decl.span.file):
        raise RenameError(f"`{decl.name}` is declared in the standard library and cannot be renamed here")
    return lsp.PrepareRenamePlaceholder(range=rng, placeholder=decl.name)


def rename(doc: Document, offset: int, new_name: str, others: list[Document] = ()) -> lsp.WorkspaceEdit | None:
    """Edits for every file of the program; `others` are more programs (e.g. recipes) that may use the declaration."""
    found = _target(doc, offset)
    if found is None:
        return None
    decl, _ = found
    if not _IDENT.match(new_name):
        raise RenameError(f"`{new_name}` is not an identifier")
    if new_name in KEYWORDS:
        raise RenameError(f"`{new_name}` is a reserved word")
    if _in_stdlib(decl.span.file):
        raise RenameError(f"`{decl.name}` is declared in the standard library and cannot be renamed here")
    edits: dict[str, dict[tuple[int, int], lsp.TextEdit]] = {}
    for program_doc in [doc, *others]:
        index = program_doc.index
        if index is None:
            continue
        same = next((d for d in index.decls if d.key == decl.key), None)
        if same is None:
            continue
        for span in occurrences(program_doc, same):
            source = program_doc.result.sources.get(span.file)
            if source is None or source.text[span.start:span.end] != decl.name:
                continue
            edits.setdefault(uri_of(span.file), {})[(span.start, span.end)] = lsp.TextEdit(
                range=to_range(source, span), new_text=new_name
            )
    return lsp.WorkspaceEdit(changes={uri: [e for _, e in sorted(spans.items())] for uri, spans in sorted(edits.items())})
