"""`abplc check FILE…`: check files named together as one program (a blueprint and its recipe)."""

from __future__ import annotations

import sys

from .common import EXIT_OK, EXIT_USER_ERROR, add_format_option, compile_and_report


def register(subparsers) -> None:
    p = subparsers.add_parser("check", help="check ABPL files (named together they form one program)",
                              description="Check ABPL files. Files named together form one program, so "
                              "`abplc check blueprint.abpl recipe.abpl` checks a recipe against its blueprint.")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--execute", action="store_true",
                   help="also execute the recipe from the initial state and report the first step that fails")
    add_format_option(p)
    p.set_defaults(run=run)


def run(args) -> int:
    result, code = compile_and_report(args)
    if code != EXIT_OK:
        return code
    if args.execute:
        return _execute(result, args)
    if args.format == "text":
        program = result.program
        counts = [
            (len(result.modules), "file"), (len(program.types), "type"), (len(program.objects) - 1, "object"),
            (len(program.variables), "state variable"), (len(program.actions), "action"), (len(program.goals), "goal"),
            (len(program.steps), "step"),
        ]
        print("ok: " + ", ".join(f"{n} {word}{'s' if n != 1 else ''}" for n, word in counts), file=sys.stderr)
    return EXIT_OK


def _execute(result, args) -> int:
    from ..planner.validate import validate_steps  # the recipe executor

    report = validate_steps(result.program)
    print(report.render(result.sources))
    return EXIT_OK if report.ok else EXIT_USER_ERROR
