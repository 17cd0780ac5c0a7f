"""Relational inference (Section IV-B): propose and validate the transform
that mates a new part to a subassembly through a pair of holes.

1. join the hole pair: positions coincident, directions opposite (5 DOF);
2. resolve the rotation about the hole axis from every second hole pair
   that can line up (least error per distinct angle), from the holes'
   allowed ``angles``, or from a few discrete orientations;
3. ICP over the remaining holes (distance threshold);
4. validate: collision (small penetration -> penalty, large -> reject),
   holes left unusable because another part covers them, fastener counts.
"""
from __future__ import annotations

import numpy as np

from ..geometry.collision import Collider
from ..geometry.transforms import align_vectors, apply_points, make_pose, signed_angle, wrap_angle
from .score import ScoringParams
from .spec import Hole, Kit, PartType

DIAM_TOL = 1e-4


def compatible(a: Hole, b: Hole, fastener_diameters: dict) -> tuple[bool, str | None]:
    """Can holes ``a`` and ``b`` mate, and through which fastener?"""
    if a.kind is not None or b.kind is not None:
        if a.mates_with and b.kind not in a.mates_with:
            return False, None
        if b.mates_with and a.kind not in b.mates_with:
            return False, None
    if a.fastener and b.fastener:
        return (a.fastener == b.fastener), a.fastener
    if a.fastener or b.fastener:
        f = a.fastener or b.fastener
        other = b if a.fastener else a
        d = fastener_diameters.get(f)
        return (d is None or abs(d - other.diameter) <= DIAM_TOL), f
    if abs(a.diameter - b.diameter) > DIAM_TOL:
        return False, None
    for name, d in sorted(fastener_diameters.items()):
        if d is not None and abs(d - a.diameter) <= DIAM_TOL:
            return True, name
    return True, None


def join_transform(p, d, q, e) -> np.ndarray:
    """Pose of the moving part that puts its hole (q, e) on the fixed hole
    (p, d): positions coincident, inward directions opposite."""
    R = align_vectors(e, -np.asarray(d, float))
    return make_pose(R, np.asarray(p, float) - R @ np.asarray(q, float))


def second_pair_angles(p, d, Qw, Ew, P2, D2, pairs_ok, params: ScoringParams) -> list[float]:
    """Rotations about the axis (p, d) that line a moving hole (world Qw,
    Ew after the join) up with a fixed one (P2, D2), for every compatible
    pair whose distance from the axis and height along it agree; pairs on
    the axis use their directions instead. Clustered: one least-error angle
    per cluster."""
    d = np.asarray(d, float)
    tol = params.position_tolerance
    found = []
    for k, j in pairs_ok:
        q, pk = Qw[j] - p, P2[k] - p
        aq, ak = np.dot(q, d), np.dot(pk, d)
        if abs(aq - ak) > tol:
            continue
        rq, rk = q - aq * d, pk - ak * d
        nq, nk = np.linalg.norm(rq), np.linalg.norm(rk)
        if abs(nq - nk) > tol:
            continue
        if nq > tol and nk > tol:
            phi = signed_angle(rq, rk, d)
            err = abs(nq - nk) + abs(aq - ak)
        else:
            eq, ek = Ew[j] - np.dot(Ew[j], d) * d, -D2[k] + np.dot(D2[k], d) * d
            if np.linalg.norm(eq) < 0.1 or np.linalg.norm(ek) < 0.1:
                continue
            phi = signed_angle(eq, ek, d)
            err = 0.0
        found.append((wrap_angle(phi), err))
    found.sort()
    clusters: list[list[tuple[float, float]]] = []
    for phi, err in found:
        if clusters and abs(wrap_angle(phi - clusters[-1][-1][0])) < 1e-2:
            clusters[-1].append((phi, err))
        else:
            clusters.append([(phi, err)])
    if len(clusters) > 1 and abs(wrap_angle(clusters[0][0][0] - clusters[-1][-1][0])) < 1e-2:
        clusters[0].extend(clusters.pop())
    return [min(c, key=lambda x: x[1])[0] for c in clusters]


def angle_ok(xa, xb, axis, allowed, tol_rad) -> bool:
    theta = signed_angle(xa, xb, axis)
    return any(min(abs(wrap_angle(theta - a)), abs(wrap_angle(-theta - a))) <= tol_rad for a in allowed)


class PartModel:
    """Per part type: collider, hole arrays and placement fingerprint."""

    def __init__(self, part: PartType):
        self.part = part
        self.collider = Collider(part.geometry)
        self.Q = np.array([h.position for h in part.holes]).reshape(-1, 3)
        self.E = np.array([h.direction for h in part.holes]).reshape(-1, 3)
        self.X = np.array([h.x_axis if h.x_axis is not None else np.zeros(3) for h in part.holes]).reshape(-1, 3)
        pts = [part.geometry.fingerprint, self.Q, self.Q + 0.01 * self.E]
        self.points = np.concatenate(pts) if len(self.Q) else part.geometry.fingerprint
        self.thickness = float(np.min(part.geometry.bounds[1] - part.geometry.bounds[0]))

    def signature(self, T, quantum=0.003) -> bytes:
        pts = apply_points(T, self.points)
        q = np.round(pts / quantum + 0.1234).astype(np.int64)
        q = q[np.lexsort(q.T[::-1])]
        return self.part.name.encode() + q.tobytes()


class KitModel:
    def __init__(self, kit: Kit):
        self.kit = kit
        self.parts = {p.name: PartModel(p) for p in kit.parts}
        self.fastener_diameters = {n: d for n, (_, d) in kit.fasteners.items()}
        self.fastener_counts = {n: c for n, (c, _) in kit.fasteners.items()}
        self._compat = {}
        for a in kit.parts:
            for b in kit.parts:
                for ha in a.holes:
                    for hb in b.holes:
                        self._compat[(a.name, ha.index, b.name, hb.index)] = compatible(
                            ha, hb, self.fastener_diameters)

    def compat(self, ta, ia, tb, ib):
        return self._compat[(ta, ia, tb, ib)]

    def has_partner(self, ta, ia) -> bool:
        """Is there a hole on another part instance that could mate with it?"""
        return any(self._compat[(ta, ia, b.name, hb.index)][0]
                   for b in self.kit.parts if b.name != ta or b.count >= 2 for hb in b.holes)
