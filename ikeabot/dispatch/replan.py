"""Re-planning from the current state with the native planner (abpl.planner).

The task is the program with every state variable's initial value replaced
by its value now, and no recipe; the planner's plan (complete bindings) is
turned into recipe steps (dispatch.execute.steps_from_plan), which the
dispatcher deorders and continues with. Robots that stopped stay in the
program (their parts are where they left them); the dispatcher does not give
them work, whatever robots the plan names.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from abpl.ir.model import Program, Step


@dataclass(frozen=True)
class Replan:
    steps: tuple[Step, ...] | None  # None: no plan
    message: str  # the planner's status, for the report


def program_at(program: Program, state: tuple) -> Program:
    """The program whose initial state is `state` and which has no recipe."""
    variables = tuple(replace(v, initial=state[v.id]) for v in program.variables)
    return replace(program, variables=variables, steps=())


def replan(program: Program, state: tuple, time_limit: float = 30.0) -> Replan:
    from abpl.planner.planner import plan
    from abpl.planner.search import SearchConfig

    from .execute import steps_from_plan

    task = program_at(program, state)
    result = plan(task, SearchConfig(time_limit=time_limit))
    if not result.solved:
        return Replan(None, f"the planner found no plan from the current state ({result.status}"
                            + (f": {result.message}" if result.message else "") + ")")
    if not result.plan:
        return Replan((), "the goal already holds")
    return Replan(steps_from_plan(program, result.plan), f"{len(result.plan)} steps ({result.mode})")
