"""Helpers of the `ikeabot assemble` tests."""
from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LACK = ROOT / "examples" / "lack_table" / "parts.yaml"


@dataclass(frozen=True)
class Run:
    code: int
    out: str
    err: str


def assemble(*argv) -> Run:
    """`ikeabot assemble ARGV…` in this process (the same entry point as the command line)."""
    from ikeabot.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["assemble", *map(str, argv)])
    return Run(code, out.getvalue(), err.getvalue())


def leftovers(out: Path) -> list[str]:
    """Temporary files or scratch directories a run left in OUT."""
    return sorted(p.name for p in Path(out).iterdir() if p.name.startswith(".tmp-"))
