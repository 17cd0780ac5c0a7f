"""Flip (Section VIII): two (or more) robots holding an assembly turn it about a virtual hinge.

    Flip(robots, bodies, direction, welds=(), segments=1, rate_deg=6.0, stop_deg=90.0, stance=None)

The robots already hold the assembly (their grasp welds are on). The hinge is the assembly's
bottom edge furthest along `direction` (a horizontal unit vector, where the top tips to): the
lowest corners of the bodies' geoms (within 5 mm of the lowest) that are extremal along
`direction`; its axis is up × direction. It is not a joint: the assembly rests there on the floor.
Each robot's tcp tracks its arc about the hinge: the target is the start pose turned by the robot's
own angle θᵢ about the hinge axis, which advances at `rate_deg`·kᵢ where kᵢ slows a robot ahead of
the others and speeds up one behind (their pace is matched); joint velocities come from the
whole-body Jacobian (base x, y, yaw and the arm, damped least squares, with the velocity of the
arc as feed-forward); with `stance(height) -> m`, a base motion in the null space of that task
(task priority) keeps the wrist that far ahead of the base, so the arm stays in the middle of its
range as the arc takes the hand up, down and along. A segment ends when every robot has turned
`stop_deg` (90°; less where the grips cannot follow further, skills.flip_grips); the hinge then
moves to the next edge for the next segment. skills.flip_team runs one Flip per segment with a
fresh grasp for each. Each robot's arc and joint velocities are updated every second 50 Hz tick
(25 Hz, as navigation's pursuit), the robots taking turns (with two, one a tick: the tick's Python
stays under its physics); in between a robot's joint velocities are held (the arm's servo
setpoints go on integrating them every tick, the base keeps its velocity). The progress, the end
of the segment, the timeout and the grasp welds are checked every tick.

Failed: 'joint limit' (a joint held at a limit for 0.5 s while the others are not done),
'singular' (the arm's Jacobian loses rank), 'blocked' (tracking error over 4 cm), 'dropped part'
(a grasp weld is off), 'timeout'.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from ..robot import youbot
from ..robot.handle import RobotHandle
from .reach import DiffIK, Frame, cross, norm, rot_error
from .status import DONE, RUNNING, Skill, failed


SINGULAR_S = 0.1  # s between checks of the arm's singular values
_DIAG3 = (np.arange(3), np.arange(3))


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    R = np.zeros(9)
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, np.asarray(axis, float), angle)
    mujoco.mju_quat2Mat(R, q)
    return R.reshape(3, 3)


def corners(model, data, bodies) -> np.ndarray:
    """The corners of the bodies' colliding geoms' boxes, each in its own frame (`model.geom_aabb`: a
    box's, a mesh's, a cylinder's), world frame (N×3). The chair's round legs are meshes: on its side
    the chair rests on them, and the hinge of its second segment is at their ends."""
    pts = []
    for g in range(model.ngeom):
        if model.geom_bodyid[g] not in bodies or (model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0):
            continue
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            continue
        R = data.geom_xmat[g].reshape(3, 3)
        c, s = data.geom_xpos[g] + R @ model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    pts.append(c + R @ (s * [sx, sy, sz]))
    return np.asarray(pts)


def hinge(model, data, bodies, direction) -> tuple[np.ndarray, np.ndarray]:
    """(point, axis) of the bottom edge furthest along `direction`."""
    d = np.array([direction[0], direction[1], 0.0])
    d /= norm(d)
    pts = corners(model, data, set(bodies))
    low = pts[pts[:, 2] < pts[:, 2].min() + 0.005]
    along = low @ d
    edge = low[along > along.max() - 0.005]
    axis = np.cross([0.0, 0.0, 1.0], d)
    point = edge.mean(axis=0)
    point[2] = pts[:, 2].min()
    return point, axis / norm(axis)


class Flip(Skill):
    def __init__(self, robots, bodies, direction, welds=(), segments: int = 1, rate_deg: float = 6.0,
                 gain: float = 3.0, pace: float = 4.0, timeout: float = 60.0, stop_deg: float = 90.0,
                 stance=None):
        super().__init__()
        self.robots: list[RobotHandle] = list(robots)
        self.bodies = list(bodies)
        self.direction = np.asarray(direction, float)
        self.welds = list(welds)  # eq ids of the grasp welds that must stay on
        self.segments, self.rate = segments, math.radians(rate_deg)
        self.gain, self.pace, self.timeout = gain, pace, timeout
        self.segment = 0
        self.setup = None
        self.limit_since = [None] * len(self.robots)
        self.done_angle = math.radians(stop_deg)  # a segment's turn (90°; less when a grip cannot follow)
        self.stance = stance  # reach(height) -> m: the base kept that far behind the tcp (null space)
        self._tick = 0  # control ticks of the segment; robot k is updated when tick + k is even
        self._updated = [None] * len(self.robots)  # simulated time of each robot's last update
        self._held = [None] * len(self.robots)  # each robot's joint velocities of its last update
        self._next_singular = [0.0] * len(self.robots)  # (the arm's singularity checked every SINGULAR_S)

    def _start_segment(self):
        m, d = self.robots[0].model, self.robots[0].data
        h, u = hinge(m, d, self.bodies, self.direction)
        starts = []
        for r in self.robots:
            frame = Frame.tcp(r)
            p, R = frame.pose(d)
            starts.append((frame, p - h, R))
        self.setup = (h, u, starts)
        self._held = [None] * len(self.robots)  # (a new segment: every robot updated at its first tick)
        self.theta = np.zeros(len(self.robots))  # commanded
        self.iks = [DiffIK(r, whole_body=True, base_weight=1.0) for r in self.robots]
        self.yaw0 = [float(r.base_pose()[2]) for r in self.robots]

    def progress(self) -> np.ndarray:
        """Each robot's measured angle about the hinge since the segment began."""
        h, u, starts = self.setup
        out = []
        for r, (frame, r0, _) in zip(self.robots, starts):
            p, _ = frame.pose(r.data)
            a, b = r0 - (r0 @ u) * u, (p - h) - ((p - h) @ u) * u
            out.append(math.atan2(float(cross(a, b) @ u), float(a @ b)))
        return np.asarray(out)

    def step(self, t, dt):
        if self.elapsed(t) > self.timeout:
            return self._stop(failed("timeout", f"the flip did not finish in {self.timeout:g} s"))
        for eq in self.welds:
            if not self.robots[0].data.eq_active[eq]:
                return self._stop(failed("dropped part", "a robot let go of the assembly during the flip"))
        if self.setup is None:
            self._start_segment()
        h, u, starts = self.setup
        meas = self.progress()
        if meas.min() >= self.done_angle - math.radians(1.0):
            self.segment += 1
            if self.segment >= self.segments:
                return self._stop(DONE)
            self.setup = None
            return RUNNING
        mean = float(meas.mean())
        self._tick += 1
        for k, (r, (frame, r0, R0)) in enumerate(zip(self.robots, starts)):
            ik = self.iks[k]
            if self._held[k] is not None and (self._tick + k) % 2:  # not this robot's update: its joint
                ik.apply(self._held[k], dt)  # velocities held (the robots take turns: half of them a tick)
                continue
            du = t - self._updated[k] if self._updated[k] is not None else dt  # (since its last update)
            self._updated[k] = t
            ahead = meas[k] - mean
            speed = self.rate * max(0.2, min(1.5, 1.0 - self.pace * ahead))
            self.theta[k] = min(self.done_angle, self.theta[k] + speed * du)
            Rt = rotation(u, self.theta[k])
            p_des, R_des = h + Rt @ r0, Rt @ R0
            p, R = frame.pose(r.data)
            err = p_des - p
            if norm(err) > 0.04:
                return self._stop(failed("blocked", f"{r.names.prefix.rstrip('/')}: {norm(err) * 1000:.0f} mm off "
                                                    f"its arc at {math.degrees(meas[k]):.0f} deg"))
            v = speed * cross(u, p - h) + self.gain * err
            w = speed * u + self.gain * rot_error(R, R_des)
            jp, jr = r.jacobian(frame.body, p, base=True)
            J = np.vstack([jp, jr])
            dq = ik.solve(J, np.concatenate([v, w]))
            if self.stance is not None:
                dq = keep_stance(self.stance, self.yaw0[k], r, ik, J, dq, p, R)
            if t >= self._next_singular[k] and np.linalg.svd(J[:, 3:], compute_uv=False)[-1] < 1e-3:
                return self._stop(failed("singular", f"{r.names.prefix.rstrip('/')}: the arm is singular at "
                                                     f"{math.degrees(meas[k]):.0f} deg"))
            if ik.at_limit():
                self.limit_since[k] = self.limit_since[k] if self.limit_since[k] is not None else t
                if t - self.limit_since[k] > 0.5:
                    names = [r.names.arm_joints[j].removeprefix(r.names.prefix) for j in np.flatnonzero(ik.blocked)]
                    return self._stop(failed("joint limit", f"{r.names.prefix.rstrip('/')}: {', '.join(names)} at a "
                                                            f"limit at {math.degrees(meas[k]):.0f} deg"))
            else:
                self.limit_since[k] = None
            if t >= self._next_singular[k]:
                self._next_singular[k] = t + SINGULAR_S - 1e-9
            ik.apply(dq, dt)
            self._held[k] = dq
        return RUNNING

    def _stop(self, status):
        for r in self.robots:
            r.stop_base()
        return status


def keep_stance(stance, yaw0: float, r, ik, J, dq, p, R):
    """Add, in the null space of a tracking task (J, dq: its Jacobian and joint velocities, ik its DiffIK),
    a base motion that keeps the base `stance(height)` behind the tcp (p, R) along the approach and its
    heading at `yaw0`: the arm stays in the middle of its range while the task takes the hand up, down
    and along (the flip's arc; the team place's track, skills.place_team)."""
    a = R[:, 2]
    ah = np.array([a[0], a[1]])
    if norm(ah) < 0.3:
        return dq
    ah /= norm(ah)
    x, y, yaw = r.base_pose()
    a4 = p - a * youbot.TCP_PAST_A4  # the wrist: as comfortable as with the hand level at its height
    want = a4[:2] - ah * (stance(float(a4[2])) - youbot.TCP_PAST_A4)
    vb = 1.5 * (want - np.array([x, y]))
    n = norm(vb)
    if n > 0.1:
        vb *= 0.1 / n
    wz = 1.5 * ((yaw0 - yaw + math.pi) % (2 * math.pi) - math.pi)
    c, s = math.cos(r.start_yaw), math.sin(r.start_yaw)
    dq0 = np.array([c * vb[0] + s * vb[1], -s * vb[0] + c * vb[1], wz])  # the base's wanted joint velocities
    n = J.shape[1]
    wts = np.ones(n)
    wts[:3] = ik.base_weight
    wts[3:][ik.blocked] = 0.0
    Jw = J * wts
    # the null space of the arc task: N = (I - pinv(Jw) Jw) diag-scaled = (I - V^T V) * wts over Jw's right
    # singular vectors V whose singular values pass pinv's cut (rcond 1e-2 of the largest); a blocked
    # joint stays out. Second task: the base's own velocity (task priority, after the arc), whose
    # rows of N are N3 = N[:3]; the base's correction is N @ pinv(N3) @ (dq0 - dq[:3]).
    _, sv, vt = np.linalg.svd(Jw, full_matrices=False)
    V = vt[sv > 1e-2 * sv[0]]
    N3 = V[:, :3].T @ V
    N3 *= -1.0
    N3[_DIAG3] += 1.0
    N3 *= wts[:3, None]
    # pinv(N3) e = N3^T (N3 N3^T)^+ e, the 3 x 3 Gram matrix's pseudo-inverse from its eigenvalues
    # (MuJoCo's mju_eig3; pinv's cut on N3's singular values, 1e-2 of the largest, is 1e-4 on them):
    # the same vector as numpy's pinv to about 1e-11, without its SVD
    G = N3 @ N3.T
    lam, U, quat = np.empty(3), np.empty(9), np.empty(4)
    mujoco.mju_eig3(lam, U, quat, G.reshape(9))
    U = U.reshape(3, 3)
    c = (dq0 - dq[:3]) @ U  # the right-hand side in the eigenvectors (U's columns)
    cut = 1e-4 * max(lam[0], lam[1], lam[2])
    for i in range(3):
        c[i] = c[i] / lam[i] if lam[i] > cut else 0.0
    x = N3.T @ (U @ c)
    out = dq + wts * (x - V.T @ (V @ x))  # dq + N @ x without the n x n matrix
    top = float(np.abs(out[3:]).max())
    if top > ik.qmax:
        out *= ik.qmax / top
    return out
