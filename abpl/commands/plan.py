"""`abplc plan FILE…`: plan with the native planner, Fast Downward or pyperplan.

    abplc plan FILE… [--optimal] [--time-limit S] [--memory-limit MB]
                     [--planner native|fd|pyperplan] [--json] [--emit recipe|pddl-plan] [-o F]

The plan is printed as a recipe (default) or as a PDDL plan; `--json` prints
a summary with the steps. Every plan, from any planner, is executed against
the program before it is printed. Exit 0 with a plan, 1 without one (the
message says why: unsolvable and which goal conditions are unreachable, or a
limit reached), 2 for a bad command line.
"""

from __future__ import annotations

import sys

from .. import driver
from ..planner.request import PLANNERS, SEARCHES, PlanRequest
from .common import EXIT_USER_ERROR, add_format_option, compile_and_report, dump_json, write_output
from .emit_backends import no_goal, unsolvable


def register(subparsers) -> None:
    p = subparsers.add_parser("plan", help="find a plan (native planner, Fast Downward or pyperplan)",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--optimal", action="store_true", help="shortest plan (A* with h_max; fd: seq-opt-lmcut)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S", help="time limit in seconds")
    p.add_argument("--memory-limit", type=float, default=None, metavar="MB", help="memory limit in MB")
    p.add_argument("--planner", choices=PLANNERS, default="native", help="which planner (default: native)")
    p.add_argument("--no-symmetry", action="store_true", help="native: search without group-symmetry reduction")
    p.add_argument("--search", choices=SEARCHES, default="auto",
                   help="native: auto (the symmetry quotient first, then the complete search), or one search "
                        "space (quotient still falls back to the complete lazy search when it fails)")
    p.add_argument("--json", action="store_true", help="print a JSON summary instead of the plan")
    p.add_argument("--emit", choices=("recipe", "pddl-plan"), default="recipe", help="how the plan is printed")
    p.add_argument("-o", "--output", help="write the plan here (default: stdout)")
    add_format_option(p)
    p.set_defaults(run=run)


def run(args) -> int:
    result, code = compile_and_report(args, quiet_json=True)  # one JSON document: the diagnostics, or E0405/E0703 below
    if code != 0:
        return code
    program = result.program
    if not program.goals:
        return no_goal(result, args, "nothing to plan for")  # E0405
    outcome = plan_with(program, args)
    if isinstance(outcome, str):
        print(f"error: {outcome}", file=sys.stderr)
        return EXIT_USER_ERROR
    summary, steps = outcome
    if args.json:
        return write_output(dump_json(summary) + "\n", args.output)
    if steps is None and summary["status"] == "unsolvable":
        return unsolvable(result, args, summary["message"], summary.get("unreachable", ()))  # E0703
    if steps is None:
        print(f"error: no plan: {summary['message']}", file=sys.stderr)
        return EXIT_USER_ERROR
    print(f"plan: {len(steps)} step{'' if len(steps) == 1 else 's'} ({summary['planner']}, {summary['time_s']:.3f} s)", file=sys.stderr)
    return write_output(driver.render_plan(program, steps, args.emit), args.output)


def request_of(args) -> PlanRequest:
    """The planning request of a command line (`plan`'s options; others take the defaults)."""
    return PlanRequest(planner=getattr(args, "planner", "native"), optimal=bool(getattr(args, "optimal", False)),
                       time_limit=getattr(args, "time_limit", None),
                       memory_limit_mb=getattr(args, "memory_limit", None),
                       symmetry=not getattr(args, "no_symmetry", False), search=getattr(args, "search", "auto"))


def plan_with(program, args):
    """(summary dict, steps or None), or an error message string (driver.plan)."""
    return driver.plan(program, request_of(args))
