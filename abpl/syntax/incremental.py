"""Incremental parsing: a new text parsed from the parse of the previous one.

`reparse(previous, text)` equals `parse(text, previous.source.path)` — the same AST,
spans included, and the same diagnostics — but re-parses only the top-level items an
edit touches:

- the edited region is where the old and new texts differ (their longest common
  prefix and suffix);
- items wholly in the common prefix are reused as they are; items wholly in the common
  suffix are reused with their spans shifted (by the change of length, of line count and,
  on the line where the region ends, of column);
- the region between the last reused item before the edit and the first one after it
  (comments included) is lexed and parsed again, alone.

This is exact only when the previous parse had no diagnostics (so its items are what
a parse of any text around them would find), when the region lexes into whole tokens
ending where the reused suffix starts, and when the region parses without error as a
sequence of items; otherwise — and whenever in doubt — it is a full `parse`. At the top
level an ABPL item always ends with `;` or `}` and nothing can continue it, so an
error-free sequence of items parses the same whatever items surround it.
"""

from __future__ import annotations

import functools
from dataclasses import fields

from ..diagnostics.span import SourceFile, Span
from . import ast
from .lexer import tokenize_range
from .parser import ParseResult, _parse_tokens, _token_span, parse
from .transform import ToAst



def reparse(previous: ParseResult | None, text: str, path: str | None = None) -> ParseResult:
    """The parse of `text` (a new version of `previous.source.text`), re-using `previous`."""
    if path is None:
        path = previous.source.path if previous is not None else "<input>"
    if previous is None or previous.source.path != path:
        return parse(text, path)
    old = previous.source.text
    if text == old:
        return previous
    result = _incremental(previous, text) if not previous.diagnostics else None
    return result if result is not None else parse(text, path)


def _common_prefix(a: str, b: str) -> int:
    lo, hi = 0, min(len(a), len(b))
    while lo < hi:  # the longest prefix in O(log n) C-speed comparisons
        mid = (lo + hi + 1) // 2
        if a[lo:mid] == b[lo:mid]:
            lo = mid
        else:
            hi = mid - 1
    return lo


def _common_suffix(a: str, b: str, limit: int) -> int:
    lo, hi = 0, limit
    la, lb = len(a), len(b)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if a[la - mid:la - lo] == b[lb - mid:lb - lo]:
            lo = mid
        else:
            hi = mid - 1
    return lo


def _incremental(previous: ParseResult, text: str) -> ParseResult | None:
    old = previous.source.text
    module = previous.module
    path = module.path
    p = _common_prefix(old, text)
    s = _common_suffix(old, text, min(len(old), len(text)) - p)
    old_edit_end = len(old) - s
    delta = len(text) - len(old)
    items = module.items

    # items before the edit: ending at or before p; after it: starting at or after old_edit_end
    i0 = 0
    while i0 < len(items) and items[i0].span.end <= p:
        i0 += 1
    j0 = len(items)
    while j0 > i0 and items[j0 - 1].span.start >= old_edit_end:
        j0 -= 1

    if i0 > 0:
        last = items[i0 - 1].span
        r0, line0, line_start0 = last.end, last.end_line, last.end - (last.end_col - 1)
    else:
        r0, line0, line_start0 = 0, 1, 0
    if j0 < len(items):
        first = items[j0].span
        r1_old = first.start
    else:
        first = None
        r1_old = len(old)
    r1 = r1_old + delta

    lexed = tokenize_range(text, r0, r1, line0, line_start0)
    if lexed is None:
        return None
    source = SourceFile(path, text)
    syntax: list = []
    if lexed.tokens:
        tree = _parse_tokens(lexed.tokens, source, syntax)
        if syntax:
            return None
        region_items = ToAst(source).module(tree, ()).items
    else:
        region_items = ()
    region_comments = tuple(ast.Comment(_token_span(source, c), str(c)) for c in lexed.comments)

    old_comments = module.comments
    before_comments = tuple(c for c in old_comments if c.span.end <= r0)
    after_comments = tuple(c for c in old_comments if c.span.start >= r1_old)

    suffix_items: tuple = ()
    if first is not None:  # (no item after the edit: no comment after it either)
        new_line, new_col = source.position(r1)
        shifter = _Shifter(delta, new_line - first.line, first.line, new_col - first.col)
        suffix_items = tuple(shifter.node(i) for i in items[j0:])
        after_comments = tuple(shifter.node(c) for c in after_comments)

    new_module = ast.Module(source.span(0, len(text)), path, items[:i0] + region_items + suffix_items,
                            before_comments + region_comments + after_comments)
    return ParseResult(new_module, source, ())


class _Shifter:
    """Copies of AST nodes with every span moved by a text edit before them."""

    def __init__(self, delta: int, line_delta: int, first_line: int, col_delta: int) -> None:
        self.delta = delta
        self.line_delta = line_delta
        self.first_line = first_line
        self.col_delta = col_delta

    def span(self, sp: Span) -> Span:
        d, dl, first, dc = self.delta, self.line_delta, self.first_line, self.col_delta
        line, end_line = sp.line, sp.end_line
        return Span(sp.file, sp.start + d, sp.end + d, line + dl, sp.col + dc if line == first else sp.col,
                    end_line + dl, sp.end_col + dc if end_line == first else sp.end_col)

    def node(self, node):
        # (a method, not a recursive closure: that would be a reference cycle for the GC)
        return _copiers()[type(node)](node, self.span, self.node)


@functools.lru_cache(maxsize=1)
def _copiers() -> dict[type, object]:
    """For each AST class, `copy(node, span, copy)`: the node rebuilt with `span` applied to
    its spans and `copy` to its sub-nodes (generated from the field annotations of ast.py)."""
    table: dict[type, object] = {}
    for cls in vars(ast).values():
        if not (isinstance(cls, type) and issubclass(cls, ast.Node)):
            continue
        args = []
        for f in fields(cls):
            kind = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
            get = f"n.{f.name}"
            if kind == "Span":
                args.append(f"span({get})")
            elif kind in ("str", "int", "bool"):
                args.append(get)
            elif kind.startswith("tuple["):
                args.append(f"tuple([copy(x) for x in {get}])")
            elif kind.endswith("| None"):
                args.append(f"(None if {get} is None else copy({get}))")
            else:
                args.append(f"copy({get})")
        namespace = {"cls": cls}
        exec(f"def copier(n, span, copy):\n    return cls({', '.join(args)})\n", namespace)  # noqa: S102
        table[cls] = namespace["copier"]
    return table
