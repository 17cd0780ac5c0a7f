"""The typed IR of an ABPL program: what every backend, the planner and the analyses consume.

Everything here is immutable and deterministic: objects are numbered in
declaration order (depth first), state variables by object then property, and
`to_json` dumps with sorted keys, so the same program gives byte-identical dumps.

Values in a state: a bool variable holds `True`/`False`; a reference variable
holds an object id (`int`) or `None`.

Terms inside actions and goals (ABPL.md, "Group semantics"):
- a *root* is a parameter (`Root.param(i)`, or `Root.param(i, k)` for element k
  of a group parameter), a *symbol* (`Root.symbol(j)`: a symbolic group index
  such as `table_top.hole[0]`, "some member of that group"), or the world (the
  top-level scope, for references to top-level objects);
- an `ObjTerm` walks fixed single sub-objects from a root (`leg.hole`);
- a `PropTerm` reads a mutable property of an `ObjTerm`;
- a `Const` is `True`, `False` or `None`.
Symbols are listed so that a symbol's owner only mentions earlier symbols.
An action or goal never names a particular group member: an index into a group
always makes a symbol, world-rooted terms walk only fixed single sub-objects,
and constants are only `True`, `False` or `None`. (The symmetry analysis relies
on this: only initial-state assignments can single out a member.)
Two symbols of the same group (same owner term and group name) with different
indices denote distinct members, as do the elements of a group parameter: these
pairs are listed in `distinct`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Union

from ..diagnostics.span import Span

BOOL = "bool"
OBJECT = "Object"  # the type every object has


# ----------------------------------------------------------------------- types
@dataclass(frozen=True)
class ValueType:
    """`bool`, or a reference to objects of `ref` (a type name; `Object` for any)."""

    kind: str  # "bool" | "ref"
    ref: str | None = None

    @staticmethod
    def boolean() -> "ValueType":
        return ValueType("bool")

    @staticmethod
    def reference(type_name: str) -> "ValueType":
        return ValueType("ref", type_name)

    @property
    def is_bool(self) -> bool:
        return self.kind == "bool"

    def text(self) -> str:
        return "bool" if self.is_bool else str(self.ref)


@dataclass(frozen=True)
class PropertyInfo:
    name: str
    type: ValueType
    default: Union[bool, None, str]  # bool, None, or the path of a default object (resolved per object)
    declared_in: str
    span: Span | None = None
    doc: str | None = None


@dataclass(frozen=True)
class SubObjectInfo:
    name: str
    type: str
    size: int | None  # None: a single fixed sub-object; N: a group of N
    declared_in: str
    span: Span | None = None
    doc: str | None = None


@dataclass(frozen=True)
class TypeInfo:
    name: str  # anonymous inline types are named after where they appear: "Robot.arm"
    base: str | None
    anonymous: bool
    properties: tuple[PropertyInfo, ...]  # inherited first, in declaration order
    subobjects: tuple[SubObjectInfo, ...]
    ancestors: tuple[str, ...]  # itself, its base, …, ending with "Object"
    span: Span | None = None
    doc: str | None = None

    def property(self, name: str) -> PropertyInfo | None:
        return next((p for p in self.properties if p.name == name), None)

    def subobject(self, name: str) -> SubObjectInfo | None:
        return next((s for s in self.subobjects if s.name == name), None)

    def member_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.subobjects) + tuple(p.name for p in self.properties)


# --------------------------------------------------------------------- objects
@dataclass(frozen=True)
class Member:
    """A named fixed sub-object slot of a concrete object: one object, or a group."""

    name: str
    objects: tuple[int, ...]
    is_group: bool


@dataclass(frozen=True)
class ObjectInfo:
    id: int
    path: str  # "table_top.hole[2]"; the world is ""
    type: str
    parent: int | None
    members: tuple[Member, ...]
    properties: tuple[str, ...]  # names of its mutable properties (their variables: Program.var_of)
    group: tuple[int, str, int] | None = None  # (owner id, group name, index) for group members
    span: Span | None = None

    def member(self, name: str) -> Member | None:
        return next((m for m in self.members if m.name == name), None)


@dataclass(frozen=True)
class StateVar:
    id: int
    object: int
    prop: str
    type: ValueType
    initial: Union[bool, int, None]
    name: str  # "table_top.hole[2].attached_to"
    initial_span: Span | None = None  # the assignment that set the initial value, if not the default


# ----------------------------------------------------------------------- terms
@dataclass(frozen=True, order=True)
class Root:
    kind: str  # "param" | "symbol" | "world"
    index: int = 0  # parameter or symbol number
    element: int | None = None  # element of a group parameter

    @staticmethod
    def param(i: int, element: int | None = None) -> "Root":
        return Root("param", i, element)

    @staticmethod
    def symbol(j: int) -> "Root":
        return Root("symbol", j)

    @staticmethod
    def world() -> "Root":
        return Root("world")


@dataclass(frozen=True)
class ObjTerm:
    root: Root
    path: tuple[str, ...]  # fixed single sub-objects walked from the root
    type: str  # the static type of the object denoted
    text: str  # as written, for messages


@dataclass(frozen=True)
class PropTerm:
    obj: ObjTerm
    prop: str
    type: ValueType
    text: str


@dataclass(frozen=True)
class Const:
    value: Union[bool, None]

    @property
    def text(self) -> str:
        return repr(self.value)


Term = Union[ObjTerm, PropTerm, Const]


@dataclass(frozen=True)
class Symbol:
    """A symbolic index: `owner.group[index]` means some member of that group."""

    id: int
    owner: ObjTerm  # the object whose group this is (the world for top-level groups)
    group: str
    index: int
    type: str
    text: str
    span: Span | None = None


@dataclass(frozen=True)
class Param:
    name: str
    type: str
    size: int | None  # a group parameter `p(T) [N]` binds N distinct objects
    span: Span | None = None


@dataclass(frozen=True)
class Condition:
    left: Term
    op: str  # "==" | "!="
    right: Term
    span: Span | None = None


@dataclass(frozen=True)
class Effect:
    target: PropTerm
    value: Term  # Const or ObjTerm (a PropTerm value is copied from the old state)
    span: Span | None = None


@dataclass(frozen=True)
class Schema:
    """What actions and goals share: parameters, symbols and conditions."""

    name: str
    params: tuple[Param, ...]
    symbols: tuple[Symbol, ...]
    distinct: tuple[tuple[Root, Root], ...]
    pre: tuple[Condition, ...]
    span: Span | None = None
    doc: str | None = None

    def roots(self) -> tuple[Root, ...]:
        """Every root that a binding must give an object to, parameters first."""
        out = []
        for i, p in enumerate(self.params):
            if p.size is None:
                out.append(Root.param(i))
            else:
                out.extend(Root.param(i, k) for k in range(p.size))
        out.extend(Root.symbol(s.id) for s in self.symbols)
        return tuple(out)


@dataclass(frozen=True)
class Action(Schema):
    post: tuple[Effect, ...] = ()


@dataclass(frozen=True)
class Goal(Schema):
    pass


# --------------------------------------------------------------------- recipes
@dataclass(frozen=True)
class Step:
    """One recipe line: an action and the objects given to its roots.

    `binding` maps roots (parameters, group-parameter elements, symbols) to
    object ids; roots the recipe leaves open (a whole group passed to a group
    parameter, symbols without a `with`) are absent and chosen at execution.
    For a group parameter given a whole group, `choices` lists the members the
    elements are drawn from.
    """

    index: int
    label: str | None
    action: str
    binding: tuple[tuple[Root, int], ...]
    choices: tuple[tuple[int, tuple[int, ...]], ...]  # (param index, candidate objects)
    after: tuple[int, ...]  # indices of steps this one waits for
    text: str
    span: Span | None = None


# --------------------------------------------------------------------- program
@dataclass(frozen=True)
class Program:
    types: tuple[TypeInfo, ...]
    objects: tuple[ObjectInfo, ...]  # objects[0] is the world
    variables: tuple[StateVar, ...]
    actions: tuple[Action, ...]
    goals: tuple[Goal, ...]
    steps: tuple[Step, ...]
    files: tuple[str, ...]
    _type_index: dict = field(default=None, compare=False, repr=False)
    _var_index: dict = field(default=None, compare=False, repr=False)
    _path_index: dict = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_type_index", {t.name: t for t in self.types})
        object.__setattr__(self, "_var_index", {(v.object, v.prop): v.id for v in self.variables})
        object.__setattr__(self, "_path_index", {o.path: o.id for o in self.objects})

    WORLD = 0

    # lookups
    def type(self, name: str) -> TypeInfo:
        return self._type_index[name]

    def has_type(self, name: str) -> bool:
        return name in self._type_index

    def is_subtype(self, sub: str, sup: str) -> bool:
        if sup == OBJECT:
            return True
        info = self._type_index.get(sub)
        return info is not None and sup in info.ancestors

    def var_of(self, obj: int, prop: str) -> int | None:
        return self._var_index.get((obj, prop))

    def object_by_path(self, path: str) -> int | None:
        return self._path_index.get(path)

    def objects_of_type(self, type_name: str) -> tuple[int, ...]:
        return tuple(o.id for o in self.objects[1:] if self.is_subtype(o.type, type_name))

    def action(self, name: str) -> Action | None:
        return next((a for a in self.actions if a.name == name), None)

    def initial_state(self) -> tuple:
        return tuple(v.initial for v in self.variables)

    def domain(self, var: StateVar) -> tuple:
        """The values a variable can take: (False, True), or None and the objects of its type."""
        if var.type.is_bool:
            return (False, True)
        return (None,) + self.objects_of_type(var.type.ref or OBJECT)

    # dumps
    def to_json(self) -> dict:
        return _jsonable(self)

    def dumps(self) -> str:
        return json.dumps(self.to_json(), indent=2, sort_keys=True)


def _jsonable(value):
    if isinstance(value, Span):
        return f"{value.file}:{value.line}:{value.col}"
    if hasattr(value, "__dataclass_fields__"):
        out = {}
        for name in value.__dataclass_fields__:
            if name.startswith("_"):
                continue
            out[name] = _jsonable(getattr(value, name))
        out["_kind"] = type(value).__name__
        return out
    if isinstance(value, (tuple, list)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    return value
