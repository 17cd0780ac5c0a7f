"""`make demo`: the whole IkeaBot pipeline on the Lack table, in one command.

    ikeabot assemble examples/lack_table/parts.yaml -o out/demo

preplan (the parts and holes of Listing 1) → blueprint (ABPL, like Listing 2)
→ compile (and PDDL) → plan (a recipe, like Listing 3) → dispatch (the robot
team's schedule) → simulate (MuJoCo, with the checks that the table stands).
Every stage's files go to out/demo/, with out/demo/report.html, one page that
shows them all. The exit code is the command's: 0 when the table stands.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = "examples/lack_table/parts.yaml"
OUT = "out/demo"


def main() -> int:
    argv = [sys.executable, "-m", "ikeabot", "assemble", SPEC, "-o", OUT]
    print(f"$ ikeabot assemble {shlex.quote(SPEC)} -o {OUT}", flush=True)
    code = subprocess.call(argv, cwd=ROOT)
    report = ROOT / OUT / "report.html"
    if report.is_file():
        print(f"\nThe report: {report}\n  open it in a browser, e.g. xdg-open {shlex.quote(str(report))}")
    return code


if __name__ == "__main__":
    sys.exit(main())
