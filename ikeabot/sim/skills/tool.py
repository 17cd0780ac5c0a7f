"""Tool change: take the Torq tool from its dock on the base (undock) and put it back (dock).

    ToolUndock(robot)   # tool docked → coupled to the wrist
    ToolDock(robot)     # coupled → docked

Section VII.A: the tool rests on a steel plate on the base; the arm pulls it straight off, and
magnets guide the coupling. Here: the tcp goes to 6 cm before the tool's coupling frame along
its approach axis, then onto it (2 mm, 2°); then the weld tool ↔ wrist is switched on at the
relative pose of that moment and the dock weld off, the fingers close on the handle, and the
tcp pulls 8 cm straight back. Docking is the reverse, onto the dock frame on the base. Failures
are the Reach's ('unreachable', 'joint limit', ...).
"""
from __future__ import annotations

import numpy as np

from ..robot import youbot
from ..robot.handle import RobotHandle, body_pose, eq_id, weld_now, weld_off
from .grasp import Open
from .reach import Goal, Reach
from .status import Call, Sequence

PRE = 0.06
PULL = 0.08


def tool_pose(robot: RobotHandle) -> np.ndarray:
    d = robot.data
    T = np.eye(4)
    T[:3, :3] = d.site_xmat[robot.tool_site].reshape(3, 3)
    T[:3, 3] = d.site_xpos[robot.tool_site]
    return T


def dock_pose(robot: RobotHandle) -> np.ndarray:
    return body_pose(robot.data, robot.base_body) @ youbot.dock_in_base()


def coupled(robot: RobotHandle) -> bool:
    return bool(robot.data.eq_active[eq_id(robot.model, robot.names.tool_couple)])


def docked(robot: RobotHandle) -> bool:
    return bool(robot.data.eq_active[eq_id(robot.model, robot.names.tool_dock)])


def _along(T: np.ndarray, dz: float) -> Goal:
    return Goal(T[:3, 3] + dz * T[:3, 2], rot=T[:3, :3])


class ToolUndock(Sequence):
    def __init__(self, robot: RobotHandle):
        couple = eq_id(robot.model, robot.names.tool_couple)
        dock = eq_id(robot.model, robot.names.tool_dock)

        def switch():
            weld_now(robot.model, robot.data, couple)
            weld_off(robot.data, dock)
            robot.set_gripper(0.007)  # onto the handle (the handle has no contacts)

        super().__init__(
            Open(robot),
            lambda: Reach(robot, _along(tool_pose(robot), -PRE)),
            lambda: Reach(robot, _along(tool_pose(robot), 0.0), speed=0.04, tol=0.002),
            Call(switch),
            lambda: Reach(robot, _along(tool_pose(robot), -PULL), speed=0.06),
        )


class ToolDock(Sequence):
    def __init__(self, robot: RobotHandle):
        couple = eq_id(robot.model, robot.names.tool_couple)
        dock = eq_id(robot.model, robot.names.tool_dock)

        def switch():
            weld_now(robot.model, robot.data, dock)
            weld_off(robot.data, couple)

        super().__init__(
            lambda: Reach(robot, _along(dock_pose(robot), -PRE)),
            lambda: Reach(robot, _along(dock_pose(robot), 0.0), speed=0.04, tol=0.002),
            Call(switch),
            Open(robot),
            lambda: Reach(robot, _along(dock_pose(robot), -PULL), speed=0.06),
        )
