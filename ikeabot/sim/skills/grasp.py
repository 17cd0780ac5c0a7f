"""Grasp, release and open: the parallel gripper.

    Grasp(robot, part_body, weld)   # weld: the robot's inactive palm ↔ part weld (youbot.add_holds)
    Release(robot, weld)
    Open(robot)

Grasp closes both fingers (one actuator, the fingers coupled by a joint equality) at 0.03 m/s
(the Webots/LUHbots gripper speed) until both pads touch the part; then it switches the weld on
at the relative pose of that moment (robot/handle.weld_now) and keeps squeezing. It fails with
'dropped part' when the fingers close on nothing or only one touches when they stop.
Release switches the weld off and opens the fingers fully; Open only opens them.
"""
from __future__ import annotations

from ..robot import youbot
from ..robot.handle import RobotHandle, eq_id, weld_now, weld_off
from .status import DONE, RUNNING, Skill, failed

CLOSE_SPEED = 0.03  # m/s of gap (both fingers together)


class Open(Skill):
    def __init__(self, robot: RobotHandle, travel: float = youbot.FINGER_TRAVEL, timeout: float = 3.0):
        super().__init__()
        self.robot, self.travel, self.timeout = robot, travel, timeout

    def step(self, t, dt):
        r = self.robot
        cmd = r.gripper_cmd()
        r.set_gripper(min(self.travel, cmd + CLOSE_SPEED / 2 * dt) if cmd < self.travel else self.travel)
        if abs(r.finger_travel() - self.travel) < 3e-3 and r.gripper_cmd() >= self.travel - 1e-9:
            return DONE  # (the command too: a part pushing a finger open does not leave the servo closing)
        if self.elapsed(t) > self.timeout:
            if r.finger_travel() > 0.5 * self.travel:  # open enough to let go, something leans on a finger
                return DONE
            return failed("blocked", f"{r.names.prefix.rstrip('/')}: the gripper does not open "
                                     f"({r.finger_travel() * 1000:.0f} of {self.travel * 1000:.0f} mm)")
        return RUNNING


class Grasp(Skill):
    def __init__(self, robot: RobotHandle, part: int, weld: str, squeeze: float = 0.003, timeout: float = 4.0):
        super().__init__()
        self.robot, self.part = robot, part
        self.weld = eq_id(robot.model, weld)
        self.squeeze, self.timeout = squeeze, timeout
        self.closed_at = None

    def step(self, t, dt):
        r = self.robot
        left, right = r.finger_contacts(self.part)
        if self.closed_at is not None:  # held: squeeze briefly, then done
            if t - self.closed_at >= 0.1:
                return DONE
            return RUNNING
        if left and right:
            weld_now(r.model, r.data, self.weld)
            r.set_gripper(max(0.0, r.finger_travel() - self.squeeze))
            self.closed_at = t
            return RUNNING
        cmd = r.gripper_cmd()
        r.set_gripper(max(0.0, cmd - CLOSE_SPEED / 2 * dt))
        stopped = cmd <= 0.0 and r.finger_travel() < 0.002
        if stopped or self.elapsed(t) > self.timeout:
            r.set_gripper(youbot.FINGER_TRAVEL)
            touching = "one finger" if left or right else "no finger"
            return failed("dropped part", f"{r.names.prefix.rstrip('/')}: the gripper closed with {touching} "
                                          f"on the part")
        return RUNNING


class Release(Skill):
    def __init__(self, robot: RobotHandle, weld: str, timeout: float = 3.0):
        super().__init__()
        self.robot = robot
        self.weld = eq_id(robot.model, weld)
        self.open = Open(robot, timeout=timeout)

    def step(self, t, dt):
        weld_off(self.robot.data, self.weld)
        return self.open.tick(t)
