"""Checking actions and goals into IR schemas: parameters, conditions, effects."""

from __future__ import annotations

from ..diagnostics import codes
from ..diagnostics.diagnostic import DiagnosticSink, Label
from ..diagnostics.span import cover
from ..ir.model import BOOL, OBJECT, Action, Condition, Const, Effect, Goal, ObjTerm, Param, PropTerm
from ..syntax import ast
from .index import Decl, IndexBuilder
from .stdlib_names import unknown_name_help
from .terms import SchemaScope, describe, term_type
from .types import ERROR_TYPE, TypeTable


# as many as a group may have (types.py, docs/language.md): a group parameter over one whole group
# of the largest size is valid
MAX_GROUP_PARAM = 100_000


def _params(table: TypeTable, decl, sink: DiagnosticSink, index: IndexBuilder, owner: str, available=None):
    params: list[Param] = []
    decls: list[Decl] = []
    seen: dict[str, ast.Param] = {}
    bad_sizes: set[str] = set()
    for p in decl.params:
        name = p.name.name
        if name in seen:
            sink.error(codes.DUPLICATE_PARAMETER, f"parameter `{name}` is declared twice in `{owner}`", p.name.span,
                       "declared again here", secondary=[Label(seen[name].name.span, "first declared here")])
            continue
        seen[name] = p
        tname = p.type.name
        if tname == BOOL:
            sink.error(codes.BAD_PROPERTY_TYPE, "a parameter cannot be a `bool`", p.type.span, "parameters bind objects",
                       help="use a property for true/false state")
            tname = ERROR_TYPE
        elif tname != OBJECT and (tname not in table.types or table.types[tname].anonymous):
            sink.error(codes.UNKNOWN_TYPE, f"unknown type `{tname}`", p.type.span, "no type of this name",
                       help=unknown_name_help("type", tname, table.named_types() + [OBJECT]))
            tname = ERROR_TYPE
        else:
            index.ref(p.type.span, table.decls.get(tname))
        size = None
        if p.size is not None:
            size = p.size.value
            if size <= 0:
                sink.error(codes.ZERO_SIZE_GROUP, f"group parameter `{name}` has no members", p.size.span, "needs at least one",
                           help=f"write `{name}({p.type.name}) [1]` or more, or drop `[{size}]` for a single object")
                size = 1
                bad_sizes.add(name)
            elif size > MAX_GROUP_PARAM:
                sink.error(codes.SYNTAX_BAD_INTEGER, f"group parameter `{name}` is too large", p.size.span,
                           f"at most {MAX_GROUP_PARAM} members")
                size = 1
                bad_sizes.add(name)
            elif available is not None and tname != ERROR_TYPE and (available(tname) or size) < size:
                have = available(tname)
                sink.error(codes.GROUP_PARAM_TOO_BIG,
                           f"group parameter `{name}` needs {size} distinct objects of type `{tname}`, but the program has {have}",
                           p.size.span, f"{have} available", notes=[f"`{owner}` can never be applied" if isinstance(decl, ast.ActionDecl) else f"goal `{owner}` can never hold"],
                           help=f"declare more objects of type `{tname}`, or make the group parameter smaller")
                # keep the size: the conditions are still checked against it
        detail = f"{name}({p.type.name})" + (f" [{size}]" if size is not None else "") + f" — parameter of `{owner}`"
        params.append(Param(name, tname, size, p.span))
        decls.append(index.decl(Decl("param", name, p.name.span, p.span, detail, owner)))
    return params, decls, bad_sizes


def _check_comparison(table: TypeTable, cond: ast.Condition, left, right, sink: DiagnosticSink) -> bool:
    lk, lt = term_type(left)
    rk, rt = term_type(right)
    kinds = {lk, rk}
    if "bool" in kinds and kinds != {"bool"}:
        sink.error(codes.TYPE_MISMATCH, f"mismatched types: {describe(left)} compared with {describe(right)}", cover(cond.left.span, cond.right.span),
                   "a bool can only be compared with `True`, `False` or another bool",
                   secondary=[Label(cond.left.span, describe(left)), Label(cond.right.span, describe(right))])
        return False
    if kinds == {"object", "none"}:
        obj = cond.left if lk == "object" else cond.right
        sink.error(codes.COMPARE_INCOMPATIBLE, f"`{obj.text()}` is an object, never `None`", cover(cond.left.span, cond.right.span),
                   "this comparison never changes", help="compare a property with `None`, e.g. `robot.arm.holding == None`")
        return False
    if lt is not None and rt is not None and not table.related(lt, rt):
        sink.error(codes.COMPARE_INCOMPATIBLE, f"{describe(left)} can never equal {describe(right)}", cover(cond.left.span, cond.right.span),
                   f"`{lt}` and `{rt}` are unrelated types",
                   secondary=[Label(cond.left.span, describe(left)), Label(cond.right.span, describe(right))])
        return False
    return True


def _conditions(table: TypeTable, scope: SchemaScope, conds, sink: DiagnosticSink) -> list[Condition]:
    out: list[Condition] = []
    shown: dict[int, object] = {}  # id(IR condition) → span shown in diagnostics (without the `;`)
    for cond in conds:
        left = scope.value(cond.left)
        right = scope.value(cond.right)
        if left is None or right is None:
            continue
        if _check_comparison(table, cond, left, right, sink):
            out.append(Condition(left, cond.op, right, cond.span))
            shown[id(out[-1])] = cover(cond.left.span, cond.right.span)
    # `x == a; x == b;` with different constants can never hold
    fixed: dict[str, tuple] = {}
    for c in out:
        if c.op == "==" and isinstance(c.left, PropTerm) and isinstance(c.right, Const):
            key = c.left.text
            if key in fixed and fixed[key][0] != c.right.value:
                sink.error(codes.CONTRADICTORY_PRE, f"`{key}` is required to be both `{_const(fixed[key][0])}` and `{_const(c.right.value)}`",
                           shown[id(c)], "contradicts this", secondary=[Label(fixed[key][1], "first required here")],
                           help="the action can never be applied")
            else:
                fixed.setdefault(key, (c.right.value, shown[id(c)]))
    return out


def _effects(table: TypeTable, scope: SchemaScope, assigns, sink: DiagnosticSink, owner: str) -> list[Effect]:
    out: list[Effect] = []
    seen: dict[str, tuple[str, ast.Assign]] = {}
    for assign in assigns:
        target = scope.resolve(assign.target)
        value = scope.value(assign.value)
        if target is None or value is None:
            continue
        if isinstance(target, ObjTerm):
            if target.path or target.root.kind == "symbol" or (target.root.kind == "world"):
                sink.error(codes.ASSIGN_TO_FIXED, f"`{assign.target.text()}` is a fixed sub-object and cannot be assigned",
                           assign.target.span, "sub-objects never change",
                           help="only properties change; declare a `property(...)` in its type for a changing relation")
            else:
                sink.error(codes.ASSIGN_TO_PARAMETER, f"`{assign.target.text()}` is a parameter and cannot be assigned",
                           assign.target.span, "a parameter names an object", help="assign one of its properties instead")
            continue
        vk, vt = term_type(value)
        tt = target.type
        ok = True
        if tt.is_bool:
            if vk != "bool":
                sink.error(codes.TYPE_MISMATCH, f"mismatched types: `{target.text}` is a bool, but the value is {describe(value)}",
                           assign.value.span, "expected `True`, `False` or a bool property")
                ok = False
        else:
            if vk == "bool":
                sink.error(codes.TYPE_MISMATCH, f"mismatched types: `{target.text}` holds `{tt.ref}`, but the value is a bool",
                           assign.value.span, f"expected `None` or an object of type `{tt.ref}`")
                ok = False
            elif vt is not None and not table.is_subtype(vt, tt.ref) and not (vk == "ref" and table.related(vt, tt.ref)):
                sink.error(codes.REF_TYPE_MISMATCH, f"`{target.text}` holds `{tt.ref}`, but the value is {describe(value)}",
                           assign.value.span, f"expected an object of type `{tt.ref}`")
                ok = False
        if not ok:
            continue
        key = target.text
        vtext = value.text if not isinstance(value, Const) else repr(value.value)
        if key in seen:
            if seen[key][0] != vtext:
                sink.error(codes.CONFLICTING_ASSIGNMENT, f"`{key}` is assigned two different values in one `post`",
                           cover(assign.target.span, assign.value.span), "second assignment",
                           secondary=[Label(cover(seen[key][1].target.span, seen[key][1].value.span), "first assignment")],
                           notes=["all assignments of a `post` happen at once, against the state before the action"])
            continue
        seen[key] = (vtext, assign)
        out.append(Effect(target, value, assign.span))
    return out


def _const(value) -> str:
    return "None" if value is None else str(value)


def check_action(table: TypeTable, module: ast.Module, decl: ast.ActionDecl, sink: DiagnosticSink, index: IndexBuilder,
                 available=None) -> Action:
    """`available(type)`: how many objects of that type (or a subtype) the program has."""
    name = decl.name.name
    params, pdecls, bad_sizes = _params(table, decl, sink, index, name, available)
    scope = SchemaScope(table, params, pdecls, sink, index, name)
    scope.bad_sizes = bad_sizes
    for kind in (ast.PreBlock, ast.PostBlock):
        blocks = [p for p in decl.parts if isinstance(p, kind)]
        for extra in blocks[1:]:
            word = "pre" if kind is ast.PreBlock else "post"
            sink.error(codes.DUPLICATE_BLOCK, f"`{word}` is given twice in action `{name}`", extra.keyword,
                       "second block", secondary=[Label(blocks[0].keyword, "first block")],
                       help=f"merge the two `{word}` blocks into one")
    pre = _conditions(table, scope, decl.pre, sink)
    post = _effects(table, scope, decl.post, sink, name)
    return Action(name, tuple(params), tuple(scope.symbols), scope.distinct_pairs(), tuple(pre), decl.span,
                  ast.doc_comment(module, decl), tuple(post))


def check_goal(table: TypeTable, module: ast.Module, decl: ast.GoalDecl, sink: DiagnosticSink, index: IndexBuilder,
               available=None) -> Goal:
    name = decl.name.name
    params, pdecls, bad_sizes = _params(table, decl, sink, index, name, available)
    scope = SchemaScope(table, params, pdecls, sink, index, name)
    scope.bad_sizes = bad_sizes
    pre = _conditions(table, scope, decl.conditions, sink)
    return Goal(name, tuple(params), tuple(scope.symbols), scope.distinct_pairs(), tuple(pre), decl.span,
                ast.doc_comment(module, decl))


def schema_detail(decl) -> str:
    params = ", ".join(
        f"{p.name.name}({p.type.name})" + (f" [{p.size.value}]" if p.size is not None else "") for p in decl.params
    )
    kind = "action" if isinstance(decl, ast.ActionDecl) else "goal"
    return f"{kind} {decl.name.name}({params})"
