"""The ``ikeabot`` command line.

Subcommands register themselves through a function ``register(subparsers)``
that adds a parser and sets ``func`` (``func(args) -> int``). This file
registers ``preplan`` and ``import-ikea-env``; other packages add theirs by
exposing ``register`` in one of the modules listed in ``PLUGIN_MODULES``
(e.g. ``ikeabot.dispatch.cli`` for a future ``dispatch`` subcommand).

Exit codes: 0 success, 1 a problem with the user's input (one line per
problem on stderr), 3 an internal error (reported as such, no traceback
unless IKEABOT_DEBUG is set).
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib
import os
import sys
from pathlib import Path

PLUGIN_MODULES = ("ikeabot.dispatch.cli", "ikeabot.sim.cli", "ikeabot.assemble.command")
EXIT_OK, EXIT_USER, EXIT_INTERNAL = 0, 1, 3


class UserError(Exception):
    def __init__(self, problems):
        super().__init__("\n".join(problems))
        self.problems = list(problems)


POSITIVE_PARAMS = ("time_limit_s", "max_nodes")
"""Scoring parameters that must be > 0 (the others are >= 0)."""
BOOL_WORDS = {"1": True, "true": True, "yes": True, "on": True, "0": False, "false": False, "no": False, "off": False}


def _parse_overrides(items):
    import difflib
    import math
    from .preplan.score import ScoringParams
    fields = {f.name: f for f in dataclasses.fields(ScoringParams)}
    out = {}
    problems = []
    for item in items or []:
        name, eq, value = item.partition("=")
        name = name.strip()
        if not eq:
            problems.append(f"--param {item!r}: expected NAME=VALUE")
            continue
        if name not in fields:
            close = difflib.get_close_matches(name, sorted(fields), n=1, cutoff=0.6)
            problems.append(f"--param {item!r}: no scoring parameter {name!r}"
                            + (f"; did you mean {close[0]!r}?" if close else
                               f"; expected one of {', '.join(sorted(fields))}"))
            continue
        typ = type(getattr(ScoringParams(), name))
        if typ is bool:
            if value.strip().lower() not in BOOL_WORDS:
                problems.append(f"--param {item!r}: expected true or false")
                continue
            out[name] = BOOL_WORDS[value.strip().lower()]
            continue
        try:
            number = typ(value)
        except ValueError:
            problems.append(f"--param {item!r}: expected {'a whole number' if typ is int else 'a number'}")
            continue
        if not math.isfinite(number) or number < 0 or (name in POSITIVE_PARAMS and number == 0):
            problems.append(f"--param {item!r}: expected a {'positive' if name in POSITIVE_PARAMS else 'non-negative'} "
                            "finite number")
            continue
        out[name] = number
    if problems:
        raise UserError(problems)
    return out


POST_SEARCH_S = 30.0
"""Time allowed, beyond the search's own limit (time_limit_s), for everything else a
preplan run computes (loading meshes, the resting pose, rendering): the whole run is
stopped with a clear message after time_limit_s + max(POST_SEARCH_S, time_limit_s / 2)."""


def cmd_preplan(args) -> int:
    from .preplan.blueprint import generate_blueprint
    from .preplan.errors import InfeasibleError
    from .preplan.output import OutputError, check_output_dir, write_outputs
    from .preplan.score import ScoringParams, params_for
    from .preplan.search import plan_assembly
    from .preplan.build import plan_build

    from abpl.commands.limits import LimitExceeded, enforced

    overrides = _parse_overrides(args.param)
    limit = overrides.get("time_limit_s", ScoringParams().time_limit_s)
    try:
        # the spec may set time_limit_s too: the hard limit is set again once it is read
        with enforced(limit + max(POST_SEARCH_S, limit / 2), None):
            kit = _load(args.spec)
            params = params_for(kit, ScoringParams(), overrides)
        limit = params.time_limit_s
        with enforced(limit + max(POST_SEARCH_S, limit / 2), None):
            check_output_dir(Path(args.output), ("blueprint.abpl", "assembly.json")
                             + (() if args.no_render else ("assembly.png",)))
            progress = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
            try:
                result = plan_assembly(kit, params, progress)
                build = plan_build(kit, result.best)
            except InfeasibleError as exc:
                raise UserError(exc.problems) from None
            text = generate_blueprint(kit, result.best, build, spec_name=Path(args.spec).name, score=-result.best.cost)
            data = write_outputs(args.output, kit, result, build, text, render=not args.no_render)
    except LimitExceeded as exc:
        raise UserError([f"{args.spec}: {exc} (the search's limit time_limit_s is {limit:g} s; the run as a whole "
                         f"gets {max(POST_SEARCH_S, limit / 2):g} s more); nothing was written"]) from None
    except OutputError as exc:
        raise UserError([str(exc) + "; nothing was written"]) from None
    if args.check:
        from .preplan.output import check_blueprint
        errors = check_blueprint(Path(args.output) / "blueprint.abpl")
        if errors:
            # a generated blueprint that does not compile is a bug here, not the user's
            raise RuntimeError("the generated blueprint does not compile: " + "; ".join(errors))
        elif not args.quiet:
            print("preplan: blueprint compiles (abpl.driver)", file=sys.stderr)
    if not args.quiet:
        print(f"preplan: {len(data['parts'])} parts, {len(data['matings'])} matings, score "
              f"{data['score']:.4f}, {result.plausible} plausible assemblies, {result.nodes} nodes, "
              f"{result.time_s:.3f} s{'' if result.complete else ' (search budget exhausted)'}",
              file=sys.stderr)
        b = data.get("build", {})
        if not b.get("feasible", True):
            print(f"preplan: note: {b.get('reason')} (built as the base part lies at the start)", file=sys.stderr)
        elif data.get("reorientation"):
            print(f"preplan: built with up {b.get('base_up')} in the base part's frame, then "
                  f"{'flipped' if data['reorientation'] == 'flip' else 'stood upright'}"
                  + (f" before attaching {', '.join(b['after_reorientation'])}" if b.get("after_reorientation") else ""),
                  file=sys.stderr)
        print(f"preplan: wrote {Path(args.output) / 'blueprint.abpl'}, assembly.json"
              + ("" if args.no_render else ", assembly.png"), file=sys.stderr)
    return EXIT_OK


def _load(spec):
    from .preplan.errors import SpecError
    from .preplan.spec import load_kit
    try:
        return load_kit(spec)
    except SpecError as exc:
        raise UserError(exc.problems) from None


def cmd_import_ikea_env(args) -> int:
    from .preplan.ikea_env import IkeaEnvError, convert_model
    try:
        convert_model(args.model, args.output)
    except IkeaEnvError as exc:
        raise UserError(exc.problems) from None
    if not args.quiet:
        print(f"import-ikea-env: wrote {args.output}", file=sys.stderr)
    return EXIT_OK


def register_preplan(sub):
    p = sub.add_parser("preplan", help="deduce how parts fit together and write an ABPL blueprint",
                       description="Geometric preplanner (paper Section IV): reads a part specification "
                                   "(Listing 1 YAML) and writes OUT/blueprint.abpl, OUT/assembly.json and "
                                   "OUT/assembly.png.")
    p.add_argument("spec", help="part specification (YAML)")
    p.add_argument("-o", "--output", required=True, help="output directory")
    p.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="override a scoring parameter (see docs/preplanner.md); repeatable")
    p.add_argument("--no-render", action="store_true", help="do not write assembly.png")
    p.add_argument("--check", action="store_true", help="compile the blueprint with the ABPL compiler")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress or summary on stderr")
    p.set_defaults(func=cmd_preplan)


def register_import_ikea_env(sub):
    p = sub.add_parser("import-ikea-env", help="convert an IKEA Furniture Assembly Environment model to a part spec",
                       description="Converts a MuJoCo model of the IKEA furniture benchmark to a part "
                                   "specification: connection sites become holes, colliders the geometry.")
    p.add_argument("model", help="MuJoCo XML model (objects/*.xml)")
    p.add_argument("-o", "--output", required=True, help="part specification to write (YAML)")
    p.add_argument("-q", "--quiet", action="store_true")
    p.set_defaults(func=cmd_import_ikea_env)


REGISTRARS = [register_preplan, register_import_ikea_env]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ikeabot", description="IkeaBot furniture-assembly toolchain")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for reg in REGISTRARS:
        reg(sub)
    for mod in PLUGIN_MODULES:  # part of the package: one that fails to import is a bug, not skipped
        importlib.import_module(mod).register(sub)
    return parser


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(argv)  # SystemExit (--help, a bad command line) passes through
        return int(args.func(args) or 0)
    except UserError as exc:
        for line in exc.problems:
            print(f"error: {line}", file=sys.stderr)
        return EXIT_USER
    except KeyboardInterrupt:
        print("ikeabot: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the one place internal errors are caught
        if os.environ.get("IKEABOT_DEBUG"):
            raise
        print(f"ikeabot: internal error ({type(exc).__name__}: {exc}); this is a bug in ikeabot, "
              f"rerun with IKEABOT_DEBUG=1 for a traceback", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
