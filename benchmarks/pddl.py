"""PDDL benchmark (issue #12): external planners on the PDDL that `abplc --emit pddl` writes.

    .venv/bin/python benchmarks/pddl.py [--ks 1,2,4,8,16,32,64] [--timeout 120] [--expert-timeout 300]
                                        [--memory-mb 3000] [--pyperplan-timeout 120] [--ns 4,16,64]
                                        [--domains lack,gripper,shelf] [--no-exact] [--no-pyperplan]
                                        [--counter] [--holder]
    .venv/bin/python benchmarks/pddl.py --repeat 3 [--ks 8,16,32]     # medians, Fast Downward's own timers

- Lack: Fast Downward `lama-first` on our emitted PDDL (adl profile) beside the same
  planner on the expert encoding (benchmarks/expert/lack_domain.pddl) and on an
  expert-style encoding of exactly the blueprint's semantics (lack_exact_domain.pddl: two
  robots may pick up one leg, as in the blueprint), at every k; the ratios are ours over
  their whole-process times (target: within 1.5x of the expert at every k). Our runs and
  the exact encoding's stop after their first timeout (a larger k only takes longer);
  the expert's always run, with --expert-timeout. `--counter` adds lack_counter_domain.pddl,
  an exact encoding that counts a leg's attachments instead of naming its old hole;
  `--holder` adds lack_holder_domain.pddl, the encoding the compiler now emits written by hand
  with the expert's naming.
- pyperplan (gbf, h_FF) on the strips profile of one Lack table (target: < 5 s).
- gripper and shelf: Fast Downward `lama-first` on our adl PDDL, pyperplan on strips.
Every plan of ours is read back (`read_pddl_plan`) and executed against the program.
Times are wall-clock and, beside them, the CPU time of the planner's processes
(`getrusage(RUSAGE_CHILDREN)` around each run: Fast Downward's driver, translator and
search; a run ended by the timeout loses its killed children's share); the Lack ratios
are given for both, and the load average is printed with every row (the machine is shared).
`--repeat N` runs Lack ours and the expert's N times each at every k, alternating, and prints
Fast Downward's own counts and timers per run (translator CPU and its instantiation and
translation phases, operators, SAS variables, task size; the search's landmark graph, search
time, expansions) and the medians of the CPU times.
Never run by the tests; the output goes to benchmarks/RESULTS.md.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from expert.lack import (counter_domain, counter_problem, exact_domain, exact_problem, expert_domain,  # noqa: E402
                         expert_problem, holder_domain, holder_problem)
from planner import gripper_text, lack_text, shelf_text  # noqa: E402

from abpl.backends.pddl import emit_pddl, read_pddl_plan  # noqa: E402
from abpl.driver import compile_text  # noqa: E402
from abpl.planner.external import fast_downward_script, run_fast_downward, run_pyperplan  # noqa: E402
from abpl.planner.validate import execute_plan  # noqa: E402


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _timed(run, *args):
    """run(*args) and the CPU seconds its child processes used."""
    c0 = _cpu()
    res = run(*args)
    return res, _cpu() - c0


def _load() -> str:
    return "/".join(f"{x:.1f}" for x in os.getloadavg())


def _program(text: str, name: str):
    result = compile_text(text, name)
    if not result.ok:
        raise SystemExit(f"internal error: benchmark program {name} does not compile")
    return result.program


def _ours(program, profile: str, run) -> dict:
    domain, problem = emit_pddl(program, profile)
    res, cpu = _timed(run, domain, problem)
    row = {"status": res.status, "time": res.time_s, "cpu": cpu, "length": None, "valid": None,
           "message": res.message, "size_kb": (len(domain) + len(problem)) / 1024}
    if res.status == "solved":
        steps = read_pddl_plan(program, res.plan_text, profile)
        row["length"], row["valid"] = len(steps), execute_plan(program, steps).ok
    return row


def _cell(row: dict) -> str:
    if row is None:
        return "—"
    if row["status"] == "solved":
        return f"{row['time']:.2f} s ({row['cpu']:.2f} s CPU)"
    if row["status"] == "timeout":
        return f"> {row['time']:.0f} s"
    return row["status"]


def _plan_len(res) -> int | None:
    return sum(1 for line in (res.plan_text or "").splitlines() if line.startswith("(")) or None


def _ratio(a: dict | None, b: dict, key: str = "time") -> str:
    if a is None or b["status"] != "solved":
        return "—"
    if a["status"] == "solved":
        return f"{a[key] / max(b[key], 1e-9):.2f}×"
    if a["status"] == "timeout" and key == "time":
        return f"> {a['time'] / b['time']:.0f}×"
    return "—"


EXTRAS = {"counting encoding": (counter_domain, counter_problem),
          "hand holder encoding": (holder_domain, holder_problem)}


def lack_rows(ks, timeout: float, expert_timeout: float, memory_mb: int, exact_on: bool = True,
              extras: tuple[str, ...] = ()) -> None:
    print("### Lack: Fast Downward lama-first, emitted PDDL (adl) vs the expert encodings\n")
    print(f"load average at the start: {_load()}\n")
    print("| k | ours | ours plan | ours valid | exact expert | expert | expert plan | ours/expert (wall) | "
          "ours/expert (CPU) | ours/exact expert (CPU) | target ≤ 1.5× of expert | load |"
          + "".join(f" {x} | {x.split()[0]}/expert (CPU) |" for x in extras))
    print("|---|---|---|---|---|---|---|---|---|---|---|---|" + "---|---|" * len(extras))
    stopped, stopped_exact, stopped_extra = False, not exact_on, dict.fromkeys(extras, False)
    for k in ks:
        program = _program(lack_text(k), f"lack{k}.abpl")
        fd = lambda d, p, t=timeout: run_fast_downward(d, p, "lama-first", t, memory_mb)  # noqa: E731
        ours = None if stopped else _ours(program, "adl", fd)
        stopped = stopped or ours["status"] != "solved"
        exact = None
        if not stopped_exact:
            e, cpu = _timed(fd, exact_domain(), exact_problem(k))
            exact = {"status": e.status, "time": e.time_s, "cpu": cpu}
            stopped_exact = e.status != "solved"
        e, cpu = _timed(fd, expert_domain(), expert_problem(k), expert_timeout)
        ex = {"status": e.status, "time": e.time_s, "cpu": cpu}
        r, rc = _ratio(ours, ex), _ratio(ours, ex, "cpu")
        met = "yes" if rc.endswith("×") and not rc.startswith(">") and float(rc[:-1]) <= 1.5 else "no"
        exact_ratio = _ratio(ours, exact, "cpu") if exact is not None else "—"
        not_run = "not run (timed out at a smaller k)"
        exact_cell = _cell(exact) if exact else not_run if exact_on else "not run (--no-exact)"
        counter = ""
        for x in extras:
            cell, ratio = not_run, "—"
            if not stopped_extra[x]:
                make_domain, make_problem = EXTRAS[x]
                c, cpu = _timed(fd, make_domain(), make_problem(k))
                row = {"status": c.status, "time": c.time_s, "cpu": cpu}
                stopped_extra[x] = c.status != "solved"
                cell, ratio = _cell(row), _ratio(row, ex, "cpu")
            counter += f" {cell} | {ratio} |"
        print(f"| {k} | {_cell(ours) if ours else not_run} | {(ours or {}).get('length') or '—'} | "
              f"{ours['valid'] if ours and ours['valid'] is not None else '—'} | "
              f"{exact_cell} | {_cell(ex)} | "
              f"{_plan_len(e) or '—'} | {r} | {rc} | {exact_ratio} | {met} | {_load()} |{counter}", flush=True)
    print()


def pyperplan_rows(timeout: float, domains) -> None:
    print("### pyperplan (gbf, h_FF) on the strips profile\n")
    print("| task | time | plan | valid | PDDL size |")
    print("|---|---|---|---|---|")
    tasks = [("lack k=1 (target < 5 s)", lack_text(1))]
    if "gripper" in domains:
        tasks.append(("gripper 8 balls", gripper_text(4)))
    if "shelf" in domains:
        tasks.append(("shelf 4 holes", shelf_text(2)))
    for name, text in tasks:
        program = _program(text, "task.abpl")
        row = _ours(program, "strips", lambda d, p: run_pyperplan(d, p, timeout=timeout))
        print(f"| {name} | {_cell(row)} | {row['length'] or '—'} | {row['valid'] if row['valid'] is not None else '—'} | "
              f"{row['size_kb']:.1f} KB |", flush=True)
    print()


def other_rows(domains, ns, timeout: float, memory_mb: int) -> None:
    makers = {"gripper": (gripper_text, "balls", 2), "shelf": (shelf_text, "holes", 2)}
    for dom in domains:
        if dom not in makers:
            continue
        make, unit, per = makers[dom]
        print(f"### {dom}: Fast Downward lama-first on the emitted PDDL (adl)\n")
        print(f"| {unit} | time | plan | valid |")
        print("|---|---|---|---|")
        for n in ns:
            program = _program(make(n), f"{dom}{n}.abpl")
            row = _ours(program, "adl", lambda d, p: run_fast_downward(d, p, "lama-first", timeout, memory_mb))
            print(f"| {per * n} | {_cell(row)} | {row['length'] or '—'} | "
                  f"{row['valid'] if row['valid'] is not None else '—'} |", flush=True)
        print()


FD_TIMERS = {"translator CPU": r"Done! \[([\d.]+)s CPU", "instantiating": r"Instantiating: \[([\d.]+)s CPU",
             "translating": r"Translating task: \[([\d.]+)s CPU", "operators": r"Translator operators: (\d+)",
             "SAS variables": r"Translator variables: (\d+)", "task size": r"Translator task size: (\d+)",
             "landmark graph": r"Landmark graph generation time: ([\d.]+)s", "search total": r"\] Total time: ([\d.]+)s",
             "expanded": r"Expanded (\d+) state", "FD plan steps": r"Plan length: (\d+) step"}


def _fd_logged(domain: str, problem: str, timeout: float, memory_mb: int) -> tuple[dict, float, str | None]:
    """lama-first as run_fast_downward runs it, keeping its log: (timers, CPU of its processes, plan or None)."""
    script = fast_downward_script()
    if script is None:
        raise SystemExit("error: Fast Downward (up-fast-downward) is not installed")
    with tempfile.TemporaryDirectory(prefix="abpl-fd-") as tmp:
        Path(tmp, "domain.pddl").write_text(domain)
        Path(tmp, "problem.pddl").write_text(problem)
        cmd = [sys.executable, str(script), "--plan-file", "plan", "--overall-memory-limit", f"{memory_mb}M",
               "--alias", "lama-first", "domain.pddl", "problem.pddl"]
        c0 = _cpu()
        try:
            out = subprocess.run(cmd, cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                 timeout=timeout).stdout
        except subprocess.TimeoutExpired:
            return {}, _cpu() - c0, None
        cpu = _cpu() - c0
        plan = Path(tmp, "plan")
        timers = {k: (m.group(1) if (m := re.search(pat, out)) else "—") for k, pat in FD_TIMERS.items()}
        return timers, cpu, plan.read_text() if plan.exists() else None


def repeat_rows(ks, n: int, timeout: float, memory_mb: int) -> None:
    print(f"### Lack: Fast Downward lama-first, {n} runs each (ours and the expert's alternating)\n")
    print(f"load average at the start: {_load()}\n")
    print("| k | run | encoding | CPU s | " + " | ".join(FD_TIMERS) + " | valid | load |")
    print("|---|---|---|---|" + "---|" * len(FD_TIMERS) + "---|---|")
    medians = []
    for k in ks:
        program = _program(lack_text(k), f"lack{k}.abpl")
        ours_text = emit_pddl(program, "adl")
        cpus: dict = {"ours": [], "expert": []}
        for i in range(n):
            for name, (d, p) in (("ours", ours_text), ("expert", (expert_domain(), expert_problem(k)))):
                timers, cpu, plan = _fd_logged(d, p, timeout, memory_mb)
                valid = "—"
                if plan is not None and name == "ours":
                    valid = execute_plan(program, read_pddl_plan(program, plan, "adl")).ok
                cpus[name].append(cpu if plan is not None else float("nan"))
                print(f"| {k} | {i + 1} | {name} | {cpu:.2f} | " + " | ".join(timers.get(x, "timeout") for x in FD_TIMERS)
                      + f" | {valid} | {_load()} |", flush=True)
        mo, me = statistics.median(cpus["ours"]), statistics.median(cpus["expert"])
        medians.append((k, cpus, mo, me))
    print("\n| k | ours CPU s (runs) | expert CPU s (runs) | ratio per run | median ours / median expert |")
    print("|---|---|---|---|---|")
    for k, cpus, mo, me in medians:
        per = ", ".join(f"{a / b:.2f}×" for a, b in zip(cpus["ours"], cpus["expert"]))
        print(f"| {k} | {', '.join(f'{x:.2f}' for x in cpus['ours'])} | {', '.join(f'{x:.2f}' for x in cpus['expert'])} | "
              f"{per} | {mo / me:.2f}× |")
    print()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ks", default="1,2,4,8,16,32,64")
    ap.add_argument("--ns", default="4,16,64", help="gripper/shelf sizes (balls and holes are twice these)")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--expert-timeout", type=float, default=300.0)
    ap.add_argument("--memory-mb", type=int, default=3000)
    ap.add_argument("--pyperplan-timeout", type=float, default=120.0)
    ap.add_argument("--domains", default="lack,gripper,shelf")
    ap.add_argument("--no-exact", action="store_true", help="skip the exact expert encoding (lack)")
    ap.add_argument("--no-pyperplan", action="store_true", help="skip the pyperplan rows")
    ap.add_argument("--counter", action="store_true",
                    help="also the exact counting encoding (benchmarks/expert/lack_counter_domain.pddl)")
    ap.add_argument("--repeat", type=int, default=0,
                    help="Lack only: N runs each of ours and the expert's at every k, Fast Downward's timers, medians")
    ap.add_argument("--holder", action="store_true",
                    help="also the exact per-robot encoding written by hand (benchmarks/expert/lack_holder_domain.pddl)")
    args = ap.parse_args()
    try:
        ks = [int(x) for x in args.ks.split(",")]
        ns = [int(x) for x in args.ns.split(",")]
    except ValueError:
        print("error: --ks and --ns take comma-separated integers", file=sys.stderr)
        return 1
    if any(k < 1 for k in ks + ns):
        print("error: sizes must be at least 1", file=sys.stderr)
        return 1
    domains = args.domains.split(",")
    if args.repeat:
        if args.repeat < 1:
            print("error: --repeat takes a positive count", file=sys.stderr)
            return 1
        repeat_rows(ks, args.repeat, args.timeout, args.memory_mb)
        return 0
    if "lack" in domains:
        extras = tuple(x for x, on in (("counting encoding", args.counter), ("hand holder encoding", args.holder)) if on)
        lack_rows(ks, args.timeout, args.expert_timeout, args.memory_mb, not args.no_exact, extras)
    if not args.no_pyperplan:
        pyperplan_rows(args.pyperplan_timeout, domains)
    other_rows(domains, ns, args.timeout, args.memory_mb)
    return 0


if __name__ == "__main__":
    sys.exit(main())
