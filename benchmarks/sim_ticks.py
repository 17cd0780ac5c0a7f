"""Where the wall time of a pipelined simulator run goes, tick by tick (issue #9's speed target).

    .venv/bin/python benchmarks/sim_ticks.py [--kit lack_table] [--seed 0] [--top 12]

One whole run as `benchmarks/sim.py --mode pipelined` makes it (tests/sim/data's blueprint, recipe
and assembly; headless, no frames), with the physics thread's loop (ikeabot.sim.stepper._run) and the
caller's `Stepper.exchange` timed from outside (the same locks and calls in the same order; the
timers are `time.perf_counter` and `time.thread_time` reads around them). Per 20 ms tick:

- *controllers*: the main thread's CPU from the end of one exchange to the start of the next (the
  skills, the executor, the guard, the dispatcher);
- *physics*: the physics thread's `mj_step` of the tick (wall and its thread's CPU), its contacts and
  constraint rows at the end;
- *waits*: how long the caller waited in `exchange` (the physics was the longer), how long the
  physics thread waited for the caller after its step (the controllers were the longer), and the
  hand-over itself (copies, on the physics thread while the caller waits).

Prints histograms of those, the sums by the kinds of step running, the longest controller ticks
(with what ran) and the wall time's decomposition: wall ~ sum over ticks of max(controllers,
physics) + hand-over + what is neither (set-up, verification). The machine is shared: the load
average is printed; the thread CPU figures are what the others' load moves least.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


class Ticks:
    """What the two timed loops record, one entry per tick (lists appended by one thread each)."""

    def __init__(self):
        self.phys_wall, self.phys_cpu, self.ncon, self.nefc = [], [], [], []
        self.phys_wait, self.handover = [], []  # physics thread: waiting for the caller, the hand-over
        self.call_wait, self.ctrl_cpu, self.running = [], [], []  # caller: in exchange, its CPU before it
        self._last_exit_cpu = None
        self.kinds: tuple = ()


def instrument(ticks: Ticks):
    """Replace the physics thread's loop and the caller's exchange by timed copies (same operations)."""
    import mujoco

    from ikeabot.sim import executor as executor_mod
    from ikeabot.sim import stepper

    def _run(model, data, nstep, handover, go, ready, done, box) -> None:
        pc, tt = time.perf_counter, time.thread_time
        while True:
            go.acquire()
            if box["stop"]:
                return
            while True:
                t0, c0 = pc(), tt()
                try:
                    mujoco.mj_step(model, data, nstep=nstep)
                except BaseException as exc:  # noqa: BLE001
                    box["error"] = exc
                t1, c1 = pc(), tt()
                ticks.phys_wall.append(t1 - t0)
                ticks.phys_cpu.append(c1 - c0)
                ticks.ncon.append(data.ncon)
                ticks.nefc.append(data.nefc)
                ready.acquire()
                t2 = pc()
                ticks.phys_wait.append(t2 - t1)
                if box["next"] and box["error"] is None:
                    try:
                        handover()
                    except BaseException as exc:  # noqa: BLE001
                        box["error"] = exc
                ticks.handover.append(pc() - t2)
                go_on = box["next"] and box["error"] is None
                done.release()
                if not go_on:
                    break

    stepper._run = _run
    original = stepper.Stepper.exchange

    def exchange(self) -> None:
        c = time.thread_time()
        if ticks._last_exit_cpu is not None:
            ticks.ctrl_cpu.append(c - ticks._last_exit_cpu)
            ticks.running.append(ticks.kinds)
        t = time.perf_counter()
        original(self)
        ticks.call_wait.append(time.perf_counter() - t)
        ticks._last_exit_cpu = time.thread_time()

    stepper.Stepper.exchange = exchange
    step = executor_mod.PhysicsExecutor._step

    def _step(self) -> None:
        ticks.kinds = tuple(sorted({r.task.kind for r in self.running.values()}))
        step(self)

    executor_mod.PhysicsExecutor._step = _step


def histogram(title: str, values_us, edges) -> None:
    counts = [0] * (len(edges) + 1)
    total = [0.0] * (len(edges) + 1)
    for v in values_us:
        k = next((i for i, e in enumerate(edges) if v < e), len(edges))
        counts[k] += 1
        total[k] += v
    print(f"| {title} (µs) | ticks | sum (s) |")
    print("|---|---|---|")
    lo = 0
    for k, c in enumerate(counts):
        hi = edges[k] if k < len(edges) else None
        label = f"{lo}-{hi}" if hi is not None else f">= {lo}"
        print(f"| {label} | {c} | {total[k] / 1e6:.2f} |")
        lo = hi if hi is not None else lo
    print()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kit", default="lack_table")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--top", type=int, default=12, help="list this many of the longest controller ticks")
    args = ap.parse_args(argv)

    from abpl.driver import compile_paths
    from ikeabot.sim.execute import Options, simulate
    from ikeabot.sim.kit import kit_from_spec, load_assembly
    from ikeabot.sim.noise import Noise

    data = ROOT / "tests" / "sim" / "data" / args.kit
    program = compile_paths([str(data / "blueprint.abpl"), str(data / "recipe.abpl")]).program
    kit = load_assembly(data / "assembly.json", kit_from_spec(ROOT / "examples" / args.kit / "parts.yaml"))
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from sim import warm_imports  # (benchmarks/sim.py: the lazily imported modules, before any timer)

    warm_imports()
    ticks = Ticks()
    instrument(ticks)
    load0 = os.getloadavg()
    t, c = time.perf_counter(), time.process_time()
    r = simulate(program, kit, None, Options(seed=args.seed, noise=Noise.none(), pipelined=True))
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    load1 = os.getloadavg()
    n = min(len(ticks.ctrl_cpu), len(ticks.phys_wall) - 1, len(ticks.call_wait) - 1)
    # tick k's controllers (between exchange k-1 and k) overlap the physics of tick k (started at exchange k-1)
    ctrl = [x * 1e6 for x in ticks.ctrl_cpu[:n]]
    phys = [x * 1e6 for x in ticks.phys_wall[1:n + 1]]
    pcpu = [x * 1e6 for x in ticks.phys_cpu[1:n + 1]]
    cwait = [x * 1e6 for x in ticks.call_wait[1:n + 1]]
    pwait = [x * 1e6 for x in ticks.phys_wait[1:n + 1]]
    hand = [x * 1e6 for x in ticks.handover[1:n + 1]]
    print(f"Simulator ticks, {args.kit}, seed {args.seed}: success {r.success}, {r.sim_time_s:.1f} simulated s, "
          f"wall {wall:.1f} s, process CPU {cpu:.1f} s, {n} ticks; load average {load0[0]:.2f} -> {load1[0]:.2f} "
          f"on {os.cpu_count()} CPUs")
    print()
    S = 1e6
    print("| per run (s) | controllers CPU | physics mj_step wall | physics thread CPU in mj_step | caller waits "
          "(exchange) | physics waits (for caller) | hand-over | sum of max(ctrl, phys) |")
    print("|---|---|---|---|---|---|---|---|")
    print(f"| | {sum(ctrl) / S:.2f} | {sum(phys) / S:.2f} | {sum(pcpu) / S:.2f} | {sum(cwait) / S:.2f} | "
          f"{sum(pwait) / S:.2f} | {sum(hand) / S:.2f} | {sum(max(a, b) for a, b in zip(ctrl, phys)) / S:.2f} |")
    print()
    print(f"sum over ticks of max(controllers CPU, physics thread CPU in mj_step): "
          f"{sum(max(a, b) for a, b in zip(ctrl, pcpu)) / S:.2f} s (the wall time of the ticks with no waiting "
          f"beyond the longer thread and no hand-over)")
    print()
    longer = sum(1 for a, b in zip(ctrl, phys) if a > b)
    print(f"controllers longer than the tick's physics in {longer} of {n} ticks; their excess "
          f"{sum(a - b for a, b in zip(ctrl, phys) if a > b) / S:.2f} s; physics' excess "
          f"{sum(b - a for a, b in zip(ctrl, phys) if b > a) / S:.2f} s")
    print()
    edges = [100, 200, 300, 400, 500, 600, 800, 1000, 1500, 2000, 5000, 10000, 20000]
    histogram("controllers CPU a tick", ctrl, edges)
    histogram("physics mj_step a tick (4 steps)", phys, edges)
    histogram("caller's wait in exchange", cwait, [20, 50, 100, 200, 400, 800, 1600, 5000])
    histogram("physics thread's wait for the caller", pwait, [20, 50, 100, 200, 400, 800, 1600, 5000, 20000])
    by = defaultdict(lambda: [0, 0.0, 0.0, 0.0, 0.0, 0.0])
    for k in range(n):
        b = by[", ".join(ticks.running[k]) or "(none)"]
        b[0] += 1
        b[1] += ctrl[k]
        b[2] += phys[k]
        b[3] += max(ctrl[k] - phys[k], 0)
        b[4] += ticks.ncon[k + 1]
        b[5] += ticks.nefc[k + 1]
    print("| steps running | ticks | controllers (µs a tick) | physics (µs a tick) | controllers' excess (s) | "
          "contacts | constraint rows |")
    print("|---|---|---|---|---|---|---|")
    for kind, (cnt, cs, ps, ex, nc, ne) in sorted(by.items(), key=lambda kv: -kv[1][0]):
        print(f"| {kind} | {cnt} | {cs / cnt:.0f} | {ps / cnt:.0f} | {ex / S:.2f} | {nc / cnt:.1f} | {ne / cnt:.1f} |")
    print()
    print(f"| longest controller ticks: tick | sim t (s) | controllers (µs) | physics (µs) | running |")
    print("|---|---|---|---|---|")
    for k in sorted(range(n), key=lambda k: -ctrl[k])[:args.top]:
        print(f"| {k} | {(k + 1) * 0.02:.2f} | {ctrl[k]:.0f} | {phys[k]:.0f} | {', '.join(ticks.running[k])} |")
    print()
    # physics per tick against contacts and constraint rows
    rows = defaultdict(lambda: [0, 0.0])
    for k in range(n):
        key = min(ticks.nefc[k + 1] // 20 * 20, 160)
        rows[key][0] += 1
        rows[key][1] += phys[k]
    print("| constraint rows at the tick's end | ticks | physics (µs a tick) |")
    print("|---|---|---|")
    for key in sorted(rows):
        print(f"| {key}-{key + 19}{'+' if key == 160 else ''} | {rows[key][0]} | {rows[key][1] / rows[key][0]:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
