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

from .common import EXIT_USER_ERROR, add_format_option, compile_and_report, dump_json, write_output
from .emit_backends import no_goal, unsolvable

PLANNERS = ("native", "fd", "pyperplan")


def register(subparsers) -> None:
    p = subparsers.add_parser("plan", help="find a plan (native planner, Fast Downward or pyperplan)",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--optimal", action="store_true", help="shortest plan (A* with h_max; fd: seq-opt-lmcut)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S", help="time limit in seconds")
    p.add_argument("--memory-limit", type=float, default=None, metavar="MB", help="memory limit in MB")
    p.add_argument("--planner", choices=PLANNERS, default="native", help="which planner (default: native)")
    p.add_argument("--no-symmetry", action="store_true", help="native: search without group-symmetry reduction")
    p.add_argument("--search", choices=("auto", "quotient", "ground", "lazy"), default="auto",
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
    return write_output(render_plan(program, steps, args.emit), args.output)


def render_plan(program, steps, emit: str) -> str:
    if emit == "pddl-plan":
        from ..backends.pddl import write_pddl_plan

        return write_pddl_plan(program, steps)
    from ..backends.recipe import emit_recipe
    from ..planner.partial_order import deorder

    return emit_recipe(program, steps, deorder(program, steps))


def plan_with(program, args):
    """(summary dict, steps or None), or an error message string."""
    from ..planner.task import step_text
    from ..planner.validate import execute_plan

    planner = getattr(args, "planner", "native")
    if planner == "native":
        from ..planner.planner import plan
        from ..planner.search import SearchConfig

        cfg = SearchConfig(optimal=args.optimal, time_limit=args.time_limit, memory_limit_mb=args.memory_limit,
                           symmetry=not getattr(args, "no_symmetry", False))
        res = plan(program, cfg, mode=getattr(args, "search", "auto"))
        steps = res.plan
        summary = {"planner": "native", "status": res.status, "solved": res.solved, "mode": res.mode,
                   "expanded": res.expanded, "generated": res.generated, "evaluated": res.evaluated,
                   "time_s": round(res.time_s, 6), "message": res.message, "unreachable": list(res.unreachable),
                   "optimal": bool(args.optimal)}
    else:
        from ..backends.pddl import PddlUnsupported, PlanFileError, emit_pddl, read_pddl_plan
        from ..planner.external import run_fast_downward, run_pyperplan

        profile = "adl" if planner == "fd" else "strips"
        try:
            domain, problem = emit_pddl(program, profile)
        except PddlUnsupported as exc:
            return f"the {profile} PDDL profile cannot express this program: {exc}"
        timeout = args.time_limit if args.time_limit is not None else 600.0
        if planner == "fd":
            ext = run_fast_downward(domain, problem, "seq-opt-lmcut" if args.optimal else "lama-first", timeout,
                                    int(args.memory_limit) if args.memory_limit else None)
        else:
            ext = run_pyperplan(domain, problem, "astar" if args.optimal else "gbf",
                                "hmax" if args.optimal else "hff", timeout)
        steps = None
        if ext.plan_text is not None:
            try:
                steps = read_pddl_plan(program, ext.plan_text, profile)
            except PlanFileError as exc:
                return f"cannot read the plan of {ext.planner}: {exc}"
        summary = {"planner": ext.planner, "status": ext.status, "solved": steps is not None,
                   "time_s": round(ext.time_s, 6), "message": ext.message, "optimal": bool(args.optimal)}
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


