"""Roots determined by another object the schema reaches, rather than chosen freely.

- Through a sub-object: a root used only as the start of paths through one fixed single
  sub-object `m` (`leg` in `leg.hole.attached_to == …`) is the parent of that sub-object,
  so the object `root.m` determines it (each object has one parent). A backend may bind
  `root.m` and recover the root (`exclusive`: no other use of the root).
- Through a functional reference property: `robot.arm.holding == leg` pins `leg` to the
  value that `robot.arm` holds (a property has one value), so `leg` is found through
  `robot` (and a leg through the hole it is attached to, `hole.attached_to == leg.hole`).
  A binder may look the value up in the state instead of enumerating the root.
IR only: pure functions from the schema to frozen results.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..ir.model import ObjTerm, PropTerm, Root, Schema
from .roots_used import object_terms


@dataclass(frozen=True)
class BySubObject:
    root: Root
    member: str  # the sub-object `root.member` that determines the root
    exclusive: bool  # every use of the root starts with `.member` (no bare use, no other path)


@dataclass(frozen=True)
class ByReference:
    root: Root
    path: tuple[str, ...]  # the value is `root.path`
    prop: PropTerm  # whose value it is (the property of an object rooted elsewhere)


@dataclass(frozen=True)
class Determined:
    by_subobject: tuple[BySubObject, ...]
    by_reference: tuple[ByReference, ...]

    def exclusive_subobject(self) -> dict[Root, str]:
        """root -> member, for the roots a backend may replace by their sub-object."""
        return {d.root: d.member for d in self.by_subobject if d.exclusive}


def determined_roots(schema: Schema) -> Determined:
    uses: dict[Root, set] = {}
    for t, _ in object_terms(schema):
        if t.root.kind == "world":
            continue
        uses.setdefault(t.root, set()).add(t.path[0] if t.path else None)
    sym_roots = {Root.symbol(s.id) for s in schema.symbols}
    subs = []
    for root, firsts in sorted(uses.items()):
        for m in sorted(x for x in firsts if x is not None):
            exclusive = firsts == {m} and root not in sym_roots
            subs.append(BySubObject(root, m, exclusive))
    refs = []
    for c in schema.pre:
        if c.op != "==":
            continue
        for a, v in ((c.left, c.right), (c.right, c.left)):
            if isinstance(a, PropTerm) and isinstance(v, ObjTerm) and v.root.kind != "world" \
                    and a.obj.root != v.root:
                refs.append(ByReference(v.root, v.path, a))
    return Determined(tuple(subs), tuple(refs))
