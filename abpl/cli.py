"""`abplc`: the command line of the ABPL compiler.

    abplc check FILE…                 check files named together as one program
    abplc FILE… --emit ast|ir|pddl|recipe [-o OUT]
    abplc FILE… --plan-file PLAN      map an external planner's plan back to ABPL
    abplc fmt FILE… [--check]         canonical formatting
    abplc plan FILE… [--optimal]      the native planner (or --planner fd|pyperplan)
    abplc lsp                         the language server, over stdio
    abplc explain [CODE]              diagnostic codes

Exit codes: 0 clean, 1 errors in the user's input, 2 bad command line,
3 internal compiler error.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback

from . import __version__
from .commands.common import EXIT_BAD_USAGE, EXIT_INTERNAL

SUBCOMMANDS = ("check", "fmt", "plan", "lsp", "explain")


def _subcommand_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="abplc", description=__doc__.split("\n\n")[0])
    p.add_argument("--version", action="version", version=f"abplc {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        module = _command_module(name)
        if module is not None:
            module.register(sub)
    return p


def _command_module(name: str):
    try:
        return importlib.import_module(f"abpl.commands.{name}")
    except ModuleNotFoundError as exc:
        if exc.name == f"abpl.commands.{name}":
            return None  # a subcommand not part of this build
        raise


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return _main(argv)
    except SystemExit as exc:  # argparse: --help (0) or a bad command line (2)
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_USAGE
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # noqa: BLE001 — the one place internal errors are caught
        print(f"error: internal compiler error: {type(exc).__name__}: {exc}", file=sys.stderr)
        print("note: this is a bug in abplc, not in your input; please file an issue with the input and this message",
              file=sys.stderr)
        if os.environ.get("ABPL_BACKTRACE"):
            traceback.print_exc()
        else:
            print("note: run with ABPL_BACKTRACE=1 for a backtrace", file=sys.stderr)
        return EXIT_INTERNAL


def _main(argv: list[str]) -> int:
    if argv and argv[0] in SUBCOMMANDS or not argv or argv[0] in ("-h", "--help", "--version"):
        parser = _subcommand_parser()
        args = parser.parse_args(argv)
        if getattr(args, "run", None) is None:
            parser.print_help()
            return EXIT_BAD_USAGE if not argv else 0
        return args.run(args)
    from .commands import emit

    args = emit.parser().parse_args(argv)
    return emit.run(args)


if __name__ == "__main__":
    sys.exit(main())
