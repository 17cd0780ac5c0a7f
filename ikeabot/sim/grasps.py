"""Where the parallel gripper can close on a part, chosen from the part's geometry as it lies.

    choose(part, pose, gripper, hole=None, floor_z=0.0) -> Grasp | NoGrasp
    ring_fits(part, hole, radius) -> (bool, clearance_m)

The youBot's hand comes down onto a low part from above (with a 5-DOF arm and the part on the
floor, the approach is vertical) and level onto a tall one's upright edge (pointing straight down
the hand reaches only `top_reach_z` high); either way its fingers close along a horizontal
direction: a grasp is a pair of opposite faces of the part whose common normal is horizontal as
the part lies (within `MAX_TILT_DEG`) and whose distance lies within the gripper's range (its
smallest gap plus a margin up to its largest gap minus one). That covers a leg or a board across
its narrow side, a round leg across its diameter, a dowel across its ends and a panel standing on
an edge across its thickness (an edge grasp). A panel lying flat has its only face pair that fits
(its thickness) facing up and down: one finger would have to pass under it, through the floor, so
it has no grasp as it lies.

Candidate closing directions come from the part's shapes: the axes of its boxes, the radial
directions of its cylinders, the face normals of its meshes (convex hulls), all in the part frame;
the distance along one is the extent of the whole part along it (the parts are convex or nearly
so). Among the candidates that fit, one perpendicular to the part's attachment hole axis wins
(the tcp's x axis then follows that axis, as the hand-off and the screwing need), then the
narrowest.

Where, from above: across the closing direction, in the middle of the face pair; along the tcp's
x axis, at `along_hole` of the part's length from its attachment hole when the hole's axis runs
along it, else over the centre of mass; in height, `pad_depth` under the part's top, no lower than
the middle of the part, and high enough that the finger tips (`tip_past_tcp` beyond the pads'
middle) stay `floor_clear` above the floor; the pads must then overlap the part by `min_contact`
in height. On an upright edge: `pad_depth` in from the edge farther from the attachment hole (or the
other, `edge`), at `side_z` above the floor (within the part's height), the tcp's x axis down; or with
the approach slanted down in the part's plane (`tilt_deg`; None: the steepest of SLANTS whose pads
still hold the edge), which brings the wrist nearer the part's centre of mass and shortens the lever
of its weight on the wrist (A4): the tcp then stays out of the edge as far as the palm's corner needs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MAX_TILT_DEG = 10.0  # a closing direction this close to horizontal counts as horizontal


@dataclass(frozen=True)
class Gripper:
    min_gap: float  # m between the pads, fingers closed
    max_gap: float  # m, fingers fully open
    margin: float = 0.004  # m the gap must exceed the part by on opening, and leave to squeeze on closing
    pad_half_height: float = 0.016  # m: the pads reach this far above and below the tcp
    tip_past_tcp: float = 0.015  # m: the finger tips beyond the tcp along the approach
    pad_depth: float = 0.02  # m: the tcp under the part's top face
    floor_clear: float = 0.002  # m: the finger tips above the floor
    min_contact: float = 0.005  # m of pad height on the part
    top_reach_z: float = 0.30  # m: the highest tcp the hand reaches pointing straight down
    side_z: float = 0.25  # m: the height of a level grasp on an upright edge
    palm_front: float = 0.031  # m: the palm's front face behind the tcp, along the approach (robot/youbot.py's palm)
    palm_half: float = 0.025  # m: the palm's half width across the approach (not along the closing)
    pad_half_width: float = 0.010  # m: the finger pads' half width across the approach
    palm_clear: float = 0.003  # m: the palm's corner outside a part's edge when the tcp goes in at a slant
    wrist_back: float = 0.205  # m: the wrist's pitch axis (A4) behind the tcp, along the approach
    side_wrist_z: float = 0.36  # m: the wrist's height at most at an edge grasp slanted down (room to lift)

    @staticmethod
    def youbot() -> "Gripper":
        from .robot import youbot

        return Gripper(youbot.FINGER_GAP0, youbot.FINGER_GAP0 + 2 * youbot.FINGER_TRAVEL, wrist_back=youbot.TCP_PAST_A4)


@dataclass(frozen=True)
class Grasp:
    """A grasp in the part frame: the tcp at `point`, the fingers closing along `closing`, the tcp's
    x axis along `x_axis`, the hand moving in along `approach` (straight down for a grasp from above,
    level for one on an upright edge); `width` is the distance between the two faces."""

    point: tuple[float, float, float]
    closing: tuple[float, float, float]
    x_axis: tuple[float, float, float]
    width: float
    approach: tuple[float, float, float]
    kind: str = "top"  # "top": from above; "side": onto an upright edge, level or slanted
    tilt_deg: float = 0.0  # "side": the approach's slant below the horizontal (negative: up)


@dataclass(frozen=True)
class NoGrasp:
    reason: str


def candidate_directions(part) -> list[np.ndarray]:
    """Unit closing directions in the part frame (one of each ± pair), from the part's shapes."""
    out: list[np.ndarray] = []

    def add(v):
        v = np.asarray(v, float)
        n = np.linalg.norm(v)
        if n < 1e-9:
            return
        v = v / n
        if not any(abs(float(v @ u)) > 0.9995 for u in out):
            out.append(v)

    for g in part.geoms:
        R = g.pose[:3, :3]
        if g.kind == "box":
            for k in range(3):
                add(R[:, k])
        elif g.kind == "cylinder":
            for a in np.radians(np.arange(0, 180, 15)):
                add(R @ [math.cos(a), math.sin(a), 0.0])
        else:
            v, f = np.asarray(g.vertices, float), np.asarray(g.faces, int)
            if len(f):
                n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
                area = np.linalg.norm(n, axis=1)
                for k in np.argsort(-area):
                    if area[k] > 1e-12:
                        add(R @ n[k])
    return out


def _hole_axis(hole) -> np.ndarray | None:
    return None if hole is None else np.asarray(hole.direction, float)


def choose(part, pose: np.ndarray, gripper: Gripper, hole=None, floor_z: float = 0.0,
           along_hole: float = 0.3, tilt_deg: float | None = 0.0, edge: int = 0) -> Grasp | NoGrasp:
    """The grasp for `part` lying at `pose` (4x4, world), or NoGrasp saying why there is none.
    `hole`: the part's attachment hole (its axis orients the grasp), or None. `tilt_deg`: for a grasp on an
    upright edge, the approach's slant below the horizontal in the part's plane (None: the steepest of
    SLANTS whose pads still hold the edge, which loads the wrist least); `edge`: which upright edge (0: the one
    farther from the attachment hole, 1: the other, for a second hand on a panel the first holds)."""
    R = np.asarray(pose, float)[:3, :3]
    up = R.T @ np.array([0.0, 0.0, 1.0])  # world up in the part frame
    pts = part.corners()
    height = pts @ up
    top, bottom = float(height.max()), float(height.min())
    z0 = float(pose[2, 3])  # the part frame's height in the world: world z = z0 + height
    lo_w, hi_w = gripper.min_gap + gripper.margin, gripper.max_gap - gripper.margin
    tilt = math.sin(math.radians(MAX_TILT_DEG))
    axis = _hole_axis(hole)
    fits, seen = [], []
    for d in candidate_directions(part):
        width = float(np.ptp(pts @ d))
        horizontal = abs(float(d @ up)) <= tilt
        seen.append((width, horizontal))
        if horizontal and lo_w <= width <= hi_w:
            along = 1.0 if axis is None else abs(float(d @ axis))
            fits.append((along > 0.1, width, tuple(d)))
    if not fits:
        return NoGrasp(_why_not(seen, lo_w, hi_w, gripper))
    fits.sort()
    width = fits[0][1]
    d = np.asarray(fits[0][2])
    d = d - (d @ up) * up  # its horizontal part (within MAX_TILT_DEG of it)
    d /= np.linalg.norm(d)
    # the tcp's x axis (top grasp): horizontal, across the closing direction; along the hole's axis when it can
    x = np.cross(up, d)
    x /= np.linalg.norm(x)
    if axis is not None:
        ax = axis - (axis @ up) * up
        if np.linalg.norm(ax) > 1e-6 and abs(float(ax @ x)) > 1e-6:
            x = -np.sign(float(ax @ x)) * x  # pointing back at the hole's end
    s = pts @ d
    across = (s.max() + s.min()) / 2
    t = pts @ x
    if z0 + top - gripper.pad_depth > gripper.top_reach_z:
        return _side(part, pts, up, d, x, across, t, top, bottom, z0, width, gripper, hole, tilt_deg, edge)
    # the point: middle of the face pair across, the hole (or the centre of mass) along, pads in height
    centre = np.asarray(part.center, float) if part.center is not None else pts.mean(axis=0)
    along = float(centre @ x)
    if axis is not None and abs(float(axis @ x)) > 0.9:
        hp = np.asarray(hole.position, float)
        length = float(np.max((pts - hp) @ -x))  # from the hole to the far end, along -x
        along = float(hp @ x) - along_hole * length
    along = float(np.clip(along, t.min() + 0.01, t.max() - 0.01)) if np.ptp(t) > 0.02 else float((t.max() + t.min()) / 2)
    lowest = (floor_z - z0) + gripper.tip_past_tcp + gripper.floor_clear
    h = max(top - gripper.pad_depth, (top + bottom) / 2, lowest)
    contact = min(top, h + gripper.pad_half_height) - max(bottom, h - gripper.pad_half_height)
    if contact < gripper.min_contact:
        return NoGrasp(f"it stands {(top - bottom) * 1000:.0f} mm high as it lies: with the finger tips clear of the "
                       f"floor the pads hold {max(contact, 0.0) * 1000:.0f} mm of it (need "
                       f"{gripper.min_contact * 1000:.0f} mm)")
    point = across * d + along * x + h * up  # (d, x, up) is an orthonormal frame
    return Grasp(tuple(float(v) for v in point), tuple(float(v) for v in d), tuple(float(v) for v in x), width,
                 tuple(float(v) for v in -up))


def _side(part, pts, up, d, x, across, t, top, bottom, z0, width, gripper, hole, tilt_deg=0.0, edge=0) -> Grasp:
    """A part too tall for the hand to come down on (a panel standing on an edge): the hand comes onto one
    of its upright edges in its plane, level or slanted `tilt_deg` down (negative: up), and closes across
    it `pad_depth` in from the edge face (less when slanted: the palm clears the edge); the end away from
    the attachment hole (`edge` 0; 1: the other), at `side_z` (within the part's height; slanted down, lower, the wrist no higher
    than `side_wrist_z`). Held by an edge, the part's weight acts on the wrist (A4, whose axis is then the
    part's normal) with the horizontal distance from A4 to its centre of mass: the half width in from the
    edge plus the wrist's `wrist_back` times the cosine of the slant (benchmarks/panels.py)."""
    ends = [(float(t.min()), 1.0), (float(t.max()), -1.0)]  # (the edge face, the approach's sign along x)
    if hole is not None:
        hx = float(np.asarray(hole.position, float) @ x)
        ends.sort(key=lambda e: -abs(e[0] - hx))  # the edge farther from the hole
    face, sign = ends[edge]
    if tilt_deg is None:  # the steepest slant down the pads still hold the edge at: the shortest lever on the wrist
        tilt_deg = next((t for t in SLANTS if _edge_depth(gripper, math.radians(t))[1] >= gripper.min_contact), 0)
    tl = math.radians(tilt_deg)
    approach = math.cos(tl) * sign * x - math.sin(tl) * up  # the hand moves along +approach onto the edge face
    depth, _ = _edge_depth(gripper, tl)
    along = face + sign * depth
    if tl < 0:  # slanted up: the wrist below the tcp
        z = gripper.side_z + gripper.wrist_back * math.sin(-tl)
    else:  # slanted down: the wrist above it, no higher than `side_wrist_z`
        z = min(gripper.side_z, gripper.side_wrist_z - gripper.wrist_back * math.sin(tl))
    h = float(np.clip(z - z0, bottom + 0.03, top - 0.03)) if top - bottom > 0.06 else (top + bottom) / 2
    point = across * d + along * x + h * up
    xa = -up - float(-up @ approach) * approach  # the tcp's x axis: across the approach, down along the edge
    xa /= np.linalg.norm(xa)
    return Grasp(tuple(float(v) for v in point), tuple(float(v) for v in d), tuple(float(v) for v in xa), width,
                 tuple(float(v) for v in approach), "side", float(tilt_deg))


SLANTS = (60, 45, 30, 15, 0)  # deg below the horizontal: the edge grasps tried, steepest first


def _edge_depth(gripper: Gripper, tilt: float) -> tuple[float, float]:
    """(how far in from an upright edge the tcp goes, how far the pads then reach in past the edge), m, for
    the approach slanted `tilt` rad from the horizontal in the part's plane: slanted, the palm's corner
    would reach in past the edge before the tcp does, so the tcp stays out until the palm clears it."""
    c, s = math.cos(tilt), abs(math.sin(tilt))
    depth = min(gripper.pad_depth, gripper.palm_front * c - gripper.palm_half * s - gripper.palm_clear)
    return depth, depth + gripper.tip_past_tcp * c + gripper.pad_half_width * s


def _why_not(seen, lo_w, hi_w, gripper) -> str:
    level = sorted(w for w, hz in seen if hz)
    flat = sorted(w for w, hz in seen if not hz and lo_w <= w <= hi_w)
    parts = []
    if level and level[0] > hi_w:
        parts.append(f"its narrowest horizontal side is {level[0] * 1000:.0f} mm across (the gripper opens "
                     f"{gripper.max_gap * 1000:.0f} mm)")
    elif level:
        small = [w for w in level if w < lo_w]
        parts.append(f"its horizontal sides are {small[-1] * 1000:.0f} mm across (the gripper closes to "
                     f"{gripper.min_gap * 1000:.0f} mm) or wider than the gripper opens ({gripper.max_gap * 1000:.0f} mm)"
                     if small else "no horizontal side fits the gripper")
    if flat:
        parts.append(f"the faces {flat[0] * 1000:.0f} mm apart that the fingers could span face up and down: one "
                     f"finger would have to pass under the part, through the floor")
    return "no pair of opposite faces fits the gripper as it lies: " + ("; ".join(parts) or "it has none")


def ring_fits(part, hole, radius: float, clearance: float = 0.002) -> tuple[bool, float]:
    """Whether a ring of `radius` goes over the part along its hole's axis: (fits, how far the part
    reaches from the axis, m)."""
    p, a = np.asarray(hole.position, float), np.asarray(hole.direction, float)
    v = part.corners() - p
    radial = v - np.outer(v @ a, a)
    reach = float(np.max(np.linalg.norm(radial, axis=1)))
    return reach <= radius - clearance, reach
