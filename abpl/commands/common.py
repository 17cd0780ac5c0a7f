"""What the subcommands share: compiling the named files and reporting diagnostics."""

from __future__ import annotations

import json
import sys

from ..diagnostics.render_json import render_json
from ..diagnostics.render_text import render_all
from ..driver import CompileResult, compile_paths

EXIT_OK = 0
EXIT_USER_ERROR = 1
EXIT_BAD_USAGE = 2
EXIT_INTERNAL = 3


def add_format_option(parser) -> None:
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="how diagnostics are printed (default: text)")
    parser.add_argument("--color", choices=("auto", "always", "never"), default="auto", help="colour text diagnostics")


def report(result: CompileResult, args, stream=None) -> None:
    """Print the diagnostics of a compilation (text on stderr, or JSON on stdout)."""
    if getattr(args, "format", "text") == "json":
        print(render_json(result.diagnostics), file=stream or sys.stdout)
        return
    if not result.diagnostics:
        return
    stream = stream or sys.stderr
    color = {"always": True, "never": False}.get(getattr(args, "color", "auto"), stream.isatty())
    print(render_all(result.diagnostics, result.sources, color=color), file=stream)


def compile_and_report(args, quiet_json: bool = False) -> tuple[CompileResult, int]:
    result = compile_paths(args.files)
    if not (quiet_json and getattr(args, "format", "text") == "json" and result.ok):
        report(result, args)
    return result, (EXIT_OK if result.ok else EXIT_USER_ERROR)


def dump_json(value) -> str:
    return json.dumps(value, indent=2, sort_keys=True)


def write_output(text: str, output: str | None) -> int:
    """Write `text` to the file `output`, or to stdout for None or `-`."""
    if output in (None, "-"):
        sys.stdout.write(text)
        return EXIT_OK
    try:
        with open(output, "w", encoding="utf-8") as handle:
            handle.write(text)
    except OSError as exc:
        print(f"error: cannot write {output}: {exc.strerror}", file=sys.stderr)
        return EXIT_USER_ERROR
    return EXIT_OK
