"""Team place: two robots, each holding one upright edge of a panel, put it on its place together and
fix it there (issue #9 item 6: a part whose weight on one wrist, at its place, is more than A4 holds;
ikeabot.preplan.two_hands decides which).

    TeamTrack(robots, part, path, rot_end, welds, speeds)      # both tcps carry the part along `path`
    Seat(robot, part, part_hole, target, target_hole, joint)   # capture check and the joint's weld
    team_place(robots, part, ..., grips)                       # grasp, track, seat, release, back out
    grip_from_above(robot, part, point, x_axis, weld)          # one hand onto a part on the floor, no lift
    team_lift(robots, part, grips, rise)                        # both onto their grips, then lifted together

The robots already stand at their grasps (or come onto them: `team_place` starts with each robot's
`onto_edge`). TeamTrack: the part's reference pose follows a polyline of positions (`path`, world, for the
part frame's origin) while its orientation turns from where it is to `rot_end`; ONE reference for both
robots, its progress s advancing at the segment's speed, slowed while the part lags it by more than
TRACK_SLACK. The feedback is the part's own pose (read from the simulated state, as the skills read a
part's pose): each robot's tcp is given the part's correcting motion at its grip (the path's velocity, the
part's position and orientation errors times a gain, the rigid-body velocity at the tcp), so both hands
make the same rigid correction. (Each hand tracking its own target on the rigid part, the two position
controllers wound up against each other through it: A4 at full torque while a 0.49 kg panel rose.)
Joint velocities come from each robot's whole-body Jacobian (base x, y, yaw and the arm; damped least
squares, skills.reach.DiffIK) with the path's velocity as feed-forward: the youBot's arm has five
joints, so a motion of the panel across the arms' plane (toward its place on the target) is made by
the bases, as in the flip; the bases are otherwise held where they stand (low weight on their columns),
or, with `stance` (grips slanted up: `slanted_reach`), kept behind the wrists in the track's null space
(skills.flip's `keep_stance`).

Seat: the TRUE holes must be within the capture tolerance (4 mm of one axis, 4 deg of opposite
directions, 2 mm in to 5 mm out), else failed 'missed hole'; then the joint weld is switched on at the
seated pose (skills.seat, as skills.place does for one robot). Then both let go and back out along
their approaches.

Failed: 'dropped part' (a grasp weld is off), 'blocked' (the part 4 cm off its path, or an arm servo at
full torque for 1 s: too heavy a load), 'joint limit' (a joint held at a limit 0.5 s), 'singular',
'timeout'. Nothing writes a pose; the welds are switched as grasp, place and screw switch them.
"""
from __future__ import annotations

import math

import numpy as np

from ..robot import youbot
from ..robot.handle import RobotHandle, body_pose, eq_id
from .flip import keep_stance, rotation
from .grasp import Release
from .reach import DiffIK, Frame, Goal, Reach, norm, rot_error
from .screw import capture_error
from .seat import weld_seated
from .status import DONE, RUNNING, Parallel, Sequence, Skill, Status, failed

BACK = 0.06  # m each hand backs out along its approach after letting go
TRACK_TOL = 0.003  # m: the part this close to its end of the path (and 1.5 deg) before the seat is checked
OFF_PATH = 0.04  # m: the part this far off its path: 'blocked'
TRACK_SLACK = 0.01  # m: the part this far behind its reference before the reference slows (TeamTrack.pace per m)


def _axis_angle(R: np.ndarray) -> tuple[np.ndarray, float]:
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s, c = 0.5 * norm(v), 0.5 * (np.trace(R) - 1.0)
    angle = math.atan2(s, c)
    return (v / (2 * s) if s > 1e-9 else np.array([0.0, 0.0, 1.0])), angle


class TeamTrack(Skill):
    def __init__(self, robots, part: int, path, rot_end, welds, speeds, gain: float = 3.0, pace: float = 40.0,
                 base_weight: float = 0.5, timeout: float = 60.0, stance=None):
        super().__init__()
        self.robots: list[RobotHandle] = list(robots)
        self.part = part
        self.path = [np.asarray(p, float) for p in path]
        self.rot_end = np.asarray(rot_end, float)
        self.welds = list(welds)  # eq ids that must stay on
        self.speeds = list(speeds)  # m/s per segment
        self.gain, self.pace, self.base_weight, self.timeout = gain, pace, base_weight, timeout
        self.stance = stance  # reach(height) -> m: each base kept so far behind its wrist (skills.flip's), or None
        self.setup = None
        self.limit_since = [None] * len(self.robots)
        self.torque_since = [None] * len(self.robots)
        self.good_since = None

    def _start(self):
        d = self.robots[0].data
        T0 = body_pose(d, self.part)
        pts = [T0[:3, 3].copy()] + self.path
        seg = [norm(b - a) for a, b in zip(pts, pts[1:])]
        self.points, self.seg = pts, seg
        self.length = float(sum(seg))
        self.R0 = T0[:3, :3].copy()
        self.turn_axis, self.turn = _axis_angle(self.rot_end @ self.R0.T)
        self.s = 0.0  # the part's progress along the path (m)
        self.iks = [DiffIK(r, whole_body=True, base_weight=self.base_weight) for r in self.robots]
        self.yaw0 = [float(r.base_pose()[2]) for r in self.robots]  # (the stance keeps each heading)
        self.setup = True

    def pose_at(self, s: float):
        """(part pose 4x4, linear velocity direction, segment speed) at arc length s along the path."""
        s = min(max(s, 0.0), self.length)
        left = s
        for k, L in enumerate(self.seg):
            if left <= L or k == len(self.seg) - 1:
                a, b = self.points[k], self.points[k + 1]
                u = (b - a) / L if L > 1e-9 else np.zeros(3)
                p = a + min(left, L) * u
                speed = self.speeds[min(k, len(self.speeds) - 1)]
                break
            left -= L
        f = s / self.length if self.length > 1e-9 else 1.0
        T = np.eye(4)
        T[:3, :3] = rotation(self.turn_axis, f * self.turn) @ self.R0
        T[:3, 3] = p
        return T, u, speed

    def step(self, t, dt):
        if self.elapsed(t) > self.timeout:
            return self._stop(failed("timeout", f"the team did not bring the part to its place in {self.timeout:g} s"))
        d = self.robots[0].data
        for eq in self.welds:
            if not d.eq_active[eq]:
                return self._stop(failed("dropped part", "a robot let go of the part on its way to its place"))
        if self.setup is None:
            self._start()
        # one reference for the part, fed back from the part's own pose: both hands make the same rigid
        # correction, so that neither winds up its servos against the other through the part (two position
        # controllers each holding its own target on one rigid part push it between them without end)
        T, u, speed = self.pose_at(self.s)
        A = body_pose(d, self.part)
        e_pos = T[:3, 3] - A[:3, 3]
        e_rot = rot_error(A[:3, :3], T[:3, :3])
        err = norm(e_pos)
        if self.s >= self.length - 1e-9 and err < TRACK_TOL and norm(e_rot) < math.radians(1.5):
            self.good_since = t if self.good_since is None else self.good_since
            if t - self.good_since >= 0.3:
                return self._stop(DONE)
        else:
            self.good_since = None
        if err > OFF_PATH:
            return self._stop(failed("blocked", f"the part {err * 1000:.0f} mm off its path, {self.s:.2f} of "
                                                f"{self.length:.2f} m along"))
        factor = max(0.2, min(1.0, 1.0 - self.pace * max(err - TRACK_SLACK, 0.0)))  # slower while it lags
        ds = min(speed * factor * dt, self.length - self.s)
        self.s += ds
        ff = (ds / dt if dt > 0 else 0.0)
        T2, u, _ = self.pose_at(self.s)
        e_pos = T2[:3, 3] - A[:3, 3]
        spin = self.turn_axis * (self.turn / self.length * ff if self.length > 1e-9 else 0.0)
        for k, r in enumerate(self.robots):
            name = r.names.prefix.rstrip("/")
            p, R = Frame.tcp(r).pose(r.data)
            w = spin + self.gain * e_rot
            v = ff * u + self.gain * e_pos + np.cross(w, p - A[:3, 3])  # the part's correcting motion at the tcp
            jp, jr = r.jacobian(Frame.tcp(r).body, p, base=True)
            J = np.vstack([jp, jr])
            ik = self.iks[k]
            dq = ik.solve(J, np.concatenate([v, w]))
            if self.stance is not None:  # the base kept behind the wrist, in the track's null space (the flip's)
                dq = keep_stance(self.stance, self.yaw0[k], r, ik, J, dq, p, R)
            if ik.singular():
                return self._stop(failed("singular", f"{name}: the arm is singular {self.s:.2f} m along the path"))
            if ik.at_limit():
                self.limit_since[k] = self.limit_since[k] if self.limit_since[k] is not None else t
                if t - self.limit_since[k] > 0.5:
                    names = [r.names.arm_joints[j].removeprefix(r.names.prefix) for j in np.flatnonzero(ik.blocked)]
                    return self._stop(failed("joint limit", f"{name}: {', '.join(names)} at a limit "
                                                            f"{self.s:.2f} m along the path"))
            else:
                self.limit_since[k] = None
            force = np.abs(r.data.actuator_force[r.arm_act])
            full = force >= 0.98 * r.model.actuator_forcerange[r.arm_act][:, 1]
            if full.any():
                self.torque_since[k] = self.torque_since[k] if self.torque_since[k] is not None else t
                if t - self.torque_since[k] > 1.0:
                    names = [r.names.arm_joints[j].removeprefix(r.names.prefix) for j in np.flatnonzero(full)]
                    return self._stop(failed("blocked", f"{name}: {', '.join(names)} at full torque for 1 s "
                                                        f"{self.s:.2f} m along the path (too heavy a load)"))
            else:
                self.torque_since[k] = None
            ik.apply(dq, dt)
        return RUNNING

    def _stop(self, status):
        for r in self.robots:
            r.stop_base()
        return status


class Seat(Skill):
    """The capture check on the TRUE holes, then the joint weld at the seated pose (skills.place's)."""

    def __init__(self, robot: RobotHandle, part: int, part_hole, target: int, target_hole, joint_weld: str,
                 capture_m: float = 0.004, capture_deg: float = 4.0):
        super().__init__()
        self.robot, self.part, self.target = robot, part, target
        self.part_hole, self.target_hole = part_hole, target_hole
        self.joint = eq_id(robot.model, joint_weld)
        self.capture_m, self.capture = capture_m, math.radians(capture_deg)
        self.result = {}

    def step(self, t, dt):
        r = self.robot
        lateral, axial, angle = capture_error(r.data, self.part, self.part_hole, self.target, self.target_hole)
        self.result.update(capture_lateral_m=lateral, capture_axial_m=axial, capture_angle_deg=math.degrees(angle))
        if lateral > self.capture_m or angle > self.capture or not -0.002 < axial < 0.005:
            return failed("missed hole", f"the part's hole is {lateral * 1000:.1f} mm off the target hole's axis, "
                                         f"{axial * 1000:.1f} mm out and {math.degrees(angle):.1f} deg askew "
                                         f"(capture: {self.capture_m * 1000:g} mm, {math.degrees(self.capture):g} deg)")
        weld_seated(r.model, r.data, self.joint, self.part, self.part_hole, self.target, self.target_hole)
        return DONE


def let_go(robot: RobotHandle, weld: str) -> Skill:
    """Open, then the hand straight back out along its approach, BACK m."""
    def back():
        R = robot.tcp_mat()
        return Reach(robot, Goal(robot.tcp_pos() - BACK * R[:, 2], axis=R[:, 2]), whole_body=True, speed=0.06,
                     tol=0.01, tol_deg=5.0, timeout=10.0)

    from .actions import Deferred
    return Sequence(Release(robot, weld), Deferred(back))


def slanted_reach(tilt_deg: float):
    """stance(height) -> m for TeamTrack (skills.flip's `keep_stance`): how far ahead of the base centre a tcp
    whose approach is slanted `tilt_deg` (negative: up) is best held with the wrist (A4) at `height`: the wrist
    in the middle of the horizontal distances from the shoulder (A2) that the arm's planar chain (A2-A4, 0.1 rad
    inside the joint limits) reaches ahead of it at that height with the hand so slanted, plus the tcp's
    0.205 m past A4 (the stance counts back from the wrist). flip_grips.comfortable_reach is the level hand's."""
    lo, hi = np.array(youbot.JOINT_RANGE[1:4]).T
    a2, a3 = np.meshgrid(np.linspace(lo[0] + 0.1, hi[0] - 0.1, 160), np.linspace(lo[1] + 0.1, hi[1] - 0.1, 160))
    a2, a3 = a2.ravel(), a3.ravel()
    a4 = math.pi / 2 + math.radians(tilt_deg) - a2 - a3  # the hand's angle from straight up: 90 deg + the slant
    ok = (a4 > lo[2] + 0.1) & (a4 < hi[2] - 0.1)
    x0 = youbot.ARM_MOUNT[0] + youbot.A1_OFFSET[0] + youbot.A2_OFFSET[0]
    z0 = youbot.BASE_Z + youbot.ARM_MOUNT[2] + youbot.A1_OFFSET[2] + youbot.A2_OFFSET[2]
    x = (youbot.L2 * np.sin(a2) + youbot.L3 * np.sin(a2 + a3))[ok]
    z = (z0 + youbot.L2 * np.cos(a2) + youbot.L3 * np.cos(a2 + a3))[ok]

    def stance(height: float) -> float:
        near = (np.abs(z - height) < 0.01) & (x >= 0.0)  # (ahead of the shoulder)
        if not near.any():
            return x0 + youbot.TCP_PAST_A4
        return x0 + float(x[near].min() + x[near].max()) / 2 + youbot.TCP_PAST_A4
    return stance


CARRY_SPEED, SEAT_SPEED = 0.05, 0.02  # m/s: the team's carry, and its last segment down onto the place


PROBE_LIFT = 0.003  # m: between two probes of the team's search the part goes this far up off the hole


class FeelAbout(Skill):
    """The team's seat check, and on a miss a compliant search about the hole as the robots believe it
    (skills.search's spiral: the offsets fixed before it starts, nearest first): for each probe the team
    carries the part PROBE_LIFT up, over by the probe's offset across the target hole's axis and back down
    to where it was along it (`track(points)`: a TeamTrack), and the capture is checked again (`seat`, a fresh
    copy each probe); the first capture makes the joint. Only whether a probe is captured is read, never where
    the true hole is. Done says where it was captured; spent, 'missed hole' with the search's summary."""

    def __init__(self, seat: Seat, track, end_fn, axis_fn, search):
        import copy

        super().__init__()
        self.seat, self.track, self.end_fn, self.axis_fn, self.search = seat, track, end_fn, axis_fn, search
        self.template = copy.copy(seat)  # unticked: a fresh check for each probe (its `result` is seat's own dict)
        self.now = seat  # the check or the probe's track being ticked
        self.checking = True

    def step(self, t, dt):
        import copy

        st = self.now.tick(t)
        if st.running:
            return RUNNING
        if not self.checking:  # a probe's track ended
            if st.failed:
                return st
            self.now, self.checking = copy.copy(self.template), True
            return RUNNING
        if st.done:
            if self.now is not self.seat:
                self.search.found()
                return Status("done", None, self.search.summary())
            return DONE
        if st.cause != "missed hole":
            return st
        offset = self.search.next()
        if offset is None:
            return failed("missed hole", f"{st.detail}; {self.search.summary()}")
        a = np.asarray(self.axis_fn(), float)
        u = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= norm(u)
        v = np.cross(a, u)
        end = np.asarray(self.end_fn(), float)
        probe = end + offset[0] * u + offset[1] * v
        here = body_pose(self.seat.robot.data, self.seat.part)[:3, 3]
        self.now, self.checking = self.track([here - PROBE_LIFT * a, probe - PROBE_LIFT * a, probe]), False
        return RUNNING


def team_place(robots, part: int, grips, path_fn, rot_fn, seat: Seat, stance=None, search=None, axis_fn=None) -> Skill:
    """Both robots onto their grips (`grips`: one Skill each that ends holding the part, e.g.
    actions.onto_edge), then TeamTrack along path_fn() (the part frame's waypoints, computed when the
    track starts; CARRY_SPEED, the last segment SEAT_SPEED; the timeout twice the path's time and 20 s) to
    orientation rot_fn(), then `seat` (with `search`, a skills.search.Search, and `axis_fn()`, the target hole's
    axis in the world, pointing into it: FeelAbout), then both let go and back out. `stance`: TeamTrack's."""
    from .actions import Deferred, park

    robots = list(robots)
    welds = [g[1] for g in grips]
    last = {}

    def along(pts):
        eqs = [eq_id(robots[0].model, w) for w in welds]
        speeds = [CARRY_SPEED] * (len(pts) - 1) + [SEAT_SPEED]
        d = robots[0].data
        prev = [body_pose(d, part)[:3, 3]] + list(pts[:-1])
        time = sum(norm(np.asarray(b) - a) / v for a, b, v in zip(prev, pts, speeds))
        return TeamTrack(robots, part, pts, rot_fn(), eqs, speeds, timeout=2 * time + 20.0, stance=stance)

    def track():
        pts = path_fn()
        last["end"] = np.asarray(pts[-1], float)
        return along(pts)

    check = seat if search is None else FeelAbout(seat, along, lambda: last["end"], axis_fn, search)
    whole = Sequence(
        Parallel(*[g[0] for g in grips]),
        Deferred(track),
        check,
        Parallel(*[let_go(r, w) for r, w in zip(robots, welds)]),
        Parallel(*[park(r) for r in robots]),
    )
    if search is None:
        return whole
    from .search import Reported

    return Reported(whole, search)  # (done says where the search captured it)


def grip_from_above(robot: RobotHandle, part: int, point, x_axis, weld: str, obstacles=(), others=()) -> Skill:
    """One robot's hand onto a part lying on the floor, from above at `point` (part frame), the tcp's x axis
    along `x_axis` (part frame): skills.actions.pick_up's approach (drive beside it, open, the hand 10 cm over
    the point, down, grasp: the weld only with both fingers in contact) without its lift, which a part heavier
    than one robot carries (ikeabot.preplan.two_hands `heavy`) leaves to the team: `team_lift`."""
    from .actions import PICK_REACH, _down_rot, _world, close_on, drive_to

    gp = lambda: _world(robot, part, point)  # noqa: E731
    rot = lambda: _down_rot(body_pose(robot.data, part)[:3, :3] @ np.asarray(x_axis, float))  # noqa: E731
    return Sequence(drive_to(robot, gp, PICK_REACH, obstacles, others, ignore=[part]),
                    *close_on(robot, part, weld, lambda: gp() + [0.0, 0.0, 0.10], gp, rot))


def team_lift(robots, part: int, grips, rise: float) -> Skill:
    """Both robots onto their grips (`grips`: (Skill, weld) each, e.g. grip_from_above), then TeamTrack lifts the
    part `rise` m straight up, its orientation kept, at CARRY_SPEED (the timeout twice that time and 20 s): a
    bar too heavy for one robot picked by two where it lies, one hand near each end."""
    from .actions import Deferred

    robots = list(robots)
    welds = [g[1] for g in grips]

    def track():
        d = robots[0].data
        T = body_pose(d, part)
        eqs = [eq_id(robots[0].model, w) for w in welds]
        return TeamTrack(robots, part, [T[:3, 3] + [0.0, 0.0, rise]], T[:3, :3], eqs, [CARRY_SPEED],
                         timeout=2 * rise / CARRY_SPEED + 20.0)

    return Sequence(Parallel(*[g[0] for g in grips]), Deferred(track))
