"""What the simulator needs to know about a kit: part shapes, masses, holes, and the target assembly.

Sources:
- a part specification (Listing 1 YAML, read with ikeabot.preplan.spec) for the shapes and holes
  (`kit_from_spec`); boxes and cylinders as they are, meshes by their convex hull;
- the preplanner's `assembly.json` for the target poses and matings (`load_assembly`), in the
  documented shape `{"parts": {instance: {"type", "pose", "center"}}, "matings": [{"a": [instance,
  hole], "b": [instance, hole]}], "rest_up": [x, y, z]}` (rest_up optional); anything else is a
  `KitError` naming the field;
- the built-in Lack table (`lack_kit()`), as in Listing 1 of the paper: a 0.551 x 0.551 x 0.050 m
  top with four holes and four 0.400 x 0.050 x 0.050 m legs with one hole at an end.

Masses: a part's `mass` (kg) or `density` (kg/m^3) in the specification wins; otherwise a thin
panel (its smallest extent at most a quarter of the middle one) is honeycomb board at
HONEYCOMB_DENSITY and anything else solid light wood at SOLID_DENSITY. For the Lack table that
gives the real figures: the top 1.1 kg, each leg 0.3 kg, 2.3 kg in all.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

HONEYCOMB_DENSITY = 72.0  # kg/m^3: IKEA board with a paper honeycomb core (Lack top 1.1 kg)
SOLID_DENSITY = 300.0  # kg/m^3: a Lack leg (0.001 m^3) weighs 0.3 kg
PANEL_RATIO = 0.25


class KitError(Exception):
    """Problems with the user's kit, assembly or blueprint mapping: one line each."""

    def __init__(self, problems):
        super().__init__("\n".join(problems))
        self.problems = list(problems)


@dataclass(frozen=True, eq=False)
class Geom:
    """One collision shape of a part: a box (size = full extents), a cylinder (size = (radius,
    length), axis z) or a convex mesh (vertices, faces), placed by `pose` in the part frame."""

    kind: str
    size: tuple = ()
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None

    def points(self) -> np.ndarray:
        """Points spanning the shape (box corners, rim points, hull vertices) in the part frame."""
        if self.kind == "box":
            h = np.asarray(self.size, float) / 2
            local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        elif self.kind == "cylinder":
            r, length = self.size
            a = np.linspace(0, 2 * np.pi, 12, endpoint=False)
            ring = np.stack([r * np.cos(a), r * np.sin(a), np.zeros_like(a)], axis=1)
            local = np.vstack([ring + [0, 0, -length / 2], ring + [0, 0, length / 2]])
        else:
            local = np.asarray(self.vertices, float)
        return local @ self.pose[:3, :3].T + self.pose[:3, 3]

    def volume(self) -> float:
        if self.kind == "box":
            return float(np.prod(self.size))
        if self.kind == "cylinder":
            return float(math.pi * self.size[0] ** 2 * self.size[1])
        import trimesh

        return float(abs(trimesh.Trimesh(self.vertices, self.faces).volume))


@dataclass(frozen=True)
class SimHole:
    position: np.ndarray
    direction: np.ndarray  # unit, pointing into the part
    diameter: float = 0.006
    through: int | None = None  # a pass-through hole's other end (the spec's expanded hole list)


@dataclass(frozen=True, eq=False)
class SimPartType:
    name: str
    geoms: tuple[Geom, ...]
    holes: tuple[SimHole, ...]
    mass: float  # kg
    center: np.ndarray | None = None  # centre of mass in the part frame (None: the shapes' centroid)

    def corners(self) -> np.ndarray:
        """Points spanning every shape, in the part frame (N x 3)."""
        return np.vstack([g.points() for g in self.geoms])

    def extents(self) -> np.ndarray:
        c = self.corners()
        return c.max(axis=0) - c.min(axis=0)

    def volume(self) -> float:
        return sum(g.volume() for g in self.geoms)


@dataclass(frozen=True, eq=False)
class SimKit:
    types: dict[str, SimPartType]
    instances: dict[str, str]  # instance -> type
    order: tuple[tuple[str, str], ...]  # (instance, type) in the specification's order
    base: str  # the instance the preplanner grows the assembly from (it starts installed)
    poses: dict[str, np.ndarray] = field(default_factory=dict)  # target poses in the assembly frame
    matings: tuple[tuple[tuple[str, int], tuple[str, int]], ...] = ()
    rest_up: np.ndarray | None = None  # world up in the assembly frame, once assembled and at rest
    layout: tuple = ()  # (field, value) of ikeabot.sim.scene.Layout the kit sets (its `layout:` section)

    def part(self, instance: str) -> SimPartType:
        return self.types[self.instances[instance]]

    def up_axis(self) -> np.ndarray:
        """The base part's axis that must point up once assembled, in the base part's frame."""
        base_pose = self.poses.get(self.base, np.eye(4))
        if self.rest_up is not None:
            v = base_pose[:3, :3].T @ np.asarray(self.rest_up, float)
            return v / np.linalg.norm(v)
        inv = np.linalg.inv(base_pose)  # else: away from where the other parts are
        centre = self.part(self.base).corners().mean(axis=0)
        others = [(inv @ self.poses[i])[:3, :3] @ self.part(i).corners().mean(axis=0) + (inv @ self.poses[i])[:3, 3]
                  for i in self.instances if i != self.base and i in self.poses]
        if not others:
            return np.array([0.0, 0.0, 1.0])
        d = np.mean(others, axis=0) - centre
        return -d / np.linalg.norm(d)


def default_mass(geoms) -> float:
    pts = np.vstack([g.points() for g in geoms])
    ext = np.sort(pts.max(axis=0) - pts.min(axis=0))
    density = HONEYCOMB_DENSITY if ext[0] <= PANEL_RATIO * ext[1] else SOLID_DENSITY
    return density * sum(g.volume() for g in geoms)


def mate_pose(fixed: SimPartType, fixed_hole: int, moving: SimPartType, moving_hole: int) -> np.ndarray:
    """The moving part's pose in the fixed part's frame: holes coincide, inward axes opposite."""
    hf, hm = fixed.holes[fixed_hole], moving.holes[moving_hole]
    R = rotation_between(np.asarray(hm.direction, float), -np.asarray(hf.direction, float))
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.asarray(hf.position, float) - R @ np.asarray(hm.position, float)
    return T


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector a to unit vector b."""
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if np.linalg.norm(v) < 1e-9:
        if c > 0:
            return np.eye(3)
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2 * np.outer(axis, axis) - np.eye(3)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx * (1 / (1 + c))


def _box_part(name, size, holes) -> SimPartType:
    pose = np.eye(4)
    pose[:3, 3] = np.asarray(size) / 2
    geoms = (Geom("box", tuple(size), pose),)
    return SimPartType(name, geoms, tuple(SimHole(np.asarray(p, float), np.asarray(d, float)) for p, d in holes),
                       default_mass(geoms))


def lack_kit() -> SimKit:
    """The built-in IKEA Lack table (Listing 1), assembled: part frames at a corner of each box."""
    top = _box_part("table_top", (0.551, 0.551, 0.050), [
        ((0.026, 0.026, 0.050), (0, 0, -1)), ((0.525, 0.026, 0.050), (0, 0, -1)),
        ((0.026, 0.525, 0.050), (0, 0, -1)), ((0.525, 0.525, 0.050), (0, 0, -1))])
    leg = _box_part("leg", (0.400, 0.050, 0.050), [((0.0, 0.025, 0.025), (1, 0, 0))])
    order = (("table_top", "table_top"),) + tuple((f"leg_{i}", "leg") for i in range(4))
    poses = {"table_top": np.eye(4)}
    for i in range(4):
        poses[f"leg_{i}"] = mate_pose(top, i, leg, 0)
    return SimKit({"table_top": top, "leg": leg}, dict(order), order, "table_top", poses,
                  tuple((("table_top", i), (f"leg_{i}", 0)) for i in range(4)), np.array([0.0, 0.0, -1.0]))


# ----------------------------------------------------------------- from a specification
def kit_from_spec(path) -> SimKit:
    """Shapes, holes and masses from a Listing 1 part specification (no target assembly yet)."""
    from ikeabot.preplan.errors import SpecError
    from ikeabot.preplan.search import choose_base
    from ikeabot.preplan.spec import load_kit

    try:
        spec = load_kit(path)
    except SpecError as exc:
        raise KitError(exc.problems) from None
    overrides = _mass_overrides(path, [p.name for p in spec.parts])
    types = {}
    for p in spec.parts:
        geoms = tuple(_geom(s) for s in p.geometry.shapes)
        mass = _mass(p.name, geoms, overrides.get(p.name, {}))
        holes = tuple(SimHole(np.asarray(h.position, float), np.asarray(h.direction, float), float(h.diameter),
                              h.through) for h in p.holes)
        types[p.name] = SimPartType(p.name, geoms, holes, mass, np.asarray(p.center, float))
    order = tuple((str(i), str(t)) for i, t in spec.instances)
    base_type = choose_base(spec)
    base = next(i for i, t in order if t == base_type)  # the preplanner's root: by_type[base][0]
    return SimKit(types, dict(order), order, base, layout=_layout_overrides(path, tuple(types)))


def _geom(shape) -> Geom:
    pose = np.asarray(shape.pose, float)
    if shape.kind == "box":
        return Geom("box", tuple(float(x) for x in shape.size), pose)
    if shape.kind == "cylinder":
        return Geom("cylinder", (float(shape.size[0]), float(shape.size[1])), pose)
    hull = shape.mesh.convex_hull
    return Geom("mesh", (), pose, np.asarray(hull.vertices, float), np.asarray(hull.faces, int))


def _mass_overrides(path, names) -> dict:
    """`mass` / `density` of each part section, validated (the spec loader accepts the keys)."""
    import yaml

    try:
        data = yaml.safe_load(open(path, encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return {}
    out, problems = {}, []
    for name in names:
        sec = data.get(name) if isinstance(data, dict) else None
        if not isinstance(sec, dict):
            continue
        for key in ("mass", "density"):
            if key in sec:
                v = sec[key]
                if isinstance(v, bool) or not isinstance(v, (int, float)) or v <= 0:
                    problems.append(f"{path}: part {name!r}, field {key!r}: expected a number > 0 "
                                    f"({'kg' if key == 'mass' else 'kg/m^3'}), got {v!r}")
                else:
                    out.setdefault(name, {})[key] = float(v)
        if len(out.get(name, {})) == 2:
            problems.append(f"{path}: part {name!r}: give either 'mass' or 'density', not both")
    if problems:
        raise KitError(problems)
    return out


LAYOUT_KEYS = ("gap", "front", "row_gap", "as_built", "support")
"""Fields of ikeabot.sim.scene.Layout a kit may set in its `layout:` section: how far apart the parts
wait on the floor (metres), as a real kit would present them, `as_built`, a list of part types that
wait turned as they stand in the build (a panel on the edge it stands on at its place), and `support`, a
fixture of the work cell: a fixed box on the floor on which a panel that two robots place together is set
down to be re-gripped (`{at: [x, y], size: [length, depth, height], yaw: deg, for: [types]}`, metres in
the cell's frame, the base part's footprint centred at the origin; ikeabot.sim.scene.Support)."""


def _support(path, v, types):
    """layout.support validated: an ikeabot.sim.scene.Support, or the problems found (field by field)."""
    from .scene import Support

    where = f"{path}: field 'layout.support"
    if not isinstance(v, dict):
        return [f"{where}': expected a mapping with at, size, for (and yaw), got {v!r}"]
    keys = ("at", "size", "yaw", "for")
    problems = [f"{where}.{k}': unknown; expected {', '.join(keys)}" for k in v if k not in keys]

    def numbers(key, n, lo, hi):
        x = v.get(key)
        if (not isinstance(x, list) or len(x) != n
                or not all(isinstance(c, (int, float)) and not isinstance(c, bool) and lo < c <= hi for c in x)):
            problems.append(f"{where}.{key}': expected {n} numbers in metres, {lo:g} < x <= {hi:g}, got {x!r}")
            return None
        return tuple(float(c) for c in x)

    at = numbers("at", 2, -10.0, 10.0)
    size = numbers("size", 3, 0.0, 2.0)
    yaw = v.get("yaw", 0.0)
    if isinstance(yaw, bool) or not isinstance(yaw, (int, float)):
        problems.append(f"{where}.yaw': expected an angle in degrees, got {yaw!r}")
    serves = v.get("for")
    if not isinstance(serves, list) or not serves or not all(isinstance(n, str) and n in types for n in serves):
        problems.append(f"{where}.for': expected a list of the kit's part types ({', '.join(sorted(types))}), "
                        f"got {serves!r}")
    if problems:
        return problems
    return Support(at, float(yaw), size, tuple(serves))


def _layout_overrides(path, types=()) -> tuple:
    """The kit's `layout:` section, validated: ((field, value), ...); `types`: the kit's part type names."""
    import yaml

    try:
        data = yaml.safe_load(open(path, encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return ()
    sec = data.get("layout") if isinstance(data, dict) else None
    if sec is None:
        return ()
    if not isinstance(sec, dict):
        raise KitError([f"{path}: field 'layout': expected a mapping of {', '.join(LAYOUT_KEYS)}, got {sec!r}"])
    problems, out = [], []
    for key, v in sec.items():
        if key not in LAYOUT_KEYS:
            problems.append(f"{path}: field 'layout.{key}': unknown; expected one of {', '.join(LAYOUT_KEYS)}")
        elif key == "support":
            got = _support(path, v, types)
            if isinstance(got, list):
                problems += got
            else:
                out.append(("support", got))
        elif key == "as_built":
            if not isinstance(v, list) or not all(isinstance(n, str) and n in types for n in v):
                problems.append(f"{path}: field 'layout.as_built': expected a list of the kit's part types "
                                f"({', '.join(sorted(types))}), got {v!r}")
            else:
                out.append(("as_built", tuple(v)))
        elif isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v <= 10:
            problems.append(f"{path}: field 'layout.{key}': expected a distance in metres, 0 < d <= 10, got {v!r}")
        else:
            out.append((str(key), float(v)))
    if problems:
        raise KitError(problems)
    return tuple(out)


def _mass(name, geoms, given) -> float:
    if "mass" in given:
        return given["mass"]
    if "density" in given:
        return given["density"] * sum(g.volume() for g in geoms)
    return default_mass(geoms)


# ----------------------------------------------------------------- assembly.json
def load_assembly(path, kit: SimKit) -> SimKit:
    """The target poses and matings of assembly.json over the shapes of `kit`; KitError on any
    departure from the documented shape (naming the file and field)."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as exc:
        raise KitError([f"{path}: cannot read the assembly ({exc.strerror or exc})"]) from None
    except ValueError as exc:
        raise KitError([f"{path}: not JSON ({exc})"]) from None
    return assembly_from_data(data, kit, str(path))


def assembly_from_data(data, kit: SimKit, source: str = "assembly.json") -> SimKit:
    if not isinstance(data, dict):
        raise KitError([f"{source}: expected a JSON object with \"parts\" and \"matings\", got {type(data).__name__}"])
    parts = data.get("parts")
    if not isinstance(parts, dict) or not parts:
        raise KitError([f"{source}: field \"parts\": expected an object with one entry per part instance "
                        "({instance: {\"type\", \"pose\", \"center\"}})"])
    problems, poses = [], {}
    for inst, info in sorted(parts.items()):
        where = f"{source}: parts.{inst}"
        if not isinstance(info, dict):
            problems.append(f"{where}: expected an object with \"type\" and \"pose\"")
            continue
        t = info.get("type")
        if inst not in kit.instances:
            problems.append(f"{where}: the part specification has no instance {inst!r} "
                            f"(it has {', '.join(sorted(kit.instances))})")
            continue
        if t != kit.instances[inst]:
            problems.append(f"{where}, field \"type\": {t!r}, but in the part specification {inst!r} is a "
                            f"{kit.instances[inst]!r}")
            continue
        pose = _matrix(info.get("pose"))
        if pose is None:
            problems.append(f"{where}, field \"pose\": expected a 4x4 rigid transform (list of 4 rows of 4 numbers)")
            continue
        poses[inst] = pose
    matings = data.get("matings")
    out = []
    if not isinstance(matings, list):
        problems.append(f"{source}: field \"matings\": expected a list of {{\"a\": [instance, hole], \"b\": [instance, hole]}}")
        matings = []
    for k, m in enumerate(matings):
        ends = []
        for end in ("a", "b"):
            v = m.get(end) if isinstance(m, dict) else None
            if not (isinstance(v, list) and len(v) == 2 and isinstance(v[0], str) and isinstance(v[1], int)
                    and not isinstance(v[1], bool)):
                problems.append(f"{source}: matings[{k}].{end}: expected [instance, hole number], got {v!r}")
                continue
            inst, hole = v
            if inst not in poses:
                if inst not in parts:  # a part reported above is not reported again for each mating
                    problems.append(f"{source}: matings[{k}].{end}: unknown part {inst!r}")
            elif not 0 <= hole < len(kit.part(inst).holes):
                problems.append(f"{source}: matings[{k}].{end}: part {inst!r} has no hole {hole} "
                                f"(it has {len(kit.part(inst).holes)})")
            else:
                ends.append((inst, hole))
        if len(ends) == 2:
            out.append(tuple(ends))
    rest = data.get("rest_up")
    if rest is not None:
        r = np.asarray(rest, float) if isinstance(rest, list) and len(rest) == 3 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in rest) else None
        if r is None or np.linalg.norm(r) < 1e-9:
            problems.append(f"{source}: field \"rest_up\": expected a non-zero vector [x, y, z], got {rest!r}")
        else:
            rest = r / np.linalg.norm(r)
    missing = sorted(set(kit.instances) - set(parts))
    if missing:
        problems.insert(0, f"{source}: field \"parts\": no pose for {', '.join(missing)} of the part specification")
    if problems:
        raise KitError(problems)
    return SimKit(kit.types, kit.instances, kit.order, kit.base, poses, tuple(out), rest, kit.layout)


def _matrix(value) -> np.ndarray | None:
    try:
        T = np.asarray(value, float)
    except (TypeError, ValueError):
        return None
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        return None
    R = T[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-4) or np.linalg.det(R) < 0 or not np.allclose(T[3], [0, 0, 0, 1]):
        return None
    return T
