"""Render diagnostics as text, in the manner of rustc:

    examples/x.abpl:3:5: error[E0103]: unknown member `holdng` of `Arm`
      |
    3 |     robot.arm.holdng == None;
      |               ^^^^^^ no member `holdng`
      |
      = note: ...
      = help: did you mean `holding`?
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from .diagnostic import Diagnostic, Label
from .span import SourceFile


MAX_LINE_WIDTH = 120
"""Source lines longer than this (characters) are shown as a window around the span,
with `...` where text is left out, as rustc does."""
_CONTEXT_BEFORE = 40


def _columns(source: SourceFile | None, label: Label) -> tuple[int, str, int, int] | None:
    """(line, its text, first and one-past-last 1-based column underlined)."""
    span = label.span
    if source is None:
        return None
    text = source.line_text(span.line)
    start_col = span.col
    if span.end_line == span.line:
        end_col = max(span.end_col, start_col + 1)
    else:
        end_col = len(text) + 1 if len(text) + 1 > start_col else start_col + 1
    return span.line, text, start_col, end_col


def _window(text: str, first_col: int) -> tuple[int, str]:
    """(offset of the window in `text`, the text shown): the whole line if it is short,
    else MAX_LINE_WIDTH characters from a little before `first_col`, marked with `...`."""
    if len(text) <= MAX_LINE_WIDTH:
        return 0, text
    start = max(0, min(first_col - 1 - _CONTEXT_BEFORE, len(text) - MAX_LINE_WIDTH))
    shown = text[start:start + MAX_LINE_WIDTH]
    prefix = "..." if start > 0 else ""
    suffix = "..." if start + MAX_LINE_WIDTH < len(text) else ""
    return start - len(prefix), prefix + shown + suffix


def _underline(text: str, offset: int, start_col: int, end_col: int, mark: str, message: str) -> str:
    """The caret line under the window of `text` that starts at `offset` (which is negative
    by the length of a leading `...`)."""
    lo = max(start_col - 1, max(offset, 0))
    hi = min(end_col - 1, max(offset, 0) + MAX_LINE_WIDTH)
    hi = max(hi, lo + 1)
    pad = "".join("\t" if ch == "\t" else " " for ch in text[max(offset, 0):lo])
    pad = " " * (max(offset, 0) - offset) + pad
    return f"{pad}{mark * (hi - lo)} {message}".rstrip()


def render(diagnostic: Diagnostic, sources: Mapping[str, SourceFile], color: bool = False) -> str:
    span = diagnostic.primary.span
    sev = diagnostic.severity.value
    head = f"{span.file}:{span.line}:{span.col}: {sev}[{diagnostic.code.code}]: {diagnostic.message}"
    if color:
        tint = "\033[1;31m" if sev == "error" else "\033[1;33m"
        head = f"\033[1m{span.file}:{span.line}:{span.col}:\033[0m {tint}{sev}[{diagnostic.code.code}]\033[0m\033[1m: {diagnostic.message}\033[0m"
    labels = [(diagnostic.primary, "^")] + [(l, "-") for l in diagnostic.secondary]
    # one source line per (file, line), with every label on it underneath
    marks: dict[tuple[str, int], tuple[str, list[tuple[int, int, str, str]]]] = {}
    for label, mark in labels:
        found = _columns(sources.get(label.span.file), label)
        if found is not None:
            line, text, start_col, end_col = found
            marks.setdefault((label.span.file, line), (text, []))[1].append((start_col, end_col, mark, label.message))
    lines: dict[tuple[str, int], tuple[str, list[str]]] = {}
    for key, (text, under) in marks.items():
        offset, shown = _window(text, under[0][0])
        lines[key] = (shown, [_underline(text, offset, a, b, mark, message) for a, b, mark, message in under])
    order = sorted(lines, key=lambda k: (k[0] != span.file, k[0], k[1]))
    width = max([len(str(k[1])) for k in order] + [1])
    gutter = " " * width
    out = [head]
    current_file = span.file
    if order:
        out.append(f"{gutter} |")
        for key in order:
            file, line = key
            text, unders = lines[key]
            if file != current_file:
                out.append(f"{gutter}--> {file}:{line}")
                current_file = file
            out.append(f"{str(line).rjust(width)} | {text}")
            for under in unders:
                out.append(f"{gutter} | {under}")
    for note in diagnostic.notes:
        out.append(f"{gutter} = note: {note}")
    if diagnostic.help:
        out.append(f"{gutter} = help: {diagnostic.help}")
    return "\n".join(out)


def render_all(diagnostics: Iterable[Diagnostic], sources: Mapping[str, SourceFile], color: bool = False,
               max_shown: int | None = None) -> str:
    """Every diagnostic (at most `max_shown` of them, then a line counting the rest),
    and a summary line."""
    diagnostics = list(diagnostics)
    shown = diagnostics if max_shown is None else diagnostics[:max_shown]
    parts = [render(d, sources, color) for d in shown]
    rest = diagnostics[len(shown):]
    if rest:
        parts.append(f"... and {len(rest)} more ({_count(rest)}) not shown: --max-errors {max_shown}; 0 shows all")
    summary = _count(diagnostics)
    if summary:
        parts.append(summary + " found")
    return "\n\n".join(parts)


def _count(diagnostics: list[Diagnostic]) -> str:
    """`2 errors and 1 warning` (empty if there are none of either)."""
    errors = sum(1 for d in diagnostics if d.severity.value == "error")
    warnings = sum(1 for d in diagnostics if d.severity.value == "warning")
    words = []
    if errors:
        words.append(f"{errors} error{'s' if errors != 1 else ''}")
    if warnings:
        words.append(f"{warnings} warning{'s' if warnings != 1 else ''}")
    return " and ".join(words)
