"""`abplc fmt FILE… [--check] [--diff]`: rewrite ABPL files in the canonical layout.

* default: rewrite each file that is not already canonical, printing
  `reformatted FILE` for each one rewritten (nothing else);
* `--check`: write nothing; list `would reformat FILE` for each file that would
  change, and exit 1 if there is any;
* `--diff`: write nothing; print a unified diff of each change (with `--check`
  as well, exit 1 if there is any);
* `-` as FILE reads the text from stdin and writes the formatted text to stdout
  (with `--check` or `--diff`, the same reporting as for a file).

A file with syntax errors is never touched: the errors are printed on stderr and
the exit status is 1. Exit 0 otherwise.
"""

from __future__ import annotations

import argparse
import difflib
import sys
from typing import TextIO

from ..diagnostics import codes
from ..diagnostics.diagnostic import error
from ..diagnostics.render_text import render_all
from ..diagnostics.span import SourceFile, Span
from ..syntax.format import format_source

STDIN = "-"


def register(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "fmt",
        help="format ABPL files in the canonical layout",
        description="Rewrite ABPL files in the canonical layout, keeping every comment.",
    )
    parser.add_argument("files", nargs="+", metavar="FILE", help="files to format (`-`: stdin to stdout)")
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if a file would be reformatted")
    parser.add_argument("--diff", action="store_true", help="change nothing; print what would change as a diff")
    parser.set_defaults(run=run)
    return parser


def run(args, stdin: TextIO | None = None, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    stdin = stdin or sys.stdin
    stdout = stdout or sys.stdout
    stderr = stderr or sys.stderr
    check = bool(getattr(args, "check", False))
    diff = bool(getattr(args, "diff", False))
    status = 0
    for name in args.files:
        if name == STDIN:
            text = stdin.read()
            display = "<stdin>"
        else:
            display = name
            try:
                with open(name, encoding="utf-8", newline="") as f:
                    text = f.read()
            except (OSError, UnicodeDecodeError) as exc:
                reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
                diag = error(codes.FILE_UNREADABLE, f"cannot read `{name}`: {reason}", Span(name, 0, 0, 1, 1, 1, 1))
                stderr.write(render_all([diag], {}) + "\n")
                status = 1
                continue
        result = format_source(text, display)
        if result.text is None:
            stderr.write(render_all(result.diagnostics, {display: SourceFile(display, text.replace("\r\n", "\n"))}) + "\n")
            status = 1
            continue
        changed = result.text != text
        if diff and changed:
            stdout.writelines(
                difflib.unified_diff(
                    text.splitlines(keepends=True),
                    result.text.splitlines(keepends=True),
                    fromfile=display,
                    tofile=display + " (formatted)",
                )
            )
            if not result.text.endswith("\n") or not text.endswith("\n"):
                stdout.write("\n")
        if check or diff:
            if changed and check:
                stdout.write(f"would reformat {display}\n")
                status = 1
            continue
        if name == STDIN:
            stdout.write(result.text)
            continue
        if changed:
            try:
                with open(name, "w", encoding="utf-8", newline="") as f:
                    f.write(result.text)
            except OSError as exc:
                diag = error(codes.FILE_UNREADABLE, f"cannot write `{name}`: {exc.strerror or exc}", Span(name, 0, 0, 1, 1, 1, 1))
                stderr.write(render_all([diag], {}) + "\n")
                status = 1
                continue
            stdout.write(f"reformatted {display}\n")
    return status
