"""Two robots place a panel together (skills.place_team): each takes one upright edge of a light panel
standing on the floor, they carry it up, across and down onto a raised support, the hole is captured and
the joint welded; both let go and back out. Nothing writes a pose (teleports 0)."""
from __future__ import annotations

import numpy as np
import pytest

from ikeabot.sim import grasps
from ikeabot.sim.actions import onto_edge, team_grip
from ikeabot.sim.kit import Geom, SimPartType
from ikeabot.sim.robot import workcell
from ikeabot.sim.robot.handle import body_pose
from ikeabot.sim.skills.place_team import Seat, team_place

SIZE = (0.30, 0.02, 0.40)  # the panel: 0.3 m wide, 20 mm thick, 0.4 m tall (too tall to grasp from above)
SUPPORT = (0.40, 0.20, 0.10)  # fixed box, its top 0.10 m up, its near edge at y = 0.05
PART_HOLE = (np.array([0.0, 0.0, -0.20]), np.array([0.0, 0.0, 1.0]))  # the panel's bottom, into it
TARGET_HOLE = (np.array([0.0, 0.08, 0.05]), np.array([0.0, 0.0, -1.0]))  # the support's top, into it
PLACE = np.array([0.0, 0.03, 0.30])  # the panel's centre at its place


@pytest.fixture(scope="module")
def placed():
    cell = workcell.build(parts=[workcell.Part("panel", SIZE, (0.0, 0.12, 0.20), mass=0.2),
                                 workcell.Part("support", SUPPORT, (0.0, -0.05, 0.05), fixed=True)],
                          robots=[(-0.9, 0.1, 0.0), (0.9, 0.1, 180.0)], joints=[("panel", "support")])
    panel, support = cell.body("panel"), cell.body("support")
    part = SimPartType("panel", (Geom("box", SIZE),), (), 0.2)
    robots = cell.robots
    T = body_pose(cell.data, panel)
    grips = []
    edges = [team_grip(part, T, None, e, 0.16) for e in (0, 1)]
    for k, r in enumerate(robots):  # each robot the edge nearer it
        g = min(edges, key=lambda g: np.linalg.norm(T[:3, :3] @ np.asarray(g.point) + T[:3, 3] - r.tcp_pos()))
        weld = cell.holds[k].grip["panel"]
        grips.append((onto_edge(r, panel, g, weld, [panel, support], [o for o in robots if o is not r]), weld))
    gap = 0.001
    path = lambda: [np.array([0.0, 0.12, 0.35]), np.array([0.0, 0.03, 0.35]), PLACE + [0.0, 0.0, gap]]  # noqa: E731
    seat = Seat(robots[0], panel, PART_HOLE, support, TARGET_HOLE, "joint__panel__support")
    skill = team_place(robots, panel, grips, path, lambda: np.eye(3), seat)
    (st,) = cell.run([skill], 150.0)
    for _ in range(50):  # 1 s: the panel rests on its weld and the support
        cell.step()
    return cell, st, seat


def test_two_robots_put_the_panel_on_its_place(placed):
    cell, st, seat = placed
    assert st.done, (st.cause, st.detail)
    T = body_pose(cell.data, cell.body("panel"))
    assert np.linalg.norm(T[:3, 3] - PLACE) < 0.004, T[:3, 3]
    assert np.degrees(np.arccos(np.clip((np.trace(T[:3, :3]) - 1) / 2, -1, 1))) < 2.0
    assert seat.result["capture_lateral_m"] < 0.004
    assert cell.guard.writes == 0  # nothing wrote a pose


def test_both_let_go(placed):
    cell, st, _ = placed
    panel = cell.body("panel")
    for k, r in enumerate(cell.robots):
        left, right = r.finger_contacts(panel)
        assert not (left or right)
        assert not cell.data.eq_active[__import__("ikeabot.sim.robot.handle", fromlist=["eq_id"]).eq_id(
            cell.model, cell.holds[k].grip["panel"])]
    joint = __import__("ikeabot.sim.robot.handle", fromlist=["eq_id"]).eq_id(cell.model, "joint__panel__support")
    assert cell.data.eq_active[joint]
