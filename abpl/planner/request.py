"""One planning request through any planner, its plan checked against the program.

`plan_program(program, PlanRequest(...))` runs the native planner (planner.py) or
an external one on the emitted PDDL (external.py), executes the plan found against
the program (validate.py) and returns (summary, steps or None), or an error
message string (the program cannot be put to that planner, or its plan is unreadable
or does not execute).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..ir.model import Program

PLANNERS = ("native", "fd", "pyperplan")
SEARCHES = ("auto", "quotient", "ground", "lazy")


@dataclass(frozen=True)
class PlanRequest:
    planner: str = "native"  # one of PLANNERS
    optimal: bool = False
    time_limit: float | None = None  # seconds
    memory_limit_mb: float | None = None
    symmetry: bool = True  # native: search on canonical states under group symmetry
    search: str = "auto"  # native: one of SEARCHES


def plan_program(program: Program, request: PlanRequest):
    """(summary dict, steps or None), or an error message string."""
    from .task import step_text
    from .validate import execute_plan

    if request.planner == "native":
        from .planner import plan
        from .search import SearchConfig

        cfg = SearchConfig(optimal=request.optimal, time_limit=request.time_limit,
                           memory_limit_mb=request.memory_limit_mb, symmetry=request.symmetry)
        res = plan(program, cfg, mode=request.search)
        steps = res.plan
        summary = {"planner": "native", "status": res.status, "solved": res.solved, "mode": res.mode,
                   "expanded": res.expanded, "generated": res.generated, "evaluated": res.evaluated,
                   "time_s": round(res.time_s, 6), "message": res.message, "unreachable": list(res.unreachable),
                   "optimal": bool(request.optimal)}
    else:
        from .external import plan_with_pddl_planner

        outcome = plan_with_pddl_planner(program, request.planner, request.optimal, request.time_limit,
                                         request.memory_limit_mb)
        if isinstance(outcome, str):
            return outcome
        summary, steps = outcome
    if steps is not None:
        ex = execute_plan(program, steps)
        if not ex.ok:
            where = f"step {ex.failure.index + 1} `{ex.failure.text}`" if ex.failure else "the end state"
            return f"the plan of {summary['planner']} does not execute ({where}); this is a bug, please report it"
        summary["steps"] = [step_text(program, s) for s in steps]
        summary["length"] = len(steps)
    else:
        summary["steps"] = []
        summary["length"] = None
    return summary, steps
