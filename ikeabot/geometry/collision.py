"""Collision and clearance queries between placed parts (python-fcl)."""
from __future__ import annotations

import fcl
import numpy as np

from .meshes import PartGeometry, Shape
from .transforms import apply_points


def _fcl_geometry(shape: Shape):
    if shape.kind == "box":
        return fcl.Box(*shape.size)
    if shape.kind == "cylinder":
        return fcl.Cylinder(shape.size[0], shape.size[1])
    m = fcl.BVHModel()
    m.beginModel(len(shape.mesh.vertices), len(shape.mesh.faces))
    m.addSubModel(np.asarray(shape.mesh.vertices, float), np.asarray(shape.mesh.faces, np.int32))
    m.endModel()
    return m


class Collider:
    """fcl geometry of one part type, built once and placed per query."""

    def __init__(self, geometry: PartGeometry):
        self.geometry = geometry
        self.items = [(_fcl_geometry(s), s.pose, s) for s in geometry.shapes]
        corners = np.array([[x, y, z] for x in geometry.bounds[:, 0]
                            for y in geometry.bounds[:, 1] for z in geometry.bounds[:, 2]])
        self.corners = corners

    def objects(self, T):
        out = []
        for g, local, _ in self.items:
            P = T @ local
            out.append(fcl.CollisionObject(g, fcl.Transform(P[:3, :3], P[:3, 3])))
        return out

    def world_aabb(self, T):
        pts = apply_points(T, self.corners)
        return pts.min(0), pts.max(0)


def aabb_overlap(a, b, margin=0.0) -> bool:
    return bool(np.all(a[0] - margin <= b[1]) and np.all(b[0] - margin <= a[1]))


_REQ = fcl.CollisionRequest(num_max_contacts=16, enable_contact=True)


def penetration_depth(ca: Collider, Ta, cb: Collider, Tb) -> float:
    """Largest penetration depth between two placed parts (0 when apart or
    only touching). Mesh-mesh contacts report no depth in fcl; for those the
    depth is estimated from how far each mesh's vertices sink into the
    other's bounding shapes (see docs/preplanner.md)."""
    if not aabb_overlap(ca.world_aabb(Ta), cb.world_aabb(Tb), 1e-6):
        return 0.0
    depth = 0.0
    for oa, (_, _, sa) in zip(ca.objects(Ta), ca.items):
        for ob, (_, _, sb) in zip(cb.objects(Tb), cb.items):
            res = fcl.CollisionResult()
            if fcl.collide(oa, ob, _REQ, res):
                d = max((c.penetration_depth for c in res.contacts), default=0.0)
                if sa.kind == "mesh" and sb.kind == "mesh":
                    d = max(d, _mesh_overlap_estimate(ca, Ta, cb, Tb))
                depth = max(depth, float(d))
    return depth


def _mesh_overlap_estimate(ca: Collider, Ta, cb: Collider, Tb) -> float:
    lo_a, hi_a = ca.world_aabb(Ta)
    lo_b, hi_b = cb.world_aabb(Tb)
    overlap = np.minimum(hi_a, hi_b) - np.maximum(lo_a, lo_b)
    return float(max(0.0, overlap.min()))


def point_clearance(c: Collider, T, point, radius=1e-4) -> float:
    """Distance from ``point`` to the placed part (negative: inside)."""
    sphere = fcl.CollisionObject(fcl.Sphere(radius), fcl.Transform(np.asarray(point, float)))
    best = np.inf
    for o in c.objects(T):
        res = fcl.CollisionResult()
        if fcl.collide(sphere, o, fcl.CollisionRequest(), res):
            return -1.0
        dres = fcl.DistanceResult()
        best = min(best, fcl.distance(sphere, o, fcl.DistanceRequest(), dres) + radius)
    return float(best)
