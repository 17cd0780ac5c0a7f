"""Document symbols (an outline from the syntax tree, so a half-typed file still has one) and workspace symbols."""

from __future__ import annotations

from lsprotocol import types as lsp

from ...diagnostics.span import SourceFile
from ...syntax import ast
from ..convert import to_range, uri_of

K = lsp.SymbolKind


def _sym(source: SourceFile, name: str, kind, node: ast.Node, name_node: ast.Node, detail: str = "", children=()):
    return lsp.DocumentSymbol(
        name=name or "?",
        kind=kind,
        range=to_range(source, node.span),
        selection_range=to_range(source, name_node.span),
        detail=detail or None,
        children=list(children) or None,
    )


def _members(source: SourceFile, block: ast.Block) -> list[lsp.DocumentSymbol]:
    out = []
    for item in block.items:
        s = _item(source, item)
        if s is not None:
            out.append(s)
    return out


def _params(source: SourceFile, params) -> list[lsp.DocumentSymbol]:
    return [
        _sym(source, p.name.name, K.Variable, p, p.name, f"({p.type.name})" + (f" [{p.size.value}]" if p.size else ""))
        for p in params
    ]


def _item(source: SourceFile, item) -> lsp.DocumentSymbol | None:
    if isinstance(item, ast.TypeDecl):
        return _sym(source, item.name.name, K.Class, item, item.name, f": {item.base.name}" if item.base else "",
                    _members(source, item.body))
    if isinstance(item, ast.ObjectDecl):
        return _sym(source, item.name.name, K.Object, item, item.name, f"({item.type.name})" if item.type else "",
                    _members(source, item.body))
    if isinstance(item, ast.GroupDecl):
        return _sym(source, item.name.name, K.Array, item, item.name, f"({item.type.name}) [{item.size.value}]",
                    _members(source, item.body))
    if isinstance(item, ast.PropertyDecl):
        return _sym(source, item.name.name, K.Property, item, item.name, f"({item.type.name})")
    if isinstance(item, ast.ActionDecl):
        return _sym(source, item.name.name, K.Function, item, item.name, "action", _params(source, item.params))
    if isinstance(item, ast.GoalDecl):
        return _sym(source, item.name.name, K.Event, item, item.name, "goal", _params(source, item.params))
    if isinstance(item, ast.StepDecl):
        name = (f"{item.label.name}: " if item.label else "") + f"step {item.action.name}"
        return _sym(source, name, K.Method, item, item.label or item.action, "")
    if isinstance(item, ast.Import):
        return _sym(source, f"import {item.target}", K.Module, item, item)
    return None


def document_symbols(module: ast.Module | None, source: SourceFile) -> list[lsp.DocumentSymbol]:
    if module is None:
        return []
    return [s for s in (_item(source, i) for i in module.items) if s is not None]


def _flatten(symbols, container: str | None, out: list) -> None:
    for s in symbols:
        out.append((s, container))
        if s.children:
            _flatten(s.children, s.name, out)


def _matches(query: str, name: str) -> bool:
    """Case-insensitive subsequence match, as editors' fuzzy pickers expect."""
    q = query.lower()
    it = iter(name.lower())
    return all(ch in it for ch in q)


def workspace_symbols(files: list[tuple[str, ast.Module, SourceFile]], query: str) -> list[lsp.SymbolInformation]:
    out: list[lsp.SymbolInformation] = []
    for path, module, source in files:
        flat: list = []
        _flatten(document_symbols(module, source), None, flat)
        for sym, container in flat:
            if sym.kind in (K.Module, K.Method) or not _matches(query, sym.name):
                continue
            out.append(lsp.SymbolInformation(
                name=sym.name, kind=sym.kind, container_name=container,
                location=lsp.Location(uri=uri_of(path), range=sym.selection_range),
            ))
    return sorted(out, key=lambda s: (s.name.lower(), s.location.uri, s.location.range.start.line))
