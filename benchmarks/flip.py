"""Lack flip benchmark: the upside-down table (legs welded at set-up) turned onto its legs by two
youBots, headless; what it takes from the arms.

    .venv/bin/python benchmarks/flip.py [--spin] [--kit lack_stool]

The scene is tests/sim/skills/test_flip.py's (the kit scene of `ikeabot simulate`, the four legs at
their places in assembly.json and welded to the top before the world is sealed); `--spin` turns
each leg about its own axis as the screwing left them in a full run (123.5, 43.5, 125.6, 12.7 deg),
so the grips must yaw. Prints: the flip's simulated duration (paper: 50 s) and wall time; each
segment's phase times and how far its grips tracked; per robot and arm joint the largest actuator
torque while the assembly was held, beside the joint's force limit (the URDF effort); and whether
the run stayed teleport-free. `--kit lack_stool`: the stool's shelf with its four legs (the posts and
the seat wait in the layout), whose first segment is turned in two parts with a re-grasp; then also
each robot's largest torques while it held the assembly alone (the other re-grasping). The segment
table lists each Flip run (the stool's first segment is two). Nothing is
asserted; numbers go to benchmarks/RESULTS.md.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SPIN = (123.5, 43.5, 125.6, 12.7)


def spun(kit, degrees):
    import math

    import mujoco

    def prepare(world):
        base = kit.base
        frame = world.scene.start_poses[base] @ np.linalg.inv(kit.poses[base])
        for inst in kit.instances:
            if inst == base or not inst.startswith("leg_"):  # (the Lack: every other part is a leg)
                continue
            T = frame @ kit.poses[inst]
            part = kit.part(inst)
            hole = part.holes[0]
            a = math.radians(degrees[int(inst.rsplit("_", 1)[1]) % len(degrees)])
            q = np.zeros(4)
            R = np.zeros(9)
            mujoco.mju_axisAngle2Quat(q, np.asarray(hole.direction, float), a)
            mujoco.mju_quat2Mat(R, q)
            S = np.eye(4)
            S[:3, :3] = R.reshape(3, 3)
            c = np.asarray(hole.position, float)
            S[:3, 3] = c - S[:3, :3] @ c  # about the hole's axis
            T = T @ S
            mujoco.mju_mat2Quat(q, T[:3, :3].reshape(9))
            world.write_state(world.scene.part_body[inst], qpos=np.concatenate([T[:3, 3], q]))
            world.join(inst, base)
    return prepare


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spin", action="store_true", help="legs turned about their axes as a full run leaves them")
    ap.add_argument("--kit", default="lack_table", choices=("lack_table", "lack_stool"))
    args = ap.parse_args(argv)
    from ikeabot.sim.actions import make_action
    from ikeabot.sim.executor import PhysicsExecutor
    from ikeabot.sim.robot.handle import eq_id
    from ikeabot.sim.robot.youbot import JOINT_EFFORT
    from ikeabot.sim.skills.flip import Flip
    from ikeabot.sim.tasks import Task
    from tests.sim.helpers import DATA, kit_of, program_of

    kit = kit_of(args.kit)
    program = program_of(DATA / args.kit / "blueprint.abpl")
    ex = PhysicsExecutor(program, kit, None, prepare=spun(kit, SPIN if args.spin else (0.0,)))
    w = ex.world
    names = ("delivery_robot[0]", "assembly_robot[0]")
    robots = [ex.crew.handle(n) for n in names]
    action = make_action(Task("flip", names, kit.base, flip_prop="upside_down"), ex)
    held = [kit.base] + [i for i in kit.instances if i.startswith("leg_")]
    welds = [[eq_id(w.model, ex.crew.holds[n].grip[ex.scene.part_body[i]]) for i in held] for n in names]
    peak = np.zeros((len(robots), 5))
    alone = np.zeros((len(robots), 5))  # while that robot alone held the assembly
    flips, phases = [], []
    last_kind, since = None, 0.0
    wall, cpu, t0 = time.perf_counter(), time.process_time(), w.time

    def current(skill):
        from ikeabot.sim.skills.status import Parallel, Sequence
        while True:
            if isinstance(skill, Sequence) and skill.current is not None:
                skill = skill.current
            elif getattr(skill, "skill", None) is not None:
                skill = skill.skill
            elif getattr(skill, "action", None) is not None:  # skills.recover.LetGo around the flip
                skill = skill.action
            elif isinstance(skill, Parallel):
                return skill
            else:
                return skill

    while w.time - t0 < 400.0:
        st = action.tick(w.time)
        if not st.running:
            break
        leaf = current(action)
        kind = "flip" if isinstance(leaf, Flip) else "grasp, release, drive"
        if isinstance(leaf, Flip) and (not flips or flips[-1] is not leaf):
            flips.append(leaf)
        if kind != last_kind:
            if last_kind is not None:
                phases.append((last_kind, w.time - since))
            last_kind, since = kind, w.time
        if kind == "flip":
            for k, r in enumerate(robots):
                peak[k] = np.maximum(peak[k], np.abs(r.data.actuator_force[r.arm_act]))
        holding = [any(w.data.eq_active[e] for e in mine) for mine in welds]
        if sum(holding) == 1:
            k = holding.index(True)
            alone[k] = np.maximum(alone[k], np.abs(robots[k].data.actuator_force[robots[k].arm_act]))
        w.step()
    phases.append((last_kind, w.time - since))
    print(f"flip of {args.kit} ({'legs turned about their axes' if args.spin else 'legs square'}): "
          f"{st.state}{' (' + str(st.cause) + ': ' + st.detail + ')' if st.failed else ''}")
    import os

    print(f"simulated {w.time - t0:.1f} s (paper 50 s), wall {time.perf_counter() - wall:.1f} s, "
          f"CPU {time.process_time() - cpu:.1f} s (this process), teleports {w.teleports}, "
          f"load average {os.getloadavg()[0]:.1f}")
    print("| phase | simulated s |\n|---|---|")
    for kind, dur in phases:
        print(f"| {kind} | {dur:.1f} |")
    print("| segment | tracked to (deg) |\n|---|---|")
    for k, f in enumerate(flips):
        print(f"| {k + 1} | {np.degrees(f.done_angle):.0f} |")
    print("| robot | " + " | ".join(f"a{j + 1} peak / limit (N·m)" for j in range(5)) + " |")
    print("|---|" + "---|" * 5)
    for name, row in zip(names, peak):
        print(f"| {name} | " + " | ".join(f"{v:.2f} / {lim:g}" for v, lim in zip(row, JOINT_EFFORT)) + " |")
    if alone.any():
        print("while it alone held the assembly (the stool: the other re-grasping; else the moments one grasps or "
              "lets go before the other):")
        for name, row in zip(names, alone):
            print(f"| {name} | " + " | ".join(f"{v:.2f} / {lim:g}" for v, lim in zip(row, JOINT_EFFORT)) + " |")
    return 0 if st.done else 1


if __name__ == "__main__":
    raise SystemExit(main())
