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
import dataclasses
import difflib
import sys
from typing import TextIO

from ..diagnostics import codes
from ..diagnostics.diagnostic import error
from ..diagnostics.render_text import render_all
from ..diagnostics.span import SourceFile, Span
from ..syntax.format import format_source
from ..syntax.source_text import BOM, SourceError, decode_source, open_source, read_limited
from .common import DEFAULT_MAX_ERRORS, add_max_errors_option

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
    add_max_errors_option(parser)
    parser.set_defaults(run=run)
    return parser


def _read(name: str, stdin: TextIO) -> tuple[str, bool]:
    """The text of a file (or of stdin for `-`), without its byte-order mark, and whether it had one."""
    if name == STDIN:
        raw = getattr(stdin, "buffer", None)
        data = read_limited(raw) if raw is not None else stdin.read().encode("utf-8")
    else:
        with open_source(name) as handle:
            data = read_limited(handle)
    return decode_source(data), data.startswith(BOM.encode("utf-8"))


def _unreadable(display: str, exc: Exception, max_errors: int | None) -> str:
    if isinstance(exc, SourceError) and exc.text is not None:
        source = SourceFile(display, exc.text)
        diag = error(codes.FILE_UNREADABLE, f"cannot read `{display}`: {exc.reason}",
                     source.span(exc.offset, exc.offset + 1), "not UTF-8", help="save the file as UTF-8 text")
        return render_all([diag], {display: source}, max_shown=max_errors)
    if isinstance(exc, SourceError):
        code, reason = (codes.FILE_TOO_LARGE if exc.too_large else codes.FILE_UNREADABLE), exc.reason
    else:
        code = codes.FILE_UNREADABLE
        reason = "it is a directory, not a file" if isinstance(exc, IsADirectoryError) else exc.strerror or str(exc)
    diag = error(code, f"cannot read `{display}`: {reason}", Span(display, 0, 0, 1, 1, 1, 1))
    return render_all([diag], {})


def run(args, stdin: TextIO | None = None, stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    stdin = stdin or sys.stdin
    stdout = stdout or sys.stdout
    stderr = stderr or sys.stderr
    check = bool(getattr(args, "check", False))
    diff = bool(getattr(args, "diff", False))
    max_errors = getattr(args, "max_errors", DEFAULT_MAX_ERRORS) or None
    status = 0
    for name in args.files:
        display = "<stdin>" if name == STDIN else name
        try:
            text, bom = _read(name, stdin)
        except (OSError, SourceError) as exc:
            stderr.write(_unreadable(display, exc, max_errors) + "\n")
            status = 1
            continue
        result = format_source(text, display)
        if result.text is None:
            stderr.write(render_all(result.diagnostics, {display: SourceFile(display, text.replace("\r\n", "\n"))},
                                    max_shown=max_errors) + "\n")
            status = 1
            continue
        if bom:  # kept as it was, like every other byte outside the layout
            text, result = BOM + text, dataclasses.replace(result, text=BOM + result.text)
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
