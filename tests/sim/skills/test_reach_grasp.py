"""Reach (differential IK on mj_jac, joint limits) and grasp/lift/hold, without writes to the state."""
from __future__ import annotations

import numpy as np
import pytest

from ikeabot.sim.robot import workcell
from ikeabot.sim.skills.grasp import Grasp, Open
from ikeabot.sim.skills.reach import Goal, MoveJoints, Reach
from ikeabot.sim.skills.status import Sequence

from .scenes import LEG, P

DOWN = np.array([0.0, 0.0, -1.0])


class LimitWatch:
    """Ticks a skill and records the worst excursion of the arm beyond its joint ranges."""

    def __init__(self, skill, robot):
        self.skill, self.robot, self.worst = skill, robot, 0.0

    def tick(self, t):
        q, rng = self.robot.arm_q(), self.robot.arm_range
        self.worst = max(self.worst, float(np.max(np.maximum(rng[:, 0] - q, q - rng[:, 1]))))
        return self.skill.tick(t)


def test_reach_within_tolerance_and_limits():
    cell = workcell.build(robots=[(0.0, 0.0, 0.0)])
    h = cell.robots[0]
    goals = [Goal(np.array([0.42, 0.0, 0.10]), axis=DOWN),
             Goal(np.array([0.30, 0.25, 0.45]))]
    for goal in goals:
        watch = LimitWatch(Reach(h, goal), h)
        (st,) = cell.run([watch], 15.0)
        assert st.done, st
        assert np.linalg.norm(h.tcp_pos() - goal.pos) < 0.004
        if goal.axis is not None:
            assert np.degrees(np.arccos(h.tcp_mat()[:, 2] @ goal.axis)) < 2.5
        assert watch.worst < 0.01  # inside the joint ranges (contact softness aside)
    assert cell.guard.writes == 0


def test_reach_out_of_range_fails_with_a_cause():
    cell = workcell.build(robots=[(0.0, 0.0, 0.0)])
    (st,) = cell.run([Reach(cell.robots[0], Goal(np.array([1.3, 0.0, 0.3])))], 15.0)
    assert st.failed and st.cause == "unreachable"
    (st,) = cell.run([Reach(cell.robots[0], Goal(np.array([1.3, 0.0, 0.3])), plan=False, timeout=3.0)], 5.0)
    assert st.failed and st.cause in ("singular", "joint limit", "unreachable")


def test_move_joints_clips_to_the_ranges():
    cell = workcell.build(robots=[(0.0, 0.0, 0.0)])
    h = cell.robots[0]
    (st,) = cell.run([MoveJoints(h, [0.0, 3.0, 0.0, 0.0, 0.0])], 6.0)  # A2 asked past its +90°
    assert st.done
    assert h.arm_cmd()[1] == pytest.approx(1.5708)  # the setpoint stops at the limit
    assert 1.5708 - 0.05 < h.arm_q()[1] <= 1.5708 + 0.005  # the stretched arm sags a little under gravity


def test_grasp_lift_and_hold_a_half_kilo_leg():
    cell = workcell.build(parts=[P("leg", LEG, (0.42, 0.0, 0.025), yaw_deg=90.0)], robots=[(0.0, 0.0, 0.0)])
    h = cell.robots[0]
    leg = cell.body("leg")
    assert cell.model.body_subtreemass[leg] == pytest.approx(0.5)
    R = np.column_stack([[0, 1.0, 0], [1.0, 0, 0], DOWN])  # approach down, tcp x along the leg (world y)
    lift = Goal(np.array([0.42, 0.0, 0.18]), rot=R)
    seq = Sequence(Open(h), Reach(h, Goal(np.array([0.42, 0.0, 0.13]), rot=R)),
                   Reach(h, Goal(np.array([0.42, 0.0, 0.03]), rot=R), speed=0.04, tol=0.002),
                   Grasp(h, leg, cell.holds[0].grip["leg"]), Reach(h, lift, speed=0.08))
    (st,) = cell.run([seq], 30.0)
    assert st.done, st
    assert 0.045 < h.gap() < 0.055  # closed on the 0.05 m leg
    assert all(h.finger_contacts(leg))
    z0 = cell.data.xpos[leg][2]
    assert z0 > 0.14
    for _ in range(100):  # hold it 2 s
        cell.step()
    assert abs(cell.data.xpos[leg][2] - z0) < 0.003
    assert cell.guard.writes == 0


def test_grasp_on_nothing_fails():
    cell = workcell.build(robots=[(0.0, 0.0, 0.0)], parts=[P("leg", LEG, (1.5, 0.0, 0.025))])
    h = cell.robots[0]
    (st,) = cell.run([Sequence(Open(h), Grasp(h, cell.body("leg"), cell.holds[0].grip["leg"]))], 10.0)
    assert st.failed and st.cause == "dropped part"
