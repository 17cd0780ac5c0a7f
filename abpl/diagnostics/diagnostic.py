"""Diagnostics: what the checks report, independent of how it is rendered."""

from __future__ import annotations

from dataclasses import dataclass, field

from .codes import Code, Severity
from .span import Span


@dataclass(frozen=True)
class Label:
    span: Span
    message: str = ""


@dataclass(frozen=True)
class Diagnostic:
    """One error or warning: a code, a message, a primary span with label,
    optional secondary labels, notes and a help line."""

    code: Code
    message: str
    primary: Label
    secondary: tuple[Label, ...] = ()
    notes: tuple[str, ...] = ()
    help: str | None = None

    @property
    def severity(self) -> Severity:
        return self.code.severity

    @property
    def span(self) -> Span:
        return self.primary.span

    def sort_key(self) -> tuple:
        s = self.primary.span
        return (s.file, s.start, s.end, self.code.code, self.message)

    def to_json(self) -> dict:
        return {
            "code": self.code.code,
            "severity": self.severity.value,
            "message": self.message,
            "primary": {"span": self.primary.span.to_json(), "label": self.primary.message},
            "secondary": [
                {"span": label.span.to_json(), "label": label.message} for label in self.secondary
            ],
            "notes": list(self.notes),
            "help": self.help,
        }


def error(
    code: Code,
    message: str,
    span: Span,
    label: str = "",
    *,
    secondary: tuple[Label, ...] | list[Label] = (),
    notes: tuple[str, ...] | list[str] = (),
    help: str | None = None,
) -> Diagnostic:
    """Shorthand used by the checks."""
    return Diagnostic(code, message, Label(span, label), tuple(secondary), tuple(notes), help)


@dataclass
class DiagnosticSink:
    """Collects diagnostics during one compilation (passed explicitly, never global)."""

    items: list[Diagnostic] = field(default_factory=list)

    def add(self, diagnostic: Diagnostic) -> None:
        self.items.append(diagnostic)

    def error(self, code: Code, message: str, span: Span, label: str = "", **kw) -> None:
        self.add(error(code, message, span, label, **kw))

    def extend(self, diagnostics) -> None:
        self.items.extend(diagnostics)

    @property
    def has_errors(self) -> bool:
        return any(d.severity is Severity.ERROR for d in self.items)

    def sorted(self) -> tuple[Diagnostic, ...]:
        seen = set()
        out = []
        for d in sorted(self.items, key=Diagnostic.sort_key):
            key = d.sort_key()
            if key not in seen:
                seen.add(key)
                out.append(d)
        return tuple(out)
