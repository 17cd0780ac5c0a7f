"""Checking recipe steps against the program's actions and objects."""

from __future__ import annotations

from ..diagnostics import codes
from ..diagnostics.diagnostic import DiagnosticSink, Label
from ..diagnostics.span import cover
from ..diagnostics.suggest import did_you_mean
from ..ir.evaluate import eval_obj
from ..ir.model import Action, ObjectInfo, Param, Program, Root, Step
from ..syntax import ast
from .index import Decl, IndexBuilder
from .stdlib_names import unknown_name_help
from .terms import SchemaScope
from .types import TypeTable


class _Objects:
    """Concrete object paths at the top level (literal indices)."""

    def __init__(self, objects: tuple[ObjectInfo, ...], table: TypeTable, sink: DiagnosticSink, index: IndexBuilder) -> None:
        self.objects = objects
        self.table = table
        self.sink = sink
        self.index = index
        self._by_name: dict[int, dict] = {}

    def _member(self, obj: int, name: str):
        table = self._by_name.get(obj)
        if table is None:
            table = self._by_name[obj] = {}
            for m in self.objects[obj].members:
                table.setdefault(m.name, m)
        return table.get(name)

    def _decl(self, type_name: str, member: str):
        info = self.table.types.get(type_name)
        for tname in info.ancestors[:-1] if info else ():
            d = self.table.member_decls.get((tname, member))
            if d is not None:
                return d
        return None

    def resolve(self, path: ast.Path, allow_group: bool):
        """→ ("object", id) or ("group", ids, name) or None."""
        obj = 0
        segs = path.segments
        for i, seg in enumerate(segs):
            o = self.objects[obj]
            name = seg.name.name
            member = self._member(obj, name)
            self.index.ref(seg.name.span, self._decl(o.type, name))
            last = i == len(segs) - 1
            if member is None:
                if self.table.is_poisoned(o.type) and obj != 0:
                    return None  # its type is unknown: already reported
                info = self.table.types[o.type]
                if info.property(name):
                    self.sink.error(codes.NOT_AN_OBJECT, f"`{path.text()}` is a property; a step argument must be an object",
                                    seg.span, "a property, not an object")
                else:
                    where = f"`{o.path}`" if o.path else "the top level"
                    self.sink.error(codes.UNKNOWN_NAME if obj == 0 else codes.UNKNOWN_MEMBER,
                                    f"unknown name `{name}`" if obj == 0 else f"no member `{name}` in {where}",
                                    seg.name.span, "no object of this name" if obj == 0 else "not found",
                                    help=did_you_mean(name, [m.name for m in o.members]))
                return None
            if member.is_group:
                if seg.index is None:
                    if last and allow_group:
                        return ("group", member.objects, path.text())
                    self.sink.error(codes.GROUP_NEEDS_INDEX, f"`{name}` is a group of {len(member.objects)}; say which member",
                                    seg.span, "group used without an index",
                                    help=f"write `{name}[0]` … `{name}[{len(member.objects) - 1}]`")
                    return None
                if seg.index.value >= len(member.objects):
                    if self.table.size_invalid(o.type, name):
                        return None
                    self.sink.error(codes.INDEX_OUT_OF_BOUNDS,
                                    f"index {seg.index.value} is out of bounds for group `{name}` of size {len(member.objects)}",
                                    seg.index.span, f"valid indices are 0 to {len(member.objects) - 1}")
                    return None
                obj = member.objects[seg.index.value]
            else:
                if seg.index is not None:
                    self.sink.error(codes.INDEX_NOT_GROUP, f"`{name}` is a single object, not a group", seg.index.span,
                                    "cannot be indexed")
                    return None
                obj = member.objects[0]
        return ("object", obj)


def check_steps(program: Program, table: TypeTable, steps: list[tuple[ast.Module, ast.StepDecl]],
                action_decls: dict[str, Decl], sink: DiagnosticSink, index: IndexBuilder) -> tuple[Step, ...]:
    """Steps of the recipe, checked against a program that has everything but its steps."""
    objects, is_subtype = program.objects, table.is_subtype
    actions = {a.name: a for a in program.actions}
    resolver = _Objects(objects, table, sink, index)
    labels: dict[str, tuple[int, ast.Ident, Decl]] = {}
    out: list[Step] = []
    hinted_blueprint = False  # the hint to name the blueprint too is given once
    for number, (module, step) in enumerate(steps):
        label = step.label.name if step.label else None
        label_decl = None
        if step.label is not None:
            if label in labels:
                sink.error(codes.DUPLICATE_STEP_LABEL, f"step label `{label}` is used twice", step.label.span, "used again here",
                           secondary=[Label(labels[label][1].span, "first used here")])
            else:
                label_decl = index.decl(Decl("step", label, step.label.span, step.span, f"step {label}: {step.action.name}(…)", None))
                labels[label] = (number, step.label, label_decl)
        after: list[int] = []
        for dep in step.after:
            if dep.name in labels and labels[dep.name][0] < number:
                after.append(labels[dep.name][0])
                index.ref(dep.span, labels[dep.name][2])
            else:
                earlier = [l for l, (n, _, _) in labels.items() if n < number]
                sink.error(codes.UNKNOWN_STEP_LABEL, f"no earlier step is labelled `{dep.name}`", dep.span, "unknown label",
                           help=did_you_mean(dep.name, earlier) or "label a step with `step NAME: action(…);` and refer to it after that step")
        action = actions.get(step.action.name)
        if action is None:
            hint = unknown_name_help("action", step.action.name, actions)
            if hint is None and not actions and not hinted_blueprint:
                hint = ("this program declares no actions: a recipe is checked together with its blueprint, "
                        "so name both files, e.g. `abplc check blueprint.abpl recipe.abpl`")
                hinted_blueprint = True
            sink.error(codes.UNKNOWN_ACTION, f"unknown action `{step.action.name}`", step.action.span, "no action of this name",
                       help=hint)
            continue
        index.ref(step.action.span, action_decls.get(action.name))
        if len(step.args) != len(action.params):
            expected = ", ".join(f"{p.name}({p.type})" + (f" [{p.size}]" if p.size else "") for p in action.params)
            sink.error(codes.STEP_ARITY,
                       f"action `{action.name}` takes {len(action.params)} argument{'s' if len(action.params) != 1 else ''}, but {len(step.args)} {'were' if len(step.args) != 1 else 'was'} given",
                       cover(step.action.span, step.span), f"expected `{action.name}({expected})`",
                       secondary=[Label(action_decls[action.name].span, "action declared here")] if action.name in action_decls else [])
            continue
        binding: dict[Root, int] = {}
        choices: list[tuple[int, tuple[int, ...]]] = []
        ok = True
        for i, (param, arg) in enumerate(zip(action.params, step.args)):
            ok &= _arg(resolver, objects, is_subtype, action, i, param, arg, binding, choices, sink)
        if ok:
            ok &= _bindings(table, resolver, program, action, step, binding, sink, index, action_decls)
        text = _step_text(step)
        out.append(Step(len(out), label, action.name, tuple(sorted(binding.items())), tuple(choices), tuple(after), text, step.span))
    return tuple(out)


def _arg(resolver, objects, is_subtype, action: Action, i: int, param: Param, arg, binding, choices, sink) -> bool:
    def type_ok(obj: int, node) -> bool:
        otype = objects[obj].type
        if not is_subtype(otype, param.type):
            sink.error(codes.STEP_ARG_TYPE, f"`{node.text()}` is a `{otype}`, but parameter `{param.name}` of `{action.name}` takes `{param.type}`",
                       node.span, f"expected an object of type `{param.type}`")
            return False
        return True

    if param.size is None:
        if isinstance(arg, ast.ListArg):
            sink.error(codes.STEP_ARG_GROUP, f"parameter `{param.name}` of `{action.name}` takes one object, not a list", arg.span,
                       "a single object is expected here")
            return False
        found = resolver.resolve(arg, allow_group=True)
        if found is None:
            return False
        if found[0] == "group":
            sink.error(codes.STEP_ARG_GROUP, f"`{found[2]}` is a group, but parameter `{param.name}` of `{action.name}` takes one object",
                       arg.span, "a group", help=f"pick a member, e.g. `{found[2]}[0]`")
            return False
        if not type_ok(found[1], arg):
            return False
        binding[Root.param(i)] = found[1]
        return True
    # a group parameter
    if isinstance(arg, ast.ListArg):
        if len(arg.items) != param.size:
            sink.error(codes.STEP_ARG_GROUP, f"group parameter `{param.name}` of `{action.name}` takes {param.size} objects, but the list has {len(arg.items)}",
                       arg.span, f"expected {param.size} objects")
            return False
        ids = []
        for item in arg.items:
            found = resolver.resolve(item, allow_group=False)
            if found is None or not type_ok(found[1], item):
                return False
            if found[1] in ids:
                first = arg.items[ids.index(found[1])]
                sink.error(codes.STEP_DISTINCT, f"`{item.text()}` is given twice to group parameter `{param.name}`", item.span,
                           "given again here", secondary=[Label(first.span, "first given here")],
                           notes=["the members of a group parameter are distinct objects"])
                return False
            ids.append(found[1])
        for k, obj in enumerate(ids):
            binding[Root.param(i, k)] = obj
        return True
    found = resolver.resolve(arg, allow_group=True)
    if found is None:
        return False
    if found[0] == "object":
        sink.error(codes.STEP_ARG_GROUP, f"group parameter `{param.name}` of `{action.name}` takes {param.size} objects, but `{arg.text()}` is one object",
                   arg.span, "one object", help=f"pass a whole group or a list `[a, b, …]` of {param.size}")
        return False
    members = found[1]
    if len(members) < param.size:
        sink.error(codes.STEP_ARG_GROUP, f"group parameter `{param.name}` of `{action.name}` takes {param.size} objects, but group `{found[2]}` has {len(members)}",
                   arg.span, f"only {len(members)} members")
        return False
    for obj in members:
        if not type_ok(obj, arg):
            return False
    choices.append((i, tuple(members)))
    return True


def _bindings(table, resolver, program: Program, action: Action, step: ast.StepDecl, binding, sink, index, action_decls) -> bool:
    objects, is_subtype = program.objects, table.is_subtype
    if not step.bindings:
        return True
    params = list(action.params)
    pdecls = [Decl("param", p.name, p.span, p.span, p.name, action.name) for p in params]
    scope = SchemaScope(table, params, pdecls, sink, index, action.name)
    # reuse the action's own symbols: resolve each binding target against them
    keys = {(s.owner.root, s.owner.path, s.group, s.index): s for s in action.symbols}
    ok = True
    for b in step.bindings:
        term = scope.resolve(b.target)
        if term is None:
            ok = False
            continue
        root = None
        if getattr(term, "path", None) == () and term.root.kind == "param" and term.root.element is not None:
            root = term.root
        elif getattr(term, "path", None) == () and term.root.kind == "symbol":
            sym = scope.symbols[term.root.index]
            own = keys.get((sym.owner.root, sym.owner.path, sym.group, sym.index))
            if own is None:
                sink.error(codes.STEP_BAD_BINDING, f"`{b.target.text()}` is not used by action `{action.name}`", b.target.span,
                           "binding has no effect", help="bind only the symbolic indices the action mentions")
                ok = False
                continue
            root = Root.symbol(own.id)
        if root is None:
            sink.error(codes.STEP_BAD_BINDING, f"`{b.target.text()}` is not a symbolic index or a member of a group parameter",
                       b.target.span, "cannot be bound",
                       help="the left side of a `with` binding names a symbolic member, e.g. `table_top.hole[0]` or `leg[2]`")
            ok = False
            continue
        found = resolver.resolve(b.value, allow_group=False)
        if found is None:
            ok = False
            continue
        obj = found[1]
        if root in binding and binding[root] != obj:
            sink.error(codes.STEP_BAD_BINDING, f"`{b.target.text()}` is bound twice", b.span, "second binding")
            ok = False
            continue
        if root.kind == "symbol":
            sym = action.symbols[root.index]
            owner = eval_obj(program, sym.owner, binding) if sym.owner.root.kind != "symbol" or sym.owner.root in binding else None
            if owner is not None:
                member = objects[owner].member(sym.group)
                if member is not None and obj not in member.objects:
                    sink.error(codes.STEP_BAD_BINDING, f"`{b.value.text()}` is not a member of `{objects[owner].path}.{sym.group}`",
                               b.value.span, f"expected one of `{objects[owner].path}.{sym.group}[…]`")
                    ok = False
                    continue
            elif not is_subtype(objects[obj].type, sym.type):
                sink.error(codes.STEP_BAD_BINDING, f"`{b.value.text()}` is not a `{sym.type}`", b.value.span, "wrong type")
                ok = False
                continue
        binding[root] = obj
    return ok


def _step_text(step: ast.StepDecl) -> str:
    def arg_text(a):
        if isinstance(a, ast.ListArg):
            return "[" + ", ".join(p.text() for p in a.items) + "]"
        return a.text()

    return f"{step.action.name}(" + ", ".join(arg_text(a) for a in step.args) + ")"
