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
import errno
import importlib
import json
import os
import sys
import traceback

from . import __version__
from .commands.common import EXIT_BAD_USAGE, EXIT_INTERNAL, EXIT_USER_ERROR
from .commands.limits import LimitExceeded, check_limits, enforced

SUBCOMMANDS = ("check", "fmt", "plan", "lsp", "explain")


def _subcommand_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="abplc", description=__doc__.split("\n\n")[0])
    p.add_argument("--version", action="version", version=f"abplc {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMANDS:
        importlib.import_module(f"abpl.commands.{name}").register(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return _main(argv)
    except SystemExit as exc:  # argparse: --help (0) or a bad command line (2)
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_USAGE
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except LimitExceeded as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except OSError as exc:
        if exc.errno not in _OUTPUT_ERRNOS:
            return _internal_error(exc, argv)
        # stdout closed early (`abplc … | head -1`) or a full disk: the output is incomplete
        _discard_stdout()
        print(f"error: cannot write the output: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except Exception as exc:  # noqa: BLE001 — the one place internal errors are caught
        return _internal_error(exc, argv)


_OUTPUT_ERRNOS = (errno.EPIPE, errno.ENOSPC, errno.EDQUOT, errno.EFBIG)


def _discard_stdout() -> None:
    """Point stdout at /dev/null, so that flushing what is left at exit does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


def _internal_error(exc: BaseException, argv: list[str]) -> int:
    message = f"internal compiler error: {type(exc).__name__}: {exc}"
    if _wants_json(argv):
        print(json.dumps({"diagnostics": [], "errors": 0, "warnings": 0,
                          "internal_error": {"exception": type(exc).__name__, "message": str(exc)}},
                         indent=2, sort_keys=True))
    print(f"error: {message}", file=sys.stderr)
    print("note: this is a bug in abplc, not in your input; please file an issue with the input and this message",
          file=sys.stderr)
    if os.environ.get("ABPL_BACKTRACE"):
        traceback.print_exception(exc)
    else:
        print("note: run with ABPL_BACKTRACE=1 for a backtrace", file=sys.stderr)
    return EXIT_INTERNAL


def _wants_json(argv: list[str]) -> bool:
    """Whether the command line asks for JSON output (read from the words, since the error
    may come before or while they are parsed)."""
    for i, word in enumerate(argv):
        if word in ("--format=json", "--json") or (word == "--format" and argv[i + 1:i + 2] == ["json"]):
            return True
    return False


def _main(argv: list[str]) -> int:
    if argv and argv[0] in SUBCOMMANDS or not argv or argv[0] in ("-h", "--help", "--version"):
        parser = _subcommand_parser()
        args = parser.parse_args(argv)
        if getattr(args, "run", None) is None:
            parser.print_help()
            return EXIT_BAD_USAGE if not argv else 0
        return _run(parser, args, args.run)
    from .commands import emit

    parser = emit.parser()
    args = parser.parse_args(argv)
    return _run(parser, args, emit.run)


def _run(parser: argparse.ArgumentParser, args, run) -> int:
    """Run a command under its --time-limit and --memory-limit, which cover every stage."""
    problem = check_limits(args)
    if problem is not None:
        parser.error(problem)
    with enforced(getattr(args, "time_limit", None), getattr(args, "memory_limit", None)):
        code = run(args)
        sys.stdout.flush()  # a closed or full stdout is reported here, not at exit
    return code


if __name__ == "__main__":
    sys.exit(main())
