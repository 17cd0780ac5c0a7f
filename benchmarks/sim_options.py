"""MuJoCo options against the cost of one control tick of the whole Lack run (issue #9's speed target).

    .venv/bin/python benchmarks/sim_options.py [--kit lack_table] [--every 25] [--repeat 3]

One whole run (sequential, the tests/sim/data blueprint, recipe and assembly, as benchmarks/sim.py)
keeps a copy of the world's MjData (`mj_copyData`: the state, the warm start, the sleeping state)
and of the model's weld poses every `--every` control ticks, with the commands the controllers
have just written. Each variant of MuJoCo's options (solver, iterations, tolerance, line search,
jacobian, cone, ...) then steps every snapshot through one control tick (`mj_step`, 4 steps) on a
copy of the run's model, `--repeat` times, on this thread; the table gives its CPU per physics step
(`time.thread_time`), MuJoCo's per-stage timers, the solver's iterations, and how far the tick's
end state is from the scene's own options' (the largest body position difference and the largest
difference of a joint's velocity, over the snapshots): a variant that moves what physics computes
shows there. The load average is printed (the figures are this thread's CPU).
"""
from __future__ import annotations

import argparse
import copy
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

STAGES = ("mjTIMER_POS_KINEMATICS", "mjTIMER_POS_INERTIA", "mjTIMER_POS_COLLISION", "mjTIMER_POS_MAKE",
          "mjTIMER_POS_PROJECT", "mjTIMER_VELOCITY", "mjTIMER_CONSTRAINT", "mjTIMER_ADVANCE")


def variants(mujoco):
    """name -> function(opt) changing a copy of the model's options."""
    Solver, Jac, Cone = mujoco.mjtSolver, mujoco.mjtJacobian, mujoco.mjtCone

    def set_(**kw):
        def f(opt):
            for k, v in kw.items():
                setattr(opt, k, v)
        return f
    return {
        "the scene's (Newton, tolerance 1e-8, jacobian dense, elliptic)": set_(),
        "jacobian auto (sparse from 60 dofs)": set_(jacobian=int(Jac.mjJAC_AUTO)),
        "jacobian sparse": set_(jacobian=int(Jac.mjJAC_SPARSE)),
        "jacobian dense": set_(jacobian=int(Jac.mjJAC_DENSE)),
        "tolerance 1e-6": set_(tolerance=1e-6),
        "tolerance 1e-5": set_(tolerance=1e-5),
        "ls_iterations 10": set_(ls_iterations=10),
        "ls_tolerance 0.1": set_(ls_tolerance=0.1),
        "CG solver": set_(solver=int(Solver.mjSOL_CG)),
        "PGS solver": set_(solver=int(Solver.mjSOL_PGS)),
        "pyramidal cone": set_(cone=int(Cone.mjCONE_PYRAMIDAL)),
        "jacobian dense, ls_iterations 10": set_(jacobian=int(Jac.mjJAC_DENSE), ls_iterations=10),
        "islands off": set_(disableflags=int(mujoco.mjtDisableBit.mjDSBL_ISLAND)),
        "jacobian dense, islands off": set_(jacobian=int(Jac.mjJAC_DENSE), disableflags=int(mujoco.mjtDisableBit.mjDSBL_ISLAND)),
    }


def snapshots(program, kit, every: int):
    """(MjModel, [(MjData copy, eq_data copy)]) of one sequential run."""
    import mujoco

    from ikeabot.sim import executor as executor_mod
    from ikeabot.sim.execute import Options, simulate

    shots, models, count = [], [], [0]
    step = executor_mod.PhysicsExecutor._step

    def _step(self):
        count[0] += 1
        if count[0] % every == 0:
            w = self.world
            d = mujoco.MjData(w.model)
            mujoco.mj_copyData(d, w.model, w.data)
            shots.append((d, w.model.eq_data.copy()))
            if not models:
                models.append(w.model)
        step(self)

    executor_mod.PhysicsExecutor._step = _step
    try:
        r = simulate(program, kit, None, Options(pipelined=False))
    finally:
        executor_mod.PhysicsExecutor._step = step
    return r, copy.copy(models[0]), shots


def run_variant(mujoco, model, shots, repeat: int):
    """(CPU s per physics step, per-stage µs per step, mean solver iterations, end states)."""
    import numpy as np

    d = mujoco.MjData(model)
    ends, stage = [], dict.fromkeys(STAGES, 0.0)
    cpu, iters, steps = 0.0, 0, 0
    for r in range(repeat):
        for shot, eq in shots:
            mujoco.mj_copyData(d, model, shot)
            model.eq_data[:] = eq
            before = {s: d.timer[int(getattr(mujoco.mjtTimer, s))].duration for s in STAGES}
            it0 = 0
            c = time.thread_time()
            for _ in range(4):
                mujoco.mj_step(model, d)
                it0 += int(d.solver_niter[0])
            cpu += time.thread_time() - c
            iters += it0
            steps += 4
            for s in STAGES:
                stage[s] += d.timer[int(getattr(mujoco.mjtTimer, s))].duration - before[s]
            if r == 0:
                ends.append((d.xpos.copy(), d.qvel.copy()))
    return cpu / steps, {s: v / steps * 1e6 for s, v in stage.items()}, iters / steps, ends


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kit", default="lack_table")
    ap.add_argument("--every", type=int, default=25)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", default=None, help="comma-separated substrings of the variants to run")
    args = ap.parse_args(argv)

    import mujoco
    import numpy as np

    from abpl.driver import compile_paths
    from ikeabot.sim.kit import kit_from_spec, load_assembly

    data = ROOT / "tests" / "sim" / "data" / args.kit
    program = compile_paths([str(data / "blueprint.abpl"), str(data / "recipe.abpl")]).program
    kit = load_assembly(data / "assembly.json", kit_from_spec(ROOT / "examples" / args.kit / "parts.yaml"))
    load0 = os.getloadavg()[0]
    report, model, shots = snapshots(program, kit, args.every)
    print(f"MuJoCo {mujoco.__version__} options, {args.kit}: {len(shots)} snapshots of a run "
          f"({report.sim_time_s:.1f} s simulated, success {report.success}), every {args.every} ticks, "
          f"{args.repeat} repeats; nv {model.nv}, nbody {model.nbody}, ngeom {model.ngeom}, neq {model.neq}; "
          f"load average {load0:.2f} -> {os.getloadavg()[0]:.2f}")
    print()
    short = [s.removeprefix("mjTIMER_").lower() for s in STAGES]
    print("| options | µs CPU a step, mean of the rounds | solver iterations a step | " + " | ".join(short) +
          " | max body position diff (mm) | max velocity diff |")
    print("|---|---|---|" + "---|" * len(STAGES) + "---|---|")
    only = [s for s in (args.only or "").split(",") if s]
    chosen = {n: f for k, (n, f) in enumerate(variants(mujoco).items()) if k == 0 or not only or any(o in n for o in only)}
    models = {}
    for name, change in chosen.items():
        m = copy.copy(model)
        change(m.opt)
        models[name] = m
    totals = {n: [] for n in chosen}
    stage_sums = {n: dict.fromkeys(STAGES, 0.0) for n in chosen}
    iters, ends = {}, {}
    names = list(chosen)
    for r in range(args.repeat):  # rounds, the variants' order alternating (the machine's state drifts)
        for name in names if r % 2 == 0 else names[::-1]:
            per_step, stages, it, end = run_variant(mujoco, models[name], shots, 1)
            totals[name].append(per_step)
            for s in STAGES:
                stage_sums[name][s] += stages[s] / args.repeat
            iters[name] = it
            ends.setdefault(name, end)
    reference = ends[names[0]]
    for name in names:
        dpos = max(float(np.max(np.abs(a[0] - b[0]))) for a, b in zip(ends[name], reference)) * 1000
        dvel = max(float(np.max(np.abs(a[1] - b[1]))) for a, b in zip(ends[name], reference))
        t = totals[name]
        print(f"| {name} | {sum(t) / len(t) * 1e6:.1f} (min {min(t) * 1e6:.1f}) | {iters[name]:.2f} | "
              + " | ".join(f"{stage_sums[name][s]:.1f}" for s in STAGES) + f" | {dpos:.4f} | {dvel:.2e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
