"""From lark's parse tree to the frozen AST, with spans."""

from __future__ import annotations

from lark import Token, Tree

from ..diagnostics.span import SourceFile, Span
from . import ast


class ToAst:
    def __init__(self, source: SourceFile) -> None:
        self.source = source
        self.path = source.path

    # ------------------------------------------------------------- helpers
    def span(self, node) -> Span:
        if isinstance(node, Token):
            if node.start_pos is None:
                return self.source.span(0, 0)
            return Span(self.path, node.start_pos, node.end_pos, node.line, node.column, node.end_line, node.end_column)
        meta = node.meta
        if getattr(meta, "empty", True):
            # a rule that matched nothing (only possible after error recovery)
            return self.source.span(0, 0)
        return Span(self.path, meta.start_pos, meta.end_pos, meta.line, meta.column, meta.end_line, meta.end_column)

    def ident(self, tok: Token) -> ast.Ident:
        return ast.Ident(self.span(tok), str(tok))

    def int_lit(self, tok: Token) -> ast.IntLit:
        text = str(tok)
        return ast.IntLit(self.span(tok), int(text) if text.isdigit() else 0)

    # -------------------------------------------------------------- module
    def module(self, tree: Tree, comments: tuple[ast.Comment, ...]) -> ast.Module:
        items = tuple(x for x in (self.item(c) for c in tree.children if isinstance(c, Tree)) if x is not None)
        return ast.Module(self.source.span(0, len(self.source.text)), self.path, items, comments)

    def item(self, tree: Tree):
        method = getattr(self, "r_" + str(tree.data), None)
        return method(tree) if method else None

    # -------------------------------------------------------- declarations
    def r_import_decl(self, t: Tree) -> ast.Import:
        tok = t.children[0]
        if tok.type == "STRING":
            return ast.Import(self.span(t), str(tok)[1:-1], True)
        return ast.Import(self.span(t), str(tok), False)

    def r_type_decl(self, t: Tree) -> ast.TypeDecl:
        name, base, block = t.children
        return ast.TypeDecl(self.span(t), self.ident(name), self.ident(base) if base is not None else None, self.block(block))

    def block(self, t: Tree) -> ast.Block:
        items = tuple(x for x in (self.item(c) for c in t.children if isinstance(c, Tree)) if x is not None)
        return ast.Block(self.span(t), items)

    def type_ref(self, t: Tree) -> ast.Ident:
        return self.ident(t.children[0])

    def size(self, t: Tree) -> ast.IntLit:
        return self.int_lit(t.children[0])

    def r_object_decl(self, t: Tree) -> ast.ObjectDecl:
        name, tref, block = t.children
        return ast.ObjectDecl(self.span(t), self.ident(name), self.type_ref(tref) if tref is not None else None, self.block(block))

    def r_group_decl(self, t: Tree) -> ast.GroupDecl:
        name, tref, size, block = t.children
        return ast.GroupDecl(self.span(t), self.ident(name), self.type_ref(tref), self.size(size), self.block(block))

    def r_property_decl(self, t: Tree) -> ast.PropertyDecl:
        tref, name, default = t.children
        return ast.PropertyDecl(self.span(t), self.type_ref(tref), self.ident(name), self.value(default) if default is not None else None)

    def r_assignment(self, t: Tree) -> ast.Assign:
        target, value = t.children
        return ast.Assign(self.span(t), self.path_(target), self.value(value))

    # ---------------------------------------------------------- expressions
    def value(self, t):
        if isinstance(t, Tree) and t.data in ("true", "false", "none"):
            return ast.Literal(self.span(t), str(t.children[0]))
        return self.path_(t)

    def path_(self, t: Tree) -> ast.Path:
        segments = []
        for seg in t.children:
            name, index = seg.children
            segments.append(ast.Segment(self.span(seg), self.ident(name), self.int_lit(index) if index is not None else None))
        return ast.Path(self.span(t), tuple(segments))

    def condition(self, t: Tree) -> ast.Condition:
        left, op, right = t.children
        return ast.Condition(self.span(t), self.value(left), str(op), self.value(right))

    # ------------------------------------------------------- actions, goals
    def params(self, t) -> tuple[ast.Param, ...]:
        if t is None:
            return ()
        out = []
        for p in t.children:
            name, tref, size = p.children
            out.append(ast.Param(self.span(p), self.ident(name), self.type_ref(tref), self.size(size) if size is not None else None))
        return tuple(out)

    def r_action_decl(self, t: Tree) -> ast.ActionDecl:
        name, params, *parts = t.children
        out = []
        for part in parts:
            if not isinstance(part, Tree):
                continue
            keyword = self.span(part.children[0])
            body = [c for c in part.children[1:] if isinstance(c, Tree)]
            if part.data == "pre_block":
                out.append(ast.PreBlock(self.span(part), keyword, tuple(self.condition(c) for c in body)))
            else:
                out.append(ast.PostBlock(self.span(part), keyword, tuple(self.r_assignment(c) for c in body)))
        return ast.ActionDecl(self.span(t), self.ident(name), self.params(params), tuple(out))

    def r_goal_decl(self, t: Tree) -> ast.GoalDecl:
        name, params, *conds = t.children
        return ast.GoalDecl(self.span(t), self.ident(name), self.params(params), tuple(self.condition(c) for c in conds if isinstance(c, Tree)))

    # ------------------------------------------------------------- recipes
    def r_step_decl(self, t: Tree) -> ast.StepDecl:
        label, action, args, with_clause, after_clause = t.children
        arg_nodes = []
        if args is not None:
            for a in args.children:
                if a.data == "list_arg":
                    arg_nodes.append(ast.ListArg(self.span(a), tuple(self.path_(p) for p in a.children)))
                else:
                    arg_nodes.append(self.path_(a))
        bindings = ()
        if with_clause is not None:
            bindings = tuple(
                ast.Binding(self.span(b), self.path_(b.children[0]), self.path_(b.children[1]))
                for b in with_clause.children
                if isinstance(b, Tree)
            )
        after = ()
        if after_clause is not None:
            after = tuple(self.ident(tok) for tok in after_clause.children if isinstance(tok, Token))
        return ast.StepDecl(
            self.span(t),
            self.ident(label) if label is not None else None,
            self.ident(action),
            tuple(arg_nodes),
            bindings,
            after,
        )
