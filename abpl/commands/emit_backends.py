"""The backends behind `abplc FILE… --emit pddl|recipe` and `abplc FILE… --plan-file P`.

`EMITTERS[name](result, args) -> exit code` (result: the CompileResult). pddl writes domain.pddl and
problem.pddl into the directory args.output (default ./pddl); recipe plans
with the native planner and writes the recipe to args.output (or stdout).
`plan_file` reads an external planner's PDDL plan, executes it against the
program and prints it as an ABPL recipe.
"""

from __future__ import annotations

import os
import sys

from .. import driver
from ..diagnostics import codes
from ..planner.request import PlanRequest
from .common import EXIT_OK, EXIT_USER_ERROR, program_error, write_output


def _err(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return EXIT_USER_ERROR


def no_goal(result, args, what: str) -> int:
    return program_error(codes.NO_GOAL, f"the program declares no goal, so there is {what}", result, args,
                         help="declare one: `goal done(…) { condition; … }`")


def emit_pddl_files(result, args) -> int:
    from ..backends.pddl import PddlUnsupported

    program = result.program
    if not program.goals:
        return no_goal(result, args, "no PDDL problem to write")
    profile = getattr(args, "pddl_profile", "adl") or "adl"
    try:
        domain, problem = driver.emit_pddl(program, profile)
    except PddlUnsupported as exc:
        return _err(f"the {profile} PDDL profile cannot express this program: {exc}")
    out = getattr(args, "output", None) or "pddl"
    try:
        os.makedirs(out, exist_ok=True)
        for name, text in (("domain.pddl", domain), ("problem.pddl", problem)):
            with open(os.path.join(out, name), "w", encoding="utf-8") as handle:
                handle.write(text)
    except OSError as exc:
        return _err(f"cannot write PDDL into {out}: {exc.strerror or exc}")
    print(f"wrote {os.path.join(out, 'domain.pddl')} and {os.path.join(out, 'problem.pddl')}", file=sys.stderr)
    return EXIT_OK


def emit_recipe_file(result, args) -> int:
    program = result.program
    if not program.goals:
        return no_goal(result, args, "no plan to print as a recipe")
    request = PlanRequest(optimal=bool(getattr(args, "optimal", False)), time_limit=getattr(args, "time_limit", None),
                          memory_limit_mb=getattr(args, "memory_limit", None))
    outcome = driver.plan(program, request)
    if isinstance(outcome, str):
        return _err(outcome)
    summary, steps = outcome
    if steps is None and summary["status"] == "unsolvable":
        return unsolvable(result, args, summary["message"], summary.get("unreachable", ()))
    if steps is None:
        return _err(f"no plan: {summary['message']}")
    return write_output(driver.render_plan(program, steps), getattr(args, "output", None))


def unsolvable(result, args, message: str, unreachable=()) -> int:
    """E0703: the planner proved that no plan reaches the goal."""
    return program_error(codes.UNSOLVABLE, f"the task has no solution: {message}", result, args,
                         help="check that some action can make each goal condition true from the initial state")


def plan_file(result, path: str, args) -> int:
    from ..backends.pddl import PlanFileError
    from ..planner.validate import execute_plan
    from ..syntax.source_text import SourceError, read_source

    program = result.program

    def bad(message: str) -> int:
        return program_error(codes.PLAN_FILE_BAD, f"{message}", result, args, path=path)

    try:
        text = read_source(path)
    except OSError as exc:
        return bad(f"cannot read the plan file: {exc.strerror or exc}")
    except SourceError as exc:
        return bad(f"cannot read the plan file: {exc.reason}")
    profile = getattr(args, "pddl_profile", "adl") or "adl"
    try:
        steps = driver.read_plan(program, text, profile)
    except PlanFileError as exc:
        return bad(str(exc))
    ex = execute_plan(program, steps)
    if ex.failure is not None:
        f = ex.failure
        false = "; ".join(f.false_conditions) or f.reason
        return bad(f"step {f.index + 1} `{f.text}` cannot be executed: {false} is false")
    if not ex.goals_hold:
        return bad(f"the plan executes but goal{'s' if len(ex.unmet_goals) > 1 else ''} "
                   f"{', '.join(ex.unmet_goals)} do{'es' if len(ex.unmet_goals) == 1 else ''} not hold")
    return write_output(driver.render_plan(program, steps), getattr(args, "output", None))


EMITTERS = {"pddl": emit_pddl_files, "recipe": emit_recipe_file}
