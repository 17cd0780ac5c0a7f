"""Part specifications: the paper's Listing 1 YAML format (plus documented
extensions), parsed and validated into immutable values.

Every problem found is reported, one line each, naming file, part, hole and
field and saying what was expected (:class:`SpecError`).
"""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ..geometry.meshes import (GeometryError, PartGeometry, Shape, box_geometry, check_solid,
                               load_geometry_file, load_mesh_file)
from ..geometry.transforms import make_pose, quat_wxyz_to_matrix
from .errors import SpecError

TOP_KEYS = {"parts", "attach_parts", "hole_diameters", "attach_diameters", "base_part", "scoring",
            "layout"}  # layout: read by ikeabot.sim.kit
PART_KEYS = {"file", "box", "shapes", "center", "holes", "scale", "collides", "mass", "density"}  # mass/density: read by ikeabot.sim.kit
HOLE_KEYS = {"diameter", "position", "direction", "pass_through", "name", "kind",
             "mates_with", "angles", "x_axis", "optional", "tag"}
DIAMETER_TOL = 1e-6
HOLE_MARGIN = 0.01
HOLE_MARGIN_FRACTION = 0.1
"""A hole farther than HOLE_MARGIN (m) or HOLE_MARGIN_FRACTION of the
part's size (its bounding-box diagonal), whichever is more, outside the
part's bounding box is reported as a mistake."""


@dataclass(frozen=True, eq=False)
class Hole:
    """One hole end in part coordinates. ``direction`` is the unit inward
    axis. ``through`` is the index of the other end of a pass-through hole."""
    index: int
    label: str
    diameter: float
    fastener: str | None
    position: np.ndarray
    direction: np.ndarray
    through: int | None = None
    kind: str | None = None
    mates_with: tuple[str, ...] = ()
    angles: tuple[float, ...] | None = None   # radians, allowed rotations about the axis
    x_axis: np.ndarray | None = None          # reference for ``angles``
    optional: bool = False                    # may stay unfilled (an alternative site)
    tag: str | None = None                    # preferred partner: a hole with the same tag


@dataclass(frozen=True, eq=False)
class PartType:
    name: str
    count: int
    geometry: PartGeometry
    center: np.ndarray
    holes: tuple[Hole, ...]
    source: str
    collides: bool = True      # False: sits inside drilled holes (dowels), not collision-checked

    @property
    def volume(self) -> float:
        ext = self.geometry.bounds[1] - self.geometry.bounds[0]
        return float(np.prod(ext))


@dataclass(frozen=True, eq=False)
class Kit:
    path: str
    parts: tuple[PartType, ...]
    fasteners: dict = field(default_factory=dict)      # name -> (count, diameter | None)
    hole_diameters: tuple[float, ...] = ()
    base: str | None = None
    scoring: dict = field(default_factory=dict)   # ScoringParams overrides from the spec

    def part(self, name: str) -> PartType:
        return next(p for p in self.parts if p.name == name)

    @property
    def instances(self) -> list[tuple[str, str]]:
        """(instance name, part type name), e.g. ('leg_2', 'leg'); a part with
        count 1 has an instance named like the part."""
        out = []
        for p in self.parts:
            if p.count == 1:
                out.append((p.name, p.name))
            else:
                out.extend((f"{p.name}_{i}", p.name) for i in range(p.count))
        return out


class _Collector:
    def __init__(self, path: str):
        self.path = path
        self.problems: list[str] = []

    def add(self, where: str, msg: str):
        self.problems.append(f"{self.path}: {where}: {msg}")


def _suggest(word, options):
    close = difflib.get_close_matches(str(word), sorted({str(o) for o in options}), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


MAX_COORDINATE = 1e6
"""Largest magnitude (m) of any coordinate or vector component: beyond it a value is
a mistake (and squaring it would overflow)."""


def _vec(value, n=3):
    if not isinstance(value, (list, tuple)) or len(value) != n:
        return None
    if any(isinstance(v, bool) for v in value):
        return None
    try:
        out = np.array([float(v) for v in value], float)
    except (TypeError, ValueError, OverflowError):
        return None
    if not np.all(np.isfinite(out)) or np.any(np.abs(out) > MAX_COORDINATE):
        return None
    return out


def _number(value):
    if isinstance(value, bool):
        return None
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        return None
    return x if np.isfinite(x) and abs(x) <= MAX_COORDINATE else None


MAX_SPEC_BYTES = 16 * 1024 * 1024
"""The largest part specification read (16 MiB; a spec is a few KB of YAML)."""


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml.SafeLoader that rejects a key given twice in one mapping (YAML says keys are
    unique; PyYAML would silently keep the last)."""


def _construct_unique_mapping(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            first = seen.get(key)
        except TypeError:  # an unhashable key: PyYAML reports it below
            continue
        if first is not None:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (first given on line {first.line + 1})", key_node.start_mark)
        seen[key] = key_node.start_mark
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping)


def read_spec_text(path: Path) -> str:
    """The text of a specification: UTF-8 (a byte-order mark is accepted), not binary,
    at most MAX_SPEC_BYTES; SpecError naming the file, and the line and column of a bad byte."""
    if path.is_dir():
        raise SpecError([f"{path}: cannot read the specification: it is a directory, not a YAML file"])
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_SPEC_BYTES + 1)
    except OSError as exc:
        raise SpecError([f"{path}: cannot read the specification: {exc.strerror or exc}"]) from None
    if len(data) > MAX_SPEC_BYTES:
        raise SpecError([f"{path}: the specification is larger than {MAX_SPEC_BYTES // (1024 * 1024)} MiB; "
                         "expected a YAML part specification"])
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line, col = _line_col(data, exc.start)
        raise SpecError([f"{path}: line {line}, column {col}: not UTF-8 text (byte 0x{data[exc.start]:02x}); "
                         "expected a YAML part specification saved as UTF-8"]) from None
    nul = text.find("\0")
    if nul != -1:
        line, col = _line_col(text.encode("utf-8"), len(text[:nul].encode("utf-8")))
        raise SpecError([f"{path}: line {line}, column {col}: binary data (a NUL byte); "
                         "expected a YAML part specification"])
    return text


def _line_col(data: bytes, offset: int) -> tuple[int, int]:
    line_start = data.rfind(b"\n", 0, offset) + 1
    return data.count(b"\n", 0, offset) + 1, len(data[line_start:offset].decode("utf-8", "replace")) + 1


def load_kit(path) -> Kit:
    path = Path(path)
    text = read_spec_text(path)
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 — a SafeLoader
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "YAML"
        raise SpecError([f"{path}: {where}: not valid YAML: {getattr(exc, 'problem', exc)}"]) from None
    return parse_kit(data, path.parent, str(path))


def parse_kit(data, base_dir: Path, path_name: str = "<spec>") -> Kit:
    c = _Collector(path_name)
    if not isinstance(data, dict):
        raise SpecError([f"{path_name}: expected a YAML mapping with 'parts' and one section per part"])
    parts = data.get("parts")
    if not isinstance(parts, dict) or not parts:
        c.add("field 'parts'", "expected a mapping from part name to count, e.g. {table_top: 1, leg: 4}")
        parts = {}
    counts = {}
    for name, n in parts.items():
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", str(name)):
            c.add(f"parts.{name}", "a part name must be an identifier (letters, digits, _; not starting "
                  "with a digit): it names the part in the blueprint")
        elif isinstance(n, bool) or not isinstance(n, int) or n < 1:
            c.add(f"parts.{name}", f"expected a positive whole count, got {n!r}")
        else:
            counts[str(name)] = n
    for key in data:
        if key not in counts and key not in TOP_KEYS:
            c.add(f"field {key!r}", "unknown top-level field; expected one of "
                  f"{', '.join(sorted(TOP_KEYS))} or a part named in 'parts'" + _suggest(key, TOP_KEYS | set(counts)))

    attach_parts = data.get("attach_parts") or {}
    attach_diam = data.get("attach_diameters") or {}
    fasteners = {}
    if not isinstance(attach_parts, dict):
        c.add("field 'attach_parts'", "expected a mapping from fastener name to count")
        attach_parts = {}
    if not isinstance(attach_diam, dict):
        c.add("field 'attach_diameters'", "expected a mapping from fastener name to diameter (m)")
        attach_diam = {}
    for name, n in attach_parts.items():
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            c.add(f"attach_parts.{name}", f"expected a whole count, got {n!r}")
            continue
        d = attach_diam.get(name)
        if d is not None and (_number(d) is None or _number(d) <= 0):
            c.add(f"attach_diameters.{name}", f"expected a positive diameter in metres, got {d!r}")
            d = None
        fasteners[str(name)] = (n, _number(d) if d is not None else None)
    for name in attach_diam:
        if name not in attach_parts:
            c.add(f"attach_diameters.{name}", "fastener not listed in 'attach_parts'" + _suggest(name, attach_parts))
    hole_diameters = data.get("hole_diameters") or []
    if not isinstance(hole_diameters, list) or any(_number(x) is None for x in hole_diameters):
        c.add("field 'hole_diameters'", "expected a list of diameters in metres, e.g. [0.006]")
        hole_diameters = []
    hole_diameters = tuple(float(x) for x in hole_diameters)

    base = data.get("base_part")
    if base is not None and str(base) not in counts:
        c.add("field 'base_part'", f"expected the name of a part, got {base!r}" + _suggest(base, counts))
        base = None

    scoring = _parse_scoring(c, data.get("scoring"))
    part_types = []
    for name, n in counts.items():
        sec = data.get(name)
        if not isinstance(sec, dict):
            c.add(f"part {name!r}", "no section for this part; expected "
                  f"'{name}: {{file: ..., center: [x, y, z], holes: [...]}}'")
            continue
        pt = _parse_part(c, name, n, sec, base_dir, fasteners, hole_diameters)
        if pt is not None:
            part_types.append(pt)
    names = {}
    for p in part_types:
        for inst in ([p.name] if p.count == 1 else [f"{p.name}_{i}" for i in range(p.count)]):
            if inst in names:
                c.add(f"part {p.name!r}", f"its instance name {inst!r} clashes with part {names[inst]!r}; "
                      "rename one of the parts")
            names[inst] = p.name
    if c.problems:
        raise SpecError(c.problems)
    return Kit(path_name, tuple(part_types), fasteners, hole_diameters, base, scoring)


def _parse_scoring(c, value) -> dict:
    """``scoring: {name: value}`` overrides of :class:`ScoringParams`."""
    from dataclasses import fields
    from .score import ScoringParams
    if value is None:
        return {}
    if not isinstance(value, dict):
        c.add("field 'scoring'", "expected a mapping from scoring parameter to value")
        return {}
    known = {f.name: type(getattr(ScoringParams(), f.name)) for f in fields(ScoringParams)}
    out = {}
    for k, v in value.items():
        if k not in known:
            c.add(f"scoring.{k}", "unknown scoring parameter" + _suggest(k, known))
        elif known[k] is bool:
            if not isinstance(v, bool):
                c.add(f"scoring.{k}", f"expected true or false, got {v!r}")
            else:
                out[k] = v
        elif _number(v) is None or _number(v) < 0:
            c.add(f"scoring.{k}", f"expected a non-negative number, got {v!r}")
        else:
            out[k] = known[k](v)
    return out


def _parse_shapes(c, name, value, base_dir):
    shapes = []
    if not isinstance(value, list) or not value:
        c.add(f"part {name!r}, field 'shapes'", "expected a non-empty list of shapes")
        return None
    for i, s in enumerate(value):
        where = f"part {name!r}, shape {i}"
        if not isinstance(s, dict):
            c.add(where, "expected a mapping with 'type'")
            continue
        pos = _vec(s.get("pos", [0, 0, 0]))
        quat = _vec(s.get("quat", [1, 0, 0, 0]), 4)
        if pos is None or quat is None:
            c.add(where, "expected 'pos' [x, y, z] and 'quat' [w, x, y, z]")
            continue
        if np.linalg.norm(quat) < 1e-9:
            c.add(where + ", field 'quat'", f"expected a non-zero quaternion [w, x, y, z], got {s.get('quat')!r}")
            continue
        quat = quat / np.linalg.norm(quat)
        T = make_pose(quat_wxyz_to_matrix(quat), pos)
        kind = s.get("type")
        if kind == "box":
            size = _vec(s.get("size"))
            if size is None or np.any(size <= 0):
                c.add(where + ", field 'size'", "expected full extents [x, y, z] > 0")
                continue
            shapes.append(Shape("box", tuple(size), T))
        elif kind == "cylinder":
            r, length = _number(s.get("radius")), _number(s.get("length"))
            if not r or not length or r <= 0 or length <= 0:
                c.add(where, "expected 'radius' and 'length' > 0")
                continue
            shapes.append(Shape("cylinder", (r, length), T))
        elif kind == "mesh":
            scale = s.get("scale")
            if scale is not None and (_number(scale) is None or _number(scale) <= 0):
                c.add(where + ", field 'scale'", f"expected a positive number, got {scale!r}")
                continue
            if not isinstance(s.get("file"), str) or not s.get("file"):
                c.add(where + ", field 'file'", f"expected the name of a mesh file, got {s.get('file')!r}")
                continue
            try:
                g = load_mesh_file(base_dir / str(s.get("file")), _number(scale) if scale is not None else None)
            except GeometryError as exc:
                c.add(where + f", file {s.get('file')!r}", str(exc))
                continue
            shapes.append(Shape("mesh", (), T, g.shapes[0].mesh))
        else:
            c.add(where + ", field 'type'", f"expected box, cylinder or mesh, got {kind!r}")
    return PartGeometry(tuple(shapes)) if shapes else None


def _parse_part(c, name, count, sec, base_dir, fasteners, hole_diameters):
    for key in sec:
        if key not in PART_KEYS:
            c.add(f"part {name!r}, field {key!r}", "unknown field; expected file, box, shapes, center, holes"
                  + _suggest(key, PART_KEYS))
    sources = [k for k in ("file", "box", "shapes") if k in sec]
    geometry = None
    source = ""
    if len(sources) != 1:
        c.add(f"part {name!r}", "expected exactly one of 'file' (a CAD file), 'box' [x, y, z] or 'shapes'"
              + (f", got {', '.join(sources)}" if sources else ""))
    elif sources[0] == "file":
        source = str(sec["file"])
        scale = sec.get("scale")
        if not isinstance(sec["file"], str) or not source:
            c.add(f"part {name!r}, field 'file'", f"expected the name of a geometry file, got {sec['file']!r}")
        elif scale is not None and (_number(scale) is None or _number(scale) <= 0):
            c.add(f"part {name!r}, field 'scale'", f"expected a positive number, got {scale!r}")
        else:
            try:
                geometry = load_geometry_file(base_dir / source)
                if scale is not None and geometry.shapes[0].kind == "mesh":
                    geometry = load_mesh_file(base_dir / source, _number(scale))
                check_solid(geometry.bounds)
            except GeometryError as exc:
                c.add(f"part {name!r}, field 'file' ({base_dir / source})", str(exc))
                geometry = None
    elif sources[0] == "box":
        dims = _vec(sec["box"])
        if dims is None or np.any(dims <= 0):
            c.add(f"part {name!r}, field 'box'", f"expected full extents [x, y, z] > 0 in metres, got {sec['box']!r}")
        else:
            geometry = box_geometry(dims)
            source = "box"
    else:
        geometry = _parse_shapes(c, name, sec["shapes"], base_dir)
        source = "shapes"
        if geometry is not None:
            try:
                check_solid(geometry.bounds)
            except GeometryError as exc:
                c.add(f"part {name!r}, field 'shapes'", str(exc))
                geometry = None
    center = _vec(sec.get("center"))
    if center is None:
        c.add(f"part {name!r}, field 'center'", f"expected the centre of mass [x, y, z] in part coordinates, "
              f"got {sec.get('center')!r}")
    elif geometry is not None:
        outside = _outside_hull(geometry, center)
        if outside is not None:
            lo, hi = geometry.bounds
            c.add(f"part {name!r}, field 'center'",
                  f"{np.round(center, 4).tolist()} lies {outside:.4f} m outside the part (its geometry spans "
                  f"{np.round(lo, 4).tolist()} to {np.round(hi, 4).tolist()}); the centre of mass must lie "
                  "inside the part")
            center = None
    holes_in = sec.get("holes", [])
    if holes_in is None:
        holes_in = []
    if not isinstance(holes_in, list):
        c.add(f"part {name!r}, field 'holes'", "expected a list of holes")
        holes_in = []
    holes = []
    for i, h in enumerate(holes_in):
        hole = _parse_hole(c, name, i, h, fasteners, hole_diameters, len(holes))
        if hole is None:
            continue
        holes.extend(hole)
    if geometry is not None:
        lo, hi = geometry.bounds
        margin = max(HOLE_MARGIN, HOLE_MARGIN_FRACTION * float(np.linalg.norm(hi - lo)))
        for h in holes:
            if h.through is not None and h.through < h.index:
                continue
            out = float(np.max(np.maximum(lo - h.position, h.position - hi)))
            if out > margin:
                c.add(f"part {name!r}, hole {h.index} ({h.label}), field 'position'",
                      f"{np.round(h.position, 4).tolist()} lies {out:.3f} m outside the part (its geometry spans "
                      f"{np.round(lo, 4).tolist()} to {np.round(hi, 4).tolist()}); expected a point on its surface")
    if geometry is None or center is None or len(holes) != sum(
            2 if isinstance(h, dict) and h.get("pass_through") is not None else 1 for h in holes_in):
        return None
    collides = sec.get("collides", True)
    if not isinstance(collides, bool):
        c.add(f"part {name!r}, field 'collides'", f"expected true or false, got {collides!r}")
        return None
    return PartType(name, count, geometry, center, tuple(holes), source, collides)


CENTER_TOLERANCE = 1e-6
"""How far (as a fraction of the part's size) a centre of mass may lie outside the part's
convex hull and still count as inside (rounding in the specification)."""


def _outside_hull(geometry: PartGeometry, point: np.ndarray) -> float | None:
    """How far `point` lies outside the convex hull of the geometry (m), or None if inside."""
    try:
        hull = geometry.mesh.convex_hull
        normals, centers = np.asarray(hull.face_normals), np.asarray(hull.triangles_center)
    except Exception:  # noqa: BLE001 — qhull on a degenerate mesh: fall back to the bounding box
        normals = centers = None
    if normals is None or len(normals) < 4:
        lo, hi = geometry.bounds
        distance = float(np.max(np.maximum(lo - point, point - hi)))
    else:
        distance = float(np.max(np.einsum("ij,ij->i", point - centers, normals)))
    return distance if distance > CENTER_TOLERANCE * max(geometry.size_scale, 1e-9) else None


def _parse_hole(c, part, i, h, fasteners, hole_diameters, next_index):
    where = f"part {part!r}, hole {i}"
    if not isinstance(h, dict):
        c.add(where, "expected a mapping with diameter, position and direction")
        return None
    ok = True
    for key in h:
        if key not in HOLE_KEYS:
            c.add(f"{where}, field {key!r}", "unknown field; expected diameter, position, direction, pass_through"
                  + _suggest(key, HOLE_KEYS))
            ok = False
    d = h.get("diameter")
    fastener = None
    diameter = None
    if isinstance(d, str):
        if d not in fasteners:
            c.add(f"{where}, field 'diameter'", f"{d!r} is not a fastener named in 'attach_parts'"
                  + _suggest(d, fasteners))
            ok = False
        else:
            fastener = d
            diameter = fasteners[d][1] or 0.0
    else:
        diameter = _number(d)
        if diameter is None or diameter <= 0:
            c.add(f"{where}, field 'diameter'", f"expected a diameter in metres or a fastener name, got {d!r}")
            ok = False
        elif hole_diameters and not any(abs(diameter - x) <= DIAMETER_TOL for x in hole_diameters):
            c.add(f"{where}, field 'diameter'", f"{diameter} is not one of hole_diameters {list(hole_diameters)}")
            ok = False
    pos = _vec(h.get("position"))
    if pos is None:
        c.add(f"{where}, field 'position'", f"expected [x, y, z] in part coordinates, got {h.get('position')!r}")
        ok = False
    direction = _vec(h.get("direction"))
    if direction is None or np.linalg.norm(direction) < 1e-9:
        c.add(f"{where}, field 'direction'", f"expected a non-zero inward vector [x, y, z], got {h.get('direction')!r}")
        ok = False
    through = h.get("pass_through")
    if through is not None and (_number(through) is None or _number(through) <= 0):
        c.add(f"{where}, field 'pass_through'", f"expected the positive distance to the exit hole, got {through!r}")
        ok = False
    angles = h.get("angles")
    x_axis = None
    if angles is not None:
        if not isinstance(angles, list) or not angles or any(_number(a) is None for a in angles):
            c.add(f"{where}, field 'angles'", "expected a list of allowed rotations in degrees")
            ok = False
        x_axis = _vec(h.get("x_axis"))
        if x_axis is None:
            c.add(f"{where}, field 'x_axis'", "expected the reference axis [x, y, z] that 'angles' are measured from")
            ok = False
    optional = h.get("optional", False)
    if not isinstance(optional, bool):
        c.add(f"{where}, field 'optional'", f"expected true or false, got {optional!r}")
        ok = False
    tag = h.get("tag")
    if tag is not None and not isinstance(tag, (str, int)):
        c.add(f"{where}, field 'tag'", f"expected a string, got {tag!r}")
        ok = False
    mates = h.get("mates_with", [])
    if isinstance(mates, str):
        mates = [mates]
    if not ok:
        return None
    direction = direction / np.linalg.norm(direction)
    if x_axis is not None:
        x_axis = x_axis - np.dot(x_axis, direction) * direction
        if np.linalg.norm(x_axis) < 1e-9:
            c.add(f"{where}, field 'x_axis'", "must not be parallel to 'direction'")
            return None
        x_axis = x_axis / np.linalg.norm(x_axis)
    label = str(h.get("name", f"hole{i}"))
    common = dict(diameter=float(diameter), fastener=fastener, kind=h.get("kind"), optional=optional,
                  tag=None if tag is None else str(tag),
                  mates_with=tuple(str(m) for m in mates),
                  angles=None if angles is None else tuple(np.radians(float(a)) for a in angles))
    if through is None:
        return [Hole(next_index, label, position=pos, direction=direction, x_axis=x_axis, **common)]
    through = float(through)
    entry = Hole(next_index, label, position=pos, direction=direction, through=next_index + 1,
                 x_axis=x_axis, **common)
    exit_ = Hole(next_index + 1, label + "_exit", position=pos + through * direction, direction=-direction,
                 through=next_index, x_axis=x_axis, **common)
    return [entry, exit_]
