"""Plan post-processing: greedy action elimination (Fink & Yang; Nakhost & Müller 2010).

For each step in turn, the step is removed, and so is every later step that can then no
longer be applied (its preconditions false in the state the shortened plan reaches); if
what remains still reaches the goal, it becomes the plan and the same position is tried
again, else the step stays. The result is a subsequence of the plan, valid by the
program's own semantics (ir.evaluate: effects read the old state, a later effect on one
variable wins), never longer, and equal to the plan when no step is redundant.

`eliminate` compiles each step once to ground conditions and effects over state variables
(a bound step's object terms do not depend on the state), so a trial is a pass of
comparisons; `reference_eliminate` is the same procedure on `ir.evaluate` directly, for
the differential tests.
"""

from __future__ import annotations

from ..analysis.goal_binding import ground_binding
from ..analysis.structure import Structure
from ..ir.evaluate import apply_effects, eval_obj, holds, slot_value, term_slot
from ..ir.model import Program
from .task import PlanStep
from .validate import goals_unmet


def _compile(program: Program, step: PlanStep) -> tuple[tuple, tuple, bool]:
    """(conditions as (equal?, slot, slot), effects as (variable, slot), roots that must
    differ are distinct)."""
    action = program.action(step.action)
    b = step.as_dict()
    conds = tuple((c.op == "==", term_slot(program, c.left, b), term_slot(program, c.right, b)) for c in action.pre)
    effs = tuple((program.var_of(eval_obj(program, e.target.obj, b), e.target.prop), term_slot(program, e.value, b))
                 for e in action.post)
    distinct = all(b.get(x) != b.get(y) for x, y in action.distinct)
    return conds, effs, distinct


class _Goal:
    """The goal test of a program (forced, exact goal bindings tested as ground conditions,
    the others through validate.goals_unmet)."""

    def __init__(self, program: Program, structure: Structure):
        self.program = program
        self.ground = []
        self.other = False
        for g in program.goals:
            b = ground_binding(program, g, structure)
            if b is None:
                self.other = True
                continue
            self.ground.append(tuple((c.op == "==", term_slot(program, c.left, b), term_slot(program, c.right, b))
                                     for c in g.pre))

    def __call__(self, state: tuple) -> bool:
        for conds in self.ground:
            if not _true(conds, state):
                return False
        return not self.other or not goals_unmet(self.program, state)


def _true(conds, state) -> bool:
    for eq, a, b in conds:
        if (slot_value(a, state) == slot_value(b, state)) != eq:
            return False
    return True


def eliminate(program: Program, plan: tuple[PlanStep, ...], structure: Structure | None = None
              ) -> tuple[PlanStep, ...]:
    """The plan after greedy action elimination (see the module docstring).

    A trial follows the shortened plan as a difference (`delta`: variable -> value) from
    the states of the current plan at the same step: when the difference is empty, the
    rest of the plan is the current plan's, which reaches the goal, so the trial succeeds
    at once. A variable that no later step reads or writes and no goal reads is dropped
    from the difference (it changes nothing), and a ground goal condition whose variables
    no later step writes is decided as soon as it is false (the trial fails)."""
    compiled = [_compile(program, s) for s in plan]
    goal = _Goal(program, structure or Structure.of(program))
    goal_vars: dict[int, list] = {}
    for conds in goal.ground:
        for c in conds:
            for slot in c[1:]:
                if slot[0] == "v":
                    goal_vars.setdefault(slot[1], []).append(c)
    keep = list(range(len(plan)))
    i = 0
    while i < len(keep):
        states = [program.initial_state()]
        for j in keep:
            st = list(states[-1])
            _apply(compiled[j][1], st)
            states.append(tuple(st))
        last_use: dict[int, int] = {}  # variable -> last position that reads or writes it
        last_write: dict[int, int] = {}
        for pos, j in enumerate(keep):
            conds, effs, _ = compiled[j]
            for c in conds:
                for slot in c[1:]:
                    if slot[0] == "v":
                        last_use[slot[1]] = pos
            for var, slot in effs:
                last_use[var] = last_write[var] = pos
                if slot[0] == "v":
                    last_use[slot[1]] = pos
        while i < len(keep):
            trial = _trial(compiled, keep, i, states, goal, goal_vars, last_use, last_write)
            if trial is not None:
                keep = trial
                break  # the plan changed: its states again
            i += 1
    return tuple(plan[j] for j in keep)


def _trial(compiled, keep, i, states, goal, goal_vars, last_use, last_write):
    """The plan without keep[i] and the steps that then fail, if it reaches the goal; else None."""
    n = len(keep)
    before, after = states[i], states[i + 1]
    delta = {v: before[v] for v, _ in compiled[keep[i]][1] if before[v] != after[v]}
    out = keep[:i]
    for pos in range(i + 1, n):
        delta = _settle(delta, pos, states[pos], goal, goal_vars, last_use, last_write)
        if delta is None:
            return None
        if not delta:
            return out + keep[pos:]  # the current plan's state again: its rest reaches the goal
        j = keep[pos]
        conds, effs, distinct = compiled[j]
        cur, nxt = states[pos], states[pos + 1]
        get = delta.get
        ok = distinct
        if ok:
            for eq, a, b in conds:
                va = get(a[1], cur[a[1]]) if a[0] == "v" else a[1]
                vb = get(b[1], cur[b[1]]) if b[0] == "v" else b[1]
                if (va == vb) != eq:
                    ok = False
                    break
        trial = dict(delta)  # the trial's values after this step, on every variable that may differ
        if ok:
            out.append(j)
            for var, val in [(var, get(slot[1], cur[slot[1]]) if slot[0] == "v" else slot[1]) for var, slot in effs]:
                trial[var] = val
        else:
            for var, _ in effs:
                trial.setdefault(var, cur[var])
        delta = {v: x for v, x in trial.items() if x != nxt[v]}
    if not delta:
        return out
    final = list(states[n])
    for v, x in delta.items():
        final[v] = x
    return out if goal(tuple(final)) else None


def _settle(delta: dict, pos: int, cur: tuple, goal, goal_vars, last_use, last_write) -> dict | None:
    """The difference before position `pos`, without the variables that nothing from `pos` on
    reads or writes and no goal reads (they change nothing); None when a ground goal
    condition on a differing variable is false and no step from `pos` on writes its
    variables (the trial cannot reach the goal)."""
    out = {}
    for v, x in delta.items():
        if last_write.get(v, -1) < pos and v in goal_vars:
            for eq, a, b in goal_vars[v]:
                if any(t[0] == "v" and last_write.get(t[1], -1) >= pos for t in (a, b)):
                    continue
                va = delta.get(a[1], cur[a[1]]) if a[0] == "v" else a[1]
                vb = delta.get(b[1], cur[b[1]]) if b[0] == "v" else b[1]
                if (va == vb) != eq:
                    return None
        if goal.other or last_use.get(v, -1) >= pos or v in goal_vars:
            out[v] = x
    return out


def _apply(effs, state: list) -> None:
    new = [(var, slot_value(slot, state)) for var, slot in effs]  # effects read the old state
    for var, val in new:
        state[var] = val


def reference_eliminate(program: Program, plan: tuple[PlanStep, ...]) -> tuple[PlanStep, ...]:
    """Reference for `eliminate`: the same procedure on ir.evaluate and validate.goals_unmet."""

    def applicable(step: PlanStep, state: tuple) -> bool:
        action = program.action(step.action)
        b = step.as_dict()
        return (all(b.get(x) != b.get(y) for x, y in action.distinct)
                and all(holds(program, c, b, state) for c in action.pre))

    plan = tuple(plan)
    i = 0
    while i < len(plan):
        state = program.initial_state()
        for step in plan[:i]:
            state = apply_effects(program, program.action(step.action), step.as_dict(), state)
        trial = list(plan[:i])
        for step in plan[i + 1:]:
            if applicable(step, state):
                state = apply_effects(program, program.action(step.action), step.as_dict(), state)
                trial.append(step)
        if len(trial) < len(plan) and not goals_unmet(program, state):
            plan = tuple(trial)
        else:
            i += 1
    return plan
