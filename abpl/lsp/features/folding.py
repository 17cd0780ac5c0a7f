"""Folding ranges: blocks that span lines, comment blocks and runs of imports."""

from __future__ import annotations

from lsprotocol import types as lsp

from ...syntax import ast


def _blocks(node, out: list[tuple[int, int, str | None]]) -> None:
    span = getattr(node, "span", None)
    if isinstance(node, (ast.TypeDecl, ast.ObjectDecl, ast.GroupDecl, ast.ActionDecl, ast.GoalDecl, ast.PreBlock,
                         ast.PostBlock, ast.StepDecl)) and span is not None and span.end_line > span.line:
        out.append((span.line, span.end_line, None))
    for child in _children(node):
        _blocks(child, out)


def _children(node):
    if isinstance(node, (ast.TypeDecl, ast.ObjectDecl, ast.GroupDecl)):
        return node.body.items
    if isinstance(node, ast.ActionDecl):
        return node.parts
    if isinstance(node, ast.Module):
        return node.items
    return ()


def folding_ranges(module: ast.Module | None) -> list[lsp.FoldingRange]:
    if module is None:
        return []
    spans: list[tuple[int, int, str | None]] = []
    _blocks(module, spans)
    # comments: a block comment over several lines, or consecutive line comments
    run: list[ast.Comment] = []
    for c in list(module.comments) + [None]:
        if c is not None and run and c.span.line == run[-1].span.end_line + 1 and not c.text.startswith("/*") \
                and not run[-1].text.startswith("/*"):
            run.append(c)
            continue
        if run:
            first, last = run[0].span, run[-1].span
            if last.end_line > first.line:
                spans.append((first.line, last.end_line, lsp.FoldingRangeKind.Comment))
        run = [c] if c is not None else []
    imports = [i for i in module.items if isinstance(i, ast.Import)]
    if len(imports) > 1 and imports[-1].span.line > imports[0].span.line:
        spans.append((imports[0].span.line, imports[-1].span.end_line, lsp.FoldingRangeKind.Imports))
    out = {}
    for start, end, kind in spans:
        out.setdefault((start, end), kind)
    return [lsp.FoldingRange(start_line=s - 1, end_line=e - 1, kind=k) for (s, e), k in sorted(out.items())]
