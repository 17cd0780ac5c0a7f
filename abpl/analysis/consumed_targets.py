"""Reference properties that point into objects each pointed at once: "someone points here" is a fact.

Lack: every leg hole's `attached_to` (P) is written only by `attach_leg_to_top`, which asks
that the table hole it stores is empty (`table_top.hole[0].attached_to == None`, Q) and fills
it; no action empties a table hole. So a table hole is stored into P at most once, ever, and
at any time at most one leg hole points at it. The flip asks "some leg's hole points at this
table hole"; with this analysis the PDDL backend keeps that as a fact `(abpl_P_pointed v)`,
where without it Fast Downward grounds one derived axiom per (table hole, leg hole, writer).

The pattern, for a property P and a class C = {o.π : o an object of type T} (π empty or one
single sub-object):

  (C) every term of the program that reads or writes P and may denote an object of C
      denotes only objects of C (terms are sorted statically, holder_writes.denotation);
      P is never copied into another property;
  (I) every object of C starts with P = None;
  (W) every effect writing P on C assigns an object term V (never None, never a copy); its
      action has the precondition `V.Q == None` and an effect `V.Q = U` with U an object
      term, and no other effect writing P on C. Y, the *targets*, is every object such a V
      may denote; Y and C are disjoint;
  (Q) every effect of the program writing Q on a term that may denote an object of Y
      assigns an object term (so a target's Q, once not None, stays so);
  (R) conditions compare P on C with None (`==` or `!=`), or by `==` with an object term in
      a schema that writes no P on C (at least one such read: without one only None is ever
      asked, and none_only or holder_writes keep less); nothing else (no `!=` with an object,
      no property).

Claim: in every reachable state, (a) if x.P = y for x in C and y in Y then y.Q is not None,
and (b) every object y is the value of P of at most one object of C.

Proof, by induction over an execution. Initially no object of C has a value (I). A step
whose action writes no P on C changes no x.P for x in C (C), and changes a target's Q only to
an object (Q), so (a) and (b) still hold. A step whose action writes P on C makes exactly one
such write (W), x.P := y, in a state where y.Q == None: by (a) no object of C points at y
before the step, so after it only x does, and y.Q is not None (the effect `V.Q = U`); every
other object of C keeps its value. Both hold after the step.

What the PDDL backend makes of it (adl; builder.py, emit.py): x.P keeps the None flag
`(P x abpl_none)`, value atoms `(abpl_P_at x y)`, `(abpl_P_clean x)` (x points at nothing
live) and `(abpl_P_pointed y)`; a write of x requires `clean x`, deletes it and
`(P x abpl_none)`, adds `at x y` and `pointed y`. The old value is never named: a separate
action `abpl_unlink_P x v`, of cost 0 (every other action costs 1), deletes `at x v` and
`pointed v` and adds `clean x`. By (b) no other
object points at v, so `pointed` stays exact. A plan is an ABPL plan with unlink steps
inserted before the writes of objects that point somewhere (written plans insert them, read
plans drop them); a PDDL state reached by any plan is at most as permissive as its ABPL
state (every read of a value or of `pointed` is positive), and exactly it right after a step
of the ABPL plan: the same plans, and the same optimal costs as ABPL lengths.
An existential read, `R.π.P == V` with a root R that no other term of the schema mentions
and whose π ranges over the whole of C, is `(abpl_P_pointed V)`.

Tests: tests/planner/test_pddl_consumed_targets.py checks (a) and (b) on every state of the
reference breadth-first search of generated Lack variants (and that the pattern is rejected
where a premise fails), and the differential suite the plans and optimal lengths.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..ir.model import Const, ObjTerm, Program, PropTerm, Root, Schema
from .holder_writes import _class, _prop_terms, _root_type, denotation


@dataclass(frozen=True)
class ConsumedTargets:
    """P on C points only into targets each pointed at once (see module)."""
    prop: str  # P
    owner_type: str  # T
    path: tuple[str, ...]  # π (empty or one member)
    objects: frozenset[int]  # C
    target_prop: str  # Q
    targets: frozenset[int]  # Y
    writes: tuple[tuple[str, int], ...]  # (action, effect index)
    exists_reads: tuple[tuple[str, Root], ...]  # (schema, root R): `R.π.P == V`, R used nowhere else

    def covers(self, program: Program, schema: Schema, term: ObjTerm) -> bool:
        return bool(denotation(program, schema, term) & self.objects)

    def exists_root(self, schema: Schema, root: Root) -> bool:
        return (schema.name, root) in self.exists_reads


def consumed_targets(program: Program) -> tuple[ConsumedTargets, ...]:
    """Every property and class the pattern applies to (at most one per property, the first
    candidate that passes), in a deterministic order."""
    out, seen = [], set()
    for a in program.actions:
        for e in a.post:
            t = e.target
            if t.type.is_bool or t.prop in seen or len(t.obj.path) > 1:
                continue
            owner_type = _root_type(a, t.obj.root)
            if owner_type is None:
                continue
            found = _check(program, t.prop, owner_type, t.obj.path)
            if found is not None:
                out.append(found)
                seen.add(t.prop)
    return tuple(out)


def _schemas(program: Program):
    return tuple(program.actions) + tuple(program.goals)


def _touches(program: Program, s: Schema, term: ObjTerm, objects: frozenset[int]) -> bool:
    return bool(denotation(program, s, term) & objects)


def _check(program: Program, prop: str, owner_type: str, path: tuple[str, ...]) -> ConsumedTargets | None:
    objects = _class(program, owner_type, path)
    if not objects:
        return None
    for o in objects:  # (I)
        v = program.var_of(o, prop)
        if v is None or program.variables[v].initial is not None:
            return None
    writes, target_prop, targets, value_read = [], None, set(), False
    for s in _schemas(program):
        for term, where in _prop_terms(s):  # (C)
            if term.prop != prop:
                continue
            d = denotation(program, s, term.obj)
            if d & objects and (not d <= objects or where == "value"):
                return None
        own = [(i, e) for i, e in enumerate(getattr(s, "post", ())) if e.target.prop == prop
               and _touches(program, s, e.target.obj, objects)]
        if len(own) > 1:
            return None
        for i, e in own:  # (W)
            v = e.value
            if not isinstance(v, ObjTerm):
                return None
            q = _consuming_prop(s, v)
            if q is None or target_prop not in (None, q):
                return None
            target_prop = q
            writes.append((s.name, i))
            targets |= denotation(program, s, v)
        for c in s.pre:  # (R)
            for a, b in ((c.left, c.right), (c.right, c.left)):
                if not (isinstance(a, PropTerm) and a.prop == prop and _touches(program, s, a.obj, objects)):
                    continue
                if isinstance(b, Const) and b.value is None:
                    continue
                if isinstance(b, ObjTerm) and c.op == "==" and not own:
                    value_read = True
                    continue
                return None
    if not writes or not value_read or targets & objects:
        return None  # (no value read: only None is ever asked, which the other encodings keep smaller)
    for s in program.actions:  # (Q)
        for e in s.post:
            if e.target.prop == target_prop and _touches(program, s, e.target.obj, frozenset(targets)) \
                    and not isinstance(e.value, ObjTerm):
                return None
    exists_reads = tuple(dict.fromkeys(
        (s.name, c_root) for s in _schemas(program) for c_root in _exists_roots(program, s, prop, objects, path)))
    return ConsumedTargets(prop, owner_type, path, objects, target_prop, frozenset(targets), tuple(writes),
                           exists_reads)


def _consuming_prop(s: Schema, v: ObjTerm) -> str | None:
    """Q such that the schema requires `v.Q == None` and writes `v.Q = <object term>`."""
    for c in s.pre:
        if c.op != "==":
            continue
        for a, b in ((c.left, c.right), (c.right, c.left)):
            if isinstance(a, PropTerm) and _same(a.obj, v) and not a.type.is_bool and b == Const(None):
                if any(e.target.prop == a.prop and _same(e.target.obj, v) and isinstance(e.value, ObjTerm)
                       for e in s.post):
                    return a.prop
    return None


def _same(a: ObjTerm, b: ObjTerm) -> bool:
    return a.root == b.root and a.path == b.path


def root_uses(s: Schema) -> dict[Root, int]:
    """How many terms of the schema mention each root (conditions, effects, symbol owners)."""
    count: dict[Root, int] = {}

    def obj(t) -> None:
        if isinstance(t, PropTerm):
            t = t.obj
        if isinstance(t, ObjTerm):
            count[t.root] = count.get(t.root, 0) + 1
    for c in s.pre:
        obj(c.left)
        obj(c.right)
    for e in getattr(s, "post", ()):
        obj(e.target)
        obj(e.value)
    for sym in s.symbols:
        obj(sym.owner)
    return count


def _exists_roots(program: Program, s: Schema, prop: str, objects: frozenset[int], path: tuple[str, ...]):
    """Roots R of `R.π.P == V` reads that mention R nowhere else and range over all of C."""
    uses = root_uses(s)
    for c in s.pre:
        if c.op != "==":
            continue
        for a, b in ((c.left, c.right), (c.right, c.left)):
            if not (isinstance(a, PropTerm) and a.prop == prop and isinstance(b, ObjTerm)):
                continue
            r = a.obj.root
            if r.kind != "param" or a.obj.path != path or uses.get(r, 0) != 1 or b.root == r:
                continue
            if denotation(program, s, a.obj) == objects:
                yield r
