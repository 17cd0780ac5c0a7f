"""Executing plans and recipes against the reference semantics (ir.evaluate).

`execute_plan` checks a fully bound plan step by step. `execute_recipe` runs
Program.steps: a step binds some roots; the others (a whole group passed to a
group parameter, symbols without `with`) are chosen at execution, by searching
a completion consistent with the state (the first in a fixed order). Both
return structured results naming the failing step and the false
preconditions, and whether the goals hold at the end.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..analysis.goal_binding import ground_binding
from ..analysis.structure import Structure
from ..ir.evaluate import apply_effects, holds
from ..ir.model import Program, Root, Step
from .bind import Binder, Query, StateView
from .ground import compile_action
from .task import PlanStep, step_text


@dataclass(frozen=True)
class StepFailure:
    index: int
    text: str  # the step as written (or printed)
    false_conditions: tuple[str, ...]  # preconditions that are false under the closest binding
    reason: str
    span: object = None


@dataclass(frozen=True)
class Execution:
    ok: bool  # every step applied and every goal holds
    steps_applied: int
    failure: StepFailure | None
    goals_hold: bool
    unmet_goals: tuple[str, ...]
    bindings: tuple[PlanStep, ...]  # the complete binding used for each applied step
    final_state: tuple


def _cond_text(c) -> str:
    return f"{c.left.text} {c.op} {c.right.text}"


def false_conditions(program: Program, action, binding: dict, state: tuple) -> tuple[str, ...]:
    out = []
    for c in action.pre:
        try:
            ok = holds(program, c, binding, state)
        except KeyError:
            continue
        if not ok:
            out.append(_cond_text(c))
    return tuple(out)


def goals_unmet(program: Program, state: tuple, binder: Binder | None = None) -> tuple[str, ...]:
    """The goals no binding satisfies in state. A goal whose binding is forced and exact
    (analysis.goal_binding) is tested under that one binding; any other is bound."""
    binder = binder or Binder(program, Structure.of(program))
    view = StateView(program, state)
    out = []
    for g in program.goals:
        b = ground_binding(program, g, binder.structure)
        if b is not None:
            met = not false_conditions(program, g, b, state)
        else:
            met = next(binder.bindings(compile_action(program, g).cs, view), None) is not None
        if not met:
            out.append(g.name)
    return tuple(out)


def execute_plan(program: Program, plan: tuple[PlanStep, ...]) -> Execution:
    state = program.initial_state()
    binder = Binder(program, Structure.of(program))
    for i, step in enumerate(plan):
        action = program.action(step.action)
        b = step.as_dict()
        bad = false_conditions(program, action, b, state)
        distinct_bad = [(x, y) for x, y in action.distinct if b.get(x) == b.get(y)]
        if bad or distinct_bad:
            reason = "precondition false" if bad else "two roots that must differ are bound to one object"
            return Execution(False, i, StepFailure(i, step_text(program, step), bad, reason), False, (),
                             plan[:i], state)
        state = apply_effects(program, action, b, state)
    unmet = goals_unmet(program, state, binder)
    return Execution(not unmet, len(plan), None, not unmet, unmet, plan, state)


def execute_recipe(program: Program, steps: tuple[Step, ...] | None = None) -> Execution:
    """Run the recipe's steps from the initial state (steps in order; `after` only constrains order)."""
    steps = program.steps if steps is None else steps
    structure = Structure.of(program)
    binder = Binder(program, structure)
    state = program.initial_state()
    done: list[PlanStep] = []
    for i, step in enumerate(steps):
        action = program.action(step.action)
        if action is None:
            return Execution(False, i, StepFailure(i, step.text, (), f"unknown action `{step.action}`", step.span),
                             False, (), tuple(done), state)
        ca = compile_action(program, action)
        partial = dict(step.binding)
        choice = dict(step.choices)
        view = StateView(program, state)
        found = None
        for b in binder.bindings(ca.cs, view, Query.extending(partial)):
            full = dict(zip(ca.cs.roots, b))
            if all(full[Root.param(pi, k)] in cands
                   for pi, cands in choice.items() for k in range(action.params[pi].size or 0)):
                found = full
                break
        if found is None:
            bad, reason = _diagnose(program, binder, ca, action, partial, choice, state)
            return Execution(False, i, StepFailure(i, step.text, bad, reason, step.span), False, (),
                             tuple(done), state)
        state = apply_effects(program, action, found, state)
        done.append(PlanStep(action.name, tuple((r, found[r]) for r in ca.cs.roots)))
    unmet = goals_unmet(program, state, binder)
    return Execution(not unmet, len(steps), None, not unmet, unmet, tuple(done), state)


def _diagnose(program, binder, ca, action, partial, choice, state):
    """The preconditions false under the binding that satisfies the most of them."""
    from ..ir.evaluate import bindings as naive_bindings

    best, best_bad = None, None
    for n, b in enumerate(naive_bindings(program, action, partial)):
        if any(b[Root.param(pi, k)] not in cands for pi, cands in choice.items()
               for k in range(action.params[pi].size or 0)):
            continue
        bad = false_conditions(program, action, b, state)
        if best_bad is None or len(bad) < len(best_bad):
            best, best_bad = b, bad
        if n > 20000:
            break
    if best_bad is None:
        return (), "no objects fit the step's arguments"
    if partial and all(r in partial for r in ca.cs.roots):
        return best_bad, "precondition false"
    return best_bad, "no choice of the open members makes every precondition true"


# ------------------------------------------------------------- reporting
def execution_diagnostics(program: Program, ex: Execution) -> tuple:
    """The outcome as diagnostics (E0701 a step fails, E0702 the goals are not reached)."""
    from ..analysis.symmetry import _fallback_span
    from ..diagnostics import codes
    from ..diagnostics.diagnostic import error

    if ex.failure is not None:
        f = ex.failure
        span = f.span or _fallback_span(program)
        notes = tuple(f"precondition `{c}` is false" for c in f.false_conditions)
        return (error(codes.RECIPE_STEP_FAILS, f"step {f.index + 1} `{f.text}` cannot be executed: {f.reason}",
                      span, f.false_conditions[0] + " is false" if f.false_conditions else f.reason,
                      notes=notes + (f"the {f.index} step{'s' if f.index != 1 else ''} before it executed",)),)
    if not ex.goals_hold:
        span = program.steps[-1].span if program.steps and program.steps[-1].span else _fallback_span(program)
        return (error(codes.RECIPE_GOAL_UNMET, "the recipe executes but does not reach the goal", span,
                      "after the last step", notes=tuple(f"goal `{g}` does not hold" for g in ex.unmet_goals)),)
    return ()


@dataclass(frozen=True)
class RecipeReport:
    program: Program
    execution: Execution

    @property
    def ok(self) -> bool:
        return self.execution.ok

    def render(self, sources, color: bool = False) -> str:
        from ..diagnostics.render_text import render_all

        diags = execution_diagnostics(self.program, self.execution)
        if not diags:
            return f"ok: all {self.execution.steps_applied} steps execute and every goal holds"
        return render_all(diags, sources, color=color)


def validate_steps(program: Program) -> RecipeReport:
    """Execute Program.steps from the initial state (for `abplc check --execute`)."""
    return RecipeReport(program, execute_recipe(program))
