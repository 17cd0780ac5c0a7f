"""Static types of paths at the cursor: which names a path can start with, and what members follow."""

from __future__ import annotations

from dataclasses import dataclass

from ...ir.model import Program, TypeInfo
from ...semantics.types import WORLD_TYPE
from ..document import Document
from .context import Context, Header


@dataclass(frozen=True)
class Name:
    name: str
    kind: str  # "param" | "object" | "group" | "property"
    type: str  # the object's type, or the property's value type
    size: int | None = None
    doc: str | None = None

    @property
    def detail(self) -> str:
        if self.kind == "property":
            return f"property({self.type})"
        if self.kind == "param":
            return f"param({self.type})" + (f" [{self.size}]" if self.size is not None else "")
        return f"{self.kind}({self.type})" + (f" [{self.size}]" if self.size is not None else "")


def params_of(header: Header) -> list[Name]:
    """The parameters written in an `action`/`goal` header: `name(Type)` and `name(Type) [N]`."""
    toks = header.tokens
    out: list[Name] = []
    i = 0
    while i < len(toks):
        if (i + 3 < len(toks) and toks[i].type == "NAME" and toks[i + 1].type == "LPAR" and toks[i + 2].type == "NAME"
                and toks[i + 3].type == "RPAR"):
            size = None
            if i + 5 < len(toks) and toks[i + 4].type == "LSQB" and toks[i + 5].type == "INT":
                size = int(str(toks[i + 5]))
            out.append(Name(str(toks[i]), "param", str(toks[i + 2]), size))
            i += 4
            continue
        i += 1
    return out


def members(program: Program | None, type_name: str | None) -> list[Name]:
    if program is None or type_name is None or not program.has_type(type_name):
        return []
    info: TypeInfo = program.type(type_name)
    out = [Name(s.name, "object" if s.size is None else "group", s.type, s.size, s.doc) for s in info.subobjects]
    out += [Name(p.name, "property", p.type.text(), None, p.doc) for p in info.properties]
    return out


def body_type(program: Program | None, headers: tuple[Header, ...]) -> str:
    """The type whose body the cursor is in (the top level: WORLD_TYPE)."""
    current = WORLD_TYPE
    for h in headers:
        if h.keyword == "TYPE" and h.name:
            current = h.name
        elif h.keyword in ("OBJECT", "GROUP") and h.name and program is not None and program.has_type(current):
            sub = program.type(current).subobject(h.name)
            if sub is None:
                return current
            current = sub.type
    return current


def start_names(doc: Document, ctx: Context) -> list[Name]:
    """The names a path can start with at the cursor."""
    program = doc.program
    schema = ctx.in_kind("ACTION", "GOAL")
    if schema is not None:
        params = params_of(schema)
        taken = {p.name for p in params}
        return params + [m for m in members(program, WORLD_TYPE) if m.name not in taken]
    if ctx.in_kind("WITH") is not None:
        return members(program, WORLD_TYPE)
    return members(program, body_type(program, ctx.headers))


def resolve(doc: Document, ctx: Context, segments: list[tuple[str, int | None]]) -> str | None:
    """The type of the object a path denotes (None if it is unknown or a property)."""
    names = {n.name: n for n in start_names(doc, ctx)}
    first = names.get(segments[0][0])
    if first is None or first.kind == "property":
        return None
    current = first.type
    program = doc.program
    for name, _index in segments[1:]:
        sub = {m.name: m for m in members(program, current)}.get(name)
        if sub is None or sub.kind == "property":
            return None
        current = sub.type
    return current
