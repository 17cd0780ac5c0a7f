"""Rigid-transform maths: 4x4 homogeneous poses, axis rotations, Kabsch.

Everything here is a pure function of numpy arrays; poses are 4x4 float
arrays (row-major, acting on column vectors: ``p_world = T @ [p, 1]``).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

EPS = 1e-9


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    n = np.linalg.norm(v)
    if n < EPS:
        raise ValueError("zero-length vector")
    return v / n


def make_pose(R=None, t=None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def inverse(T) -> np.ndarray:
    R = T[:3, :3]
    Ti = np.eye(4)
    Ti[:3, :3] = R.T
    Ti[:3, 3] = -R.T @ T[:3, 3]
    return Ti


def apply_points(T, pts) -> np.ndarray:
    pts = np.asarray(pts, dtype=float)
    return pts @ T[:3, :3].T + T[:3, 3]


def apply_dirs(T, dirs) -> np.ndarray:
    return np.asarray(dirs, dtype=float) @ T[:3, :3].T


def axis_angle(axis, angle: float) -> np.ndarray:
    """3x3 rotation of ``angle`` radians about unit ``axis`` (right-handed)."""
    return Rotation.from_rotvec(unit(axis) * angle).as_matrix()


def rotation_about_line(point, axis, angle: float) -> np.ndarray:
    """4x4 rotation of ``angle`` about the line through ``point`` along ``axis``."""
    R = axis_angle(axis, angle)
    p = np.asarray(point, dtype=float)
    return make_pose(R, p - R @ p)


def any_perpendicular(v) -> np.ndarray:
    v = unit(v)
    helper = np.array([1.0, 0.0, 0.0]) if abs(v[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    return unit(np.cross(v, helper))


def align_vectors(u, v) -> np.ndarray:
    """Minimal 3x3 rotation taking unit vector ``u`` onto unit vector ``v``."""
    u, v = unit(u), unit(v)
    c = float(np.dot(u, v))
    axis = np.cross(u, v)
    s = np.linalg.norm(axis)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        return axis_angle(any_perpendicular(u), np.pi)
    return axis_angle(axis / s, float(np.arctan2(s, c)))


def signed_angle(u, v, axis) -> float:
    """Angle (radians, in (-pi, pi]) rotating u onto v about ``axis``, after
    projecting both onto the plane perpendicular to ``axis``."""
    a = unit(axis)
    u = np.asarray(u, float) - np.dot(u, a) * a
    v = np.asarray(v, float) - np.dot(v, a) * a
    return float(np.arctan2(np.dot(np.cross(u, v), a), np.dot(u, v)))


def kabsch(src, dst, weights=None) -> np.ndarray:
    """Least-squares rigid 4x4 transform T with T(src) ~= dst (Kabsch/Umeyama,
    no scale). Needs at least three non-collinear points to be unique."""
    src = np.asarray(src, float)
    dst = np.asarray(dst, float)
    w = np.ones(len(src)) if weights is None else np.asarray(weights, float)
    w = w / w.sum()
    cs = (w[:, None] * src).sum(0)
    cd = (w[:, None] * dst).sum(0)
    H = ((src - cs) * w[:, None]).T @ (dst - cd)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
    D = np.diag([1.0, 1.0, d])
    R = Vt.T @ D @ U.T
    return make_pose(R, cd - R @ cs)


def quat_wxyz_to_matrix(q) -> np.ndarray:
    q = np.asarray(q, float)
    if np.linalg.norm(q) < EPS:
        return np.eye(3)
    return Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()


def wrap_angle(a: float) -> float:
    return float((a + np.pi) % (2 * np.pi) - np.pi)
