"""A part's own symmetries: the turns that leave its shape and its holes where they were.

A square Lack leg turned 90° about its long axis looks the same and mates the same (its one hole
is on that axis), so an angle error of 90° for it is no error. `symmetries(part)` lists the
rotations (about the part's centroid, among the 24 turns of the part frame's axes) that map every
shape point onto a shape point and every hole onto a hole with the same direction, within `tol`;
`angle_error_deg(R_target, R_now, syms)` is the least angle between the two orientations over them.
The identity is always among them, so a part without symmetry gets the plain angle.
"""
from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial import cKDTree


def axis_turns() -> list[np.ndarray]:
    """The 24 proper rotations that permute the coordinate axes (with signs)."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            R = np.zeros((3, 3))
            for row, (col, s) in enumerate(zip(perm, signs)):
                R[row, col] = s
            if np.linalg.det(R) > 0:
                out.append(R)
    return out


def symmetries(part, tol: float = 1e-3) -> tuple[np.ndarray, ...]:
    """The part's symmetry turns (3x3, part frame, about its centroid); the identity first."""
    pts = np.asarray(part.corners(), float)
    c = pts.mean(axis=0)
    rel = pts - c
    tree = cKDTree(rel)
    holes = [(np.asarray(h.position, float) - c, np.asarray(h.direction, float)) for h in part.holes]
    out = []
    for R in axis_turns():
        d, _ = tree.query(rel @ R.T)
        if float(np.max(d)) > tol:
            continue
        if all(any(np.linalg.norm(R @ p - q) <= tol and float((R @ a) @ b) > 1.0 - 1e-6 for q, b in holes)
               for p, a in holes):
            out.append(R)
    out.sort(key=lambda R: -float(np.trace(R)))  # the identity (trace 3) first
    return tuple(out)


def angle_deg(R: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))))


def angle_error_deg(R_target: np.ndarray, R_now: np.ndarray, syms=(np.eye(3),)) -> float:
    """The least angle between R_now and R_target·S over the part's symmetry turns S."""
    return min(angle_deg((R_target @ S).T @ R_now) for S in syms)
