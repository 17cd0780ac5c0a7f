"""Lazy search space: successors matched from the lifted actions against each state.

Used when full grounding is too large. Successors: the binder enumerates the
bindings whose preconditions hold in the state (joins through the state's
reverse index, schema symmetries broken by ordering constraints). The goal
test binds each goal schema against the state. The heuristic is h_FF computed
on the lifted actions: a layered relaxed planning graph (FF's), where each
layer binds every action against the facts reached so far, and a relaxed
plan is extracted from the first achievers; the helpful actions are its steps
applicable in the state. Optimal mode uses the layer count (h_max with unit
costs: the first layer where every goal has a binding), admissible.
"""

from __future__ import annotations

import math

from ..analysis.structure import Structure
from ..ir.model import Program
from .bind import Binder, RelaxedView, StateView
from .ground import compile_action, first_instance, instantiate
from .task import PlanStep


class LazySpace:
    mode = "lazy"

    def __init__(self, program: Program, structure: Structure | None = None, optimal: bool = False):
        self.program = program
        self.structure = structure or Structure.of(program)
        self.binder = Binder(program, self.structure)
        self.actions = [compile_action(program, a) for a in program.actions]
        self.goals = [compile_action(program, g) for g in program.goals]
        self.effect_roots = [_effect_roots(ca) for ca in self.actions]
        self.init = program.initial_state()
        self.optimal = optimal

    def successors(self, state: tuple) -> list[tuple[tuple, tuple]]:
        view = StateView(self.program, state)
        out = []
        seen = set()
        for ai, ca in enumerate(self.actions):
            for b in self.binder.bindings(ca.cs, view):
                for _, eff in instantiate(self.binder, ca, b, view):
                    new = list(state)
                    for var, val in eff:
                        new[var] = val
                    new = tuple(new)
                    if new != state and new not in seen:
                        seen.add(new)
                        out.append(((ai, b), new))
        return out

    def is_goal(self, state: tuple) -> bool:
        view = StateView(self.program, state)
        return all(next(self.binder.bindings(g.cs, view), None) is not None for g in self.goals)

    def step(self, label) -> PlanStep:
        ai, b = label
        return PlanStep(self.program.actions[ai].name, tuple(zip(self.actions[ai].cs.roots, b)))

    def heuristic(self, state: tuple) -> tuple[float, frozenset]:
        binder = self.binder
        view = RelaxedView(self.program, state)
        achiever: dict = {}  # fact -> (label, pre facts) of its first achiever
        goal_pres = None
        while True:
            goal_pres = self._goal_facts(view)
            if goal_pres is not None:
                break
            pending: dict = {}
            for ai, ca in enumerate(self.actions):
                first = self.effect_roots[ai]
                prune = self._pruner(ca, view, pending) if first is not None else None
                for b in binder.bindings(ca.cs, view, first=first, prune=prune):
                    for pre, eff in instantiate(binder, ca, b, view):
                        for fact in eff:
                            if fact[1] not in view.values(fact[0]) and fact not in pending:
                                pending[fact] = ((ai, b), pre)
            if not pending:
                return math.inf, frozenset()
            for fact, how in pending.items():
                view.add(*fact)
                achiever[fact] = how
            if self.optimal:
                achiever.setdefault(("layers",), 0)
                achiever[("layers",)] += 1
        if self.optimal:
            return float(achiever.get(("layers",), 0)), frozenset()
        plan: dict = {}
        stack = list(goal_pres)
        done = set()
        while stack:
            fact = stack.pop()
            if fact in done:
                continue
            done.add(fact)
            how = achiever.get(fact)
            if how is None:
                continue
            lab, pre = how
            if lab not in plan:
                plan[lab] = pre
                stack.extend(pre)
        helpful = frozenset(lab for lab, pre in plan.items() if all(state[v] == x for v, x in pre))
        return float(len(plan)), helpful

    def _pruner(self, ca, view, pending):
        """Reject a binding of the effect roots whose effects are all reached already."""
        binder = self.binder

        def prune(bound) -> bool:
            for target, value in ca.effects:
                var = binder.var_of(target, bound)
                if value[0] == "p":
                    return False
                val = binder.values_of(value, bound, view)[0]
                if val not in view.values(var) and (var, val) not in pending:
                    return False
            return True

        return prune

    def _goal_facts(self, view) -> list | None:
        facts = []
        for g in self.goals:
            b = next(self.binder.bindings(g.cs, view), None)
            if b is None:
                return None
            pre = first_instance(self.binder, g, b, view)
            if pre is None:
                return None
            facts.extend(pre)
        return facts


def _effect_roots(ca) -> frozenset | None:
    """The roots the effects depend on, or None when that is all of them (nothing to gain)."""
    roots = set()
    for target, value in ca.effects:
        for t in (target, value):
            if t[0] != "c" and t[1] >= 0:
                roots.add(t[1])
    # a symbol's owner must be bound before the symbol
    if len(roots) >= len(ca.cs.roots):
        return None
    return frozenset(roots)
