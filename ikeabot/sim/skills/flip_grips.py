"""Where the robots hold an assembly for one 90° flip segment: side grips chosen by their arcs.

    grips = side_grips(model, data, bodies, direction, hinge)    # {+1: [SideGrip...], -1: [...]}

A youBot's arm turns its hand only about axes perpendicular to its arm plane, except by the
wrist roll A5. So the robots stand at the two SIDES of the flip (across `direction`), facing the
assembly, the approach horizontal along the hinge axis: turning the assembly about the hinge is
then a pure wrist roll, and the arc itself is the arm's height plus the base driving along the
flip direction (whole body). A candidate approaches a box geom of the assembly horizontally
through one of its vertical faces (the face normal within 50° of the side direction, so a leg
the screwing left turned about its axis is gripped square to its faces, the approach yawed); the
fingers close across the box's other horizontal extent (at most the gripper's opening), the tcp
`DEPTH` inside the face; the hand, the arm's way in and the base's stance must be clear of the
rest of the assembly.

Each candidate (a face, a height on it, 2 cm apart) is judged by its arc about the hinge: A4
(0.205 m behind the tcp along the approach) must stay under `H_MAX` (the arm straight up:
0.245 + L2 + L3) and over `H_MIN` (the lowest A4 goes with the hand level: A2 forward at its
limit, link 3 down), the approach no steeper than 50° down or 30° up, and the hand (fingers,
palm, wrist) `FLOOR_CLEAR` above the floor. `SideGrip.stop_deg` is how far the segment can be
tracked with that grip (≤ 90°); the best grip reaches furthest (in 3° steps), then has the
longest lever about the hinge (the least force for the same torque). `comfortable_reach(h)` is
where the base is best kept behind a level hand at height h (the middle of `reach_band(h)`); a
grip whose pre-grasp (`PRE_GRASP` back along the approach) would be nearer than the band has its
stance moved back, or is no candidate when the band is too narrow for it.

Part of a turn done (`turn_deg`: what is left of it; skills.flip_team re-grasps partway), a box
tilted about the approach is a candidate too: the fingers close across either of its two axes
across the approach (the stool's shelf across its 50 mm thickness, a tilted leg across its
width), the tcp at points along the other. Pure geometry on the state given; no state is written.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from ..robot import youbot

H_MAX = 0.533  # m: highest tcp with a horizontal approach (A4 ≤ 0.245 + 0.29, the arm straight up)
H_MIN = 0.13  # m: lowest tcp with a horizontal approach (A2 forward to its limit, link 3 down: A4 ≥ 0.11)
FLOOR_CLEAR = 0.012  # m: the hand's lowest point above the floor along the tracked arc
PRE_GRASP = 0.08  # m: the tcp backed out along the approach before it closes in (skills.flip_team)
DEPTH = 0.025  # m: the tcp inside the outer face (fingers reach 0.015 past the tcp, the palm starts 0.031 behind)
MIN_DEPTH_EXTENT = 0.035  # m: a part at least this deep along the approach (the tcp at its middle, the palm 0.031 behind)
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
    band = reach_band(height)
    return 0.5 if band is None else (band[0] + band[1]) / 2


def reach_band(height: float):
    """(nearest, furthest) the tcp can be ahead of the base centre at `height` with the approach
    horizontal and straight ahead (as comfortable_reach), or None."""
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
        order = np.argsort(z[ok], kind="stable")  # sorted by height: a band of heights is a slice
        _REACH.append((x[ok][order], z[ok][order].tolist()))
    x, z = _REACH[0]
    for tol in (0.005, 0.01, 0.02, 0.05):
        lo, hi = bisect.bisect_right(z, height - tol), bisect.bisect_left(z, height + tol)
        if hi - lo >= 3:  # the points with |z - height| < tol
            band = x[lo:hi]
            return float(band.min()), float(band.max())
    return None


def _rotation(axis, angle) -> np.ndarray:
    q, R = np.zeros(4), np.zeros(9)
    mujoco.mju_axisAngle2Quat(q, np.asarray(axis, float), angle)
    mujoco.mju_quat2Mat(R, q)
    return R.reshape(3, 3)


BOXED = (int(mujoco.mjtGeom.mjGEOM_MESH), int(mujoco.mjtGeom.mjGEOM_CYLINDER))
"""Geoms taken as their bounding box in their own frame (MuJoCo's geom_aabb): a round leg is gripped
across its diameter, its box's faces tangent to it."""


def _boxes(model, data, bodies):
    """(geom, body, centre, R, half sizes) of the colliding box geoms of `bodies`, and of their mesh
    and cylinder geoms as their bounding boxes."""
    out = []
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        kind = int(model.geom_type[g])
        if b not in bodies or (kind != int(mujoco.mjtGeom.mjGEOM_BOX) and kind not in BOXED):
            continue
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        R = data.geom_xmat[g].reshape(3, 3).copy()
        if kind == int(mujoco.mjtGeom.mjGEOM_BOX):
            out.append((g, b, data.geom_xpos[g].copy(), R, model.geom_size[g].copy()))
        else:
            aabb = model.geom_aabb[g]
            out.append((g, b, data.geom_xpos[g] + R @ aabb[:3], R, aabb[3:].copy()))
    return out


def _extent(R, half, v) -> float:
    return float(np.sum(np.abs(R.T @ v) * half))


def _hand_points(p, a, c):
    """Points spanning the hand at tcp `p` (approach a, closing c): finger tips, palm corners, wrist."""
    x = np.cross(c, a)
    pts = []
    for sc in (-1, 1):
        for sx in (-1, 1):
            pts.append(p + a * 0.015 + sc * c * 0.049 + sx * x * 0.012)  # finger tips, open
            pts.append(p - a * 0.031 + sc * c * PALM_HALF[0] + sx * x * PALM_HALF[1])  # palm, front
            pts.append(p - a * 0.084 + sc * c * 0.03 + sx * x * 0.03)  # wrist (link 5)
    return np.asarray(pts)


_SIGNS = np.array([(sc, sx) for sc in (-1, 1) for sx in (-1, 1)], float)  # _hand_points' order


def _hand_low(p, a, c) -> np.ndarray:
    """The lowest z of `_hand_points` for each row of p, a, c (N×3 each): the same points, all arc
    angles at once (one array expression instead of 12 small vector sums per angle)."""
    x = np.cross(c, a)
    sc, sx = _SIGNS[:, 0][None, :, None], _SIGNS[:, 1][None, :, None]
    P, A, C, X = p[:, None, :], a[:, None, :], c[:, None, :], x[:, None, :]
    tips = P + A * 0.015 + sc * C * 0.049 + sx * X * 0.012
    palm = P - A * 0.031 + sc * C * PALM_HALF[0] + sx * X * PALM_HALF[1]
    wrist = P - A * 0.084 + sc * C * 0.03 + sx * X * 0.03
    return np.minimum(np.minimum(tips[..., 2].min(axis=1), palm[..., 2].min(axis=1)), wrist[..., 2].min(axis=1))


_ARC_DEG = np.arange(0.0, 90.0 + 1e-9, STEP_DEG)


def _arc_rotations(axis) -> np.ndarray:
    """The rotations about `axis` by every angle of _ARC_DEG (n×3×3), by `_rotation` each."""
    return np.stack([_rotation(axis, math.radians(deg)) for deg in _ARC_DEG])


def _arc(p0, a0, c0, hinge, axis, rotations=None, turn_deg: float = 90.0):
    """(stop angle deg, peak A4 height) of a grip (tcp p0, approach a0, closing c0) turned about the
    hinge by up to `turn_deg`: tracked while A4 (0.205 m behind the tcp along the approach) stays
    between H_MIN and H_MAX, the approach no steeper than 50° down or 30° up, and the hand above the
    floor. `rotations`: `_arc_rotations(axis)`, when the caller judges many grips about one hinge."""
    Rs = _arc_rotations(axis) if rotations is None else rotations
    Rs = Rs[: int(np.searchsorted(_ARC_DEG, turn_deg + 1e-9))]
    p = hinge + Rs @ (p0 - hinge)
    a, c = Rs @ a0, Rs @ c0
    a4 = p[:, 2] - youbot.TCP_PAST_A4 * a[:, 2]
    low = _hand_low(p, a, c)
    bad = (a4 > H_MAX) | (a4 < H_MIN) | (low < FLOOR_CLEAR) | (a[:, 2] < -0.77) | (a[:, 2] > 0.5)
    n = int(np.argmax(bad)) if bad.any() else len(Rs)  # the first angle that breaks a bound
    if n == 0:
        return 0.0, -np.inf
    return float(_ARC_DEG[n - 1]), float(a4[:n].max())


def side_grips(model, data, bodies, direction, hinge, why=None, turn_deg: float = 90.0,
               min_deg: float = 45.0) -> dict[int, list[SideGrip]]:
    """Candidate side grips on the assembly `bodies` for a segment about `hinge` = (point, axis),
    the assembly tipping toward `direction`; each side's list best first. `why` (a dict), if given,
    counts the rejected candidates by reason, per side.

    A candidate approaches a box geom horizontally through one of its vertical faces (the face
    normal within 50° of the side direction: a leg turned about its axis by the screwing is gripped
    square to its faces, the approach yawed), the fingers closing across the box's other horizontal
    extent (at most the gripper's opening), the tcp DEPTH inside the face; a box tilted about the
    approach is closed across either of its other two axes. The arcs are followed for `turn_deg`
    (what is left of the segment's 90°); a grip tracked less than `min_deg` is no candidate."""
    why = {} if why is None else why

    def reject(side, reason):
        why.setdefault(side, {}).setdefault(reason, 0)
        why[side][reason] += 1

    bodies = set(int(b) for b in bodies)
    d = np.array([direction[0], direction[1], 0.0])
    d /= np.linalg.norm(d)
    up = np.array([0.0, 0.0, 1.0])
    point, axis = np.asarray(hinge[0], float), np.asarray(hinge[1], float)
    boxes = _boxes(model, data, bodies)
    gap = youbot.FINGER_GAP0 + 2 * youbot.FINGER_TRAVEL
    from .navigate import footprint

    feet = [fp for fp in (footprint(model, data, b) for b in bodies) if len(fp)]
    rotations = _arc_rotations(axis)
    out: dict[int, list[SideGrip]] = {1: [], -1: []}
    for side in (1, -1):
        s = side * np.cross(up, d)
        for g, b, c, R, h in boxes:
            k_up = int(np.argmax(np.abs(R[2, :])))
            upright = abs(R[2, k_up]) >= math.cos(math.radians(6.0))
            found = False
            for k in range(3):
                if k == k_up if upright else abs(R[2, k]) > math.sin(math.radians(6.0)):
                    continue  # the face approached must be vertical (its normal level)
                n = R[:, k] * (1 if float(R[:, k] @ s) >= 0 else -1)  # the face normal toward this side
                n[2] = 0.0
                n /= np.linalg.norm(n)
                if float(n @ s) < math.cos(math.radians(50.0)):
                    continue
                # (across, along): an upright box is closed across its other horizontal axis, the tcp at
                # heights up its vertical one; a box tilted about the approach (part of a turn done) across
                # either of its two axes across the approach, the tcp along the other
                pairs = [(3 - k - k_up, k_up)] if upright else [(j, 3 - k - j) for j in range(3) if j != k]
                for m, u in pairs:
                    if 2 * h[m] > gap - 0.006:
                        reject(side, "too wide")
                        continue
                    if 2 * h[k] < MIN_DEPTH_EXTENT:
                        reject(side, "too thin")
                        continue
                    depth = min(DEPTH, float(h[k]))  # a part thinner than 2 DEPTH (a 40 mm round leg): at its middle
                    found = True
                    a = -n
                    if upright:
                        closing = np.cross(up, a)  # horizontal, ⟂ approach; sign: tcp x = closing × approach down
                    else:
                        closing = R[:, m] - float(R[:, m] @ a) * a  # the box's axis, ⟂ approach
                    closing /= np.linalg.norm(closing)
                    if float(np.cross(closing, a) @ up) > 0:
                        closing = -closing
                    face = c + (h[k] - depth) * n
                    if upright:
                        wz = h[k_up]
                        points = [np.concatenate([face[:2], [z]])
                                  for z in np.arange(c[2] - wz + 0.03, c[2] + wz - 0.03 + 1e-9, 0.02)]
                    else:
                        points = [face + t * R[:, u] for t in np.arange(-h[u] + 0.03, h[u] - 0.03 + 1e-9, 0.02)]
                    for p in points:
                        grip = _candidate(side, reject, boxes, feet, data, b, g, p, a, closing, h[m], point, axis,
                                          rotations, turn_deg, min_deg)
                        if grip is not None:
                            out[side].append(grip)
            if not found:
                reject(side, "no face toward this side")
        out[side].sort(key=lambda gp: (-round(gp.stop_deg / 3.0), -gp.lever_m))
    return out


def _candidate(side, reject, boxes, feet, data, b, g, p, a, closing, half_c, point, axis, rotations, turn_deg,
               min_deg):
    """The SideGrip with the tcp at `p` (approach a, closing c) on geom g of body b, or None (the reason
    counted by `reject`)."""
    from .navigate import base_rect, polys_overlap

    if _blocked(boxes, g, p, a, closing, half_c):
        reject(side, "hand meets the assembly")
        return None
    if _blocked(boxes, g, p, a, closing, 0.06, back=(0.03, 0.6), tall=0.045):
        reject(side, "arm's way blocked")  # another part between the face and the robot
        return None
    stop, peak = _arc(p, a, closing, point, axis, rotations, turn_deg)
    if stop < min_deg:
        reject(side, "arc out of reach")
        return None
    band = reach_band(float(p[2]))
    reach = comfortable_reach(float(p[2]))
    if band is not None and reach - PRE_GRASP < band[0] + 0.01:  # the pre-grasp nearer than the arm puts the hand
        reach = band[0] + 0.01 + PRE_GRASP  # (the base further back)
        if reach > band[1]:
            reject(side, "pre-grasp out of reach")  # the band at that height narrower than the way in
            return None
    stance = (float(p[0] - reach * a[0]), float(p[1] - reach * a[1]), math.atan2(a[1], a[0]))
    if any(polys_overlap(base_rect(*stance, 0.03), fp) for fp in feet):
        reject(side, "no room for the base")
        return None
    Rb = data.xmat[b].reshape(3, 3)
    local = Rb.T @ (p - data.xpos[b])
    lever = float(np.linalg.norm(np.cross(p - point, axis)))
    return SideGrip(b, tuple(local), tuple(a), tuple(closing), side, stop, lever, peak, stance, 2 * float(half_c))


def _blocked(boxes, own, p, a, c, half_c, back=(-0.02, 0.09), tall=0.018) -> bool:
    """Whether the open fingers and the palm at tcp `p` (approach a, closing c) would meet another geom
    of the assembly (boxes compared in the hand's frame, as axis-aligned bounds); with `back` and
    `tall`, the same for a corridor behind the hand (the arm's way in)."""
    x = np.cross(c, a)
    F = np.column_stack([c, -a, x])  # (across, back out along the approach, tcp x)
    lo = np.array([-(half_c + FINGER_OUT + 0.004), back[0], -tall])
    hi = np.array([half_c + FINGER_OUT + 0.004, back[1], tall])
    for g, _, ctr, R, h in boxes:
        if g == own:
            continue
        rel = F.T @ (ctr - p)
        ext = np.abs(F.T @ R) @ h
        if np.all(rel + ext > lo) and np.all(rel - ext < hi):
            return True
    return False
