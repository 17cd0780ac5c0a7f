"""Hover: the declaration named under the cursor, its type, default and doc comment."""

from __future__ import annotations

from lsprotocol import types as lsp

from ...semantics.index import Decl
from ...semantics.types import WORLD_TYPE
from ..convert import to_range
from ..document import Document
from .common import decl_at

_KIND = {
    "type": "type",
    "property": "property",
    "object": "fixed sub-object",
    "group": "fixed group",
    "action": "action",
    "goal": "goal",
    "param": "parameter",
    "step": "recipe step",
}


def _type_facts(doc: Document, decl: Decl) -> list[str]:
    program = doc.program
    if program is None:
        return []
    owner = decl.container or WORLD_TYPE
    if decl.kind in ("property", "object", "group") and program.has_type(owner):
        info = program.type(owner)
        if decl.kind == "property":
            prop = info.property(decl.name)
            if prop is not None:
                default = prop.default
                shown = "None" if default is None else str(default)
                return [f"type `{prop.type.text()}`, default `{shown}`" + ("" if prop.declared_in == owner else f" (inherited from `{prop.declared_in}`)")]
        else:
            sub = info.subobject(decl.name)
            if sub is not None:
                what = f"type `{sub.type}`" if sub.size is None else f"{sub.size} members of type `{sub.type}`"
                t = program.type(sub.type) if program.has_type(sub.type) else None
                members = ", ".join(f"`{m}`" for m in t.member_names()) if t else ""
                return [what + (f"; members {members}" if members else "")]
    if decl.kind == "param":
        typ = decl.detail.split(" — ")[0].partition("(")[2].partition(")")[0]
        if program.has_type(typ):
            members = program.type(typ).member_names()
            return [f"type `{typ}`" + ("; members " + ", ".join(f"`{m}`" for m in members) if members else "")]
    if decl.kind == "type" and program.has_type(decl.name):
        info = program.type(decl.name)
        lines = []
        if len(info.ancestors) > 2:
            lines.append("extends " + " → ".join(f"`{a}`" for a in info.ancestors[1:]))
        if info.member_names():
            lines.append("members " + ", ".join(f"`{m}`" for m in info.member_names()))
        return lines
    return []


def hover_text(doc: Document, decl: Decl) -> str:
    kind = _KIND.get(decl.kind, decl.kind)
    where = ""
    if decl.container:
        where = f" of `{decl.container}`"
    elif decl.kind in ("property", "object", "group"):
        where = " (top level)"
    code = decl.detail.split(" — ")[0]  # the declaration as written; the rest is said below
    parts = [f"```abpl\n{code}\n```", f"*{kind}*{where}"]
    parts.extend(_type_facts(doc, decl))
    if decl.doc:
        parts.append("---\n" + decl.doc)
    return "\n\n".join(parts)


def hover(doc: Document, offset: int) -> lsp.Hover | None:
    decl = decl_at(doc, offset)
    if decl is None:
        return None
    span = None
    index = doc.index
    for ref in index.refs:
        if ref.span.file == doc.path and ref.span.start <= offset <= ref.span.end:
            span = ref.span
            break
    if span is None and decl.span.file == doc.path:
        span = decl.span
    return lsp.Hover(
        contents=lsp.MarkupContent(kind=lsp.MarkupKind.Markdown, value=hover_text(doc, decl)),
        range=to_range(doc.source, span) if span is not None else None,
    )
