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


def _underline(source: SourceFile | None, label: Label, mark: str) -> list[tuple[int, str, str]]:
    span = label.span
    if source is None:
        return []
    text = source.line_text(span.line)
    start_col = span.col
    if span.end_line == span.line:
        end_col = max(span.end_col, start_col + 1)
    else:
        end_col = len(text) + 1 if len(text) + 1 > start_col else start_col + 1
    pad = "".join("\t" if ch == "\t" else " " for ch in text[: start_col - 1])
    carets = mark * (end_col - start_col)
    return [(span.line, text, f"{pad}{carets} {label.message}".rstrip())]


def render(diagnostic: Diagnostic, sources: Mapping[str, SourceFile], color: bool = False) -> str:
    span = diagnostic.primary.span
    sev = diagnostic.severity.value
    head = f"{span.file}:{span.line}:{span.col}: {sev}[{diagnostic.code.code}]: {diagnostic.message}"
    if color:
        tint = "\033[1;31m" if sev == "error" else "\033[1;33m"
        head = f"\033[1m{span.file}:{span.line}:{span.col}:\033[0m {tint}{sev}[{diagnostic.code.code}]\033[0m\033[1m: {diagnostic.message}\033[0m"
    labels = [(diagnostic.primary, "^")] + [(l, "-") for l in diagnostic.secondary]
    # one source line per (file, line), with every label on it underneath
    lines: dict[tuple[str, int], tuple[str, list[str]]] = {}
    for label, mark in labels:
        source = sources.get(label.span.file)
        for line, text, under in _underline(source, label, mark):
            lines.setdefault((label.span.file, line), (text, []))[1].append(under)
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


def render_all(diagnostics: Iterable[Diagnostic], sources: Mapping[str, SourceFile], color: bool = False) -> str:
    diagnostics = list(diagnostics)
    parts = [render(d, sources, color) for d in diagnostics]
    errors = sum(1 for d in diagnostics if d.severity.value == "error")
    warnings = sum(1 for d in diagnostics if d.severity.value == "warning")
    summary = []
    if errors:
        summary.append(f"{errors} error{'s' if errors != 1 else ''}")
    if warnings:
        summary.append(f"{warnings} warning{'s' if warnings != 1 else ''}")
    if summary:
        parts.append(" and ".join(summary) + " found")
    return "\n\n".join(parts[:-1]) + ("\n\n" if len(parts) > 1 else "") + parts[-1] if parts else ""
