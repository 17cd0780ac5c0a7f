"""Differential check of the consumed-targets and holder-write encodings (analysis/consumed_targets.py,
analysis/holder_writes.py) on many members of the Lack-like program family of
tests/planner/test_pddl_holder_writes.py (the generated programs of abpl.testing.generate never
have either pattern).

    .venv/bin/python benchmarks/pddl_family.py [--n 60] [--seed 0]

Members are drawn at random (fields uniformly, sizes 1-3 holders and parts, 1-2 tops and holes,
at most 12 for their product); each where one of the patterns holds goes through every route of
abpl.testing.differential (Fast Downward seq-opt on both profiles, plans read back and executed,
the native optimal plan's PDDL round trip). Never run by the tests; output to benchmarks/RESULTS.md.
"""

from __future__ import annotations

import argparse
import os
import random
import sys
import time
from dataclasses import fields
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "planner"))

from test_pddl_holder_writes import Family  # noqa: E402

from abpl.analysis.consumed_targets import consumed_targets  # noqa: E402
from abpl.analysis.holder_writes import holder_writes  # noqa: E402
from abpl.testing.differential import check_program  # noqa: E402


def draw(rng: random.Random) -> Family:
    while True:
        kw = {f.name: rng.random() < 0.5 for f in fields(Family) if f.type in (bool, "bool")}
        kw.update(holders=rng.randint(1, 3), parts=rng.randint(1, 3), tops=rng.randint(1, 2), holes=rng.randint(1, 2))
        f = Family(**kw)
        if f.holders * f.parts * f.tops * f.holes <= 12:
            program = f.program()
            if consumed_targets(program) or holder_writes(program):
                return f


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=60)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.n < 1:
        print("error: --n must be at least 1", file=sys.stderr)
        return 1
    rng = random.Random(args.seed)
    t0, bad, solvable, timeouts, seen, consumed, slow = time.time(), [], 0, 0, set(), 0, []
    for _ in range(args.n):
        family = draw(rng)
        seen.add(family)
        program = family.program()
        consumed += bool(consumed_targets(program))
        report = check_program(program, fd=True, time_limit=20.0, fd_timeout=60.0)
        solvable += report.optimal is not None
        timeouts += bool(report.timeouts)
        if report.timeouts:
            slow.append((family, report.timeouts))
        if not report.ok or not report.reference_complete:
            bad.append((family, report.disagreements))
    print(f"family: {args.n} drawn members ({len(seen)} distinct), seed {args.seed}, {time.time() - t0:.1f} s, "
          f"load {'/'.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"  consumed-targets encoding: {consumed}, holder-write encoding: {args.n - consumed}")
    print(f"  solvable (reference BFS): {solvable}; with a timeout: {timeouts}; with a disagreement: {len(bad)}")
    for family, routes in slow:
        print(f"  timeout: {', '.join(routes)} on {family}")
    for family, dis in bad:
        print(f"  {family}: {dis}")
    return 0 if not bad else 3


if __name__ == "__main__":
    sys.exit(main())
