"""One leg picked, handed off to the Torq ring, placed and screwed into a fixed top; a misaligned leg
that misses its hole; the Torq tool docked and undocked; a two-robot flip of a light box."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ikeabot.sim.robot import workcell
from ikeabot.sim.robot.handle import eq_id
from ikeabot.sim.skills import actions, tool

from .scenes import LEG_GRASP, LEG_HOLE, RING_STATION, TOP_HOLE, P, leg_and_top, relative


@pytest.fixture(scope="module")
def handed_off():
    """The leg picked by robot 0 and handed to robot 1's Torq ring (one run, forked by the tests)."""
    cell = leg_and_top()
    g, k = cell.robots
    leg, top = cell.body("leg"), cell.body("top")
    pick = actions.pick_up(g, leg, LEG_GRASP, cell.holds[0].grip["leg"], [leg, top], [k])
    (st,) = cell.run([pick], 60.0)
    assert st.done, st
    assert eq_id(cell.model, cell.holds[0].grip["leg"]) >= 0 and cell.data.eq_active[
        eq_id(cell.model, cell.holds[0].grip["leg"])]
    assert cell.data.xpos[leg][2] > 0.15  # held up
    ho = actions.hand_off(g, k, leg, cell.holds[0].grip["leg"], cell.holds[1].ring["leg"], RING_STATION,
                          obstacles=[leg, top])
    (st,) = cell.run([ho], 60.0)
    assert st.done, st
    assert cell.guard.writes == 0
    return cell


def _attach(cell, **kw):
    g, k = cell.robots
    leg, top = cell.body("leg"), cell.body("top")
    return actions.attach(k, leg, LEG_HOLE, top, TOP_HOLE, cell.joints[("leg", "top")], cell.holds[1].ring["leg"],
                          [leg, top], [g], **kw)


def test_handed_off_to_the_ring(handed_off):
    cell = handed_off
    d, m = cell.data, cell.model
    assert d.eq_active[eq_id(m, cell.holds[1].ring["leg"])]
    assert not d.eq_active[eq_id(m, cell.holds[0].grip["leg"])]
    assert tool.coupled(cell.robots[1]) and not tool.docked(cell.robots[1])
    assert not cell.robots[0].touches(cell.body("leg"))


def test_leg_placed_and_screwed(handed_off):
    cell = handed_off.fork()
    at = _attach(cell)
    (st,) = cell.run([at], 60.0)
    assert st.done, st
    T = relative(cell, "top", "leg")
    # mated: the leg's hole on the top's hole, the leg's axis along the top's +z (out of the face)
    hole = np.asarray(TOP_HOLE[0])
    assert np.linalg.norm(T[:3, 3] - (hole + [0, 0, 0.2])) < 0.002
    assert math.degrees(math.acos(min(1.0, T[2, 0]))) < 1.0
    screw = at.parts[1]
    assert screw.result["turns"] == pytest.approx(12.0, abs=0.05)  # 12 mm at 1 mm per turn
    d, m = cell.data, cell.model
    assert d.eq_active[eq_id(m, cell.joints[("leg", "top")])]
    assert not d.eq_active[eq_id(m, cell.holds[1].ring["leg"])]
    for _ in range(100):  # stays put once the robot is gone
        cell.step()
    assert np.linalg.norm(relative(cell, "top", "leg")[:3, 3] - T[:3, 3]) < 5e-4
    assert cell.guard.writes == 0


def test_misaligned_leg_misses_the_hole(handed_off):
    cell = handed_off.fork()
    true_hole = ((-0.2, 0.0, 0.008), (1.0, 0.0, 0.0))  # 8 mm off where the robot believes it is
    (st,) = cell.run([_attach(cell, true_part_hole=true_hole)], 60.0)
    assert st.failed and st.cause == "missed hole", st
    assert "8.0 mm" in st.detail
    assert not cell.data.eq_active[eq_id(cell.model, cell.joints[("leg", "top")])]
    assert cell.guard.writes == 0


def test_tool_undock_and_dock():
    cell = workcell.build(robots=[(0.3, -0.2, 30.0)])
    h = cell.robots[0]
    (st,) = cell.run([actions.tool_undock(h)], 30.0)
    assert st.done, st
    assert tool.coupled(h) and not tool.docked(h)
    assert np.linalg.norm(tool.tool_pose(h)[:3, 3] - h.tcp_pos()) < 0.003  # on the wrist, where it coupled
    lifted = tool.tool_pose(h)[2, 3] - tool.dock_pose(h)[2, 3]
    assert lifted > 0.05  # pulled off the plate
    (st,) = cell.run([actions.tool_dock(h)], 30.0)
    assert st.done, st
    assert tool.docked(h) and not tool.coupled(h)
    assert np.linalg.norm(tool.tool_pose(h)[:3, 3] - tool.dock_pose(h)[:3, 3]) < 0.003
    assert cell.guard.writes == 0


def test_two_robot_flip_of_a_light_box():
    W, H, hy = 0.10, 0.24, 0.22
    handles = (((0.05, 0.03, 0.08), (-W / 2 - 0.025, hy, 0.03)), ((0.05, 0.03, 0.08), (-W / 2 - 0.025, -hy, 0.03)))
    grips = [(-W / 2 - 0.035, hy, 0.03), (-W / 2 - 0.035, -hy, 0.03)]  # the finger tips 2 cm clear of the face
    cell = workcell.build(parts=[P("box", (W, 0.6, H), (0.0, 0.0, H / 2), mass=0.3, extra=handles)],
                          robots=[(-1.2, 0.5, 0.0), (-1.2, -0.5, 0.0)])
    a, b = cell.robots
    box = cell.body("box")
    fl = actions.flip([a, b], [box], grips, [cell.holds[0].grip["box"],
                      cell.holds[1].grip["box"]], (1.0, 0.0))
    (st,) = cell.run([fl], 80.0)
    assert st.done, st
    z = cell.data.xmat[box].reshape(3, 3)[:, 2]
    assert math.degrees(math.acos(min(1.0, z @ [1.0, 0.0, 0.0]))) < 5.0  # tipped over onto its far face
    assert cell.data.xpos[box][2] == pytest.approx(W / 2, abs=0.005)  # lying on the floor
    assert cell.data.xpos[box][0] > 0.1  # about the far edge (x = +0.05), not the near one
    assert cell.guard.writes == 0


def test_hand_off_gripper_to_gripper():
    cell = leg_and_top()
    g, k = cell.robots
    leg, top = cell.body("leg"), cell.body("top")
    (st,) = cell.run([actions.pick_up(g, leg, LEG_GRASP, cell.holds[0].grip["leg"], [leg, top], [k])], 60.0)
    assert st.done, st
    ho = actions.hand_off(g, k, leg, cell.holds[0].grip["leg"], cell.holds[1].grip["leg"], RING_STATION,
                          obstacles=[leg, top], with_ring=False)
    (st,) = cell.run([ho], 60.0)
    assert st.done, st
    d, m = cell.data, cell.model
    assert d.eq_active[eq_id(m, cell.holds[1].grip["leg"])] and not d.eq_active[eq_id(m, cell.holds[0].grip["leg"])]
    assert all(k.finger_contacts(leg)) and tool.docked(k)
    assert cell.data.xpos[leg][2] > 0.15  # still up, now in the taker's hand
    assert cell.guard.writes == 0
