"""Iterated closest point over holes: correspondences between the free holes
of two subassemblies under a proposed transform, then rigid refinement.

Holes are points with an inward axis; a correspondence needs the positions
within ``position_tolerance`` and the axes opposite within
``direction_tolerance_deg``. Pairs beyond the threshold stay unmatched (free
for later use), as in Section IV-B.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..geometry.transforms import align_vectors, apply_dirs, apply_points, kabsch, make_pose
from .score import ScoringParams

BIG = 1e9


@dataclass(frozen=True, eq=False)
class HoleMatch:
    transform: np.ndarray            # refined pose of the moving holes
    pairs: tuple[tuple[int, int], ...]   # (fixed index, moving index)
    position_errors: np.ndarray
    direction_errors: np.ndarray     # radians


def correspond(P, D, Q, E, allowed, params: ScoringParams, forced=()):
    """Optimal one-to-one correspondence (fixed P/D, moving Q/E in the same
    frame) under the thresholds; ``allowed[k, j]`` masks compatible pairs;
    ``forced`` pairs are kept whatever their distance."""
    P, D, Q, E = map(np.asarray, (P, D, Q, E))
    if len(P) == 0 or len(Q) == 0:
        return list(forced)
    dist = np.linalg.norm(P[:, None, :] - Q[None, :, :], axis=2)
    cosang = -np.einsum("kd,jd->kj", D, E)
    ok = allowed & (dist <= params.position_tolerance) & (
        cosang >= np.cos(np.radians(params.direction_tolerance_deg)))
    fk = {k for k, _ in forced}
    fj = {j for _, j in forced}
    for k in fk:
        ok[k, :] = False
    for j in fj:
        ok[:, j] = False
    if not ok.any():
        return list(forced)
    cost = np.where(ok, dist / params.position_tolerance + (1 - cosang), BIG)
    rows, cols = linear_sum_assignment(cost)
    pairs = [(int(k), int(j)) for k, j in zip(rows, cols) if ok[k, j]]
    return sorted(list(forced) + pairs)


COLLINEAR = 0.05
"""Matched points spread across their line by less than this fraction of
their length leave the rotation about that line undetermined."""


def refine_pose(T, src, dst) -> np.ndarray:
    """Rigid refinement of ``T`` moving ``src`` (own frame) onto ``dst``
    (Kabsch). When the points are collinear (two holes whose axes lie on
    the line joining them: a rail between two legs) Kabsch cannot see the
    rotation about that line and returns an arbitrary one; then only the
    line is aligned and the rotation about it is kept from ``T``."""
    S = apply_points(T, src)
    cs, cd = S.mean(0), dst.mean(0)
    _, sv, vt = np.linalg.svd(S - cs)
    if len(sv) >= 2 and sv[1] > COLLINEAR * sv[0]:
        return kabsch(src, dst)
    us = vt[0]
    ud = np.linalg.svd(dst - cd)[2][0]
    if np.dot(np.dot(S - cs, us), np.dot(dst - cd, ud)) < 0:
        ud = -ud
    R = align_vectors(us, ud)
    return make_pose(R, cd - R @ cs) @ T


def icp(P, D, Q, E, allowed, T0, params: ScoringParams, forced=(), refine=True) -> HoleMatch:
    """Alternate correspondence and Kabsch refinement of the transform of
    the moving holes (Q, E given in their own frame) from ``T0``."""
    T = np.array(T0, float)
    pairs = list(forced)
    for _ in range(max(1, params.icp_iterations)):
        Qw, Ew = apply_points(T, Q), apply_dirs(T, E)
        new_pairs = correspond(P, D, Qw, Ew, allowed, params, forced)
        T_new = T
        if refine and len(new_pairs) >= 2:   # one pair leaves the axis rotation free
            lever = params.icp_lever
            src = np.concatenate([[Q[j], Q[j] + lever * E[j]] for _, j in new_pairs])
            dst = np.concatenate([[P[k], P[k] - lever * D[k]] for k, _ in new_pairs])
            T_new = refine_pose(T, src, dst)
        converged = new_pairs == pairs and np.allclose(T_new, T, atol=1e-9)
        pairs, T = new_pairs, T_new
        if converged:
            break
    Qw, Ew = apply_points(T, Q), apply_dirs(T, E)
    pe = np.array([np.linalg.norm(P[k] - Qw[j]) for k, j in pairs])
    de = np.array([np.arccos(np.clip(-np.dot(D[k], Ew[j]), -1, 1)) for k, j in pairs])
    return HoleMatch(T, tuple(pairs), pe, de)
