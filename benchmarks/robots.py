"""Robot skills benchmark: real-time factor of the youBot skills in small worlds, headless.

    .venv/bin/python benchmarks/robots.py [--repeat 1]

Runs the skills' test scenes (tests/sim/skills/scenes.py): one leg picked by robot 0, handed to
robot 1's Torq ring, placed and screwed into a fixed top; two robots crossing; a two-robot flip of
a light box; the Torq tool undocked and docked. For each: simulated seconds, wall seconds, CPU
seconds of this process, and the real-time factors sim/wall and sim/CPU (the machine is shared:
CPU time says what the skills cost, wall time what a run took). Also each action's simulated
duration beside the paper's (pick up leg 20 s, hand off 6 s, place + screw 13 + 45 s, flip 50 s).
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def timed(cell, skills, limit):
    w, c, s = time.perf_counter(), time.process_time(), cell.t
    statuses = cell.run(skills, limit)
    return statuses, cell.t - s, time.perf_counter() - w, time.process_time() - c


def scenario_leg():
    from ikeabot.sim.skills import actions
    from tests.sim.skills.scenes import LEG_GRASP, LEG_HOLE, RING_STATION, TOP_HOLE, leg_and_top

    cell = leg_and_top()
    g, k = cell.robots
    leg, top = cell.body("leg"), cell.body("top")
    rows = []
    steps = [("pick up leg", 20.0, actions.pick_up(g, leg, LEG_GRASP, cell.holds[0].grip["leg"], [leg, top], [k])),
             ("hand off (incl. drive, tool undock)", 6.0,
              actions.hand_off(g, k, leg, cell.holds[0].grip["leg"], cell.holds[1].ring["leg"], RING_STATION,
                               obstacles=[leg, top])),
             ("attach: place + screw (incl. drive)", 58.0,
              actions.attach(k, leg, LEG_HOLE, top, TOP_HOLE, cell.joints[("leg", "top")], cell.holds[1].ring["leg"],
                             [leg, top], [g]))]
    for name, paper, skill in steps:
        (st,), sim, wall, cpu = timed(cell, [skill], 120.0)
        rows.append((name, paper, st, sim, wall, cpu))
    return rows, cell.guard.writes


def scenario_crossing():
    from ikeabot.sim.robot import workcell
    from ikeabot.sim.skills.navigate import Navigate

    cell = workcell.build(robots=[(0.0, 0.0, 0.0), (3.0, 0.05, 180.0)])
    a, b = cell.robots
    sts, sim, wall, cpu = timed(cell, [Navigate(a, (3.0, 0.0, 0.0), others=[b]),
                                       Navigate(b, (0.0, 0.0, math.pi), others=[a])], 40.0)
    return [("two robots crossing 3 m", None, sts[0] if sts[0].failed else sts[1], sim, wall, cpu)], cell.guard.writes


def scenario_flip():
    from ikeabot.sim.robot import workcell
    from ikeabot.sim.skills import actions
    from tests.sim.skills.scenes import P

    W, H, hy = 0.10, 0.24, 0.22
    handles = (((0.05, 0.03, 0.08), (-W / 2 - 0.025, hy, 0.03)), ((0.05, 0.03, 0.08), (-W / 2 - 0.025, -hy, 0.03)))
    grips = [(-W / 2 - 0.035, hy, 0.03), (-W / 2 - 0.035, -hy, 0.03)]  # the finger tips 2 cm clear of the face
    cell = workcell.build(parts=[P("box", (W, 0.6, H), (0.0, 0.0, H / 2), mass=0.3, extra=handles)],
                          robots=[(-1.2, 0.5, 0.0), (-1.2, -0.5, 0.0)])
    a, b = cell.robots
    box = cell.body("box")
    fl = actions.flip([a, b], [box], grips,
                      [cell.holds[0].grip["box"], cell.holds[1].grip["box"]], (1.0, 0.0))
    (st,), sim, wall, cpu = timed(cell, [fl], 80.0)
    return [("flip a light box 90 deg (incl. drive, grasp)", 50.0, st, sim, wall, cpu)], cell.guard.writes


def scenario_tool():
    from ikeabot.sim.robot import workcell
    from ikeabot.sim.skills import actions
    from ikeabot.sim.skills.status import Sequence

    cell = workcell.build(robots=[(0.3, -0.2, 30.0)])
    h = cell.robots[0]
    (st,), sim, wall, cpu = timed(cell, [Sequence(actions.tool_undock(h), actions.tool_dock(h))], 60.0)
    return [("tool undock + dock", None, st, sim, wall, cpu)], cell.guard.writes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args(argv)
    print("| scene / action | paper s | result | sim s | wall s | CPU s | sim/wall | sim/CPU |")
    print("|---|---:|---|---:|---:|---:|---:|---:|")
    total = [0.0, 0.0, 0.0]
    writes = 0
    for _ in range(args.repeat):
        for scenario in (scenario_leg, scenario_crossing, scenario_flip, scenario_tool):
            rows, w = scenario()
            writes += w
            for name, paper, st, sim, wall, cpu in rows:
                total[0] += sim
                total[1] += wall
                total[2] += cpu
                result = "ok" if st.done else f"{st.state}: {st.cause}"
                print(f"| {name} | {'' if paper is None else f'{paper:g}'} | {result} | {sim:.1f} | {wall:.1f} | "
                      f"{cpu:.1f} | {sim / wall:.1f}x | {sim / cpu:.1f}x |")
    print(f"| **all** | | | {total[0]:.1f} | {total[1]:.1f} | {total[2]:.1f} | {total[0] / total[1]:.1f}x | "
          f"{total[0] / total[2]:.1f}x |")
    print(f"\nwrites to qpos/qvel/mocap after building: {writes}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
