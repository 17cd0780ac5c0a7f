"""`abplc check FILE…`: check files named together as one program (a blueprint and its recipe)."""

from __future__ import annotations

import sys

from .common import EXIT_BAD_USAGE, EXIT_OK, EXIT_USER_ERROR, add_format_option, compile_and_report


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
    try:
        from ..planner.validate import validate_steps  # the recipe executor
    except ModuleNotFoundError as exc:
        if exc.name not in ("abpl.planner", "abpl.planner.validate"):
            raise  # a module the executor itself needs is missing: a real internal error
        print("error: `--execute` needs the recipe executor (abpl.planner.validate), which is not part of this build",
              file=sys.stderr)
        print("note: the files were checked without errors; run `abplc check` without `--execute` to check only",
              file=sys.stderr)
        return EXIT_BAD_USAGE
    except ImportError as exc:  # the module exists but has no `validate_steps` (yet)
        print(f"error: `--execute` is unavailable: the recipe executor cannot be loaded ({exc})", file=sys.stderr)
        return EXIT_BAD_USAGE

    report = validate_steps(result.program)
    print(report.render(result.sources) if hasattr(report, "render") else str(report))
    return EXIT_OK if getattr(report, "ok", False) else EXIT_USER_ERROR
