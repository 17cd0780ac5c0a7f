"""Grounding the IR into a SAS+ task, driven by relaxed reachability (Fast Downward translate style).

Starting from the initial facts, every action schema is bound against the
facts reached so far (bind.Binder: preconditions pick the join order); the
effects of the bindings found add facts; this repeats until no new fact
appears. Only bindings whose preconditions are relaxed-reachable become
operators, so `flip_table(robot[2], leg[4], table_top)` is instantiated for
the legs that can be attached to that table's holes, not for all (4k)^4 leg
tuples. Where even that is too large, `GroundingTooLarge` tells the caller to
search lazily (lazy.py) instead.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from ..analysis.structure import Structure
from ..analysis.symmetry import generators, var_permutation
from ..ir.model import Action, Program, Schema
from .bind import Binder, CompiledSchema, RelaxedView, _compile_term, compile_schema
from .task import Operator, Task


class GroundingTooLarge(Exception):
    """More operators (or goal alternatives) than the limit: search lazily instead."""


def value_key(v):
    if v is None:
        return (0, 0)
    if isinstance(v, bool):
        return (1, int(v))
    return (2, v)


@dataclass(frozen=True)
class CompiledAction:
    cs: CompiledSchema
    effects: tuple  # (target term, value term)


def compile_action(program: Program, action: Schema) -> CompiledAction:
    cs = compile_schema(program, action)
    effects = tuple((_compile_term(e.target, cs.index), _compile_term(e.value, cs.index))
                    for e in getattr(action, "post", ()))
    return CompiledAction(cs, effects)


def instantiate(binder: Binder, ca: CompiledAction, bound: tuple, view,
                limit: int | None = None) -> list[tuple[tuple, tuple]]:
    """The ground (pre, eff) pairs of one binding: one per choice of the values that
    `!=`, property-to-property comparisons and copied values leave open."""
    choices: list[list[tuple[tuple, tuple]]] = []  # each: alternatives of (pre facts, eff facts)
    for op, left, right, _ in ca.cs.conds:
        lp, rp = left[0] == "p", right[0] == "p"
        if not lp and not rp:
            continue
        if lp and rp:
            x, y = binder.var_of(left, bound), binder.var_of(right, bound)
            xs, ys = sorted(view.values(x), key=value_key), sorted(view.values(y), key=value_key)
            if x == y:
                if op == "!=":
                    return []
                continue
            if op == "==":
                alts = [(((x, u), (y, u)), ()) for u in xs if u in view.values(y)]
            else:
                alts = [(((x, u), (y, w)), ()) for u in xs for w in ys if u != w]
        else:
            var = binder.var_of(left if lp else right, bound)
            v = binder.values_of(right if lp else left, bound, view)[0]
            if op == "==":
                alts = [(((var, v),), ())]
            else:
                alts = [(((var, u),), ()) for u in sorted(view.values(var), key=value_key) if u != v]
        choices.append(alts)
    for target, value in ca.effects:
        t = binder.var_of(target, bound)
        if value[0] == "p":
            src = binder.var_of(value, bound)
            choices.append([(((src, u),), ((t, u),)) for u in sorted(view.values(src), key=value_key)])
        else:
            choices.append([((), ((t, binder.values_of(value, bound, view)[0]),))])
    if limit is not None:
        total = 1
        for c in choices:
            total *= len(c)
        if total > limit:
            raise GroundingTooLarge(f"one binding of {ca.cs.schema.name} has {total} ground forms")
    out = []
    for combo in itertools.product(*choices):
        pre: dict = {}
        eff: dict = {}
        ok = True
        for p, e in combo:
            for var, val in p:
                if pre.setdefault(var, val) != val:
                    ok = False
            for var, val in e:
                eff[var] = val
        if ok:
            out.append((tuple(sorted(pre.items())), tuple(sorted(eff.items()))))
    return out


def first_instance(binder: Binder, ca: CompiledAction, bound: tuple, view) -> tuple | None:
    """The preconditions of the first ground form of a binding, without enumerating the others
    (a goal with six `!= None` conditions has 8^6 forms over eight possible values)."""
    pre: dict = {}
    for op, left, right, _ in ca.cs.conds:
        lp, rp = left[0] == "p", right[0] == "p"
        if not lp and not rp:
            continue
        if lp and rp:
            x, y = binder.var_of(left, bound), binder.var_of(right, bound)
            if x == y:
                if op == "!=":
                    return None
                continue
            xs, ys = sorted(view.values(x), key=value_key), sorted(view.values(y), key=value_key)
            pair = next(((u, w) for u in xs for w in ys if (u == w) == (op == "==")), None)
            if pair is None:
                return None
            facts = ((x, pair[0]), (y, pair[1]))
        else:
            var = binder.var_of(left if lp else right, bound)
            v = binder.values_of(right if lp else left, bound, view)[0]
            if op == "==":
                facts = ((var, v),)
            else:
                u = next((u for u in sorted(view.values(var), key=value_key) if u != v), None)
                if u is None:
                    return None
                facts = ((var, u),)
        for var, val in facts:
            if pre.setdefault(var, val) != val:
                return None
    return tuple(sorted(pre.items()))


def relaxed_reachable(program: Program, binder: Binder, actions: list[CompiledAction], state: tuple,
                      max_bindings: int | None = None, symmetries: tuple = ()) -> tuple[RelaxedView, dict]:
    """The relaxed-reachable facts from state, and the reachable bindings of each action.

    `symmetries`: object permutations (generators) under which the fact set is
    closed, so that the operators also cover every symmetric image of a state
    (the search runs on canonical images, analysis.symmetry)."""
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


def ground_goals(program: Program, binder: Binder, view, max_alternatives: int | None = None):
    out = []
    for goal in program.goals:
        ca = compile_action(program, goal)
        alts: dict[tuple, None] = {}
        for b in binder.bindings(ca.cs, view):
            for pre, _ in instantiate(binder, ca, b, view, max_alternatives):
                alts[pre] = None
                if max_alternatives is not None and len(alts) > max_alternatives:
                    raise GroundingTooLarge(f"goal {goal.name} has more than {max_alternatives} ground forms")
        out.append(tuple(alts))
    return tuple(out)


def ground(program: Program, max_operators: int | None = 100_000, structure: Structure | None = None,
           symmetric: bool = True) -> Task:
    """The SAS+ task of a program (raises GroundingTooLarge above max_operators).

    symmetric: make the operator set closed under group symmetry (needed when
    the search canonicalises states and the initial state breaks a symmetry)."""
    structure = structure or Structure.of(program)
    binder = Binder(program, structure)
    actions = [compile_action(program, a) for a in program.actions]
    init = program.initial_state()
    gens = generators(program, structure) if symmetric else ()
    view, found = relaxed_reachable(program, binder, actions, init, max_operators, gens)
    ops = []
    for ai, b in sorted(found, key=lambda k: (k[0], k[1])):
        ca = actions[ai]
        binding = tuple(zip(ca.cs.roots, b))
        for pre, eff in instantiate(binder, ca, b, view):
            ops.append(Operator(program.actions[ai].name, binding, pre, eff))
            if max_operators is not None and len(ops) > max_operators:
                raise GroundingTooLarge(f"more than {max_operators} operators")
    goals = ground_goals(program, binder, view, max_operators)
    return Task(program, init, tuple(ops), goals)
