"""Objects and the initial state: instantiate every object, then set every property.

Order of initial values, innermost first, each overriding the one before:
the property's default; assignments in the object's type body (bases first);
assignments in the body of the declaration that made the object (for a group,
applied to every member); then the same for each enclosing object, up to the
top level. Two assignments in one body that give one property different values
are an error.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..diagnostics import codes
from ..diagnostics.diagnostic import DiagnosticSink, Label
from ..diagnostics.span import Span, cover
from ..diagnostics.suggest import did_you_mean
from ..ir.model import Member, ObjectInfo, StateVar
from ..syntax import ast
from .index import IndexBuilder
from .types import ERROR_TYPE, WORLD_TYPE, TypeTable, literal_hint


@dataclass
class _Obj:
    id: int
    path: str
    type: str
    parent: int | None
    slot: tuple[int, str] | None  # (parent, slot name) that declared it
    group: tuple[int, str, int] | None
    depth: int
    members: list[Member]
    by_name: dict[str, Member]


@dataclass(frozen=True)
class World:
    objects: tuple[ObjectInfo, ...]
    variables: tuple[StateVar, ...]


MAX_OBJECTS = 1_000_000


def _replacements(table: TypeTable, sink: DiagnosticSink) -> set[tuple[str, str]]:
    """Sub-objects that cannot be instantiated, reported here and made single objects
    of the error type: those whose type contains itself, and the largest top-level
    ones while the program would have more than MAX_OBJECTS objects."""
    out: set[tuple[str, str]] = set()
    counts: dict[str, int] = {}
    active: list[str] = []

    def count(type_name: str) -> int:
        if type_name in counts:
            return counts[type_name]
        active.append(type_name)
        total = 1
        for sub in table.types[type_name].subobjects:
            if sub.type in active:
                chain = " contains ".join(f"`{t}`" for t in active[active.index(sub.type):] + [sub.type])
                if (sub.declared_in, sub.name) not in out:
                    sink.error(codes.TYPE_CONTAINS_ITSELF, f"type `{sub.type}` contains itself", sub.span or table.types[type_name].span,
                               f"`{sub.name}` is of type `{sub.type}`", notes=[f"{chain}: its objects would never end"],
                               help="a sub-object is part of its owner; to refer to another object, use `property(Type) name = None;`")
                out.add((sub.declared_in, sub.name))
                continue
            if (sub.declared_in, sub.name) in out:
                continue
            total = min(total + (sub.size or 1) * count(sub.type), 10 * MAX_OBJECTS)
        active.pop()
        counts[type_name] = total
        return total

    world = table.types[WORLD_TYPE]
    sizes = {s.name: (s.size or 1) * count(s.type) for s in world.subobjects if (s.declared_in, s.name) not in out}
    total = 1 + sum(sizes.values())
    while total > MAX_OBJECTS and sizes:
        name = max(sizes, key=lambda n: (sizes[n], n))
        sub = world.subobject(name)
        sink.error(codes.PROGRAM_TOO_LARGE, f"`{name}` would make {sizes[name]} objects", sub.span or table.types[WORLD_TYPE].span,
                   "declared here", notes=[f"a program may have at most {MAX_OBJECTS} objects, sub-objects included"],
                   help="make the groups smaller: planning on this many objects is out of reach anyway")
        out.add((sub.declared_in, name))
        total -= sizes.pop(name)
    return out


def instantiate(table: TypeTable, sink: DiagnosticSink, index: IndexBuilder) -> World:
    objs: list[_Obj] = []
    replaced = _replacements(table, sink)

    def make(type_name: str, path: str, parent: int | None, slot, group, depth: int) -> int:
        oid = len(objs)
        obj = _Obj(oid, path, type_name, parent, slot, group, depth, [], {})
        objs.append(obj)
        info = table.types[type_name]
        for sub in info.subobjects:
            sub_path = f"{path}.{sub.name}" if path else sub.name
            if (sub.declared_in, sub.name) in replaced:
                child = make(ERROR_TYPE, sub_path, oid, (oid, sub.name), None, depth + 1)
                obj.members.append(Member(sub.name, (child,), sub.size is not None))
                obj.by_name.setdefault(sub.name, obj.members[-1])
            elif sub.size is None:
                child = make(sub.type, sub_path, oid, (oid, sub.name), None, depth + 1)
                obj.members.append(Member(sub.name, (child,), False))
                obj.by_name.setdefault(sub.name, obj.members[-1])
            else:
                ids = tuple(
                    make(sub.type, f"{sub_path}[{i}]", oid, (oid, sub.name), (oid, sub.name, i), depth + 1)
                    for i in range(sub.size)
                )
                obj.members.append(Member(sub.name, ids, True))
                obj.by_name.setdefault(sub.name, obj.members[-1])
        return oid

    make(WORLD_TYPE, "", None, None, None, 0)
    resolver = _Resolver(table, objs, sink, index)

    # variables with defaults
    values: dict[tuple[int, str], object] = {}
    spans: dict[tuple[int, str], Span] = {}
    for obj in objs:
        for prop in table.types[obj.type].properties:
            default = prop.default
            if isinstance(default, str):
                default = resolver.default_object(obj.id, prop)
            values[(obj.id, prop.name)] = default

    # assignments, innermost first
    for obj in sorted(objs, key=lambda o: -o.depth):
        info = table.types[obj.type]
        for tname in reversed(info.ancestors[:-1]):
            resolver.apply(table.assignments.get(tname, ()), obj.id, values, spans)
        if obj.slot is not None:
            parent_type = objs[obj.slot[0]].type
            for tname in reversed(table.types[parent_type].ancestors[:-1]):
                body = table.slot_assignments.get((tname, obj.slot[1]))
                if body:
                    resolver.apply(body, obj.id, values, spans)

    objects = tuple(
        ObjectInfo(
            o.id,
            o.path,
            o.type,
            o.parent,
            tuple(o.members),
            tuple(p.name for p in table.types[o.type].properties),
            o.group,
        )
        for o in objs
    )
    variables = []
    for o in objs:
        for prop in table.types[o.type].properties:
            key = (o.id, prop.name)
            name = f"{o.path}.{prop.name}" if o.path else prop.name
            variables.append(StateVar(len(variables), o.id, prop.name, prop.type, values[key], name, spans.get(key)))
    return World(objects, tuple(variables))


class _Resolver:
    """Resolves the paths of initial-state assignments (literal indices)."""

    def __init__(self, table: TypeTable, objs: list[_Obj], sink: DiagnosticSink, index: IndexBuilder) -> None:
        self.table = table
        self.objs = objs
        self.sink = sink
        self.index = index
        self.reported: set[tuple] = set()
        self.silent = False
        self.failed_defaults: set[tuple[str, str]] = set()

    def error(self, code, message: str, span: Span, label: str, **kw) -> None:
        if self.silent:
            return
        key = (code.code, span.file, span.start, message)
        if key not in self.reported:  # an assignment in a group body is checked once per member
            self.reported.add(key)
            self.sink.error(code, message, span, label, **kw)

    def member_decl(self, type_name: str, member: str):
        info = self.table.types[type_name]
        for tname in info.ancestors[:-1]:
            d = self.table.member_decls.get((tname, member))
            if d is not None:
                return d
        return None

    def walk(self, start: int, path: ast.Path, want_property: bool):
        """Follow `path` from object `start`. Returns (object, property name or None) or None."""
        obj = start
        segs = path.segments
        for i, seg in enumerate(segs):
            o = self.objs[obj]
            info = self.table.types[o.type]
            name = seg.name.name
            last = i == len(segs) - 1
            member = o.by_name.get(name)
            self.index.ref(seg.name.span, self.member_decl(o.type, name))
            if member is not None:
                if member.is_group:
                    if seg.index is None and last and want_property:
                        # an assignment to the group itself: its members are objects, which are fixed,
                        # so an index would only lead to E0205; what can be assigned is their properties
                        props = [p.name for p in self.table.types[self.objs[member.objects[0]].type].properties]
                        example = (f"`{name}[0].{props[0]} = …;` for one member, or `{props[0]} = …;` in the group's "
                                   "body for every member") if props else "a property of its members"
                        self.error(codes.GROUP_NEEDS_INDEX, f"`{name}` is a group of {len(member.objects)} sub-objects, "
                                   "which cannot be assigned", seg.span, "a group of fixed sub-objects",
                                   help=f"assign {example}" if props else
                                   f"sub-objects are fixed; declare a `property(...)` in their type to assign")
                        return None
                    if seg.index is None:
                        self.error(codes.GROUP_NEEDS_INDEX, f"`{name}` is a group of {len(member.objects)}; say which member",
                                   seg.span, "group used without an index",
                                   help=f"write `{name}[0]` … `{name}[{len(member.objects) - 1}]`, or assign in the group's body to set every member")
                        return None
                    if seg.index.value >= len(member.objects):
                        if self.table.size_invalid(o.type, name) or self.objs[member.objects[0]].type == ERROR_TYPE:
                            return None
                        self.error(codes.INDEX_OUT_OF_BOUNDS, f"index {seg.index.value} is out of bounds for group `{name}` of size {len(member.objects)}",
                                   seg.index.span, f"valid indices are 0 to {len(member.objects) - 1}")
                        return None
                    obj = member.objects[seg.index.value]
                else:
                    if seg.index is not None:
                        self.error(codes.INDEX_NOT_GROUP, f"`{name}` is a single object, not a group", seg.index.span,
                                   "cannot be indexed")
                        return None
                    obj = member.objects[0]
                continue
            prop = self.table.prop(o.type, name)
            if prop is not None:
                if seg.index is not None:
                    self.error(codes.INDEX_NOT_GROUP, f"`{name}` is a property, not a group", seg.index.span, "cannot be indexed")
                    return None
                if not last:
                    self.error(codes.TRAVERSE_PROPERTY, f"`{name}` is a property; a path cannot go through it",
                               segs[i + 1].span, "a property's value cannot be followed",
                               help="paths go through fixed sub-objects and groups only")
                    return None
                return obj, name
            if self.table.is_poisoned(o.type):
                return None  # its type is unknown: already reported
            where = "the top level" if o.type == WORLD_TYPE else f"`{_tname(o.type)}`"
            self.error(codes.UNKNOWN_MEMBER if o.type != WORLD_TYPE else codes.UNKNOWN_NAME,
                       f"no member `{name}` in {where}" if o.type != WORLD_TYPE else f"unknown name `{name}`",
                       seg.name.span, "not found",
                       help=did_you_mean(name, [m.name for m in o.members] + [p.name for p in info.properties]))
            return None
        return obj, None

    def resolve_value_object(self, scope: int, path: ast.Path):
        """An object named in a value: looked up in the object, then each enclosing one, then the top level."""
        first = path.segments[0].name.name
        current: int | None = scope
        while current is not None:
            o = self.objs[current]
            if first in o.by_name or self.table.prop(o.type, first):
                break
            current = o.parent
        if current is None:
            current = 0
        found = self.walk(current, path, want_property=False)
        if found is None:
            return None, False
        obj, prop = found
        if prop is not None:
            self.error(codes.NOT_AN_OBJECT, f"`{path.text()}` is a property; an initial value must be an object, `True`, `False` or `None`",
                       path.span, "a property, not an object")
            return None, False
        return obj, True

    def _names(self, scope: int, name: str) -> bool:
        current: int | None = scope
        while current is not None:
            if name in self.objs[current].by_name or self.table.prop(self.objs[current].type, name):
                return True
            current = self.objs[current].parent
        return False

    def default_object(self, obj: int, prop):
        """The object an object-valued default names for object `obj` (None if it names none).

        The default's path is resolved for every object that has the property, with
        the scoping of initial values; a default that is wrong is reported once, for
        the first object, and is None for the others."""
        key = (prop.declared_in, prop.name)
        node = self.table.object_defaults.get(key)
        if node is None:
            return None
        self.silent = key in self.failed_defaults
        before = len(self.reported)
        try:
            value = self.value(obj, node, prop)
        finally:
            self.silent = False
        if len(self.reported) != before:
            self.failed_defaults.add(key)
        return None if value is _BAD else value

    def apply(self, assigns, obj: int, values: dict, spans: dict) -> None:
        seen: dict[tuple[int, str], tuple[object, ast.Assign]] = {}
        for assign in assigns:
            found = self.walk(obj, assign.target, want_property=True)
            if found is None:
                continue
            target, prop_name = found
            if prop_name is None:
                self.error(codes.ASSIGN_TO_FIXED, f"`{assign.target.text()}` is a fixed sub-object and cannot be assigned",
                           assign.target.span, "sub-objects are fixed",
                           help="only properties can be assigned; declare a `property(...)` for a changing relation")
                continue
            prop = self.table.prop(self.objs[target].type, prop_name)
            value = self.value(obj, assign.value, prop)
            if value is _BAD:
                continue
            key = (target, prop_name)
            if key in seen and seen[key][0] != value:
                first = seen[key][1]
                self.error(codes.CONFLICTING_INITIAL, f"`{assign.target.text()}` is given two different initial values",
                           cover(assign.target.span, assign.value.span), "second value here",
                           secondary=[Label(cover(first.target.span, first.value.span), "first value here")],
                           help="one body may set a property once; an inner body overrides an outer one")
                continue
            seen[key] = (value, assign)
            values[key] = value
            spans[key] = assign.span

    def value(self, scope: int, node, prop):
        if isinstance(node, ast.Literal):
            if prop.type.is_bool and node.is_bool:
                return node.value == "True"
            if not prop.type.is_bool and node.value == "None":
                return None
            expected = "`True` or `False`" if prop.type.is_bool else f"`None` or an object of type `{prop.type.ref}`"
            self.error(codes.TYPE_MISMATCH, f"mismatched types: `{prop.name}` is {_describe(prop.type)}, not `{node.value}`",
                       node.span, f"expected {expected}")
            return _BAD
        if prop.type.is_bool:
            self.error(codes.TYPE_MISMATCH, f"mismatched types: `{prop.name}` is a bool, not an object", node.span,
                       "expected `True` or `False`", help=literal_hint(node))
            return _BAD
        if literal_hint(node) and not self._names(scope, node.segments[0].name.name):
            self.error(codes.UNKNOWN_NAME, f"unknown name `{node.text()}`", node.span, "not an object",
                       help=literal_hint(node))
            return _BAD
        obj, ok = self.resolve_value_object(scope, node)
        if not ok:
            return _BAD
        otype = self.objs[obj].type
        if not self.table.is_subtype(otype, prop.type.ref):
            self.error(codes.REF_TYPE_MISMATCH, f"`{node.text()}` is a `{_tname(otype)}`, but `{prop.name}` holds `{prop.type.ref}`",
                       node.span, f"expected an object of type `{prop.type.ref}`")
            return _BAD
        return obj


_BAD = object()


def _tname(name: str) -> str:
    return name


def _describe(vtype) -> str:
    return "a bool" if vtype.is_bool else f"a reference to `{vtype.ref}`"
