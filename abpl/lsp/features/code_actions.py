"""Quick fixes: "did you mean …" for unknown names, and declaring a missing property in its type."""

from __future__ import annotations

import re

from lsprotocol import types as lsp

from ...diagnostics import codes
from ...diagnostics.diagnostic import Diagnostic
from ...syntax import ast
from ..convert import position, to_diagnostic, to_range, uri_of
from ..document import Document

_DID_YOU_MEAN = re.compile(r"did you mean `([^`]+)`\?")
_IN_TYPE = re.compile(r"no member `([A-Za-z_][A-Za-z0-9_]*)` in type `([^`]+)`")


def _overlaps(d: Diagnostic, start: int, end: int) -> bool:
    s = d.span
    return s.start <= end and start <= s.end


def code_actions(doc: Document, start: int, end: int) -> list[lsp.CodeAction]:
    out: list[lsp.CodeAction] = []
    for d in doc.result.diagnostics:
        if d.span.file != doc.path or not _overlaps(d, start, end):
            continue
        lsp_diag = to_diagnostic(d, doc.result.sources)
        fix = did_you_mean(doc, d, lsp_diag)
        if fix is not None:
            out.append(fix)
        add = declare_property(doc, d, lsp_diag)
        if add is not None:
            out.append(add)
    return out


def did_you_mean(doc: Document, d: Diagnostic, lsp_diag: lsp.Diagnostic) -> lsp.CodeAction | None:
    m = _DID_YOU_MEAN.search(d.help or "")
    if m is None:
        return None
    name = m.group(1)
    edit = lsp.TextEdit(range=to_range(doc.source, d.span), new_text=name)
    return lsp.CodeAction(title=f"Change to `{name}`", kind=lsp.CodeActionKind.QuickFix, diagnostics=[lsp_diag],
                          is_preferred=True, edit=lsp.WorkspaceEdit(changes={doc.uri: [edit]}))


def _value_is_bool(module: ast.Module | None, offset: int) -> bool:
    """Whether the path at `offset` is compared with or assigned `True`/`False`."""
    if module is None:
        return False

    def visit(node) -> bool | None:
        if isinstance(node, (ast.Condition, ast.Assign)) and node.span.start <= offset <= node.span.end:
            values = (node.left, node.right) if isinstance(node, ast.Condition) else (node.target, node.value)
            return any(isinstance(v, ast.Literal) and v.is_bool for v in values)
        for child in _children(node):
            found = visit(child)
            if found is not None:
                return found
        return None

    return bool(visit(module))


def _children(node):
    if isinstance(node, ast.Module):
        return node.items
    if isinstance(node, (ast.TypeDecl, ast.ObjectDecl, ast.GroupDecl)):
        return node.body.items
    if isinstance(node, ast.ActionDecl):
        return node.parts
    if isinstance(node, ast.PreBlock):
        return node.conditions
    if isinstance(node, ast.PostBlock):
        return node.assignments
    if isinstance(node, ast.GoalDecl):
        return node.conditions
    return ()


def _type_decl(doc: Document, type_name: str):
    """The declaration whose body holds the members of `type_name` (a named type, or an inline object type)."""
    index = doc.index
    if index is None:
        return None
    if "." in type_name:
        container, _, name = type_name.rpartition(".")
        if container == "<world>":  # the inline type of a top-level object: declared with no container
            container = None
        return next((d for d in index.decls if d.kind == "object" and d.name == name and d.container == container), None)
    return next((d for d in index.decls if d.kind == "type" and d.name == type_name), None)


def declare_property(doc: Document, d: Diagnostic, lsp_diag: lsp.Diagnostic) -> lsp.CodeAction | None:
    if d.code is not codes.UNKNOWN_MEMBER:
        return None
    m = _IN_TYPE.search(d.message)
    if m is None:
        return None
    name, type_name = m.group(1), m.group(2)
    decl = _type_decl(doc, type_name)
    if decl is None:
        return None
    source = doc.result.sources.get(decl.full_span.file)
    if source is None:
        return None
    text = source.text
    close = text.rfind("}", decl.full_span.start, decl.full_span.end)
    if close < 0:
        return None
    is_bool = _value_is_bool(doc.module, d.span.start)
    line = f"property(bool) {name} = False;" if is_bool else f"property(Object) {name} = None;"
    line_start = text.rfind("\n", 0, close) + 1
    before = text[line_start:close]
    if before.strip() == "":  # `}` on a line of its own: a new line above it, indented one level deeper
        at, new_text = line_start, f"{before}  {line}\n"
    else:
        at, new_text = close, f" {line} "
    pos = position(source, at)
    edit = lsp.TextEdit(range=lsp.Range(start=pos, end=pos), new_text=new_text)
    shown = type_name
    return lsp.CodeAction(title=f"Declare `{line[:-1]}` in `{shown}`", kind=lsp.CodeActionKind.QuickFix,
                          diagnostics=[lsp_diag], edit=lsp.WorkspaceEdit(changes={uri_of(decl.full_span.file): [edit]}))
