"""The ABPL abstract syntax tree: frozen dataclasses, each carrying its source span.

The tree is exactly what was written (no name resolution); `abpl.semantics`
turns it into the typed IR.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, fields
from typing import Union

from ..diagnostics.span import Span


@dataclass(frozen=True, slots=True)
class Node:
    span: Span

    def to_json(self) -> dict:
        out: dict = {"node": type(self).__name__}
        for f in fields(self):
            out[f.name] = _json(getattr(self, f.name))
        return out


def _json(value):
    if isinstance(value, Node):
        return value.to_json()
    if isinstance(value, Span):
        return [value.line, value.col, value.end_line, value.end_col]
    if isinstance(value, tuple):
        return [_json(v) for v in value]
    return value


@dataclass(frozen=True, slots=True)
class Ident(Node):
    name: str


@dataclass(frozen=True, slots=True)
class IntLit(Node):
    value: int


@dataclass(frozen=True, slots=True)
class Literal(Node):
    """`True`, `False` or `None`."""

    value: str

    @property
    def is_bool(self) -> bool:
        return self.value in ("True", "False")


@dataclass(frozen=True, slots=True)
class Segment(Node):
    name: Ident
    index: IntLit | None


@dataclass(frozen=True, slots=True)
class Path(Node):
    segments: tuple[Segment, ...]

    def text(self) -> str:
        return ".".join(
            s.name.name + (f"[{s.index.value}]" if s.index is not None else "") for s in self.segments
        )


Value = Union[Path, Literal]


@dataclass(frozen=True, slots=True)
class Assign(Node):
    target: Path
    value: Value


@dataclass(frozen=True, slots=True)
class Condition(Node):
    left: Value
    op: str  # "==" or "!="
    right: Value


@dataclass(frozen=True, slots=True)
class PropertyDecl(Node):
    type: Ident
    name: Ident
    default: Value | None


@dataclass(frozen=True, slots=True)
class Block(Node):
    items: tuple["Member", ...]


@dataclass(frozen=True, slots=True)
class ObjectDecl(Node):
    name: Ident
    type: Ident | None  # None: inline anonymous type
    body: Block


@dataclass(frozen=True, slots=True)
class GroupDecl(Node):
    name: Ident
    type: Ident
    size: IntLit
    body: Block


Member = Union[ObjectDecl, GroupDecl, PropertyDecl, Assign]


@dataclass(frozen=True, slots=True)
class TypeDecl(Node):
    name: Ident
    base: Ident | None
    body: Block


@dataclass(frozen=True, slots=True)
class Import(Node):
    target: str
    is_path: bool  # `import "file.abpl";` rather than `import name;`


@dataclass(frozen=True, slots=True)
class Param(Node):
    name: Ident
    type: Ident
    size: IntLit | None  # a group parameter `p(T) [N]`


@dataclass(frozen=True, slots=True)
class PreBlock(Node):
    keyword: Span
    conditions: tuple[Condition, ...]


@dataclass(frozen=True, slots=True)
class PostBlock(Node):
    keyword: Span
    assignments: tuple[Assign, ...]


@dataclass(frozen=True, slots=True)
class ActionDecl(Node):
    name: Ident
    params: tuple[Param, ...]
    parts: tuple[Union[PreBlock, PostBlock], ...]

    @property
    def pre(self) -> tuple[Condition, ...]:
        return tuple(c for p in self.parts if isinstance(p, PreBlock) for c in p.conditions)

    @property
    def post(self) -> tuple[Assign, ...]:
        return tuple(a for p in self.parts if isinstance(p, PostBlock) for a in p.assignments)


@dataclass(frozen=True, slots=True)
class GoalDecl(Node):
    name: Ident
    params: tuple[Param, ...]
    conditions: tuple[Condition, ...]


@dataclass(frozen=True, slots=True)
class ListArg(Node):
    items: tuple[Path, ...]


Arg = Union[Path, ListArg]


@dataclass(frozen=True, slots=True)
class Binding(Node):
    target: Path  # in the action's parameter namespace, e.g. table_top.hole[0]
    value: Path  # a concrete object, e.g. table_top.hole[2]


@dataclass(frozen=True, slots=True)
class StepDecl(Node):
    label: Ident | None
    action: Ident
    args: tuple[Arg, ...]
    bindings: tuple[Binding, ...]
    after: tuple[Ident, ...]


Item = Union[Import, TypeDecl, ObjectDecl, GroupDecl, PropertyDecl, Assign, ActionDecl, GoalDecl, StepDecl]


@dataclass(frozen=True, slots=True)
class Comment(Node):
    text: str


@dataclass(frozen=True, slots=True)
class Module(Node):
    path: str
    items: tuple[Item, ...]
    comments: tuple[Comment, ...]

    def to_json(self) -> dict:
        return {
            "node": "Module",
            "path": self.path,
            "items": [_json(i) for i in self.items],
            "comments": [_json(c) for c in self.comments],
        }


def doc_comment(module: Module, node: Node) -> str | None:
    """The comment block written immediately above `node` (no blank line between).

    A trailing comment, one written after code on its line (`x = True; // …`),
    documents nothing: it ends the block above a declaration."""
    lines: list[str] = []
    expect = node.span.line - 1
    # comments are in source order: start at the last one ending above the node
    last = bisect.bisect_right(module.comments, expect, key=lambda c: c.span.end_line)
    comments = module.comments
    for i in range(last - 1, -1, -1):
        comment = comments[i]
        if comment.span.end_line != expect or _follows_code(module, comment):
            break
        lines.insert(0, _strip_comment(comment.text))
        expect = comment.span.line - 1
    return "\n".join(lines).strip() or None


def _follows_code(module: Module, comment: Comment) -> bool:
    """Whether code comes before `comment` on the line it starts on.

    Found in the tree: the innermost node that starts before the comment either
    ends on that line before it, or starts on that line (and holds the comment)."""
    line, pos = comment.span.line, comment.span.start
    nodes: tuple | list = module.items
    while nodes:
        i = bisect.bisect_right(nodes, pos, key=lambda n: n.span.start) - 1
        if i < 0:
            return False
        span = nodes[i].span
        if span.end <= pos:
            return span.end_line == line
        if span.line == line:
            return True
        nodes = _children(nodes[i])
    return False


def _children(node: Node) -> tuple | list:
    """The nodes directly inside `node`, in source order."""
    if isinstance(node, Block):
        return node.items
    out: list[Node] = []
    for f in fields(node):
        value = getattr(node, f.name)
        if isinstance(value, Node):
            out.append(value)
        elif isinstance(value, tuple):
            out.extend(v for v in value if isinstance(v, Node))
    out.sort(key=lambda n: n.span.start)
    return out


def _strip_comment(text: str) -> str:
    if text.startswith("/*"):
        body = text[2:-2]
        return "\n".join(l.strip().lstrip("*").strip() for l in body.splitlines()).strip()
    if text.startswith("//"):
        return text[2:].strip()
    return text[1:].strip()
