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


TEXT_MESH_SUFFIXES = {".obj", ".off", ".gltf"}
"""Mesh formats that are text throughout (ASCII STL and PLY are checked by their header)."""
MAX_MESH_BYTES = 512 * 1024 * 1024


def load_mesh_file(path: Path, scale=None) -> PartGeometry:
    """A mesh file (trimesh) as one mesh shape; GeometryError saying what is wrong with the
    file (missing, a directory, unreadable, corrupt or truncated, no triangles, degenerate)."""
    path = Path(path)
    data = _read_file(path)
    _check_mesh_bytes(path, data)
    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # trimesh raises many kinds, some unrelated to the file (a missing codec)
        detail = str(exc) if not isinstance(exc, ImportError) else "it could not be decoded"
        raise GeometryError(f"cannot read the mesh: the file is corrupt or truncated ({detail})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise GeometryError("the file holds no triangles (empty, corrupt or truncated)")
    if not np.all(np.isfinite(mesh.vertices)):
        raise GeometryError("the mesh has vertices that are not finite numbers (corrupt file)")
    if scale is not None:
        mesh.apply_scale(scale)
    check_solid(mesh.bounds)
    return PartGeometry((Shape("mesh", (), np.eye(4), mesh),))


def check_solid(bounds) -> None:
    """GeometryError unless the geometry spans a volume (every extent > 0)."""
    ext = np.asarray(bounds[1], float) - np.asarray(bounds[0], float)
    if not np.all(np.isfinite(ext)) or np.any(ext <= 1e-9):
        raise GeometryError(f"the geometry is flat or degenerate (extents {np.round(ext, 6).tolist()} m); "
                            "expected a solid")


def _check_regular_file(path: Path) -> None:
    if path.is_dir():
        raise GeometryError("it is a directory, not a file")
    if not path.exists():
        raise GeometryError("file not found")
    if not path.is_file():
        raise GeometryError("not a regular file (a device or a pipe)")


def _read_file(path: Path) -> bytes:
    _check_regular_file(path)
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_MESH_BYTES + 1)
    except OSError as exc:
        raise GeometryError(f"cannot read the file: {exc.strerror or exc}") from None
    if len(data) > MAX_MESH_BYTES:
        raise GeometryError(f"the file is larger than {MAX_MESH_BYTES // (1024 * 1024)} MiB")
    return data


def _check_mesh_bytes(path: Path, data: bytes) -> None:
    """What can be told from the bytes alone: a binary STL's length against its triangle
    count, text formats that are not text."""
    suffix = path.suffix.lower()
    if not data:
        raise GeometryError("the file is empty")
    if suffix == ".stl":
        if len(data) >= 84 and not (data[:5].lower() == b"solid" and _is_text(data)):
            count = int.from_bytes(data[80:84], "little")
            expected = 84 + 50 * count
            if len(data) != expected:
                raise GeometryError(f"corrupt or truncated binary STL: its header announces {count} triangles "
                                    f"({expected} bytes), the file has {len(data)} bytes")
        elif not _is_text(data):
            raise GeometryError("corrupt or truncated STL: neither ASCII text nor a complete binary STL")
    elif suffix in TEXT_MESH_SUFFIXES and not _is_text(data):
        raise GeometryError(f"corrupt {suffix[1:].upper()} file: expected text, found binary data")
    elif suffix == ".ply":
        end = data.find(b"end_header")
        if not data.startswith(b"ply") or end == -1:
            raise GeometryError("corrupt or truncated PLY: no 'ply' ... 'end_header' header")
        if b"ascii" in data[:end] and not _is_text(data):
            raise GeometryError("corrupt ASCII PLY: expected text, found binary data")


def _is_text(data: bytes) -> bool:
    if b"\0" in data:
        return False
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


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
    data = _read_file(path)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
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
    _check_regular_file(path)
    suffix = path.suffix.lower()
    if suffix == ".xml":
        return load_kinbody_xml(path)
    if suffix in MESH_SUFFIXES:
        return load_mesh_file(path)
    raise GeometryError(f"unknown geometry format {suffix!r}; expected .xml (KinBody) or a mesh "
                        f"({', '.join(sorted(MESH_SUFFIXES))})")
