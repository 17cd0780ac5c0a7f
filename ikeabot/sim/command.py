"""`ikeabot simulate BLUEPRINT RECIPE [--assembly assembly.json] [--spec parts.yaml] [--json] [--save-xml F]`.

Dispatches the recipe (ikeabot.dispatch), executes the steps in MuJoCo and
checks the assembled furniture physically. Exit codes: 0 every check passed,
1 a problem with the input, a step that cannot run, or a failed check.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

EXIT_OK, EXIT_USER = 0, 1


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate", help="execute a recipe in MuJoCo and check the assembled result",
        description="Runs the dispatcher on the recipe, replays every executed step in a MuJoCo scene of the kit "
                    "(parts scattered on the floor, pick-ups, hand-offs, attachments welded at the mated hole "
                    "frames, the flip about a virtual hinge) and checks that the parts sit at their mated poses "
                    "and the furniture stands upright and stable.")
    p.add_argument("blueprint", help="ABPL blueprint")
    p.add_argument("recipe", help="ABPL recipe for the blueprint")
    p.add_argument("--assembly", help="assembly.json from `ikeabot preplan` (target poses and matings)")
    p.add_argument("--spec", help="part specification (Listing 1 YAML) for the part shapes and holes; "
                                  "default: the built-in Lack table kit")
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    p.add_argument("--save-xml", metavar="FILE", help="write the MJCF scene (initial state) to FILE")
    p.set_defaults(func=run)


def run(args) -> int:
    from ikeabot.dispatch.command import compile_program

    from .execute import simulate
    from .kit import KitError, kit_from_spec, lack_kit, load_assembly

    def fail(lines) -> int:
        for line in lines:
            print(f"error: {line}", file=sys.stderr)
        return EXIT_USER

    program, problems = compile_program(args.blueprint, args.recipe)
    if program is None:
        return fail(problems)
    try:
        kit = kit_from_spec(args.spec) if getattr(args, "spec", None) else lack_kit()
        if getattr(args, "assembly", None):
            kit = load_assembly(args.assembly, kit)
        elif getattr(args, "spec", None):
            return fail(["--spec needs --assembly (the preplanner's assembly.json) for the target assembly"])
        result = simulate(program, kit)
    except KitError as exc:
        return fail(exc.problems)
    if getattr(args, "save_xml", None):
        Path(args.save_xml).write_text(result.xml, encoding="utf-8")
    if args.json:
        print(json.dumps(result.to_json(), indent=2, sort_keys=True))
    else:
        print(result.render())
    if not result.ok:
        if result.report:
            print(result.report, file=sys.stderr)
        for c in result.checks:
            if not c.ok:
                print(f"error: check failed: {c.name}: {c.detail}", file=sys.stderr)
        return EXIT_USER
    return EXIT_OK
