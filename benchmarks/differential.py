"""Differential testing at scale: thousands of generated programs through every planning route.

    .venv/bin/python benchmarks/differential.py [--seeds 0:2000] [--no-fd] [--jobs 1]
                                                [--out benchmarks/differential-failures]
                                                [--shrink-per-kind 3]

For each seed, abpl.testing.generate makes a small valid ABPL program (asserted to
compile cleanly) and abpl.testing.differential.check_program compares the reference
breadth-first search, the native planner (--optimal on the ground and lazy spaces,
with and without symmetry; satisficing quotient, ground and lazy search), Fast
Downward seq-opt-lmcut on the adl and strips PDDL profiles (plans read back and
executed) and the native plan's PDDL round trip. Every disagreement (and every
internal error) is written to OUT/<seed>.abpl with the disagreements as comments;
the first failures of each kind are shrunk (abpl.testing.shrink) to a minimal
program, written to OUT/<kind>-<seed>.min.abpl. Prints a table of counts and the
time. Never run by the tests (tests/differential runs a few dozen seeds).
"""

from __future__ import annotations

import argparse
import collections
import multiprocessing
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from abpl.driver import compile_text  # noqa: E402
from abpl.testing.differential import check_program, uses  # noqa: E402
from abpl.testing.generate import generate  # noqa: E402
from abpl.testing.shrink import shrink  # noqa: E402


def run_seed(args: tuple) -> dict:
    seed, fd = args
    g = generate(seed)
    result = compile_text(g.text(), f"gen{seed}.abpl")
    if not result.ok:
        return {"seed": seed, "compile_error": [d.message for d in result.diagnostics]}
    t0 = time.perf_counter()
    report = check_program(result.program, fd=fd)
    return {"seed": seed, "time": time.perf_counter() - t0, "optimal": report.optimal,
            "complete": report.reference_complete, "timeouts": report.timeouts,
            "unsupported": report.unsupported, "uses": sorted(uses(result.program)),
            "disagreements": [(d.kind, d.detail) for d in report.disagreements]}


def _slug(kind: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", kind.lower()).strip("-")[:60]


def _comment(lines) -> str:
    return "".join("// " + line + "\n" for text in lines for line in str(text).splitlines())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="0:2000", help="a range A:B of seeds (default 0:2000)")
    ap.add_argument("--no-fd", action="store_true", help="skip Fast Downward")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "differential-failures"),
                    help="where reproductions are written")
    ap.add_argument("--shrink-per-kind", type=int, default=3, help="failures shrunk per kind (default 3)")
    args = ap.parse_args(argv)
    a, b = (int(x) for x in args.seeds.split(":"))
    out = Path(args.out)
    fd = not args.no_fd
    t0 = time.perf_counter()
    work = [(s, fd) for s in range(a, b)]
    results = []
    pool = multiprocessing.Pool(args.jobs) if args.jobs > 1 else None
    try:
        for r in (pool.imap(run_seed, work, chunksize=4) if pool else map(run_seed, work)):
            results.append(r)
            if len(results) % 100 == 0:  # progress, for long runs
                bad = sum(1 for x in results if x.get("disagreements") or "compile_error" in x)
                print(f"  … {len(results)} programs, {bad} failing, {time.perf_counter() - t0:.0f} s",
                      file=sys.stderr, flush=True)
    finally:
        if pool:
            pool.close()
    elapsed = time.perf_counter() - t0
    kinds: collections.Counter = collections.Counter()
    coverage: collections.Counter = collections.Counter()
    failing, compile_errors, timeouts, unsupported = [], 0, 0, 0
    solvable = sum(1 for r in results if r.get("optimal") is not None)
    incomplete = sum(1 for r in results if r.get("complete") is False)
    for r in results:
        if "compile_error" in r:
            compile_errors += 1
            failing.append(r)
            continue
        coverage.update(r["uses"])
        timeouts += bool(r["timeouts"])
        unsupported += bool(r["unsupported"])
        for k in {k for k, _ in r["disagreements"]}:
            kinds[k] += 1
        if r["disagreements"]:
            failing.append(r)
    shrunk: collections.Counter = collections.Counter()
    if failing:
        out.mkdir(parents=True, exist_ok=True)
    for r in failing:
        g = generate(r["seed"])
        text = g.text()
        notes = r.get("compile_error") or [f"{k}: {d}" for k, d in r["disagreements"]]
        (out / f"{r['seed']}.abpl").write_text(_comment(notes) + text)
        for kind in {k for k, _ in r.get("disagreements", [])}:
            if shrunk[kind] >= args.shrink_per_kind:
                continue
            shrunk[kind] += 1
            small = shrink(g, lambda p, kind=kind: kind in check_program(p, fd=fd).kinds())
            (out / f"{_slug(kind)}-{r['seed']}.min.abpl").write_text(_comment([kind]) + small.text())
    print(f"differential: seeds {a}:{b} ({len(results)} programs), Fast Downward {'on' if fd else 'off'}, "
          f"{args.jobs} job(s), {elapsed:.1f} s ({elapsed / max(1, len(results)):.3f} s per program)")
    print(f"  solvable (reference BFS): {solvable}, unsolvable: {len(results) - solvable - incomplete - compile_errors}, "
          f"reference state limit: {incomplete}")
    print(f"  programs with a disagreement or internal error: {len(failing)} (compile errors: {compile_errors})")
    print(f"  programs with a timeout: {timeouts}; with a profile that rejects them: {unsupported}")
    for k, n in kinds.most_common():
        print(f"  {n:6d}  {k}")
    print("  coverage (programs using each construct):")
    for k, n in sorted(coverage.items()):
        print(f"  {n:6d}  {k}")
    if failing:
        print(f"  reproductions in {out}")
    return 1 if failing else 0


if __name__ == "__main__":
    sys.exit(main())
