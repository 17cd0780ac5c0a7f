"""Two robots pick a bar too heavy for one (skills.place_team.team_lift): the bench's stretcher's size and
0.69 kg (more than one youBot's 0.5 kg, within two's 1 kg) lying on the floor; each robot grips it from above
near one end where it lies (grip_from_above: the weld only with both fingers in contact), and together they
lift it 0.10 m, level. Nothing writes a pose (teleports 0)."""
from __future__ import annotations

import numpy as np
import pytest

from ikeabot.sim import grasps
from ikeabot.sim.kit import Geom, SimPartType
from ikeabot.sim.robot import workcell
from ikeabot.sim.robot.handle import body_pose, eq_id
from ikeabot.sim.skills.place_team import grip_from_above, team_lift

BAR = (0.92, 0.05, 0.05)  # the bench's stretcher
MASS = 0.69
FROM_END = 0.20  # m: each grip this far in from its end of the bar
RISE = 0.10


@pytest.fixture(scope="module")
def lifted():
    cell = workcell.build(parts=[workcell.Part("bar", BAR, (0.0, 0.0, 0.025), mass=MASS)],
                          robots=[(-0.26, -0.75, 90.0), (0.26, -0.75, 90.0)])
    bar = cell.body("bar")
    T0 = body_pose(cell.data, bar)
    g = grasps.choose(SimPartType("bar", (Geom("box", BAR),), (), MASS), T0, grasps.Gripper.youbot())
    assert g.kind == "top", g
    grips = []
    for k, (r, sign) in enumerate(zip(cell.robots, (-1.0, 1.0))):
        point = np.asarray(g.point, float) + [sign * (BAR[0] / 2 - FROM_END), 0.0, 0.0]
        weld = cell.holds[k].grip["bar"]
        grips.append((grip_from_above(r, bar, point, g.x_axis, weld, [bar], [o for o in cell.robots if o is not r]),
                      weld))
    (st,) = cell.run([team_lift(cell.robots, bar, grips, RISE)], 90.0)
    return cell, st, T0


def test_two_robots_lift_the_bar_level(lifted):
    cell, st, T0 = lifted
    assert st.done, (st.cause, st.detail)
    T = body_pose(cell.data, cell.body("bar"))
    assert T[2, 3] - T0[2, 3] == pytest.approx(RISE, abs=0.004)
    assert np.linalg.norm(T[:2, 3] - T0[:2, 3]) < 0.01
    assert np.degrees(np.arccos(np.clip(T[:3, 0] @ T0[:3, 0], -1, 1))) < 2.0  # level: its long axis kept
    assert cell.guard.writes == 0


def test_each_hand_holds_it_with_both_fingers(lifted):
    cell, st, _ = lifted
    bar = cell.body("bar")
    for k, r in enumerate(cell.robots):
        left, right = r.finger_contacts(bar)
        assert left and right, k
        assert cell.data.eq_active[eq_id(cell.model, cell.holds[k].grip["bar"])]
