"""CPU seconds of one in-process plan of a scaled domain, first search only.

    .venv/bin/python benchmarks/planner_cpu.py [--domain lack] [--k 64] [--runs 1]

Compiles the generated ABPL text (benchmarks/planner.py) and plans it with the
anytime phase and plan post-processing off, so that expansions do not depend on the
time (the anytime phase is bounded by time); prints CPU seconds (`time.process_time`,
less sensitive to a loaded machine than wall time), wall seconds, plan length and
expansions per run. Comparing two trees: run it in each, alternating.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from planner import gripper_text, lack_text, shelf_text  # noqa: E402

from abpl.driver import compile_text  # noqa: E402
from abpl.planner.planner import plan  # noqa: E402
from abpl.planner.search import SearchConfig  # noqa: E402

TEXTS = {"lack": lack_text, "gripper": gripper_text, "shelf": shelf_text}


def first_search_only() -> SearchConfig:
    fields = {f.name for f in dataclasses.fields(SearchConfig)}
    options = {name: 0 for name in ("improve",) if name in fields}
    if "eliminate" in fields:
        options["eliminate"] = False
    return SearchConfig(**options)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--domain", choices=sorted(TEXTS), default="lack")
    ap.add_argument("--k", type=int, default=64)
    ap.add_argument("--runs", type=int, default=1)
    args = ap.parse_args()
    print("| domain | k | run | CPU s | wall s | length | expanded |")
    print("|---|---|---|---|---|---|---|")
    for run in range(1, args.runs + 1):
        program = compile_text(TEXTS[args.domain](args.k), f"{args.domain}{args.k}_{run}.abpl").program
        cpu, wall = time.process_time(), time.perf_counter()
        res = plan(program, first_search_only())
        cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
        print(f"| {args.domain} | {args.k} | {run} | {cpu:.3f} | {wall:.3f} | "
              f"{len(res.plan) if res.plan else '–'} | {res.expanded} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
