"""Resting poses: how the finished assembly stands (trimesh
``compute_stable_poses`` with the parts' centres of mass) versus how the base
part lies at the start (as in its own frame, z up)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from ..geometry.transforms import apply_points


@dataclass(frozen=True, eq=False)
class Rest:
    transform: np.ndarray     # assembly frame -> resting world frame (z up, on z = 0)
    up: np.ndarray            # world up expressed in the assembly frame
    tilt_deg: float           # angle between that up and the base part's start up (+z)
    center_of_mass: np.ndarray
    probability: float

    @property
    def reorientation(self) -> str | None:
        """``flip`` (upside down), ``tip`` (on its side) or None."""
        if self.tilt_deg > 135:
            return "flip"
        if self.tilt_deg > 45:
            return "tip"
        return None


def part_mass(geometry) -> float:
    m = geometry.mesh
    vol = abs(m.volume) if m.is_volume else float(np.prod(geometry.bounds[1] - geometry.bounds[0]))
    return max(vol, 1e-12)


def assembly_mesh_and_com(kit, asm):
    meshes, masses, coms = [], [], []
    for p in asm.placed:
        part = kit.part(p.type)
        m = part.geometry.mesh.copy()
        m.apply_transform(p.pose)
        meshes.append(m)
        masses.append(part_mass(part.geometry))
        coms.append(apply_points(p.pose, part.center[None])[0])
    masses = np.array(masses)
    com = (np.array(coms) * masses[:, None]).sum(0) / masses.sum()
    return trimesh.util.concatenate(meshes), com


MIN_PROBABILITY = 0.02
"""Stable poses less likely than this (a box balanced on an edge) are ignored."""
CONTACT_TOL = 1e-3
HEIGHT_RESOLUTION = 0.01
"""Centre-of-mass heights closer than this (m) count as equal."""


def strictly_inside(hull, point):
    """`point`, or a point a hair's breadth from it towards the hull's centroid, strictly inside
    the convex hull (trimesh's stable poses sample the centre of mass until one falls strictly
    inside, and would never return for one outside or on the surface); None if there is none
    (a degenerate hull)."""
    normals, centers = np.asarray(hull.face_normals), np.asarray(hull.triangles_center)
    if len(normals) < 4:
        return None
    centroid = np.asarray(hull.vertices, float).mean(axis=0)
    point = np.asarray(point, float)
    for t in (0.0, 1e-9, 1e-6, 1e-3, 1e-1, 0.5, 1.0):
        q = point + t * (centroid - point)
        if np.all(np.einsum("ij,ij->i", q - centers, normals) < 0):
            return q
    return None


def resting_pose(kit, asm) -> Rest:
    """The pose the furniture is used in. Of the stable poses of its convex
    hull (trimesh, with the parts' centres of mass), prefer the one standing
    on the most "feet" - parts touching the floor whose longest dimension is
    upright (legs, trestles, a bookshelf's sides); then the highest centre
    of mass (a table on its legs rather than on its top); then the one
    closest to the base part's start orientation; then the most probable."""
    mesh, com = assembly_mesh_and_com(kit, asm)
    hull = mesh.convex_hull
    com_inside = strictly_inside(hull, com)
    if com_inside is None:
        transforms, probs = [], []
    else:
        transforms, probs = trimesh.poses.compute_stable_poses(hull, center_mass=com_inside, sigma=0.0, n_samples=1)
    parts = []
    for p in asm.placed:
        g = kit.part(p.type).geometry
        ext = g.bounds[1] - g.bounds[0]
        axis = p.pose[:3, :3][:, int(np.argmax(ext))]
        parts.append((apply_points(p.pose, g.mesh.vertices), axis))
    ranked = []
    for i, (T, pr) in enumerate(zip(transforms, probs)):
        if pr < MIN_PROBABILITY and len(ranked) > 0:
            continue
        lows = [float((v @ T[2, :3]).min()) for v, _ in parts]
        z0 = min(lows)
        feet = sum(1 for (v, axis), lo in zip(parts, lows)
                   if lo - z0 < CONTACT_TOL and abs(float(T[2, :3] @ axis)) > 0.9)
        height = float(T[2, :3] @ com + T[2, 3])
        up_z = float(np.clip(T[2, 2], -1, 1))   # start up (+z of the base) in the resting frame
        ranked.append((-feet, -round(height / HEIGHT_RESOLUTION), -round(up_z, 6), -round(float(pr), 6), i))
    if not ranked:
        T, p = np.eye(4), 1.0
    else:
        i = sorted(ranked)[0][-1]
        T, p = np.asarray(transforms[i]), float(probs[i])
    up = T[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    tilt = float(np.degrees(np.arccos(np.clip(up[2], -1, 1))))
    return Rest(T, up, tilt, com, p)
