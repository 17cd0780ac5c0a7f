"""`ikeabot dispatch BLUEPRINT RECIPE [--team T] [-o OUT] [--json] ...`: run a recipe on the robot team.

Exit codes: 0 every step executed, 1 a bad input (compile error, bad team
file, bad option value) or a step that can never become executable (the report
says which and why), 3 an internal error (ikeabot.cli).
"""
from __future__ import annotations

import json
import sys

EXIT_OK, EXIT_USER = 0, 1


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "dispatch", help="run a recipe on the robot team (timed executor, in process or distributed)",
        description="Dispatcher (paper Sections VI and VIII): runs the recipe's steps on the team, binding any idle "
                    "robot that may do a step (team actions first), and prints each robot's timeline and the "
                    "makespan, or which step can never become executable and why.")
    p.add_argument("blueprint", help="ABPL blueprint")
    p.add_argument("recipe", help="ABPL recipe (steps) for the blueprint")
    add_run_options(p)
    p.add_argument("-o", "--output", metavar="OUT", help="write OUT/schedule.json and OUT/schedule.png")
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    p.add_argument("--distributed", action="store_true",
                   help="every robot its own process with its own dispatcher, agreeing over Zenoh (loopback)")
    p.add_argument("--time-scale", type=float, default=0.01, metavar="S",
                   help="--distributed: wall seconds per schedule second (default 0.01)")
    p.set_defaults(func=run)
    from ikeabot.trials.command import register as register_trials
    register_trials(subparsers)


def add_run_options(p) -> None:
    p.add_argument("--team", metavar="TEAM.yaml", help="the team file (default: the blueprint's robots)")
    p.add_argument("--duration", action="append", metavar="PATTERN=SECONDS", default=[],
                   help="override the duration of actions whose name matches PATTERN (fnmatch); repeatable")
    p.add_argument("--keep-robots", action="store_true", help="every step keeps the robots the recipe names")
    p.add_argument("--kill", action="append", metavar="ROBOT@SECONDS", default=[],
                   help="stop ROBOT for good at SECONDS of schedule time; repeatable")
    p.add_argument("--max-attempts", type=int, default=3, metavar="N",
                   help="attempts of a failed step before re-planning (default 3)")
    p.add_argument("--max-replans", type=int, default=2, metavar="N", help="re-plans per run (default 2)")
    p.add_argument("--faults", metavar="paper|none", default="none",
                   help="timed executor: fail steps at the paper's rates (seeded by --seed)")
    p.add_argument("--seed", type=int, default=0, help="seed of the fault model")
    p.add_argument("--priority", choices=("critical", "paper"), default="critical",
                   help="which eligible step gets robots first: critical (default: the longest remaining path "
                        "first, team actions first among equals) or paper (team actions always first)")


def parse_kills(items) -> list[tuple[str, float]]:
    out = []
    for text in items or []:
        name, sep, value = text.rpartition("@")
        try:
            t = float(value)
        except ValueError:
            t = None
        if not sep or not name or t is None or t < 0:
            raise ValueError(f"--kill {text!r}: expected ROBOT@SECONDS, e.g. 'robot[1]@30'")
        out.append((name, t))
    return out


def compile_program(blueprint: str, recipe: str, team=None):
    """The compiled program, or (None, error lines). With a team, robots it names that the blueprint
    does not declare are added to it (`object NAME(TYPE) {}`)."""
    from abpl.driver import compile_paths
    from abpl.semantics.imports import read_disk

    from .team import TeamError, team_declarations

    extra = ""
    if team is not None:
        base = compile_paths([blueprint])
        if base.ok and base.program is not None:
            try:
                extra = team_declarations(team, base.program)
            except TeamError as exc:
                return None, [str(exc)]

    def read(path: str) -> str:
        text = read_disk(path)
        return text + "\n" + extra + "\n" if extra and path == blueprint else text

    result = compile_paths([blueprint, recipe], read=read)
    if not result.ok or result.program is None:
        lines = []
        for d in result.errors:
            span = getattr(d, "span", None) or getattr(getattr(d, "primary", None), "span", None)
            where = f"{span.file}:{span.line}:{span.col}: " if span is not None and hasattr(span, "line") else ""
            lines.append(f"{where}{d.message}")
        return None, lines or [f"cannot compile {blueprint} and {recipe}"]
    if not result.program.steps:
        return None, [f"{recipe}: the recipe has no steps"]
    return result.program, []


def prepare(args):
    """(program, team, durations, kills, faults) from the options, or raise ValueError with the message."""
    from .durations import DurationTable
    from .team import Team, load_team
    from .timed import FaultModel

    durations = DurationTable().with_overrides(DurationTable.parse(getattr(args, "duration", [])))
    kills = parse_kills(getattr(args, "kill", []))
    if args.max_attempts < 1:
        raise ValueError(f"--max-attempts {args.max_attempts}: expected at least 1")
    if args.max_replans < 0:
        raise ValueError(f"--max-replans {args.max_replans}: expected 0 or more")
    if args.faults not in ("paper", "none"):
        raise ValueError(f"--faults {args.faults!r}: expected paper or none")
    team = load_team(args.team) if getattr(args, "team", None) else None
    program, problems = compile_program(args.blueprint, args.recipe, team)
    if program is None:
        raise ValueError("\n".join(problems))
    if team is None:
        team = Team.from_program(program)
    if not team.robots:
        raise ValueError(f"{args.blueprint}: the blueprint has no robot objects and no --team was given")
    faults = FaultModel.paper(args.seed) if args.faults == "paper" else None
    return program, team, durations, kills, faults


def run(args) -> int:
    from .execute import dispatch

    try:
        program, team, durations, kills, faults = prepare(args)
    except ValueError as exc:
        for line in str(exc).splitlines():
            print(f"error: {line}", file=sys.stderr)
        return EXIT_USER
    try:
        if getattr(args, "distributed", False):
            if args.time_scale <= 0:
                raise ValueError(f"--time-scale {args.time_scale}: expected a positive number")
            from .distributed.launch import dispatch_distributed
            result = dispatch_distributed(args.blueprint, args.recipe, getattr(args, "team", None), program, team,
                                          durations, kills, faults, args.keep_robots, args.max_attempts,
                                          args.max_replans, args.time_scale, args.seed,
                                          priority=getattr(args, "priority", "critical"))
        else:
            result = dispatch(program, durations=durations, team=team, keep_robots=args.keep_robots, kills=kills,
                              faults=faults, max_attempts=args.max_attempts, max_replans=args.max_replans,
                              priority=getattr(args, "priority", "critical"))
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USER
    if args.output:
        from .schedule import write_schedule
        write_schedule(result, args.output)
    if args.json:
        print(json.dumps(result.to_json(), indent=2, sort_keys=True))
    else:
        print(result.timeline.render())
        if result.critical_path:
            print(f"critical path: {result.critical_path:g} s")
        notes = [e for e in result.events if e["event"] in ("failed", "robot_stopped", "replan", "replan_failed")]
        for e in notes:
            what = e["event"].replace("_", " ")
            step = f" step {e['step']}" if "step" in e else ""
            who = f" ({', '.join(e['robots'])})" if e.get("robots") else ""
            print(f"  t = {e['t']:g} s: {what}{step}{who}" + (f": {e['cause']}" if e.get("cause") else ""))
    if result.failure is not None:
        print(result.failure.render(), file=sys.stderr)
        return EXIT_USER
    return EXIT_OK
