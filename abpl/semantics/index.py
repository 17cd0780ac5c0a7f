"""The symbol index: every declaration and every resolved use of a name, with spans.

Built during resolution and handed to the language server (hover, go to
definition, references, rename) — the LSP never resolves names itself.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..diagnostics.span import Span


@dataclass(frozen=True)
class Decl:
    kind: str  # type | property | object | group | action | goal | param | step
    name: str
    span: Span  # the name
    full_span: Span  # the whole declaration
    detail: str  # one line, e.g. "property(bool) upside_down = True"
    container: str | None = None  # the type, action or goal it belongs to
    doc: str | None = None

    @property
    def key(self) -> tuple:
        return (self.span.file, self.span.start, self.kind)


@dataclass(frozen=True)
class Ref:
    span: Span  # the use
    decl: Decl


@dataclass(frozen=True)
class SymbolIndex:
    decls: tuple[Decl, ...]
    refs: tuple[Ref, ...]

    def at(self, file: str, offset: int) -> Decl | None:
        """The declaration named at a position (by a use or by the declaration itself)."""
        for ref in self.refs:
            if ref.span.file == file and ref.span.start <= offset <= ref.span.end:
                return ref.decl
        for decl in self.decls:
            if decl.span.file == file and decl.span.start <= offset <= decl.span.end:
                return decl
        return None

    def references(self, decl: Decl) -> tuple[Span, ...]:
        return tuple(sorted(r.span for r in self.refs if r.decl.key == decl.key))


class IndexBuilder:
    def __init__(self) -> None:
        self.decls: list[Decl] = []
        self.refs: list[Ref] = []

    def decl(self, decl: Decl) -> Decl:
        self.decls.append(decl)
        return decl

    def ref(self, span: Span, decl: Decl | None) -> None:
        if decl is not None:
            self.refs.append(Ref(span, decl))

    def build(self) -> SymbolIndex:
        # deduplicated by position (hashing whole frozen dataclasses is slow on large programs)
        decls = {(d.span.file, d.span.start, d.kind, d.span.end, d.name): d for d in self.decls}
        refs = {(r.span.file, r.span.start, r.decl.key, r.span.end): r for r in self.refs}
        return SymbolIndex(tuple(decls[k] for k in sorted(decls)), tuple(refs[k] for k in sorted(refs)))
