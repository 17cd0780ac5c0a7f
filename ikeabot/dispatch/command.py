"""`ikeabot dispatch BLUEPRINT RECIPE [--json]`: run a recipe on the robot team.

Exit codes: 0 every step executed, 1 a compile error or a step that can
never become executable (the report says which and why), as in ikeabot.cli.
"""
from __future__ import annotations

import json
import sys

EXIT_OK, EXIT_USER = 0, 1


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "dispatch", help="run a recipe on the robot team (discrete-event simulation)",
        description="Dispatcher (paper Sections VI and VIII): runs the recipe's steps on the blueprint's robots, "
                    "team actions first, and prints each robot's timeline and the makespan, or which step can "
                    "never become executable and which precondition is false.")
    p.add_argument("blueprint", help="ABPL blueprint")
    p.add_argument("recipe", help="ABPL recipe (steps) for the blueprint")
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    p.add_argument("--duration", action="append", metavar="PATTERN=SECONDS", default=[],
                   help="override the duration of actions whose name matches PATTERN (fnmatch); repeatable")
    p.set_defaults(func=run)


def compile_program(blueprint: str, recipe: str):
    """The compiled program, or (None, error lines)."""
    from abpl.driver import compile_paths

    result = compile_paths([blueprint, recipe])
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


def run(args) -> int:
    from .durations import DurationTable
    from .execute import dispatch

    try:
        durations = DurationTable().with_overrides(DurationTable.parse(getattr(args, "duration", [])))
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USER
    program, problems = compile_program(args.blueprint, args.recipe)
    if program is None:
        for line in problems:
            print(f"error: {line}", file=sys.stderr)
        return EXIT_USER
    result = dispatch(program, durations=durations)
    if args.json:
        print(json.dumps(result.to_json(), indent=2, sort_keys=True))
    else:
        print(result.timeline.render())
    if result.failure is not None:
        print(result.failure.render(), file=sys.stderr)
        return EXIT_USER
    return EXIT_OK
