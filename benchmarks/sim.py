"""Simulator benchmark: the whole Lack assembly by two youBots in MuJoCo, headless, no video.

    .venv/bin/python benchmarks/sim.py [--kit lack_table] [--seed 0] [--noise none|paper] [--repeat 1]
                                       [--frames] [--mode pipelined|sequential|both]

Prints (tables for benchmarks/RESULTS.md): simulated seconds per wall second (target >= 20x on
this 2-core machine) and per CPU second of this process (the machine is shared: the load average
before and after is printed, and the CPU figure is what an idle machine's wall time would
approach), the makespan, each action's simulated duration beside the paper's figures
(pick up leg 20 s, place 13 s, hand off 6 s, screw 45 s, flip 50 s; attach = place + screw), and
each part's position / angle error against assembly.json, and MuJoCo's warnings counted by the guard
(a run with an instability fails with cause `unstable`); beside the CPU time, the seconds MuJoCo's
own timer counted in mj_step (the physics; the rest is Python). The kit's blueprint, recipe and
assembly are the ones in tests/sim/data (from `ikeabot preplan` and `abplc plan`). The runs are
headless without video; with --frames each run also renders its key frames (as `ikeabot simulate`
does by default) into a temporary directory, and the table gives their cost. `--mode`: the
executor's way of stepping (ikeabot.sim.world): `pipelined` (the default of `ikeabot simulate`:
physics on a second thread, the controllers one tick behind), `sequential` (one thread), or `both`
(each repeat runs the two one after the other, alternating which goes first). The CPU column
counts both threads; "controllers CPU" is the main thread's alone (`time.thread_time`: the skills,
the executor, the guard, the dispatcher; pipelined, the physics thread's is the difference), which
the other engineers' load moves less than the wall time. Each run's row gives the load average at
its start. The modules a run imports lazily are imported before the first timer (`warm_imports`).
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kit", default="lack_table")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--noise", default="none", choices=("none", "paper"))
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--frames", action="store_true", help="render the key frames too (the default run's cost)")
    ap.add_argument("--mode", default="pipelined", choices=("pipelined", "sequential", "both"),
                    help="the executor's stepping (default pipelined, as ikeabot simulate)")
    args = ap.parse_args(argv)

    from abpl.driver import compile_paths
    from ikeabot.sim.execute import Options, simulate
    from ikeabot.sim.kit import kit_from_spec, load_assembly
    from ikeabot.sim.noise import Noise

    data = ROOT / "tests" / "sim" / "data" / args.kit
    program = compile_paths([str(data / "blueprint.abpl"), str(data / "recipe.abpl")]).program
    kit = load_assembly(data / "assembly.json", kit_from_spec(ROOT / "examples" / args.kit / "parts.yaml"))
    noise = Noise.paper() if args.noise == "paper" else Noise.none()
    import tempfile

    warm_s, warm_n = warm_imports()

    load0 = os.getloadavg()[0]
    reports, cpus, physics, modes, mains, loads = [], [], [], [], [], []
    for k in range(args.repeat):
        order = ("pipelined", "sequential") if args.mode == "both" else (args.mode,)
        for mode in order if k % 2 == 0 else order[::-1]:
            worlds = []
            loads.append(os.getloadavg()[0])
            with tempfile.TemporaryDirectory() as tmp:
                t, c, main = time.perf_counter(), time.process_time(), time.thread_time()
                r = simulate(program, kit, None, Options(seed=args.seed + k, noise=noise,
                                                         frames_dir=tmp if args.frames else None,
                                                         prepare=worlds.append, pipelined=mode == "pipelined"))
                r.wall_time_s = time.perf_counter() - t
                cpus.append(time.process_time() - c)
                mains.append(time.thread_time() - main)
            reports.append(r)
            physics.append(_physics_seconds(worlds[0]))
            modes.append(mode)
    load1 = os.getloadavg()[0]
    print(f"Simulator, {args.kit}, {len(program.steps)} steps, noise {args.noise}, seed {args.seed}, "
          f"{args.repeat} run(s); load average {load0:.1f} -> {load1:.1f} on {os.cpu_count()} CPUs; "
          f"{warm_n} modules imported before the runs in {warm_s:.1f} s (not timed)")
    print()
    frames = " key frames (s) |" if args.frames else ""
    print(f"| run | mode | load | success | sim time (s) | wall (s) | sim s / wall s | CPU (s) | controllers CPU (s) | "
          f"sim s / CPU s | mj_step (s) |{frames} teleports | collisions | MuJoCo warnings | cause |")
    print(f"|-----|------|------|---------|--------------|----------|----------------|---------|---------------------|"
          f"---------------|-------------|{'----------------|' if args.frames else ''}-----------|------------|"
          f"-----------------|-------|")
    for k, (r, cpu, phys, mode, main, load) in enumerate(zip(reports, cpus, physics, modes, mains, loads)):
        cause = (r.causes[0] if r.causes else "")[:70].replace("|", "/")
        keys = f" {len((r.render or {}).get('key_frames') or [])} in {(r.render or {}).get('render_s', 0):.1f} |" \
            if args.frames else ""
        print(f"| {k + 1} | {mode} | {load:.1f} | {r.success} | {r.sim_time_s:.1f} | {r.wall_time_s:.1f} | "
              f"{r.sim_time_s / max(r.wall_time_s, 1e-9):.1f}x | {cpu:.1f} | {main:.1f} | "
              f"{r.sim_time_s / max(cpu, 1e-9):.1f}x | "
              f"{phys:.1f} |{keys} {r.teleports} | {r.collisions} | {_warnings(r.warnings)} | {cause} |")
    print("\n(mj_step: MuJoCo's own timer of its step, wall seconds; the rest of the CPU time is Python: the "
          "skills, the executor, the guard, collision counting, the dispatcher, verification; pipelined, mj_step "
          "runs on its own thread beside the Python and CPU counts both threads)")
    if any(len(r.causes) > 1 for r in reports):
        print()
        for k, r in enumerate(reports):
            for c in r.causes:
                print(f"run {k + 1}: {c}")
    print()
    r = reports[0]
    by_action: dict[str, list[float]] = {}
    for s in r.steps:
        if s["ok"] and s["end_s"] is not None:
            by_action.setdefault(s["action"], []).append(s["end_s"] - s["start_s"])
    paper = {s["action"]: s["paper_s"] for s in r.steps}
    print("| action | n | simulated duration (s), mean | min | max | paper (s) |")
    print("|--------|---|------------------------------|-----|-----|-----------|")
    for action, d in by_action.items():
        p = paper.get(action)
        print(f"| {action} | {len(d)} | {statistics.mean(d):.1f} | {min(d):.1f} | {max(d):.1f} | "
              f"{'' if p is None else f'{p:g}'} |")
    print(f"\nmakespan (simulated): {max((s['end_s'] or 0) for s in r.steps):.1f} s"
          + (f"; critical path of these durations: {r.dispatch.get('critical_path_s'):.1f} s"
             if r.dispatch and r.dispatch.get("critical_path_s") is not None else ""))
    print()
    print("| part | position error (mm) | angle error (deg) |")
    print("|------|--------------------|-------------------|")
    for inst, e in r.parts.items():
        print(f"| {inst} | {e['pos_error_m'] * 1000:.1f} | {e['angle_error_deg']:.1f} |")
    return 0


WARM_PACKAGES = ("ikeabot.sim", "ikeabot.dispatch", "ikeabot.preplan", "abpl.planner", "abpl.analysis")


def warm_imports() -> tuple[float, int]:
    """Import every module of the packages a run imports lazily (the skills, the dispatcher's re-planning,
    the planner's validation), before any timer: a run's first repeat otherwise times their import, and
    with stale or no .pyc files (PYTHONDONTWRITEBYTECODE is set here) that is their compilation, 2.1 s
    for the 43 modules in /work/main at load 3. Returns (seconds, modules). A module whose optional
    dependency is missing is left out (a run that needs it fails as it would)."""
    import importlib
    import pkgutil

    t, n = time.perf_counter(), 0
    for name in WARM_PACKAGES:
        package = importlib.import_module(name)
        for info in pkgutil.walk_packages(package.__path__, name + "."):
            try:
                importlib.import_module(info.name)
                n += 1
            except ImportError:
                pass
    return time.perf_counter() - t, n


def _physics_seconds(world) -> float:
    """Seconds MuJoCo spent in mj_step in this world (its own timer, data.timer[mjTIMER_STEP])."""
    import mujoco

    return float(world.data.timer[int(mujoco.mjtTimer.mjTIMER_STEP)].duration)


def _warnings(counts: dict) -> str:
    """MuJoCo's warnings of a run (ikeabot.sim.guard): the non-zero ones by name, or 0."""
    shown = [f"{n} {k}" for k, n in counts.items() if n]
    return ", ".join(shown) if shown else "0"


if __name__ == "__main__":
    sys.exit(main())
