"""Fasten: a screw driven with the Torq tool into a joint between two parts already in place.

    Fasten(robot, entry, part, part_hole, target, target_hole, joint_weld,
           true_part_hole=None, true_target_hole=None)

The parts are both installed (held by the assembly, not by the robot): a second screw between a
seat and a back already joined by a first one, a seat bolted to a post that another part holds.
Nothing is turned but the screw, which the tool's ring carries to the joint. `entry` is
(body, point, direction) — the point on the surface where the screw goes in and the direction it
goes, in that body's frame (what the robot BELIEVES; ikeabot.sim.actions chooses the side from the
parts' shapes); `part_hole` and `target_hole` are the two holes of the joint, (position,
direction into the part) in each part's frame, the TRUE ones (`true_*`, default the same) decide
the capture. Steps:

1. align: the ring's centre is brought, by Reach, to `approach` m outside the entry on the screw's
   axis, its axis along the screw or against it (whichever the arm can reach: the ring sits at 45°
   on the tool, so a screw going down is driven from above only about 0.4 m up, a level one with
   the ring's axis toward the robot at any height) (3 mm, 2°), then onto the entry (1 mm, 1°);
2. capture: the screw's axis (the ring's) must pass within `capture_m` of the TRUE target hole and
   within `capture_deg` of its axis, and the TRUE part hole must lie on that hole's axis within the
   same tolerances (the two parts held where the first joint put them): else failed 'missed hole';
3. screw: the ring turns at `rate` rev/s (velocity actuator, ≤ 3 N·m) while its slide advances
   `pitch` per turn, for engagement/pitch whole turns;
4. fix: the joint weld part ↔ target is switched on at the relative pose the parts have then (if
   the pair is already welded by an earlier screw, it stays as it is), the slide goes back.
"""
from __future__ import annotations

import math

import numpy as np

from ..robot.handle import RobotHandle, body_pose, eq_id, weld_now
from .reach import Frame, Goal, Reach, norm, plan_arm
from .screw import ENGAGEMENT, PITCH, frame_from_axis, hole_world
from .status import DONE, RUNNING, Skill, failed


def ring_frame(robot: RobotHandle) -> Frame:
    """The ring's centre and axis (its x) as a frame held by the hand."""
    d = robot.data
    R = d.xmat[robot.ring_body].reshape(3, 3)
    return Frame.held(robot, frame_from_axis(d.xpos[robot.ring_body], R[:, 0]), axis=(1.0, 0.0, 0.0))


def line_error(point, axis, origin, direction) -> tuple[float, float]:
    """(distance of `point` from the line through `origin` along `direction`, angle between `axis` and
    that line in radians)."""
    n = np.asarray(direction, float) / norm(direction)
    v = np.asarray(point, float) - np.asarray(origin, float)
    lateral = norm(v - float(v @ n) * n)
    angle = math.acos(max(-1.0, min(1.0, abs(float(np.asarray(axis, float) @ n)) / norm(axis))))
    return lateral, angle


class Fasten(Skill):
    def __init__(self, robot: RobotHandle, entry, part: int, part_hole, target: int, target_hole, joint_weld: str,
                 true_part_hole=None, true_target_hole=None, engagement: float = ENGAGEMENT, pitch: float = PITCH,
                 rate: float = 1.0, approach: float = 0.04, capture_m: float = 0.004, capture_deg: float = 4.0,
                 timeout: float = 60.0):
        super().__init__()
        self.robot = robot
        self.entry_body, self.entry_point, self.entry_dir = entry[0], np.asarray(entry[1], float), np.asarray(entry[2], float)
        self.part, self.target = part, target
        self.part_hole, self.target_hole = part_hole, target_hole
        self.true_part_hole = true_part_hole or part_hole
        self.true_target_hole = true_target_hole or target_hole
        self.joint = eq_id(robot.model, joint_weld)
        self.engagement, self.pitch, self.rate = engagement, pitch, rate
        self.approach, self.capture_m, self.capture = approach, capture_m, math.radians(capture_deg)
        self.timeout = timeout
        self.phase = "approach"
        self.reach = None
        self.ring_sign = None
        self.turned = 0.0
        self.result = {}

    def entry_world(self) -> tuple[np.ndarray, np.ndarray]:
        T = body_pose(self.robot.data, self.entry_body)
        return T[:3, :3] @ self.entry_point + T[:3, 3], T[:3, :3] @ self.entry_dir

    def _align(self, offset: float, speed: float, tol: float, tol_deg: float, plan: bool) -> Reach:
        p, d = self.entry_world()
        frame = ring_frame(self.robot)
        if self.ring_sign is None:  # the ring's axis along the screw or against it, whichever the arm reaches
            scores = []
            for sign in (-1.0, 1.0):
                _, ep, er = plan_arm(self.robot, frame, Goal(p - offset * d, axis=sign * d))
                scores.append((ep + 0.1 * er, sign))
            self.ring_sign = min(scores)[1]
        return Reach(self.robot, Goal(p - offset * d, axis=self.ring_sign * d), frame=frame, speed=speed, tol=tol,
                     tol_deg=tol_deg, timeout=20.0, plan=plan)

    def capture_error(self) -> dict:
        """Where the screw's axis (the ring's) and the TRUE holes are now."""
        r, d = self.robot, self.robot.data
        centre = d.xpos[r.ring_body].copy()
        axis = d.xmat[r.ring_body].reshape(3, 3)[:, 0].copy()
        h, n = hole_world(d, self.target, self.true_target_hole)
        p, a = hole_world(d, self.part, self.true_part_hole)
        tool_lateral, tool_angle = line_error(centre, axis, h, n)
        hole_lateral, _ = line_error(p, n, h, n)
        hole_angle = math.acos(max(-1.0, min(1.0, float(-a @ n))))
        return {"tool_lateral_m": tool_lateral, "tool_angle_deg": math.degrees(tool_angle),
                "hole_lateral_m": hole_lateral, "hole_angle_deg": math.degrees(hole_angle)}

    def step(self, t, dt):
        r = self.robot
        if self.elapsed(t) > self.timeout:
            r.set_ring(r.ring_slide(), 0.0)
            return failed("timeout", f"fastening took longer than {self.timeout:g} s")
        if self.phase in ("approach", "align"):
            if self.reach is None:
                self.reach = (self._align(self.approach, 0.1, 0.003, 2.0, True) if self.phase == "approach"
                              else self._align(0.0, 0.02, 0.001, 1.0, False))
            st = self.reach.tick(t)
            if st.failed:
                return st
            if not st.done:
                return RUNNING
            self.reach = None
            if self.phase == "approach":
                self.phase = "align"
                return RUNNING
            err = self.capture_error()
            self.result.update(err)
            cm, cd = self.capture_m, math.degrees(self.capture)
            if err["tool_lateral_m"] > cm or err["tool_angle_deg"] > cd:
                return failed("missed hole", f"the screw is {err['tool_lateral_m'] * 1000:.1f} mm off the hole's axis "
                                             f"and {err['tool_angle_deg']:.1f} deg askew (capture: {cm * 1000:g} mm, "
                                             f"{cd:g} deg)")
            if err["hole_lateral_m"] > cm or err["hole_angle_deg"] > cd:
                return failed("missed hole", f"the two holes are {err['hole_lateral_m'] * 1000:.1f} mm apart across "
                                             f"the axis and {err['hole_angle_deg']:.1f} deg askew (capture: "
                                             f"{cm * 1000:g} mm, {cd:g} deg)")
            self.phase = "screw"
            self.theta0, self.s0 = r.ring_angle(), float(r.data.ctrl[r.ring_act[0]])
            _, d = self.entry_world()
            ring_x = r.data.xmat[r.ring_body].reshape(3, 3)[:, 0]
            self.sign = 1.0 if float(ring_x @ d) > 0 else -1.0
            return RUNNING
        if self.phase == "screw":
            turns = self.engagement / self.pitch
            self.turned = abs(r.ring_angle() - self.theta0) / (2 * math.pi)
            if self.turned >= turns:
                r.set_ring(self.s0 + self.sign * self.engagement, 0.0)
                self.phase, self.t_fix = "settle", t
                return RUNNING
            spin = 2 * math.pi * self.rate * min(1.0, 4 * (turns - self.turned) + 0.05)
            r.set_ring(self.s0 + self.sign * self.pitch * self.turned, spin * self.sign)
            return RUNNING
        if self.phase == "settle":
            if t - self.t_fix < 0.2:
                return RUNNING
            if not r.data.eq_active[self.joint]:
                weld_now(r.model, r.data, self.joint)
            self.result.update(turns=self.turned, welded=True)
            r.set_ring(self.s0, 0.0)  # the slide back
            self.phase, self.t_fix = "retract", t
            return RUNNING
        if self.phase == "retract":
            return DONE if t - self.t_fix >= 0.3 else RUNNING
        return DONE
