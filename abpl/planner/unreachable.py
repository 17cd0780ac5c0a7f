"""Which goal conditions can never hold: relaxed reachability from the initial state."""

from __future__ import annotations

from dataclasses import replace

from ..analysis.structure import Structure
from ..ir.model import Program
from .bind import Binder
from .ground import compile_action, relaxed_reachable


def unreachable_goal_conditions(program: Program, structure: Structure | None = None) -> tuple[str, ...]:
    """Messages naming each goal condition that no relaxed-reachable binding satisfies,
    or, if each one alone is reachable, the goals whose conditions cannot hold together."""
    structure = structure or Structure.of(program)
    binder = Binder(program, structure)
    actions = [compile_action(program, a) for a in program.actions]
    view, _ = relaxed_reachable(program, binder, actions, program.initial_state())
    out = []
    for goal in program.goals:
        bad = []
        for cond in goal.pre:
            single = compile_action(program, replace(goal, pre=(cond,)))
            if next(binder.bindings(single.cs, view), None) is None:
                bad.append(cond)
        for cond in bad:
            out.append(f"goal `{goal.name}`: `{cond.left.text} {cond.op} {cond.right.text}` can never hold")
        if not bad and next(binder.bindings(compile_action(program, goal).cs, view), None) is None:
            out.append(f"goal `{goal.name}`: its conditions can never hold together")
    return tuple(out)
