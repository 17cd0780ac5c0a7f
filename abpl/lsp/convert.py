"""Between the compiler's positions and the protocol's.

The compiler counts 1-based lines and columns in characters (code points);
LSP counts 0-based lines and columns in UTF-16 code units. Offsets are the
common ground: a `Span` carries character offsets, a `SourceFile` maps them to
lines. This module is also the LSP renderer of diagnostics (the checks know
nothing about the protocol).
"""

from __future__ import annotations

import bisect
import functools
import os
import re
from collections.abc import Mapping

from lsprotocol import types as lsp
from pygls import uris

from ..diagnostics.codes import Severity
from ..diagnostics.diagnostic import Diagnostic
from ..diagnostics.span import SourceFile, Span

_SEVERITY = {
    Severity.ERROR: lsp.DiagnosticSeverity.Error,
    Severity.WARNING: lsp.DiagnosticSeverity.Warning,
    Severity.NOTE: lsp.DiagnosticSeverity.Information,
}


_SCHEME = re.compile(r"[A-Za-z][A-Za-z0-9+.-]+:")


def path_of(uri: str) -> str:
    """The normalised file-system path of a `file:` URI (other schemes, e.g. `untitled:`: the URI itself)."""
    if not uri.startswith("file:"):
        return uri
    path = uris.to_fs_path(uri)
    return os.path.normpath(os.path.abspath(path)) if path else uri


def uri_of(path: str) -> str:
    """The URI of a path (a path that is itself a URI of another scheme is returned as it is)."""
    if not os.path.isabs(path) and _SCHEME.match(path):
        return path
    return uris.from_fs_path(os.path.abspath(path)) or path


_ASTRAL = re.compile("[\U00010000-\U0010FFFF]")


@functools.lru_cache(maxsize=8)
def _astral_offsets(text: str) -> tuple[int, ...]:
    """The offsets of the characters outside the BMP (two UTF-16 units each), for one text.

    With them a column converts in O(log n), whatever the length of its line: converting
    by slicing the line made semantic tokens quadratic on a long line (9 s for 220 KB)."""
    return () if text.isascii() else tuple(m.start() for m in _ASTRAL.finditer(text))


def position(source: SourceFile, offset: int) -> lsp.Position:
    line, col = source.position(offset)
    start = source.line_starts[line - 1]
    astral = _astral_offsets(source.text)
    extra = bisect.bisect_left(astral, start + col - 1) - bisect.bisect_left(astral, start) if astral else 0
    return lsp.Position(line=line - 1, character=col - 1 + extra)


def to_range(source: SourceFile, span: Span) -> lsp.Range:
    return lsp.Range(start=position(source, span.start), end=position(source, span.end))


def offset(source: SourceFile, pos: lsp.Position) -> int:
    """The character offset of an LSP position (clamped to the line and the text; a column
    inside a character of two UTF-16 units is after it)."""
    line = pos.line + 1
    starts = source.line_starts
    if line > len(starts):
        return len(source.text)
    at = starts[line - 1]
    end = starts[line] - 1 if line < len(starts) else len(source.text)
    units = pos.character
    astral = _astral_offsets(source.text)
    i = bisect.bisect_left(astral, at)
    while i < len(astral) and astral[i] < end:
        if units <= astral[i] - at:
            break
        units -= astral[i] - at + 2  # the characters before it, then the pair
        at = astral[i] + 1
        if units <= 0:
            return at
        i += 1
    return min(at + units, end)


def text_offset(text: str, pos: lsp.Position) -> int:
    """Offset of a position in a plain string (used to apply incremental edits)."""
    return offset(SourceFile("", text), pos)


def location(sources: Mapping[str, SourceFile], span: Span) -> lsp.Location | None:
    source = sources.get(span.file)
    if source is None:
        return None
    return lsp.Location(uri=uri_of(span.file), range=to_range(source, span))


def to_diagnostic(diag: Diagnostic, sources: Mapping[str, SourceFile]) -> lsp.Diagnostic:
    """One compiler diagnostic as an LSP diagnostic (secondary labels become related information)."""
    source = sources.get(diag.span.file) or SourceFile(diag.span.file, "")
    message = diag.message
    if diag.primary.message:
        message += f"\n{diag.primary.message}"
    for note in diag.notes:
        message += f"\nnote: {note}"
    if diag.help:
        message += f"\nhelp: {diag.help}"
    related = []
    for label in diag.secondary:
        loc = location(sources, label.span)
        if loc is not None:
            related.append(lsp.DiagnosticRelatedInformation(location=loc, message=label.message or diag.message))
    return lsp.Diagnostic(
        range=to_range(source, diag.span),
        message=message,
        severity=_SEVERITY.get(diag.severity, lsp.DiagnosticSeverity.Error),
        code=diag.code.code,
        source="abplc",
        related_information=related or None,
        data={"help": diag.help} if diag.help else None,
    )
