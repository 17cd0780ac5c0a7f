"""`abplc explain CODE`: what a diagnostic code means."""

from __future__ import annotations

import sys

from ..diagnostics.codes import all_codes, lookup
from .common import EXIT_BAD_USAGE, EXIT_OK


def register(subparsers) -> None:
    p = subparsers.add_parser("explain", help="explain a diagnostic code, or list them all")
    p.add_argument("code", nargs="?", help="e.g. E0103; without it, every code is listed")
    p.set_defaults(run=run)


def run(args) -> int:
    if args.code is None:
        for code in all_codes():
            print(f"{code.code}  {code.severity.value:7}  {code.title}")
        return EXIT_OK
    code = lookup(args.code.upper())
    if code is None:
        print(f"error: no diagnostic code `{args.code}` (try `abplc explain` for the list)", file=sys.stderr)
        return EXIT_BAD_USAGE
    print(f"{code.code} ({code.severity.value}): {code.title}")
    print("See docs/language.md, section 'Diagnostics', for an example.")
    return EXIT_OK
