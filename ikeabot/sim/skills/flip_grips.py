"""Where the robots hold an assembly for one 90° flip segment: side grips chosen by their arcs.

    grips = side_grips(model, data, bodies, direction, hinge)    # {+1: [SideGrip...], -1: [...]}

A youBot's arm turns its hand only about axes perpendicular to its arm plane, except by the
wrist roll A5. So the robots stand at the two SIDES of the flip (across `direction`), facing the
assembly, the approach horizontal along the hinge axis: turning the assembly about the hinge is
then a pure wrist roll, and the arc itself is the arm's height plus the base driving along the
flip direction (whole body). The fingers close along `direction`, across a box geom of the
assembly that is at most the gripper's opening wide that way and lies on the assembly's outer
face on that side (so the palm stays outside).

Each candidate (a geom, a height on it) is judged by its arc about the hinge: the tcp (with the
approach horizontal, A4 is at the tcp's height) must stay under `H_MAX` — A4 at most 0.29 m
(L2 + L3) above A2 (0.245 m) with the elbow bent — and over `H_MIN` (the wrist above the floor),
and the hand (palm, fingers) must stay `FLOOR_CLEAR` above the floor as the closing axis turns
toward the vertical. `SideGrip.stop_deg` is how far the segment can be tracked with that grip
(≤ 90°); the best grip reaches furthest, then has the longest lever about the hinge (the least
force for the same torque). Pure geometry on the state given; no state is written.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ..robot import youbot

H_MAX = 0.533  # m: highest tcp with a horizontal approach (A4 ≤ 0.245 + 0.29, the arm straight up)
H_MIN = 0.13  # m: lowest tcp with a horizontal approach (A2 forward to its limit, link 3 down: A4 ≥ 0.11)
FLOOR_CLEAR = 0.012  # m: the hand's lowest point above the floor along the tracked arc
DEPTH = 0.025  # m: the tcp inside the outer face (fingers reach 0.015 past the tcp, the palm starts 0.031 behind)
PALM_HALF = (0.047, 0.025)  # m: the palm's half width along the closing axis and along tcp x
FINGER_OUT = 0.014  # m: a finger's outer face beyond its pad
STEP_DEG = 1.0


@dataclass(frozen=True)
class SideGrip:
    body: int  # the body gripped
    point: tuple  # tcp position in that body's frame
    approach: tuple  # world direction of the approach (tcp z), horizontal, into the assembly
    closing: tuple  # world direction the fingers close along (tcp y), the flip direction
    side: int  # +1: the side along up × direction, -1: the other
    stop_deg: float  # how far the segment can be tracked with this grip
    lever_m: float  # the grip's distance from the hinge axis
    peak_m: float  # the tcp's highest point along the arc
    stance: tuple  # (x, y, yaw) of the base at the grasp
    width_m: float  # what the fingers close across

    def rot(self) -> np.ndarray:
        """The tcp orientation at the grasp: z = approach, y = closing, x = y × z (down)."""
        z, y = np.asarray(self.approach, float), np.asarray(self.closing, float)
        return np.column_stack([np.cross(y, z), y, z])


_REACH: list = []


def comfortable_reach(height: float) -> float:
    """How far ahead of the base centre the tcp is best held at `height` with the approach horizontal
    and straight ahead: the middle of the range the arm's planar chain (A2-A4, 0.1 rad inside the
    joint limits) can put it at that height (youbot's link lengths and ranges)."""
    if not _REACH:
        lo, hi = np.array(youbot.JOINT_RANGE[1:4]).T
        a2, a3 = np.meshgrid(np.linspace(lo[0] + 0.1, hi[0] - 0.1, 160), np.linspace(lo[1] + 0.1, hi[1] - 0.1, 160))
        a2, a3 = a2.ravel(), a3.ravel()
        x0 = youbot.ARM_MOUNT[0] + youbot.A1_OFFSET[0] + youbot.A2_OFFSET[0]
        z0 = youbot.BASE_Z + youbot.ARM_MOUNT[2] + youbot.A1_OFFSET[2] + youbot.A2_OFFSET[2]
        a4 = math.pi / 2 - a2 - a3  # the hand horizontal, pointing ahead
        ok = (a4 > lo[2] + 0.1) & (a4 < hi[2] - 0.1)
        x = x0 + youbot.L2 * np.sin(a2) + youbot.L3 * np.sin(a2 + a3) + youbot.TCP_PAST_A4
        z = z0 + youbot.L2 * np.cos(a2) + youbot.L3 * np.cos(a2 + a3)
        _REACH.append((x[ok], z[ok]))
    x, z = _REACH[0]
    for tol in (0.005, 0.01, 0.02, 0.05):
        sel = np.abs(z - height) < tol
        if sel.sum() >= 3:
            return float((x[sel].min() + x[sel].max()) / 2)
    return 0.5


def _rotation(axis, angle) -> np.ndarray:
    q, R = np.zeros(4), np.zeros(9)
    mujoco.mju_axisAngle2Quat(q, np.asarray(axis, float), angle)
    mujoco.mju_quat2Mat(R, q)
    return R.reshape(3, 3)


def _boxes(model, data, bodies):
    """(geom, body, centre, R, half sizes) of the colliding box geoms of `bodies`."""
    out = []
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        if b not in bodies or model.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
            continue
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        out.append((g, b, data.geom_xpos[g].copy(), data.geom_xmat[g].reshape(3, 3).copy(), model.geom_size[g].copy()))
    return out


def _extent(R, half, v) -> float:
    return float(np.sum(np.abs(R.T @ v) * half))


def _arc(r0, hinge, axis, closing, width, up=np.array([0.0, 0.0, 1.0])):
    """(stop angle deg, peak height) of a grip at hinge + r0 turned about `axis`."""
    peak, stop = -np.inf, 0.0
    x0 = np.cross(closing, np.cross(axis, closing))  # not used for height: tcp x is ⟂ approach and closing
    del x0
    for deg in np.arange(0.0, 90.0 + 1e-9, STEP_DEG):
        R = _rotation(axis, math.radians(deg))
        p = hinge + R @ r0
        c = R @ closing
        xz = math.sqrt(max(0.0, 1.0 - c[2] ** 2))  # the tcp x axis's vertical part (approach stays horizontal)
        low = p[2] - max(PALM_HALF[0], width / 2 + FINGER_OUT + 0.01) * abs(c[2]) - PALM_HALF[1] * xz
        if p[2] > H_MAX or p[2] < H_MIN or low < FLOOR_CLEAR:
            break
        peak, stop = max(peak, p[2]), deg
    return stop, peak


def side_grips(model, data, bodies, direction, hinge) -> dict[int, list[SideGrip]]:
    """Candidate side grips on the assembly `bodies` for a segment about `hinge` = (point, axis),
    the assembly tipping toward `direction`; each side's list best first."""
    bodies = set(int(b) for b in bodies)
    d = np.array([direction[0], direction[1], 0.0])
    d /= np.linalg.norm(d)
    up = np.array([0.0, 0.0, 1.0])
    point, axis = np.asarray(hinge[0], float), np.asarray(hinge[1], float)
    boxes = _boxes(model, data, bodies)
    gap = youbot.FINGER_GAP0 + 2 * youbot.FINGER_TRAVEL
    out: dict[int, list[SideGrip]] = {1: [], -1: []}
    for side in (1, -1):
        s = side * np.cross(up, d)
        outer = max(float(c @ s) + _extent(R, h, s) for _, _, c, R, h in boxes)
        for g, b, c, R, h in boxes:
            wd, ws, wz = (_extent(R, h, v) for v in (d, s, up))
            A = np.abs(R.T @ np.column_stack([d, s, up]))  # |cos| between the box axes and d, s, up
            aligned = bool(np.all(A.max(axis=0) > math.cos(math.radians(6.0))))
            if not aligned or 2 * wd > gap - 0.006 or 2 * ws < 2 * DEPTH - 0.005:
                continue
            face = float(c @ s) + ws
            if face < outer - 0.004:
                continue  # not on the outside: the palm would meet the rest of the assembly
            for z in np.arange(c[2] - wz + 0.03, c[2] + wz - 0.03 + 1e-9, 0.02):
                p = c + (face - DEPTH - float(c @ s)) * s
                p[2] = z
                if _blocked(boxes, g, p, d, s, wd):
                    continue
                stop, peak = _arc(p - point, point, axis, d, 2 * wd)
                if stop < 45.0:
                    continue
                Rb = data.xmat[b].reshape(3, 3)
                local = Rb.T @ (p - data.xpos[b])
                lever = float(np.linalg.norm(np.cross(p - point, axis)))
                yaw = math.atan2(-s[1], -s[0])
                reach = comfortable_reach(p[2])
                stance = (float(p[0] + reach * s[0]), float(p[1] + reach * s[1]), yaw)
                # the fingers close along ±d, the sign that has tcp x (= closing × approach) down: A5 near 0
                closing = d if float(np.cross(d, -s) @ up) < 0 else -d
                out[side].append(SideGrip(b, tuple(local), tuple(-s), tuple(closing), side, stop, lever, peak,
                                          stance, 2 * wd))
        out[side].sort(key=lambda gp: (-round(gp.stop_deg / 3.0), -gp.lever_m))
    return out


def _blocked(boxes, own, p, d, s, wd) -> bool:
    """Whether the fingers and palm at tcp `p` (approach -s, closing d) would meet another geom."""
    up = np.array([0.0, 0.0, 1.0])
    half_d = wd + FINGER_OUT + 0.004
    lo = np.array([-half_d, -0.02, -0.018])  # (along d, along s from the tcp, vertical)
    hi = np.array([half_d, DEPTH + 0.06, 0.018])
    for g, _, c, R, h in boxes:
        if g == own:
            continue
        rel = c - p
        ctr = np.array([rel @ d, rel @ s, rel @ up])
        ext = np.array([_extent(R, h, d), _extent(R, h, s), _extent(R, h, up)])
        if np.all(ctr + ext > lo) and np.all(ctr - ext < hi):
            return True
    return False
