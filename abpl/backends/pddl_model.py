"""How an ABPL program maps onto PDDL: names, predicates, and each action's parameter layout.

- Objects: one PDDL object per ABPL object (the world excepted), named after
  its path (`table_top.hole[2]` → `table_top_hole_2`); `abpl_none` stands for None.
- Types: one PDDL type per ABPL type, with its base as supertype.
- Static structure: `(sub_NAME parent child)` for fixed sub-objects,
  `(grp_NAME owner member)` for group members; strips adds `(ne a b)` where it
  needs inequality.
- One predicate per property: `(p o)` for bool (strips also keeps `(not_p o)`),
  `(p o v)` for references, `v` an object or `abpl_none`.
- Action parameters: the ABPL roots (parameters, group-parameter elements,
  symbols) first, then auxiliary variables: sub-objects walked from a root, and
  values (the old value of an assigned reference, a copied value, a value
  compared between two properties). An assignment whose old value a
  precondition fixes needs no auxiliary variable; otherwise one parameter for
  the old value replaces one conditional effect per constant.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..analysis.structure import Structure
from ..ir.model import Program, Root, Schema

NONE = "abpl_none"
NONE_TYPE = "abpl_none_t"


class PddlUnsupported(Exception):
    """The program uses something the chosen profile cannot express."""


def sanitize(text: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_]+", "_", text).strip("_").lower()
    if not s or not s[0].isalpha():
        s = "x" + s
    return s


@dataclass(frozen=True)
class AuxVar:
    name: str  # "?leg_hole"
    kind: str  # "root" | "sub" | "val" | "const" (a top-level object named from the world: parent = its id)
    root: Root | None = None
    parent: int | None = None  # index into the layout of the object variable
    member: str | None = None
    prop: str | None = None  # for "val": the value of parent.prop
    type: str = "object"


@dataclass
class Layout:
    """The PDDL variables of one schema, in order; `header` are those in `:parameters`."""

    vars: list[AuxVar]
    header: list[int]

    def values(self, program: Program, structure: Structure, binding: dict, state: tuple,
               names: "Names") -> list[str]:
        """The PDDL objects of the header variables for one binding in one state."""
        objs: list = []
        for v in self.vars:
            if v.kind == "root":
                objs.append(binding[v.root])
            elif v.kind == "const":
                objs.append(v.parent)
            elif v.kind == "sub":
                objs.append(structure.fixed[objs[v.parent]][v.member])
            else:
                var = program.var_of(objs[v.parent], v.prop)
                objs.append(state[var])
        return [names.obj(objs[i]) for i in self.header]


class Names:
    def __init__(self, program: Program):
        self.program = program
        self._obj = {}
        used = {NONE}
        for o in program.objects[1:]:
            self._obj[o.id] = _unique(sanitize(o.path), used)
        self.by_name = {v: k for k, v in self._obj.items()}
        self._type = {}
        tused = {"object", NONE_TYPE} | used | {sanitize(v.prop) for v in program.variables} \
            | {sanitize(a.name) for a in program.actions}
        for t in program.types:
            if t.name == "Object":
                self._type[t.name] = "object"
                continue
            base = sanitize(t.name)
            if base in ("object", "either", "number"):
                base += "_t"
            self._type[t.name] = _unique(base, tused)
        kinds: dict[str, set] = {}
        for v in program.variables:
            kinds.setdefault(v.prop, set()).add("bool" if v.type.is_bool else "ref")
        self._pred = {}
        for p, ks in kinds.items():
            for k in ks:
                self._pred[(p, k)] = sanitize(p) + (f"_{k}" if len(ks) > 1 else "")
        self._action = {a.name: sanitize(a.name) for a in program.actions}
        self.action_by_name = {v: k for k, v in self._action.items()}

    def obj(self, oid) -> str:
        return NONE if oid is None else self._obj[oid]

    def type(self, name: str) -> str:
        return self._type.get(name, "object")

    def pred(self, prop: str, is_bool: bool) -> str:
        return self._pred[(prop, "bool" if is_bool else "ref")]

    def action(self, name: str) -> str:
        return self._action[name]


def root_var_name(schema: Schema, root: Root) -> str:
    if root.kind == "symbol":
        return "?" + sanitize(schema.symbols[root.index].text)
    p = schema.params[root.index]
    return "?" + sanitize(p.name) + ("" if root.element is None else str(root.element))


def _unique(base: str, used: set[str]) -> str:
    """`base`, or `base_2`, `base_3`, … : the first name not in `used` (which it joins)."""
    name, n = base, 1
    while name in used:
        n += 1
        name = f"{base}_{n}"
    used.add(name)
    return name
