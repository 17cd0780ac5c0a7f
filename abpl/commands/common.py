"""What the subcommands share: compiling the named files and reporting diagnostics."""

from __future__ import annotations

import json
import os
import sys

from ..diagnostics.render_json import render_json
from ..diagnostics.render_text import render_all
from ..driver import CompileResult, compile_paths

EXIT_OK = 0
EXIT_USER_ERROR = 1
EXIT_BAD_USAGE = 2
EXIT_INTERNAL = 3


DEFAULT_MAX_ERRORS = 50


def add_format_option(parser) -> None:
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="how diagnostics are printed (default: text)")
    parser.add_argument("--color", choices=("auto", "always", "never"), default="auto", help="colour text diagnostics")
    add_max_errors_option(parser)


def add_max_errors_option(parser) -> None:
    parser.add_argument("--max-errors", type=_count, default=DEFAULT_MAX_ERRORS, metavar="N",
                        help=f"print at most N diagnostics as text, then how many more there are "
                             f"(default {DEFAULT_MAX_ERRORS}; 0: all)")


def _count(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return value


def report(result: CompileResult, args, stream=None) -> None:
    """Print the diagnostics of a compilation (text on stderr, or JSON on stdout)."""
    if getattr(args, "format", "text") == "json":
        print(render_json(result.diagnostics), file=stream or sys.stdout)
        return
    if not result.diagnostics:
        return
    stream = stream or sys.stderr
    color = {"always": True, "never": False}.get(getattr(args, "color", "auto"), stream.isatty())
    print(render_all(result.diagnostics, result.sources, color=color,
                     max_shown=getattr(args, "max_errors", DEFAULT_MAX_ERRORS) or None), file=stream)


def compile_and_report(args, quiet_json: bool = False) -> tuple[CompileResult, int]:
    result = compile_paths(args.files)
    if not (quiet_json and getattr(args, "format", "text") == "json" and result.ok):
        report(result, args)
    return result, (EXIT_OK if result.ok else EXIT_USER_ERROR)


def program_error(code, message: str, result: CompileResult, args, label: str = "", notes=(), help=None,
                  path: str | None = None) -> int:
    """Report an error about the program as a whole (no goal, no solution) or about a file that
    is not ABPL (a plan file): a diagnostic at the start of `path` (default: the first file
    named), printed like the others (text on stderr or JSON on stdout). Returns EXIT_USER_ERROR."""
    from ..diagnostics.diagnostic import error
    from ..diagnostics.span import SourceFile
    from dataclasses import replace

    where = path or (args.files[0] if getattr(args, "files", None) else "<input>")
    diagnostic = error(code, message, SourceFile(where, "").span(0, 0), label, notes=tuple(notes), help=help)
    # no source line is shown: the diagnostic is about the file as a whole
    report(replace(result, diagnostics=(diagnostic,), sources={}), args)
    return EXIT_USER_ERROR


def dump_json(value) -> str:
    return json.dumps(value, indent=2, sort_keys=True)


def write_output(text: str, output: str | None) -> int:
    """Write `text` to the file `output` (creating its missing folders), or to stdout for None or `-`."""
    if output in (None, "-"):
        sys.stdout.write(text)
        return EXIT_OK
    try:
        parent = os.path.dirname(output)
        if parent:
            os.makedirs(parent, exist_ok=True)
        with open(output, "w", encoding="utf-8") as handle:
            handle.write(text)
    except OSError as exc:
        print(f"error: cannot write {output}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    return EXIT_OK
