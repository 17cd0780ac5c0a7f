"""Place and screw: a part held in the Torq ring is aligned with a hole and screwed in (Section VII).

    Screw(robot, part, part_hole, target, target_hole, joint_weld, ring_weld)

`part_hole` and `target_hole` are (position, direction into the part) in each body's own frame:
what the robot BELIEVES; `true_part_hole`/`true_target_hole` (default: the same) are where the
holes really are, and only they decide the capture. Steps:

1. align: the part's hole frame (on the palm, since the part is welded to the ring and the tool to
   the wrist) is brought, by Reach, to `approach` m then `engagement` m outside the target hole on
   its axis, its direction opposite the target hole's (1 mm, 1°);
2. capture: the TRUE holes must then be within `capture_m` of the same axis and `capture_deg` of
   opposite directions, else failed 'missed hole' (the paper's main failure);
3. screw: the ring turns at `rate` rev/s (velocity actuator, ≤ 3 N·m) while its slide advances
   the part along the ring axis by `pitch` per turn, for engagement/pitch whole turns;
3b. square (with `twist`, a function giving the part's signed angle about the hole axis from the
   nearest orientation its place allows, rad): after the whole turns the ring turns on, slowly and
   still advancing at the pitch, until that angle is within `SQUARE_DEG` — a square leg ends with its
   faces along the edges of what it is screwed into (at most one symmetry period more: a quarter turn,
   0.25 mm, for a square leg), not wherever the ring's grip about the axis left it (turned 36°, its
   corners stood out 9 mm past the shelf's edge and the stool's flip could not set it on that edge);
4. fix: the joint weld part ↔ target is switched on, the ring weld off: the part seated with its TRUE
   hole on the target's (skills.seat: the thread has drawn it onto the hole's axis and against the face).

With `search` (a skills.search.Search: the retry of a missed attachment), a miss in step 2 is not
final: the part is lifted 3 mm, moved to the search's next lateral offset in the target hole's
plane, advanced again and felt for capture, until one is captured or the search is spent
('missed hole', with the probes tried). Only the yes/no of each capture is read.
"""
from __future__ import annotations

import math

import numpy as np

from ..robot.handle import RobotHandle, body_pose, eq_id, weld_off
from .reach import Frame, Goal, Reach, norm
from .seat import weld_seated
from .status import DONE, RUNNING, Skill, failed

PITCH = 0.001  # M6 coarse thread
ENGAGEMENT = 0.012  # screw length turned into the hole
SQUARE_DEG = 0.6  # the part's faces squared with its place within this
SQUARE_RATE = 0.1  # rev/s while squaring
SQUARE_MAX_TURNS = 1.0  # more than any symmetry period: the squaring gives up after this (result says so)


def hole_world(data, body: int, hole) -> tuple[np.ndarray, np.ndarray]:
    T = body_pose(data, body)
    return T[:3, :3] @ np.asarray(hole[0], float) + T[:3, 3], T[:3, :3] @ np.asarray(hole[1], float)


def capture_error(data, part: int, part_hole, target: int, target_hole) -> tuple[float, float, float]:
    """(lateral m, axial m outside the hole, angle rad) of `part_hole` of body `part` against
    `target_hole` of body `target`, as they are in `data` now (the screw's and the place skill's
    capture test reads the TRUE holes through it)."""
    p, a = hole_world(data, part, part_hole)
    h, n = hole_world(data, target, target_hole)
    v = p - h
    axial = -float(v @ n)
    lateral = norm(v + axial * n)
    angle = math.acos(max(-1.0, min(1.0, float(-a @ n))))
    return lateral, axial, angle


def frame_from_axis(origin, x_axis) -> np.ndarray:
    """A 4×4 pose with the given x axis (any perpendicular y)."""
    x = np.asarray(x_axis, float) / norm(x_axis)
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    y = np.cross(helper, x)
    y /= norm(y)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, np.cross(x, y), origin
    return T


class Screw(Skill):
    def __init__(self, robot: RobotHandle, part: int, part_hole, target: int, target_hole, joint_weld: str,
                 ring_weld: str, true_part_hole=None, true_target_hole=None, engagement: float = ENGAGEMENT,
                 pitch: float = PITCH, rate: float = 1.0, approach: float = 0.04, capture_m: float = 0.004,
                 capture_deg: float = 4.0, timeout: float = 60.0, search=None, twist=None):
        super().__init__()
        self.robot, self.part, self.target = robot, part, target
        self.part_hole, self.target_hole = part_hole, target_hole
        self.true_part_hole = true_part_hole or part_hole
        self.true_target_hole = true_target_hole or target_hole
        self.joint = eq_id(robot.model, joint_weld)
        self.ring = eq_id(robot.model, ring_weld)
        self.engagement, self.pitch, self.rate = engagement, pitch, rate
        self.capture_m, self.capture = capture_m, math.radians(capture_deg)
        self.timeout = timeout
        self.phase = "approach"
        self.reach = None
        self.approach = approach
        self.turned = 0.0
        self.result = {}
        self.search = search
        self.twist = twist
        self.shift = (0.0, 0.0)  # the search's lateral offset (m) in the target hole's plane

    def _reach_then_align(self, t: float, *align_args):
        """One tick of a reach to `_align(*align_args)`; the phase `align` once it is there."""
        self.reach = self.reach or self._align(*align_args)
        st = self.reach.tick(t)
        if st.failed:
            return st
        if st.done:
            self.phase, self.reach = "align", None
        return RUNNING

    def _align(self, offset: float, speed: float, tol: float, tol_deg: float) -> Reach:
        r, d = self.robot, self.robot.data
        p, a = hole_world(d, self.part, self.part_hole)
        h, n = hole_world(d, self.target, self.target_hole)
        frame = Frame.held(r, frame_from_axis(p, a), axis=(1.0, 0.0, 0.0))
        plane = frame_from_axis(h, n)  # its y and z axes span the hole's plane
        h = h + self.shift[0] * plane[:3, 1] + self.shift[1] * plane[:3, 2]
        return Reach(r, Goal(h - offset * n, axis=-n), frame=frame, speed=speed, tol=tol, tol_deg=tol_deg,
                     timeout=20.0, plan=False)  # Cartesian: the held part stays clear of the floor

    def capture_error(self) -> tuple[float, float, float]:
        """(lateral m, axial m outside the hole, angle rad) of the TRUE holes now."""
        return capture_error(self.robot.data, self.part, self.true_part_hole, self.target, self.true_target_hole)

    def captured(self) -> bool:
        """Whether the screw bites where the part is now: the TRUE holes within the capture tolerances
        (the simulator's contact model of the thread; a skill reads only this yes/no)."""
        lateral, axial, angle = self.capture_error()
        self.result.update(capture_lateral_m=lateral, capture_axial_m=axial, capture_angle_deg=math.degrees(angle))
        return lateral <= self.capture_m and angle <= self.capture and -0.002 < axial < self.engagement + 0.005

    def step(self, t, dt):
        r = self.robot
        probes = self.search.tried if self.search is not None else 0
        if self.elapsed(t) > self.timeout + 3.0 * probes:
            r.set_ring(r.ring_slide(), 0.0)
            return failed("timeout", f"screwing took longer than {self.timeout:g} s")
        if self.phase == "approach":
            return self._reach_then_align(t, self.engagement + self.approach, 0.1, 0.003, 2.0)
        if self.phase == "shift":  # the search: 3 mm clear of the surface to the next offset
            return self._reach_then_align(t, self.engagement + 0.003, 0.02, 0.001, 1.0)
        if self.phase == "align":
            self.reach = self.reach or self._align(self.engagement, 0.02, 0.001, 1.0)
            st = self.reach.tick(t)
            if st.failed:
                return st
            if not st.done:
                return RUNNING
            if not self.captured():
                nxt = self.search.next() if self.search is not None else None
                if nxt is not None:
                    self.shift, self.phase, self.reach = nxt, "shift", None
                    return RUNNING
                lateral, axial, angle = self.capture_error()
                more = f"; {self.search.summary()}" if self.search is not None else ""
                return failed("missed hole", f"the screw is {lateral * 1000:.1f} mm off the hole's axis, "
                                             f"{math.degrees(angle):.1f} deg askew and {axial * 1000:.1f} mm outside the "
                                             f"hole (capture: {self.capture_m * 1000:g} mm, {math.degrees(self.capture):g} "
                                             f"deg, -2 to {(self.engagement + 0.005) * 1000:g} mm outside){more}")
            if self.search is not None and self.search.tried:
                self.search.found()
            self.phase = "screw"
            self.theta0, self.s0 = r.ring_angle(), float(r.data.ctrl[r.ring_act[0]])  # the setpoint, not the sagged position
            ring_x = r.data.xmat[r.ring_body].reshape(3, 3)[:, 0]
            _, n = hole_world(r.data, self.target, self.target_hole)
            self.sign = 1.0 if float(ring_x @ n) > 0 else -1.0
            return RUNNING
        if self.phase == "screw":
            turns = self.engagement / self.pitch
            self.turned = abs(r.ring_angle() - self.theta0) / (2 * math.pi)
            advance = self.sign * self.pitch * min(self.turned, turns)
            if self.turned >= turns:
                if self.twist is not None:
                    self.phase, self.last_twist = "square", self.twist()
                    return RUNNING
                r.set_ring(self.s0 + self.sign * self.engagement, 0.0)
                self.phase, self.t_fix = "settle", t
                return RUNNING
            spin = 2 * math.pi * self.rate * min(1.0, 4 * (turns - self.turned) + 0.05)
            r.set_ring(self.s0 + advance, spin * self.sign)
            return RUNNING
        if self.phase == "square":  # on past the whole turns until the part's faces are square with its place
            self.turned = abs(r.ring_angle() - self.theta0) / (2 * math.pi)
            psi = self.twist()
            crossed = psi * self.last_twist < 0 and abs(psi - self.last_twist) < 0.5
            extra = self.turned - self.engagement / self.pitch
            if abs(psi) < math.radians(SQUARE_DEG) or crossed or extra > SQUARE_MAX_TURNS:
                r.set_ring(self.s0 + self.sign * self.pitch * self.turned, 0.0)
                self.result.update(square_deg=math.degrees(psi), square_turns=extra)
                self.phase, self.t_fix = "settle", t
                return RUNNING
            self.last_twist = psi
            r.set_ring(self.s0 + self.sign * self.pitch * self.turned, 2 * math.pi * SQUARE_RATE * self.sign)
            return RUNNING
        if self.phase == "settle":
            if t - self.t_fix < 0.2:
                return RUNNING
            weld_seated(r.model, r.data, self.joint, self.part, self.true_part_hole, self.target,
                        self.true_target_hole)  # the thread draws the part onto the true hole (skills.seat)
            weld_off(r.data, self.ring)
            r.set_ring(0.0, 0.0)  # the empty ring's slide back to the middle of its stroke for the next screw
            lateral, axial, angle = self.capture_error()
            self.result.update(final_lateral_m=lateral, final_axial_m=axial, final_angle_deg=math.degrees(angle),
                               turns=self.turned)
            return DONE
        return DONE
