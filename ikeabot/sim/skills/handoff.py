"""Hand-off: the giver holds a part while the taker takes it, then the giver lets go.

    HandOff(giver, taker, part, giver_weld, taker_weld, station, axis, with_ring=True)

`station` is a point on the part's axis (part frame) where the taker takes it and `axis` the
part's long axis (part frame). With the Torq ring (`with_ring`), the ring comes from `PRE` m
beyond the station along +axis (over the part's free end) down onto the station, the ring's own
axis along −axis; when the part's axis passes within `capture_m` of the ring centre the ring weld
is switched on (the elastic cables close). With the gripper, the taker's tcp comes to the station
with the approach perpendicular to the axis and grasps (grasp.Grasp). Then the giver releases
(weld off, fingers open) and pulls its hand back along its approach (the base backs off with it). Failed 'dropped part' when
the taker cannot close on the part; the giver still holds it then.
"""
from __future__ import annotations

import numpy as np

from ..robot.handle import RobotHandle, body_pose, eq_id, weld_now
from .grasp import Grasp, Open, Release
from .reach import Frame, Goal, Reach, norm
from .screw import frame_from_axis
from .status import DONE, RUNNING, Skill, failed

PRE = 0.14
PRE_ALONG = 0.07  # the same for a ring whose axis runs along the part (the wrist above it: as low as it goes)
BACK = 0.07  # the finger tips (15 mm past the tcp) clear the far side of a 50 mm part


class HandOff(Skill):
    def __init__(self, giver: RobotHandle, taker: RobotHandle, part: int, giver_weld: str, taker_weld: str,
                 station, axis=(1.0, 0.0, 0.0), with_ring: bool = True, capture_m: float = 0.005,
                 ring_along: bool = False):
        super().__init__()
        self.giver, self.taker, self.part = giver, taker, part
        self.giver_weld, self.taker_weld = giver_weld, taker_weld
        self.station, self.axis = np.asarray(station, float), np.asarray(axis, float)
        self.with_ring, self.capture_m = with_ring, capture_m
        self.ring_sign = 1.0 if ring_along else -1.0  # the ring's axis along ±axis
        self.pre = PRE_ALONG if ring_along else PRE
        self.phase = "pre"
        self.skill = None

    def _station(self):
        T = body_pose(self.taker.data, self.part)
        return T[:3, :3] @ self.station + T[:3, 3], T[:3, :3] @ self.axis

    def _ring_frame(self) -> Frame:
        r = self.taker
        d = r.data
        R = d.xmat[r.ring_body].reshape(3, 3)
        return Frame.held(r, frame_from_axis(d.xpos[r.ring_body], R[:, 0]), axis=(1.0, 0.0, 0.0))

    def step(self, t, dt):
        g, k = self.giver, self.taker
        if self.phase == "pre":
            if self.skill is None:
                p, a = self._station()
                if self.with_ring:
                    self.skill = Reach(k, Goal(p + self.pre * a, axis=self.ring_sign * a), frame=self._ring_frame(), timeout=20.0)
                else:
                    self.skill = Open(k)
            st = self.skill.tick(t)
            if st.failed:
                return st
            if st.done:
                self.phase, self.skill = "on", None
            return RUNNING
        if self.phase == "on":
            if self.skill is None:
                p, a = self._station()
                if self.with_ring:
                    self.skill = Reach(k, Goal(p, axis=self.ring_sign * a), frame=self._ring_frame(), speed=0.04, tol=0.002,
                                       timeout=20.0)
                else:
                    # approach from the taker's arm toward the part, perpendicular to the part's axis
                    x0, y0, yaw = k.base_pose()
                    a1 = np.array([x0 + 0.167 * np.cos(yaw), y0 + 0.167 * np.sin(yaw), p[2]])
                    to_part = p - a1
                    approach = to_part - float(to_part @ a) * a
                    approach /= norm(approach)
                    x = -a  # tcp x down the part's axis: with the hand level that needs no roll past A5's range
                    R = np.column_stack([x, np.cross(approach, x), approach])
                    self.skill = Reach(k, Goal(p, rot=R), timeout=20.0)
            st = self.skill.tick(t)
            if st.failed:
                return st
            if not st.done:
                return RUNNING
            if self.with_ring:
                p, a = self._station()
                c = k.data.xpos[k.ring_body]
                off = norm((c - p) - float((c - p) @ a) * a)
                if off > self.capture_m:
                    return failed("dropped part", f"the Torq ring is {off * 1000:.1f} mm off the part's axis")
                weld_now(k.model, k.data, eq_id(k.model, self.taker_weld))
                self.phase, self.skill = "release", None
            else:
                self.phase, self.skill = "grasp", Grasp(k, self.part, self.taker_weld)
            return RUNNING
        if self.phase == "grasp":
            st = self.skill.tick(t)
            if st.failed:
                return st
            if st.done:
                self.phase, self.skill = "release", None
            return RUNNING
        if self.phase == "release":
            self.skill = self.skill or Release(g, self.giver_weld)
            st = self.skill.tick(t)
            if st.failed:
                return st
            if st.done:
                self.phase, self.skill = "back", None
            return RUNNING
        if self.phase == "back":
            if self.skill is None:
                R = g.tcp_mat()
                self.skill = Reach(g, Goal(g.tcp_pos() - BACK * R[:, 2], axis=R[:, 2]), speed=0.08, tol=0.01,
                                   whole_body=True)  # the base backs off with the hand
            st = self.skill.tick(t)
            if st.failed:
                return st
            return DONE if st.done else RUNNING
        return DONE
