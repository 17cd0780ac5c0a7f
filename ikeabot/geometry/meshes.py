"""Part geometry: a rigid set of primitive or mesh shapes in the part frame.

Loaders turn a geometry source (mesh file through trimesh, OpenRAVE KinBody
XML, or a box primitive) into an immutable :class:`PartGeometry`.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh

from .transforms import axis_angle, make_pose

MESH_SUFFIXES = {".stl", ".obj", ".ply", ".glb", ".gltf", ".off"}


class GeometryError(Exception):
    """A geometry source could not be read; the message says why."""


@dataclass(frozen=True, eq=False)
class Shape:
    """One shape: ``kind`` is ``box`` (``size`` = full extents), ``cylinder``
    (``size`` = (radius, length), axis z) or ``mesh`` (``mesh``); ``pose`` is
    its 4x4 placement in the part frame."""
    kind: str
    size: tuple = ()
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))
    mesh: trimesh.Trimesh | None = None

    def to_trimesh(self) -> trimesh.Trimesh:
        if self.kind == "box":
            return trimesh.creation.box(extents=self.size, transform=self.pose)
        if self.kind == "cylinder":
            return trimesh.creation.cylinder(radius=self.size[0], height=self.size[1],
                                             sections=24, transform=self.pose)
        m = self.mesh.copy()
        m.apply_transform(self.pose)
        return m


@dataclass(frozen=True, eq=False)
class PartGeometry:
    shapes: tuple[Shape, ...]

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        meshes = [s.to_trimesh() for s in self.shapes]
        return trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]

    @cached_property
    def bounds(self) -> np.ndarray:
        return np.asarray(self.mesh.bounds, float)

    @cached_property
    def fingerprint(self) -> np.ndarray:
        """A few points that pin down the shape: convex hull vertices (at most
        64, farthest-point subsampled) - used to compare placements."""
        hull = self.mesh.convex_hull.vertices if len(self.mesh.vertices) >= 4 else self.mesh.vertices
        pts = np.asarray(hull, float)
        if len(pts) > 64:
            chosen = [0]
            d = np.linalg.norm(pts - pts[0], axis=1)
            for _ in range(63):
                i = int(np.argmax(d))
                chosen.append(i)
                d = np.minimum(d, np.linalg.norm(pts - pts[i], axis=1))
            pts = pts[sorted(chosen)]
        return pts

    @cached_property
    def size_scale(self) -> float:
        return float(np.linalg.norm(self.bounds[1] - self.bounds[0]))


def box_geometry(dims, origin_corner: bool = True) -> PartGeometry:
    """A box of full extents ``dims``; by default spanning [0, dims] (the
    coordinate convention of the paper's Listing 1)."""
    dims = tuple(float(x) for x in dims)
    center = np.array(dims) / 2 if origin_corner else np.zeros(3)
    return PartGeometry((Shape("box", dims, make_pose(t=center)),))


def load_mesh_file(path: Path, scale=None) -> PartGeometry:
    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # trimesh raises many kinds
        raise GeometryError(f"cannot read mesh: {exc}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise GeometryError("the file holds no triangles")
    if scale is not None:
        mesh.apply_scale(scale)
    return PartGeometry((Shape("mesh", (), np.eye(4), mesh),))


def _floats(text, n, what):
    try:
        vals = [float(x) for x in (text or "").split()]
    except ValueError:
        vals = []
    if len(vals) != n:
        raise GeometryError(f"<{what}> must hold {n} numbers, got {text!r}")
    return vals


def load_kinbody_xml(path: Path) -> PartGeometry:
    """OpenRAVE KinBody XML: every ``<Geom>`` of type box (``<extents>`` =
    half extents), cylinder (``<radius>``, ``<height>``, axis y as in
    OpenRAVE) or trimesh/sphere, with ``<translation>`` and
    ``<rotationaxis>`` (x y z degrees)."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise GeometryError(f"not well-formed XML: {exc}") from None
    shapes = []
    geoms = root.iter("Geom")
    for n, g in enumerate(geoms):
        kind = (g.get("type") or "").lower()
        T = np.eye(4)
        if g.find("translation") is not None:
            T[:3, 3] = _floats(g.find("translation").text, 3, "translation")
        if g.find("rotationaxis") is not None:
            ax = _floats(g.find("rotationaxis").text, 4, "rotationaxis")
            T[:3, :3] = axis_angle(ax[:3], np.radians(ax[3]))
        if kind == "box":
            ext = g.find("extents")
            if ext is None:
                raise GeometryError(f"Geom {n} (box) has no <extents>")
            half = _floats(ext.text, 3, "extents")
            shapes.append(Shape("box", tuple(2 * h for h in half), T))
        elif kind == "cylinder":
            r = _floats(getattr(g.find("radius"), "text", ""), 1, "radius")[0]
            h = _floats(getattr(g.find("height"), "text", ""), 1, "height")[0]
            # OpenRAVE cylinders run along their local y axis.
            shapes.append(Shape("cylinder", (r, h), T @ make_pose(axis_angle([1, 0, 0], np.pi / 2))))
        elif kind == "sphere":
            r = _floats(getattr(g.find("radius"), "text", ""), 1, "radius")[0]
            m = trimesh.creation.icosphere(subdivisions=2, radius=r)
            shapes.append(Shape("mesh", (), T, m))
        elif kind == "trimesh":
            data = g.find("data") if g.find("data") is not None else g.find("render")
            if data is None or not (data.text or "").strip():
                raise GeometryError(f"Geom {n} (trimesh) names no <data> file")
            parts = data.text.split()
            sub = load_mesh_file(path.parent / parts[0], float(parts[1]) if len(parts) > 1 else None)
            shapes.append(Shape("mesh", (), T, sub.shapes[0].mesh))
        else:
            raise GeometryError(f"Geom {n} has type {kind!r}; expected box, cylinder, sphere or trimesh")
    if not shapes:
        raise GeometryError("no <Geom> elements (expected <KinBody><Body><Geom type=\"box\">...)")
    return PartGeometry(tuple(shapes))


def load_geometry_file(path: Path) -> PartGeometry:
    if not path.is_file():
        raise GeometryError("file not found")
    suffix = path.suffix.lower()
    if suffix == ".xml":
        return load_kinbody_xml(path)
    if suffix in MESH_SUFFIXES:
        return load_mesh_file(path)
    raise GeometryError(f"unknown geometry format {suffix!r}; expected .xml (KinBody) or a mesh "
                        f"({', '.join(sorted(MESH_SUFFIXES))})")
