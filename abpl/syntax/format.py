"""The canonical ABPL formatter (`abplc fmt`).

`format_source(text)` parses the text and, when it has no syntax errors, prints
the tree in the one canonical layout:

* 2-space indentation, one member, condition, assignment or step per line;
* `type A : B {`, `object o(T) {`, `group g(T) [4] {}` (an empty block is `{}`),
  `action a(p(T), q(T) [2]) {` with `pre {` / `post {` blocks, `goal g(...) {`,
  `step L: a(x, [y, z]) with { p.q[0] = c.d[1]; } after L1, L2;`,
  `import name;` / `import "file.abpl";`;
* at the top level, one blank line between declarations of different kinds
  (imports, types, world state — objects, groups, properties, assignments —,
  actions, goals, steps) and around every declaration that takes more than one
  line; everywhere, a blank line the user wrote between two members (or
  comments) is kept, several collapse into one; none after `{` or before `}`.

Every comment is kept, in its original order and with its text unchanged:

* a comment on the line of the end of a member (after its `;` or `}`) stays
  there, as a trailing comment;
* a comment on the line of a block's `{` stays after the `{`;
* any other comment between members is printed on its own line(s) before the
  member that follows it, or before the `}` of its block if none follows;
* a comment written *inside* a single statement (say between `robot.arm` and
  `== None`) moves to the end of that statement's line, and one in the header
  of a declaration (before its `{`) to just after the `{`: a line comment there
  would swallow the rest of the line;
* on one line, nothing can follow a line comment or a block comment that spans
  lines: comments that would have to are printed on their own lines after it.

A block comment keeps its inner lines verbatim (only its first line is
re-indented), so its text never changes.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Callable

from ..diagnostics.codes import Severity
from ..diagnostics.diagnostic import Diagnostic
from . import ast
from .lexer import tokenize
from .parser import parse

INDENT = "  "


@dataclass(frozen=True)
class FormatResult:
    text: str | None  # None: the input has syntax errors and was not formatted
    diagnostics: tuple[Diagnostic, ...]

    @property
    def ok(self) -> bool:
        return self.text is not None


def format_source(text: str, path: str = "<input>") -> FormatResult:
    """Format ABPL source; refuses (text None) if it has syntax errors.

    Line ends are normalised to `\n` first (the output always uses `\n`)."""
    text = text.replace("\r\n", "\n")
    result = parse(text, path)
    errors = tuple(d for d in result.diagnostics if d.severity is Severity.ERROR)
    if errors:
        return FormatResult(None, result.diagnostics)
    printer = _Printer(text, result.module)
    return FormatResult(printer.run(), result.diagnostics)


# ------------------------------------------------------------------ plain text of nodes
def value_text(v: ast.Value) -> str:
    if isinstance(v, ast.Literal):
        return v.value
    return v.text()


def _param(p: ast.Param) -> str:
    s = f"{p.name.name}({p.type.name})"
    if p.size is not None:
        s += f" [{p.size.value}]"
    return s


def _params(params: tuple[ast.Param, ...]) -> str:
    return "(" + ", ".join(_param(p) for p in params) + ")"


def _arg(a: ast.Arg) -> str:
    if isinstance(a, ast.ListArg):
        return "[" + ", ".join(p.text() for p in a.items) + "]"
    return a.text()


def simple_text(node) -> str:
    """The one-line text of a statement that has no block of members."""
    if isinstance(node, ast.Import):
        return f'import "{node.target}";' if node.is_path else f"import {node.target};"
    if isinstance(node, ast.PropertyDecl):
        s = f"property({node.type.name}) {node.name.name}"
        if node.default is not None:
            s += f" = {value_text(node.default)}"
        return s + ";"
    if isinstance(node, ast.Assign):
        return f"{node.target.text()} = {value_text(node.value)};"
    if isinstance(node, ast.Condition):
        return f"{value_text(node.left)} {node.op} {value_text(node.right)};"
    if isinstance(node, ast.StepDecl):
        s = "step "
        if node.label is not None:
            s += f"{node.label.name}: "
        s += node.action.name + "(" + ", ".join(_arg(a) for a in node.args) + ")"
        if node.bindings:
            s += " with { " + " ".join(f"{b.target.text()} = {b.value.text()};" for b in node.bindings) + " }"
        if node.after:
            s += " after " + ", ".join(i.name for i in node.after)
        return s + ";"
    raise TypeError(f"not a simple statement: {type(node).__name__}")


def _kind(node) -> str:
    if isinstance(node, ast.Import):
        return "import"
    if isinstance(node, ast.TypeDecl):
        return "type"
    if isinstance(node, ast.ActionDecl):
        return "action"
    if isinstance(node, ast.GoalDecl):
        return "goal"
    if isinstance(node, ast.StepDecl):
        return "step"
    return "state"  # objects, groups, properties and assignments at the top level


# ---------------------------------------------------------------------------- printer
@dataclass
class _Block:
    """Where a node's block of members is: its `{` and `}`, and the members."""

    open: int  # offset of `{`
    open_line: int
    close: int  # offset of `}`
    children: tuple


class _Printer:
    def __init__(self, text: str, module: ast.Module) -> None:
        self.text = text
        self.module = module
        self.comments = sorted(module.comments, key=lambda c: c.span.start)
        self.starts = [c.span.start for c in self.comments]
        self.used = [False] * len(self.comments)
        braces = [t for t in tokenize(text).tokens if t.type == "LBRACE"]
        self.lbraces = [t.start_pos for t in braces]
        self.lbrace_lines = [t.line for t in braces]

    # --------------------------------------------------------------- comments
    def take(self, lo: int, hi: int, pred: Callable[[ast.Comment], bool] = lambda c: True) -> list[ast.Comment]:
        """The unused comments starting in [lo, hi) (in order) that satisfy `pred`; marks them used.

        Stops at the first one that does not satisfy `pred`, so that order is kept."""
        out = []
        i = bisect.bisect_left(self.starts, lo)
        while i < len(self.comments) and self.comments[i].span.start < hi:
            if not self.used[i]:
                if not pred(self.comments[i]):
                    break
                self.used[i] = True
                out.append(self.comments[i])
            i += 1
        return out

    def _lbrace(self, at: int) -> tuple[int, int]:
        i = bisect.bisect_left(self.lbraces, at)
        return self.lbraces[i], self.lbrace_lines[i]

    # --------------------------------------------------------------- structure
    def block_of(self, node) -> _Block | None:
        if isinstance(node, (ast.TypeDecl, ast.ObjectDecl, ast.GroupDecl)):
            b = node.body
            return _Block(b.span.start, b.span.line, b.span.end - 1, b.items)
        if isinstance(node, (ast.ActionDecl, ast.GoalDecl, ast.PreBlock, ast.PostBlock)):
            after = node.keyword.end if isinstance(node, (ast.PreBlock, ast.PostBlock)) else (
                node.params[-1].span.end if node.params else node.name.span.end)
            pos, line = self._lbrace(after)
            children = {
                ast.ActionDecl: lambda n: n.parts,
                ast.GoalDecl: lambda n: n.conditions,
                ast.PreBlock: lambda n: n.conditions,
                ast.PostBlock: lambda n: n.assignments,
            }[type(node)](node)
            return _Block(pos, line, node.span.end - 1, tuple(children))
        return None

    def header(self, node) -> str:
        if isinstance(node, ast.TypeDecl):
            return f"type {node.name.name}" + (f" : {node.base.name}" if node.base else "")
        if isinstance(node, ast.ObjectDecl):
            return f"object {node.name.name}" + (f"({node.type.name})" if node.type else "")
        if isinstance(node, ast.GroupDecl):
            return f"group {node.name.name}({node.type.name}) [{node.size.value}]"
        if isinstance(node, ast.ActionDecl):
            return f"action {node.name.name}{_params(node.params)}"
        if isinstance(node, ast.GoalDecl):
            return f"goal {node.name.name}{_params(node.params)}"
        if isinstance(node, ast.PreBlock):
            return "pre"
        if isinstance(node, ast.PostBlock):
            return "post"
        raise TypeError(type(node).__name__)

    # ----------------------------------------------------------------- output
    def run(self) -> str:
        lines = self.sequence(self.module.items, 0, len(self.text), 0, top=True)
        # every comment must have been placed exactly once
        missing = [c.text for c, u in zip(self.comments, self.used) if not u]
        if missing:  # pragma: no cover - a formatter bug, never silently drop a comment
            raise AssertionError(f"formatter lost comments: {missing!r}")
        return "\n".join(lines) + "\n" if lines else ""

    def comment_lines(self, comment: ast.Comment, depth: int) -> list[str]:
        first, *rest = comment.text.split("\n")
        return [INDENT * depth + first, *rest]

    def attach(self, lines: list[str], comments: list[ast.Comment]) -> list[ast.Comment]:
        """Append comments to the last of `lines`, in order, as long as that is possible.

        After a line comment, or a block comment that spans lines, nothing more
        can follow on that line: the remaining comments are returned, to be
        printed on their own lines before whatever comes next."""
        for i, c in enumerate(comments):
            first, *rest = c.text.split("\n")
            lines[-1] += " " + first
            lines.extend(rest)
            if rest or not c.text.startswith("/*"):
                return comments[i + 1:]
        return []

    def sequence(self, children, lo: int, hi: int, depth: int, top: bool = False,
                 pending: list[ast.Comment] | None = None) -> list[str]:
        """The lines of a sequence of members in the text range [lo, hi) (a block's inside).

        `pending`: comments that could not stay where they were, printed first."""
        out: list[str] = []
        pending = list(pending or ())
        prev_end_line: int | None = None  # source line where the last printed element ended
        prev_kind: str | None = None
        prev_multi = False

        def gap(line: int) -> bool:
            return prev_end_line is not None and line - prev_end_line >= 2

        for i, node in enumerate(children):
            kind = _kind(node)
            following = children[i + 1].span.start if i + 1 < len(children) else hi
            leading = pending + self.take(lo, node.span.start)
            block = self.block_of(node)
            inner = self.take(node.span.start, block.open if block else node.span.end)
            if block is not None:
                body = self.node_lines(node, block, depth, inner)
                inner = []
            else:
                body = [INDENT * depth + simple_text(node)]
            forced = top and prev_kind is not None and (kind != prev_kind or prev_multi or len(body) > 1)
            first = True
            for c in leading:
                if (first and forced) or gap(c.span.line):
                    out.append("")
                first = False
                out.extend(self.comment_lines(c, depth))
                prev_end_line = max(prev_end_line or 0, c.span.end_line)
            if (first and forced) or gap(node.span.line):
                out.append("")
            # trailing comments: those inside a statement, then those on the line where it ends
            end_line = node.span.end_line
            trailing = self.take(node.span.end, following, lambda c: c.span.line == end_line)
            pending = self.attach(body, inner + trailing)
            out.extend(body)
            prev_end_line = max([node.span.end_line] + [c.span.end_line for c in trailing])
            lo = max([node.span.end] + [c.span.end for c in trailing])
            prev_kind, prev_multi = kind, len(body) > 1
        for c in pending + self.take(lo, hi):
            if gap(c.span.line):
                out.append("")
            out.extend(self.comment_lines(c, depth))
            prev_end_line = max(prev_end_line or 0, c.span.end_line)
        return out

    def node_lines(self, node, block: _Block, depth: int, header: list[ast.Comment]) -> list[str]:
        """The lines of a declaration with a block; `header`: the comments before its `{`."""
        pad = INDENT * depth
        lines = [pad + self.header(node) + " {"]
        # comments before the `{`, and on the line of the `{` before any member, stay after the `{`
        first_start = block.children[0].span.start if block.children else block.close
        opener = self.take(block.open + 1, first_start, lambda c: c.span.line == block.open_line)
        pending = self.attach(lines, header + opener)
        start = max([block.open + 1] + [c.span.end for c in opener])
        inside = self.sequence(block.children, start, block.close, depth + 1, pending=pending)
        if len(lines) == 1 and not inside and not (header or opener):
            return [lines[0] + "}"]
        return [*lines, *inside, pad + "}"]
