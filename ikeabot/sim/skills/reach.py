"""Reach: move a frame on the robot (the tcp, or a point on a held part) to a goal by differential IK.

    Reach(robot, Goal(pos, axis=None, rot=None), frame=Frame.tcp(robot), whole_body=False)

A static goal reached by the arm alone is first PLANNED: damped least squares on a scratch copy
of the state from a few starting postures (`plan_arm`; no posture within 1 cm / 5° fails at once
with 'unreachable'), and the arm moves there in joint space at the joint speed limit; then:

Each tick: task velocity v = gain * error (clipped to `speed` m/s and `ang_speed` rad/s); joint
velocities by damped least squares on MuJoCo's Jacobian (mj_jac) of the frame, over the five arm
joints (and the base's x, y, yaw when `whole_body`, with the base columns weighted by
`base_weight`); a joint within 0.02 rad of a limit that the solution would push further is taken
out and the solve repeated; joint speeds are capped at the youBot's π/2 rad/s. The arm's servo
setpoints integrate the joint velocities (so gravity sag is driven out), the base gets velocity
commands. Goals: a position, plus either a world direction for one axis of the frame (`axis`, 5-D
task: rotation about that axis is free) or a full orientation (`rot`).

The Cartesian stage updates every `UPDATE_S` (0.04 s: every second 50 Hz tick, as navigation's
pursuit); in between the joint velocities are held (the arm's servo setpoints go on integrating them
every tick, the base keeps its velocity). Its checks run at the updates. Done once the error stays
under (`tol` m, `tol_deg`) for `settle` s. Failed at `timeout` with
'joint limit' (a joint at its limit blocks the error), 'blocked' (a joint servo at full torque:
a contact, or a load too heavy), 'singular' (the task Jacobian's smallest singular value < 1e-3)
or 'unreachable'.
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..robot import youbot
from ..robot.handle import RobotHandle
from .status import DONE, RUNNING, Skill, failed

LIMIT_MARGIN = 0.02
UPDATE_S = 0.04  # s between the Cartesian stage's updates (25 Hz, every second 50 Hz tick), as navigation


def cross(a, b) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def norm(v) -> float:
    return float(np.sqrt(np.dot(v, v)))


@dataclass(frozen=True)
class Goal:
    pos: np.ndarray
    axis: np.ndarray | None = None  # world direction for Frame.axis
    rot: np.ndarray | None = None  # world orientation for the frame (3×3)


@dataclass(frozen=True)
class Frame:
    """A frame fixed to a body: origin `point` and orientation `rot` in the body frame, controlled axis `axis`."""

    body: int
    point: np.ndarray
    rot: np.ndarray
    axis: np.ndarray  # in the frame

    @staticmethod
    def tcp(robot: RobotHandle, axis=(0.0, 0.0, 1.0)) -> "Frame":
        m = robot.model
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.site_quat[robot.tcp_site])
        return Frame(robot.palm_body, m.site_pos[robot.tcp_site].copy(), R.reshape(3, 3), np.asarray(axis, float))

    @staticmethod
    def on_body(robot: RobotHandle, body: int, world_pose: np.ndarray, axis=(0.0, 0.0, 1.0)) -> "Frame":
        """A frame on `body` that is at `world_pose` (4×4) now."""
        d = robot.data
        Rb = d.xmat[body].reshape(3, 3)
        point = Rb.T @ (world_pose[:3, 3] - d.xpos[body])
        return Frame(body, point, Rb.T @ world_pose[:3, :3], np.asarray(axis, float))

    @staticmethod
    def held(robot: RobotHandle, world_pose: np.ndarray, axis=(1.0, 0.0, 0.0)) -> "Frame":
        """A frame on something the hand holds rigidly (a part, the tool and its ring), fixed to the palm
        where it is now: the arm's Jacobian then applies (the held body is a free body under a weld)."""
        return Frame.on_body(robot, robot.palm_body, world_pose, axis)

    def pose(self, data) -> tuple[np.ndarray, np.ndarray]:
        Rb = data.xmat[self.body].reshape(3, 3)
        return data.xpos[self.body] + Rb @ self.point, Rb @ self.rot


def rot_error(R: np.ndarray, R_des: np.ndarray) -> np.ndarray:
    """Rotation vector taking R to R_des, in the world frame."""
    Re = R_des @ R.T
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, Re.reshape(9))
    v = np.zeros(3)
    mujoco.mju_quat2Vel(v, q, 1.0)
    return v


class DiffIK:
    """One robot's differential IK state: the arm setpoints it integrates and its limits."""

    def __init__(self, robot: RobotHandle, whole_body: bool = False, base_weight: float = 0.3,
                 damping: float = 0.03, speed_factor: float = 1.0):
        self.robot = robot
        self.whole_body = whole_body
        self.base_weight = base_weight
        self.damping = damping
        self.qmax = youbot.JOINT_SPEED * speed_factor
        self.q_cmd = robot.arm_cmd()
        self.blocked = np.zeros(5, bool)
        nb = 3 if whole_body else 0
        self._w = np.ones(nb + 5)
        self._w[:nb] = base_weight
        self._lo = robot.arm_range[:, 0] + LIMIT_MARGIN
        self._hi = robot.arm_range[:, 1] - LIMIT_MARGIN
        self._range = robot.arm_range
        self._eye = {}

    def solve(self, jac: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Joint velocities [base (3 if whole body)] + arm (5) for task velocity v = jac @ dq."""
        nb = 3 if self.whole_body else 0
        m = jac.shape[0]
        eye = self._eye.get(m)
        if eye is None:
            eye = self._eye[m] = self.damping ** 2 * np.eye(m)
        q = self.robot.arm_q()
        w = self._w.copy()
        self.blocked[:] = False
        v = np.ascontiguousarray(v, float)
        y = np.empty(m)
        for _ in range(3):  # a joint at a limit that the solution pushes further is taken out
            Jw = jac * w
            A = Jw @ Jw.T
            A += eye  # symmetric positive definite (the damping): solved by MuJoCo's Cholesky, a few us
            mujoco.mju_cholFactor(A, 0.0)
            mujoco.mju_cholSolve(y, A, v)
            dq = w * (Jw.T @ y)
            arm = dq[nb:]
            push = ((q <= self._lo) & (arm < 0)) | ((q >= self._hi) & (arm > 0))
            if not push.any():
                break
            self.blocked |= push
            w[nb:][push] = 0.0
        self._last_jac = jac[:, nb:]
        top = float(np.abs(dq[nb:]).max())
        if top > self.qmax:
            dq *= self.qmax / top
        return dq

    def apply(self, dq: np.ndarray, dt: float) -> None:
        nb = 3 if self.whole_body else 0
        r = self.robot
        q = r.arm_q()
        cmd = np.minimum(np.maximum(self.q_cmd + dq[nb:] * dt, q - 0.2), q + 0.2)
        self.q_cmd = np.minimum(np.maximum(cmd, self._range[:, 0]), self._range[:, 1])
        r.data.ctrl[r.arm_act] = self.q_cmd  # within the ctrlrange (= the joint range)
        if nb:
            r.set_base_joint_velocity(dq[:3])

    def singular(self) -> bool:
        """Whether the last task Jacobian (arm columns) had a singular value under 1e-3."""
        jac = getattr(self, "_last_jac", None)
        return jac is not None and float(np.linalg.svd(jac, compute_uv=False)[-1]) < 1e-3

    def at_limit(self) -> bool:
        return bool(self.blocked.any())


def task_jacobian(robot: RobotHandle, frame: Frame, goal: Goal, whole_body: bool):
    """(J, R, p): the rows for the goal's task (3 position + 3 or 2 rotation rows)."""
    p, R = frame.pose(robot.data)
    jp, jr = robot.jacobian(frame.body, p, base=whole_body)
    return jp, jr, p, R


def task_error(frame: Frame, goal: Goal, p, R):
    ep = goal.pos - p
    if goal.rot is not None:
        er = rot_error(R, goal.rot)
    elif goal.axis is not None:
        a = R @ frame.axis
        b = np.asarray(goal.axis, float)
        b = b / norm(b)
        er = cross(a, b)
        c = min(1.0, max(-1.0, float(np.dot(a, b))))
        n = norm(er)
        if n > 1e-9:
            er *= np.arccos(c) / n
        elif c < 0:  # opposite: any perpendicular axis
            er = cross(a, [1.0, 0, 0]) if abs(a[0]) < 0.9 else cross(a, [0, 1.0, 0])
            er *= np.pi / norm(er)
    else:
        er = np.zeros(3)
    return ep, er


def _palm_pose(data, body: int) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = data.xmat[body].reshape(3, 3)
    T[:3, 3] = data.xpos[body]
    return T


def seeds(robot: RobotHandle, goal: Goal) -> list[np.ndarray]:
    """Starting postures for the arm IK: where the arm is, and 'down'/'forward' shapes facing the goal."""
    x, y, yaw = robot.base_pose()
    a1 = np.array([x, y]) + (youbot.ARM_MOUNT[0] + youbot.A1_OFFSET[0]) * np.array([np.cos(yaw), np.sin(yaw)])
    rel = np.asarray(goal.pos[:2]) - a1
    az = float(np.clip(wrap_angle(np.arctan2(rel[1], rel[0]) - yaw), -2.9, 2.9))
    out = [robot.arm_q()]
    for a2 in (0.3, 0.9, -0.3):
        for a3 in (1.4, 0.6, 2.1):
            for a4 in (0.0, -1.1, 1.1):
                out.append(np.array([az, a2, a3, a4, 0.0]))
    out += [np.array([az, 0.9, 1.2, a4, 2.6]) for a4 in (-1.0, 1.0)]
    # last, the arm turned back over the base (A1 half a turn round, as far as its ±169° go) and bent the
    # other way: the hand's roll is then the other half turn, which A5's ±167.5° alone cannot give (a
    # Torq ring with its axis up, the wrist above it)
    back = float(np.clip(wrap_angle(az + np.pi), -2.9, 2.9))
    out += [np.array([back, a2, a3, a4, 0.0]) for a2 in (-0.1, -0.5) for a3 in (-1.2, -0.6, -1.8) for a4 in (-1.0, -0.4)]
    return out


def wrap_angle(a: float) -> float:
    return (a + np.pi) % (2 * np.pi) - np.pi


def plan_arm(robot: RobotHandle, frame: Frame, goal: Goal, iters: int = 40):
    """Joint angles that put `frame` at `goal` with the base where it is, by damped least squares on a
    scratch copy of the state (bodies welded to the hand, like a held part, move with the hand).
    Returns (q, position error m, angle error rad) of the best of a few starting postures, taken in
    order until one is within 1 mm and 0.01 rad.

    The first `SEQUENTIAL_SEEDS` seeds run one after the other (the arm where it is, and the next: in
    the Lack run every call but three stops there, after 4-48 iterations); the rest, needed only when
    none of those reaches the goal, run together (`_descend_batch`: the same iterations per seed,
    their arithmetic batched over the seeds, equal to the one-by-one loop's to about 1e-15 rad), and
    their results are taken in the same order as one by one."""
    m = robot.model
    d = robot.scratch()
    d.qpos[:] = robot.data.qpos
    palm = robot.palm_body
    p0, R0 = frame.pose(robot.data)
    T_frame = np.eye(4)
    T_frame[:3, :3], T_frame[:3, 3] = R0, p0
    in_palm = np.linalg.inv(_palm_pose(robot.data, palm)) @ T_frame
    lo, hi = robot.arm_range[:, 0] + 0.01, robot.arm_range[:, 1] - 0.01
    hand = Frame(palm, in_palm[:3, 3], in_palm[:3, :3], frame.axis)
    starts = seeds(robot, goal)
    best, rest = (None, np.inf, np.inf), None
    for k, q0 in enumerate(starts):
        if k < SEQUENTIAL_SEEDS:
            q, ep, er = _descend(robot, d, hand, goal, np.clip(q0, lo, hi), iters, lo, hi)
        else:
            if rest is None:
                rest = zip(*_descend_batch(robot, d, hand, goal, np.clip(np.array(starts[k:]), lo, hi), iters, lo, hi))
            q, ep, er = next(rest)
        score = ep + 0.1 * er
        if score < best[1] + 0.1 * best[2]:
            best = (q.copy(), ep, er)
        if best[1] < 1e-3 and best[2] < 0.01:
            break
    return best


SEQUENTIAL_SEEDS = 2  # plan_arm's seeds run one by one before the rest run together


def _descend(robot: RobotHandle, d, hand: Frame, goal: Goal, q, iters: int, lo, hi):
    """Damped least squares from one seed: (final q, |position error|, |angle error|), the errors of the
    last posture evaluated (its iterations end when they are under 0.2 mm and 2 mrad)."""
    m, palm = robot.model, robot.palm_body
    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    eye3 = np.eye(3)
    damp = 1e-4 * np.eye(6 if goal.rot is not None or goal.axis is not None else 3)
    y = np.empty(len(damp))
    for _ in range(iters):
        d.qpos[robot.arm_qadr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        p, R = hand.pose(d)
        ep, er = task_error(hand, goal, p, R)
        mujoco.mj_jac(m, d, jacp, jacr, p, palm)
        jp, jr = jacp[:, robot.arm_dofs], jacr[:, robot.arm_dofs]
        if goal.rot is not None:
            J, e = np.vstack([jp, 0.3 * jr]), np.concatenate([ep, 0.3 * er])
        elif goal.axis is not None:
            a = R @ hand.axis
            P = eye3 - np.outer(a, a)
            J, e = np.vstack([jp, 0.3 * P @ jr]), np.concatenate([ep, 0.3 * er])
        else:
            J, e = jp, ep
        if norm(ep) < 2e-4 and norm(er) < 2e-3:
            break
        A = J @ J.T
        A += damp  # symmetric positive definite: MuJoCo's Cholesky (as DiffIK.solve)
        mujoco.mju_cholFactor(A, 0.0)
        mujoco.mju_cholSolve(y, A, np.ascontiguousarray(e, float))
        dq = J.T @ y
        n = np.max(np.abs(dq))
        if n > 0.3:
            dq *= 0.3 / n
        q = np.clip(q + dq, lo, hi)
    return q, norm(ep), norm(er)


def _descend_batch(robot: RobotHandle, d, hand: Frame, goal: Goal, Q: np.ndarray, iters: int, lo, hi):
    """`_descend` from every row of Q at once, each seed on its own (its iterations end when its error is
    under 0.2 mm and 2 mrad): (final q, |position error|, |angle error|) per seed. Per seed and
    iteration only MuJoCo's kinematics and the palm's Jacobian (mj_jacBody, moved to the hand frame's
    origin); the rest is numpy over the seeds still running."""
    m, palm = robot.model, robot.palm_body
    S = len(Q)
    Q = Q.copy()
    dofs, qadr = robot.arm_dofs, robot.arm_qadr
    XP, XM = np.zeros((S, 3)), np.zeros((S, 9))
    JP, JR = np.zeros((S, 3, m.nv)), np.zeros((S, 3, m.nv))  # at the palm's origin
    NEP, NER = np.full(S, np.inf), np.full(S, np.inf)
    active = np.ones(S, bool)
    xpos, xmat, qpos = d.xpos[palm], d.xmat[palm], d.qpos  # (live views of the scratch data)
    if goal.axis is not None:
        b = np.asarray(goal.axis, float)
        b = b / norm(b)
    damp = 1e-4 * np.eye(6 if goal.rot is not None or goal.axis is not None else 3)
    for _ in range(iters):
        idx = np.flatnonzero(active)
        for s in idx:
            qpos[qadr] = Q[s]
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            XP[s] = xpos
            XM[s] = xmat
            mujoco.mj_jacBody(m, d, JP[s], JR[s], palm)
        Rb = XM[idx].reshape(-1, 3, 3)
        off = Rb @ hand.point  # the hand frame's origin from the palm's, in the world
        R = Rb @ hand.rot
        jr = JR[idx][:, :, dofs]
        jp = JP[idx][:, :, dofs] + np.cross(jr.transpose(0, 2, 1), off[:, None, :]).transpose(0, 2, 1)
        ep = goal.pos - (XP[idx] + off)
        if goal.rot is not None:
            er = rot_vectors(goal.rot @ R.transpose(0, 2, 1))
        elif goal.axis is not None:  # the rotation taking the frame's axis a onto b (task_error)
            a = R @ np.asarray(hand.axis, float)
            er = np.cross(a, b)
            c = np.clip(a @ b, -1.0, 1.0)
            n = np.sqrt(np.einsum("ij,ij->i", er, er))
            big = n > 1e-9
            er[big] *= (np.arccos(c[big]) / n[big])[:, None]
            for k in np.flatnonzero(~big):
                if c[k] < 0:  # opposite: any perpendicular axis
                    e = cross(a[k], [1.0, 0, 0]) if abs(a[k][0]) < 0.9 else cross(a[k], [0, 1.0, 0])
                    er[k] = e * (np.pi / norm(e))
                else:
                    er[k] = 0.0
        else:
            er = np.zeros_like(ep)
        nep = np.sqrt(np.einsum("ij,ij->i", ep, ep))
        ner = np.sqrt(np.einsum("ij,ij->i", er, er))
        NEP[idx], NER[idx] = nep, ner
        go = (nep >= 2e-4) | (ner >= 2e-3)
        active[idx[~go]] = False
        if not go.any():
            break
        if goal.rot is not None:
            J = np.concatenate([jp[go], 0.3 * jr[go]], axis=1)
            e = np.concatenate([ep[go], 0.3 * er[go]], axis=1)
        elif goal.axis is not None:
            ag = a[go]
            P = np.eye(3) - ag[:, :, None] * ag[:, None, :]
            J = np.concatenate([jp[go], 0.3 * P @ jr[go]], axis=1)
            e = np.concatenate([ep[go], 0.3 * er[go]], axis=1)
        else:
            J, e = jp[go], ep[go]
        Jt = J.transpose(0, 2, 1)
        dq = (Jt @ np.linalg.solve(J @ Jt + damp, e[:, :, None]))[:, :, 0]
        top = np.abs(dq).max(axis=1)
        over = top > 0.3
        dq[over] *= (0.3 / top[over])[:, None]
        g = idx[go]
        Q[g] = np.clip(Q[g] + dq, lo, hi)
    return Q, NEP, NER


def rot_vectors(Re: np.ndarray) -> np.ndarray:
    """Rotation vectors (k×3) of rotation matrices (k×3×3): rot_error's mju_mat2Quat then mju_quat2Vel, batched."""
    x = Re.reshape(-1, 9)
    q = np.empty((len(x), 4))
    c0 = x[:, 0] + x[:, 4] + x[:, 8] > 0
    c1 = ~c0 & (x[:, 0] > x[:, 4]) & (x[:, 0] > x[:, 8])
    c2 = ~c0 & ~c1 & (x[:, 4] > x[:, 8])
    c3 = ~c0 & ~c1 & ~c2
    for c, big, signs, rest in ((c0, 0, (1, 1, 1), ((7, 5, -1), (2, 6, -1), (3, 1, -1))),
                                (c1, 1, (1, -1, -1), ((7, 5, -1), (1, 3, 1), (2, 6, 1))),
                                (c2, 2, (-1, 1, -1), ((2, 6, -1), (1, 3, 1), (5, 7, 1))),
                                (c3, 3, (-1, -1, 1), ((3, 1, -1), (2, 6, 1), (5, 7, 1)))):
        if not c.any():
            continue
        y = x[c]
        v = 0.5 * np.sqrt(1 + signs[0] * y[:, 0] + signs[1] * y[:, 4] + signs[2] * y[:, 8])
        others = [k for k in range(4) if k != big]
        q[c, big] = v
        for k, (i, j, sign) in zip(others, rest):
            q[c, k] = 0.25 * (y[:, i] + sign * y[:, j]) / v
    q /= np.sqrt(np.einsum("ij,ij->i", q, q))[:, None]
    v = q[:, 1:]
    s = np.sqrt(np.einsum("ij,ij->i", v, v))
    small = s < 1e-15
    axis = np.where(small[:, None], np.array([1.0, 0.0, 0.0]), v / np.where(small, 1.0, s)[:, None])
    angle = 2 * np.arctan2(s, q[:, 0])
    angle = np.where(angle > np.pi, angle - 2 * np.pi, angle)
    return axis * angle[:, None]


class Reach(Skill):
    def __init__(self, robot: RobotHandle, goal, frame: Frame | None = None, whole_body: bool = False,
                 tol: float = 0.003, tol_deg: float = 2.0, speed: float = 0.15, ang_speed: float = 0.8,
                 timeout: float = 12.0, settle: float = 0.15, gain: float = 3.0, ik: DiffIK | None = None,
                 plan: bool | None = None):
        super().__init__()
        self.plan = (not callable(goal) and not whole_body) if plan is None else plan
        self.q_goal = None
        self.robot = robot
        self.goal_fn = goal if callable(goal) else (lambda t, g=goal: g)
        self.frame = frame or Frame.tcp(robot)
        self.whole_body = whole_body
        self.tol, self.tol_ang = tol, np.radians(tol_deg)
        self.speed, self.ang_speed = speed, ang_speed
        self.timeout, self.settle, self.gain = timeout, settle, gain
        self.ik = ik
        self._good_since = None
        self.err = (np.inf, np.inf)
        self._next_update = 0.0  # (the Cartesian stage) simulated time of the next update, UPDATE_S apart
        self._held = None  # the joint velocities of the last update, held until the next

    def step(self, t, dt):
        r = self.robot
        if self.ik is None:
            self.ik = DiffIK(r, self.whole_body)
        goal = self.goal_fn(t)
        if self.plan:  # first a joint-space move to a planned posture, then the Cartesian refinement
            if self.q_goal is None:
                q, ep, er = plan_arm(r, self.frame, goal)
                if ep > 0.01 or er > np.radians(5):
                    return failed("unreachable", f"{r.names.prefix.rstrip('/')}: no arm posture puts the hand within "
                                                 f"{ep * 1000:.0f} mm and {np.degrees(er):.1f} deg of the goal")
                self.q_goal = q
            cmd = self.ik.q_cmd
            step = self.ik.qmax * self.speed / 0.15 * dt
            delta = self.q_goal - cmd
            top = float(np.max(np.abs(delta)))
            self.ik.q_cmd = cmd + (delta if top <= step else delta * step / top)
            r.set_arm(self.ik.q_cmd)
            if top > 1e-9:
                return RUNNING
            self._arrived = self._arrived if getattr(self, "_arrived", None) is not None else t
            if float(np.max(np.abs(r.arm_q() - self.q_goal))) > 0.05 and t - self._arrived < 0.5:
                return RUNNING  # let the servos catch up, then refine (gravity sag included)
            self.plan = False
        if self._held is not None and t < self._next_update:  # between updates: the joint velocities held
            self.ik.apply(self._held, dt)
            return RUNNING
        self._next_update, self._held = t + UPDATE_S - 1e-9, None
        jp, jr, p, R = task_jacobian(r, self.frame, goal, self.whole_body)
        ep, er = task_error(self.frame, goal, p, R)
        self.err = (norm(ep), norm(er))
        if self.err[0] < self.tol and self.err[1] < self.tol_ang:
            self._good_since = t if self._good_since is None else self._good_since
            if t - self._good_since >= self.settle:
                if self.whole_body:
                    r.stop_base()
                return DONE
        else:
            self._good_since = None
        if self.elapsed(t) > self.timeout:
            if self.whole_body:
                r.stop_base()
            where = f"{self.err[0] * 1000:.0f} mm and {np.degrees(self.err[1]):.1f} deg from the goal"
            if self.ik.at_limit():
                names = [r.names.arm_joints[k].removeprefix(r.names.prefix) for k in np.flatnonzero(self.ik.blocked)]
                return failed("joint limit", f"{r.names.prefix.rstrip('/')}: {', '.join(names)} at a limit, {where}")
            force = r.data.actuator_force[r.arm_act]
            limit = r.model.actuator_forcerange[r.arm_act][:, 1]
            if (np.abs(force) >= 0.98 * limit).any():
                names = [r.names.arm_joints[k].removeprefix(r.names.prefix)
                         for k in np.flatnonzero(np.abs(force) >= 0.98 * limit)]
                return failed("blocked", f"{r.names.prefix.rstrip('/')}: {', '.join(names)} at full torque "
                                         f"(a contact or too heavy a load), {where}")
            if self.ik.singular():
                return failed("singular", f"{r.names.prefix.rstrip('/')}: the arm is singular, {where}")
            return failed("unreachable", f"{r.names.prefix.rstrip('/')}: {where} after {self.timeout:g} s")
        v = self.gain * ep
        n = norm(v)
        if n > self.speed:
            v *= self.speed / n
        w = self.gain * er
        n = norm(w)
        if n > self.ang_speed:
            w *= self.ang_speed / n
        if goal.rot is not None:
            J, task = np.vstack([jp, jr]), np.concatenate([v, w])
        elif goal.axis is not None:
            a = R @ self.frame.axis
            P = np.eye(3) - np.outer(a, a)  # rotation about the axis is free
            J, task = np.vstack([jp, P @ jr]), np.concatenate([v, P @ w])
        else:
            J, task = jp, v
        dq = self.ik.solve(J, task)
        self.ik.apply(dq, dt if dt > 0 else 0.0)
        self._held = dq
        return RUNNING


class MoveJoints(Skill):
    """The arm to joint angles `q` in joint space, all joints arriving together at ≤ speed·π/2 rad/s."""

    def __init__(self, robot: RobotHandle, q, speed: float = 0.8, tol: float = 0.05, timeout: float = 10.0):
        super().__init__()
        self.robot, self.q = robot, np.clip(np.asarray(q, float), robot.arm_range[:, 0], robot.arm_range[:, 1])
        self.vmax = youbot.JOINT_SPEED * speed
        self.tol, self.timeout = tol, timeout
        self.cmd = None

    def step(self, t, dt):
        r = self.robot
        if self.cmd is None:
            self.cmd = r.arm_cmd()
        delta = self.q - self.cmd
        top = float(np.max(np.abs(delta)))
        stepmax = self.vmax * dt
        self.cmd = self.q.copy() if top <= stepmax else self.cmd + delta * stepmax / top
        r.set_arm(self.cmd)
        if top <= 1e-9 and float(np.max(np.abs(r.arm_q() - self.q))) < self.tol:
            return DONE
        if self.elapsed(t) > self.timeout:
            return failed("blocked", f"{r.names.prefix.rstrip('/')}: the arm does not reach its posture")
        return RUNNING
