"""Relaxed reachability: the facts and action bindings reachable when facts are never deleted.

Starting from the initial facts, every action schema is bound against the facts
reached so far (bind.Binder: preconditions pick the join order); the effects of
the bindings found add facts; this repeats until no new fact appears.
"""

from __future__ import annotations

from ..analysis.symmetry import var_permutation
from ..ir.model import Program
from .bind import Binder
from .compiled import ObjectAt, PropertyOf, Value
from .instantiate import CompiledAction, GroundingTooLarge, instance_reads, instantiate
from .views import RelaxedView


class _Instances:
    """instantiate() memoised per binding, keyed by the sizes of the value sets it reads."""

    def __init__(self, binder: Binder, view: RelaxedView):
        self.binder, self.view = binder, view
        self.memo: dict = {}  # (action index, binding) -> (reads, sizes, instances)

    def get(self, ai: int, ca: CompiledAction, b: tuple) -> tuple[list, bool]:
        """(the ground forms, whether they may differ from the last call for this binding)."""
        sets = self.view.sets
        hit = self.memo.get((ai, b))
        if hit is not None:
            reads, sizes, inst = hit
            now = tuple(len(sets[v]) for v in reads)
            if now == sizes:
                return inst, False
        else:
            reads = instance_reads(self.binder, ca, b)
            now = tuple(len(sets[v]) for v in reads)
        inst = instantiate(self.binder, ca, b, self.view)
        self.memo[(ai, b)] = (reads, now, inst)
        return inst, True


def relaxed_reachable(program: Program, binder: Binder, actions: list[CompiledAction], state: tuple,
                      max_bindings: int | None = None, symmetries: tuple = (),
                      _instances: list | None = None) -> tuple[RelaxedView, dict]:
    """The relaxed-reachable facts from state, and the reachable bindings of each action.

    `symmetries`: object permutations (generators) under which the fact set is
    closed, so that the operators also cover every symmetric image of a state
    (the search runs on canonical images, analysis.symmetry). The closure is a
    worklist: only facts added since are mapped by the generators (each fact
    once per generator), see `reference_relaxed_reachable` for the plain fixpoint.
    The result is the least fixpoint, whatever the order facts are found in."""
    view = RelaxedView(program, state)
    found: dict[tuple[int, tuple], None] = {}
    var_maps = [(perm, var_permutation(program, perm)) for perm in symmetries]
    variables = program.variables
    is_ref = [not v.type.is_bool for v in variables]
    prop_of = [v.prop for v in variables]
    inst = _Instances(binder, view)
    if _instances is not None:
        _instances.append(inst)
    add = view.add
    # An action's bindings and ground forms read only the facts its conditions and copied values
    # name (_read_keys); it is bound again only when one of them was added since it was last
    # bound (`stamp`: a counter of additions; `touched[prop]`, `touched_fact[(prop, value)]`:
    # the last addition to prop, of that fact).
    reads = [_read_keys(ca) for ca in actions]
    touched: dict = {}
    touched_fact: dict = {}
    stamp = 0
    last_bound = [-1] * len(actions)
    pending = [(var, val) for var, s in enumerate(view.sets) for val in s] if var_maps else []
    changed = True
    while changed:
        changed = False
        while pending:
            var, val = pending.pop()
            ref = is_ref[var] and val is not None
            for perm, vmap in var_maps:
                img = perm[val] if ref else val
                t = vmap[var]
                if add(t, img):
                    pending.append((t, img))
                    stamp += 1
                    touched[prop_of[t]] = touched_fact[(prop_of[t], img)] = stamp
        for ai, ca in enumerate(actions):
            since, keys = last_bound[ai], reads[ai]
            if (since >= 0 and keys is not None and all(touched.get(p, -1) < since for p in keys[0])
                    and all(touched_fact.get(f, -1) < since for f in keys[1])):
                continue  # nothing it reads changed: the same bindings, the same effects
            stamp += 1
            last_bound[ai] = stamp
            for b in binder.bindings(ca.cs, view):
                if (ai, b) not in found:
                    found[(ai, b)] = None
                    if max_bindings is not None and len(found) > max_bindings:
                        raise GroundingTooLarge(f"more than {max_bindings} reachable action instances")
                forms, fresh = inst.get(ai, ca, b)
                if not fresh:
                    continue  # the same effects as last time, already added
                for _, eff in forms:
                    for var, val in eff:
                        if add(var, val):
                            changed = True
                            stamp += 1
                            touched[prop_of[var]] = touched_fact[(prop_of[var], val)] = stamp
                            if var_maps:
                                pending.append((var, val))
    return view, found


def _read_keys(ca: CompiledAction) -> tuple[frozenset, frozenset] | None:
    """What a schema's bindings and ground forms read of the relaxed values: the properties
    any new value of which can change them, and the (property, value) facts that can (a
    `p == constant` condition sees only that value). None: unknown, always bind again."""
    any_value, one_value = set(), set()
    for cond in ca.cs.conds:
        op, left, right = cond.op, cond.left, cond.right
        for t, other in ((left, right), (right, left)):
            if type(t) is PropertyOf:
                if op == "==" and type(other) is Value:
                    one_value.add((t.prop, other.value))
                else:
                    any_value.add(t.prop)
            elif type(t) not in (Value, ObjectAt):
                return None
    for _, value in ca.effects:
        if type(value) is PropertyOf:
            any_value.add(value.prop)
        elif type(value) not in (Value, ObjectAt):
            return None
    try:
        return frozenset(any_value), frozenset(one_value)
    except TypeError:  # an unhashable constant
        return None


def reference_relaxed_reachable(program: Program, binder: Binder, actions: list[CompiledAction], state: tuple,
                                max_bindings: int | None = None,
                                symmetries: tuple = ()) -> tuple[RelaxedView, dict]:
    """Reference for relaxed_reachable: the plain fixpoint (close every fact under every
    generator until nothing changes, instantiate every binding in every round)."""
    view = RelaxedView(program, state)
    found: dict[tuple[int, tuple], None] = {}
    var_maps = [(perm, var_permutation(program, perm)) for perm in symmetries]
    is_ref = [not v.type.is_bool for v in program.variables]
    changed = True
    while changed:
        changed = False
        grew = True
        while grew and var_maps:
            grew = False
            for perm, vmap in var_maps:
                for var in range(len(view.sets)):
                    for val in list(view.sets[var]):
                        img = perm[val] if is_ref[var] and val is not None else val
                        if view.add(vmap[var], img):
                            grew = True
        for ai, ca in enumerate(actions):
            for b in binder.bindings(ca.cs, view):
                if (ai, b) not in found:
                    found[(ai, b)] = None
                    if max_bindings is not None and len(found) > max_bindings:
                        raise GroundingTooLarge(f"more than {max_bindings} reachable action instances")
                for _, eff in instantiate(binder, ca, b, view):
                    for var, val in eff:
                        if view.add(var, val):
                            changed = True
    return view, found
