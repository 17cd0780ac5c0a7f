"""Navigate: around a part, and two robots crossing with reciprocal avoidance."""
from __future__ import annotations

import math

import numpy as np

from ikeabot.sim.robot import workcell
from ikeabot.sim.skills.navigate import Navigate, base_rect, footprint, polys_overlap

from .scenes import P


def test_around_an_obstacle_without_touching_it():
    cell = workcell.build(parts=[P("box", (0.3, 0.8, 0.3), (1.0, 0.0, 0.15), mass=5.0)], robots=[(0.0, 0.0, 0.0)])
    h = cell.robots[0]
    box = cell.body("box")
    nav = Navigate(h, (2.0, 0.0, math.pi / 2), obstacles=[box])
    poly = footprint(cell.model, cell.data, box)
    touched = False
    end = cell.t + 40
    while cell.t < end:
        st = nav.tick(cell.t)
        if not st.running:
            break
        cell.step()
        touched |= h.touches(box) or polys_overlap(base_rect(*h.base_pose()), poly)
    assert st.done, st
    x, y, yaw = h.base_pose()
    assert math.hypot(x - 2.0, y) < 0.012 and abs(math.degrees(yaw) - 90) < 1.5
    assert not touched
    assert np.allclose(cell.data.xpos[box], (1.0, 0.0, 0.15), atol=1e-3)  # not pushed
    assert cell.guard.writes == 0


def test_two_robots_crossing():
    cell = workcell.build(robots=[(0.0, 0.0, 0.0), (3.0, 0.05, 180.0)])
    a, b = cell.robots
    na = Navigate(a, (3.0, 0.0, 0.0), others=[b])
    nb = Navigate(b, (0.0, 0.0, math.pi), others=[a])
    closest, touched = math.inf, False
    end = cell.t + 40
    while cell.t < end:
        sts = [na.tick(cell.t), nb.tick(cell.t)]
        if not any(s.running for s in sts):
            break
        cell.step()
        closest = min(closest, float(np.linalg.norm(a.base_pose()[:2] - b.base_pose()[:2])))
        touched |= polys_overlap(base_rect(*a.base_pose()), base_rect(*b.base_pose()))
    assert all(s.done for s in sts), sts
    assert not touched and closest > 0.6
    assert np.linalg.norm(a.base_pose()[:2] - (3.0, 0.0)) < 0.012
    assert np.linalg.norm(b.base_pose()[:2] - (0.0, 0.0)) < 0.012
    assert cell.guard.writes == 0


def test_no_path_is_blocked():
    wall = [P(f"w{k}", (0.1, 0.1, 0.3), (math.cos(a) * 1.0, math.sin(a) * 1.0, 0.15), fixed=True)
            for k, a in enumerate(np.linspace(0, 2 * math.pi, 40, endpoint=False))]
    cell = workcell.build(parts=wall, robots=[(0.0, 0.0, 0.0)])
    nav = Navigate(cell.robots[0], (3.0, 0.0, 0.0), obstacles=[cell.body(p.name) for p in wall])
    (st,) = cell.run([nav], 5.0)
    assert st.failed and st.cause == "blocked"
