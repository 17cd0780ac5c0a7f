"""Search spaces: what the search needs from a task, over ground operators or lazily from lifted actions.

A space gives the initial state, successors `(label, next_state)`, the goal
test, a heuristic `(h, helpful labels)` and `step(label)`, the PlanStep a
label stands for. `GroundSpace` works on a grounded Task; `LazySpace`
(lazy.py) matches the lifted actions against each state.
"""

from __future__ import annotations

from .heuristics import HFF, HMax, RelaxedTask
from .task import Operator, PlanStep, Task


def reference_successors(task: Task, state: tuple) -> list[tuple[int, tuple]]:
    """Reference: test every operator."""
    return [(i, op.apply(state)) for i, op in enumerate(task.operators) if op.applicable(state)]


class SuccessorGenerator:
    """Operators indexed by one precondition fact, so a state only tests operators that can apply.

    Each operator is filed under its precondition fact shared by the fewest operators (the
    first such in its precondition order), so that a state fact true in most states (a
    table still upside down) does not make every operator needing it a candidate; the other
    preconditions are tested. Successors come in operator order, as in `reference_successors`."""

    def __init__(self, task: Task):
        self.by_fact: dict = {}
        self.free: list[int] = []
        uses: dict = {}
        for op in task.operators:
            for fact in op.pre:
                uses[fact] = uses.get(fact, 0) + 1
        self.rest: list[tuple] = []  # per operator: the preconditions tested after the lookup
        for i, op in enumerate(task.operators):
            if op.pre:
                k = min(range(len(op.pre)), key=lambda j: uses[op.pre[j]])
                self.by_fact.setdefault(op.pre[k], []).append(i)
                self.rest.append(op.pre[:k] + op.pre[k + 1:])
            else:
                self.free.append(i)
                self.rest.append(())
        self.ops = task.operators
        self._effs = [op.eff for op in task.operators]

    def __call__(self, state: tuple) -> list[tuple[int, tuple]]:
        found = list(self.free)
        get = self.by_fact.get
        for fact in enumerate(state):
            lst = get(fact)
            if lst:
                found.extend(lst)
        found.sort()
        out = []
        rest, effs = self.rest, self._effs
        for i in found:
            for v, x in rest[i]:
                if state[v] != x:
                    break
            else:
                new = list(state)
                for var, val in effs[i]:
                    new[var] = val
                out.append((i, tuple(new)))
        return out


class GroundSpace:
    mode = "ground"

    def __init__(self, task: Task, optimal: bool = False):
        self.task = task
        self.init = task.init
        self.successors = SuccessorGenerator(task)
        rt = RelaxedTask(task)
        self._h = HMax(task, rt) if optimal else HFF(task, rt)
        self.optimal = optimal

    def is_goal(self, state: tuple) -> bool:
        return self.task.is_goal(state)

    def heuristic(self, state: tuple) -> tuple[float, frozenset]:
        if self.optimal:
            return self._h(state), frozenset()
        h, helpful = self._h.evaluate(state)
        return h, frozenset(helpful)

    def step(self, label: int) -> PlanStep:
        op: Operator = self.task.operators[label]
        return PlanStep(op.action, op.binding)
