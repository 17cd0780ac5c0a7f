"""`abplc FILE… --emit ast|ir|pddl|recipe [-o OUT]` and `abplc FILE… --plan-file P`."""

from __future__ import annotations

import argparse

from .common import EXIT_OK, add_format_option, compile_and_report, dump_json, write_output

FRONT_END = ("ast", "ir")
BACKENDS = ("pddl", "recipe")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="abplc",
        description="Compile ABPL files (named together they form one program).",
        epilog="subcommands: check, fmt, plan, lsp, explain (abplc SUBCOMMAND --help)",
    )
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--emit", choices=FRONT_END + BACKENDS, help="what to produce (default: only check)")
    p.add_argument("-o", "--output", help="output file (ast, ir, recipe) or directory (pddl); default stdout or ./pddl")
    p.add_argument("--pddl-profile", choices=("adl", "strips"), default="adl", help="PDDL dialect (default: adl)")
    p.add_argument("--plan-file", metavar="P", help="read a PDDL plan found by an external planner and print it as an ABPL recipe")
    p.add_argument("--optimal", action="store_true", help="with --emit recipe: plan optimally")
    p.add_argument("--time-limit", type=float, default=None, help="planning time limit in seconds")
    p.add_argument("--memory-limit", type=float, default=None, help="planning memory limit in MB")
    add_format_option(p)
    return p


def run(args) -> int:
    result, code = compile_and_report(args, quiet_json=True)
    if code != EXIT_OK:
        return code
    if args.plan_file:
        from .emit_backends import plan_file

        return plan_file(result, args.plan_file, args)
    if args.emit is None:
        return EXIT_OK
    if args.emit == "ast":
        return write_output(dump_json([m.to_json() for m in result.modules]) + "\n", args.output)
    if args.emit == "ir":
        return write_output(result.program.dumps() + "\n", args.output)
    from .emit_backends import EMITTERS

    return EMITTERS[args.emit](result, args)
