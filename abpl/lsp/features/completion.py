"""Completion: members after `.` for the static type of the path before it, types inside `( )`,
keywords, and actions and objects in recipe steps (objects valid for the parameter's type)."""

from __future__ import annotations

from dataclasses import dataclass

from lsprotocol import types as lsp

from ...ir.model import BOOL, OBJECT, Program
from ...semantics.imports import stdlib_modules
from ...semantics.types import WORLD_TYPE
from ...syntax import ast
from ..document import Document
from .context import Context, context_at, inside_comment, open_call, trailing_path
from .scope import Name, members, resolve, start_names

CK = lsp.CompletionItemKind

TOP_KEYWORDS = ("type", "object", "group", "property", "action", "goal", "step", "import")
BODY_KEYWORDS = ("object", "group", "property")
ACTION_KEYWORDS = ("pre", "post")
VALUE_KEYWORDS = ("True", "False", "None")

_KIND = {"param": CK.Variable, "object": CK.Field, "group": CK.Field, "property": CK.Property}


@dataclass(frozen=True)
class ActionSig:
    name: str
    params: tuple[tuple[str, str, int | None], ...]  # (name, type, size)
    doc: str | None

    @property
    def label(self) -> str:
        return f"{self.name}(" + ", ".join(param_label(p) for p in self.params) + ")"


def param_label(p: tuple[str, str, int | None]) -> str:
    return f"{p[0]}({p[1]})" + (f" [{p[2]}]" if p[2] is not None else "")


def actions(doc: Document) -> list[ActionSig]:
    """Every action of the program: from the IR when it was checked, else as written."""
    out: dict[str, ActionSig] = {}
    if doc.program is not None:
        for a in doc.program.actions:
            out[a.name] = ActionSig(a.name, tuple((p.name, p.type, p.size) for p in a.params), a.doc)
    for module in doc.result.modules:
        for item in module.items:
            if isinstance(item, ast.ActionDecl) and item.name.name not in out:
                out[item.name.name] = ActionSig(
                    item.name.name,
                    tuple((p.name.name, p.type.name, p.size.value if p.size else None) for p in item.params),
                    ast.doc_comment(module, item),
                )
    return [out[k] for k in sorted(out)]


def type_names(program: Program | None, with_builtins: bool) -> list[str]:
    names = set()
    if program is not None:
        names = {t.name for t in program.types if not t.anonymous and t.name != WORLD_TYPE}
    if with_builtins:
        names |= {BOOL, OBJECT}
    else:
        names.add(OBJECT)
    return sorted(names)


def _item(name: Name, sort: str = "1") -> lsp.CompletionItem:
    return lsp.CompletionItem(label=name.name, kind=_KIND.get(name.kind, CK.Variable), detail=name.detail,
                              documentation=name.doc, sort_text=f"{sort}{name.name}")


def _keywords(words, sort: str = "9") -> list[lsp.CompletionItem]:
    return [lsp.CompletionItem(label=w, kind=CK.Keyword, sort_text=f"{sort}{w}") for w in words]


def _reaches(program: Program, type_name: str, wanted: str, depth: int = 0) -> bool:
    """Whether an object of `type_name` is, or has sub-objects that are, of type `wanted`."""
    if program.is_subtype(type_name, wanted):
        return True
    if depth > 8 or not program.has_type(type_name):
        return False
    return any(_reaches(program, s.type, wanted, depth + 1) for s in program.type(type_name).subobjects)


def _step_objects(doc: Document, names: list[Name], wanted: str | None) -> list[lsp.CompletionItem]:
    """Objects (never properties) for a step argument: those of the parameter's type first, then paths to them."""
    program = doc.program
    out = []
    for n in names:
        if n.kind == "property":
            continue
        if wanted is None or program is None:
            out.append(_item(n))
        elif program.is_subtype(n.type, wanted):
            out.append(_item(n, "0"))
        elif _reaches(program, n.type, wanted):
            out.append(_item(n, "2"))
    return out


def _step(doc: Document, ctx: Context) -> list[lsp.CompletionItem] | None:
    st = ctx.statement
    if not st or st[0].type != "STEP":
        return None
    kinds = [t.type for t in st]
    if "AFTER" in kinds:
        labels = sorted({d.name for d in (doc.index.decls if doc.index else ()) if d.kind == "step"})
        return [lsp.CompletionItem(label=l, kind=CK.Reference) for l in labels]
    if "WITH" in kinds:
        return None
    call = open_call(st)
    sigs = {a.name: a for a in actions(doc)}
    if call is None:
        if "LPAR" in kinds:
            return []
        return [lsp.CompletionItem(label=a.name, kind=CK.Function, detail=a.label, documentation=a.doc,
                                   sort_text=f"0{a.name}") for a in sigs.values()]
    before, arg = call
    sig = sigs.get(str(st[before])) if before >= 0 else None
    wanted = sig.params[arg][1] if sig and arg < len(sig.params) else None
    segments = trailing_path(st)
    if segments is not None:
        program = doc.program
        current = members(program, WORLD_TYPE)
        typ = None
        for name, _ in segments:
            found = {m.name: m for m in current}.get(name)
            if found is None or found.kind == "property":
                return []
            typ = found.type
            current = members(program, typ)
        return _step_objects(doc, current, wanted)
    if st[-1].type in ("LPAR", "COMMA", "LSQB"):
        return _step_objects(doc, members(doc.program, WORLD_TYPE), wanted)
    return []


def _type_position(ctx: Context) -> bool | None:
    """Inside `( )` where a type is written: True (bool allowed: a property), False (an object type), None (not there)."""
    st = ctx.statement
    if not st:
        return None
    first = st[0].type
    last = st[-1]
    if first == "TYPE" and last.type == "COLON":
        return False
    if last.type != "LPAR":
        return None
    if first == "PROPERTY" and len(st) == 2:
        return True
    if first in ("OBJECT", "GROUP") and len(st) == 3:
        return False
    if first in ("ACTION", "GOAL") and len(st) >= 4 and st[-2].type == "NAME":
        depth = sum(1 if t.type == "LPAR" else -1 if t.type == "RPAR" else 0 for t in st)
        return False if depth == 2 else None
    return None


def complete(doc: Document, offset: int) -> list[lsp.CompletionItem]:
    if inside_comment(doc, offset):
        return []
    ctx = context_at(doc, offset)
    return _complete(doc, ctx)


def _complete(doc: Document, ctx: Context) -> list[lsp.CompletionItem]:
    step = _step(doc, ctx)
    if step is not None:
        return step
    typed = _type_position(ctx)
    if typed is not None:
        return [lsp.CompletionItem(label=t, kind=CK.Class, sort_text=f"0{t}") for t in type_names(doc.program, typed)]
    st = ctx.statement
    if st and st[0].type == "IMPORT":
        if len(st) == 1:
            return [lsp.CompletionItem(label=m, kind=CK.Module, detail=f"stdlib/{m}.abpl") for m in stdlib_modules()]
        return []
    segments = trailing_path(st)
    if segments is not None:
        return [_item(m) for m in members(doc.program, resolve(doc, ctx, segments))]
    if st and st[-1].type in ("EQUAL", "COMPARE"):
        return [_item(n) for n in start_names(doc, ctx) if n.kind != "property"] + _keywords(VALUE_KEYWORDS, "0")
    if st:
        return []
    # the start of a statement
    in_schema = ctx.in_kind("ACTION", "GOAL")
    innermost = ctx.headers[-1].keyword if ctx.headers else None
    if in_schema is not None and innermost == "ACTION":
        return _keywords(ACTION_KEYWORDS, "0")
    names = [_item(n) for n in start_names(doc, ctx)]
    if in_schema is not None:
        return names
    if not ctx.headers:
        return _keywords(TOP_KEYWORDS, "0") + names
    if innermost == "WITH":
        return []
    return _keywords(BODY_KEYWORDS, "0") + names
