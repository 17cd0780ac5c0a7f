"""What the simulator needs to know about a kit: part shapes, holes, and the target assembly.

Sources, in order of preference:
- the preplanner's `assembly.json` for the target poses and matings
  (`{"parts": {instance: {"type", "pose", "center"}}, "matings": [{"a": [inst, hole], "b": [inst, hole]}]}`),
- a part specification (Listing 1 YAML, read with ikeabot.preplan.spec) for the shapes and holes,
- else the built-in Lack table (`lack_kit()`): a 0.551 × 0.551 × 0.050 m top with four
  holes at its corners and four 0.400 × 0.050 × 0.050 m legs with one hole at an end,
  as in Listing 1 of the paper.

Without an assembly, the target is computed from the hole frames: the part
that joins is placed so its hole coincides with the other part's hole and
the two inward hole axes are opposite.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class KitError(Exception):
    def __init__(self, problems):
        super().__init__("\n".join(problems))
        self.problems = list(problems)


@dataclass(frozen=True)
class Box:
    size: tuple[float, float, float]  # full extents
    pose: np.ndarray  # placement of the box centre in the part frame (4x4)


@dataclass(frozen=True)
class SimHole:
    position: np.ndarray
    direction: np.ndarray  # unit, pointing into the part


@dataclass(frozen=True)
class SimPartType:
    name: str
    boxes: tuple[Box, ...]
    holes: tuple[SimHole, ...]
    density: float = 500.0  # kg/m³, particle board

    def corners(self) -> np.ndarray:
        """The corners of every box, in the part frame (N×3)."""
        out = []
        for b in self.boxes:
            h = np.asarray(b.size) / 2
            for sx in (-1, 1):
                for sy in (-1, 1):
                    for sz in (-1, 1):
                        out.append(b.pose[:3, :3] @ (h * [sx, sy, sz]) + b.pose[:3, 3])
        return np.asarray(out)


@dataclass
class SimKit:
    types: dict[str, SimPartType]
    instances: dict[str, str]  # instance → type
    poses: dict[str, np.ndarray] = field(default_factory=dict)  # target poses in the assembly frame
    matings: list[tuple[tuple[str, int], tuple[str, int]]] = field(default_factory=list)
    rest_up: np.ndarray | None = None  # world up in the assembly frame, once assembled and at rest

    def part(self, instance: str) -> SimPartType:
        return self.types[self.instances[instance]]

    def base(self) -> str:
        """The part the others join: the one with the most matings (then by name)."""
        count = {i: 0 for i in self.instances}
        for a, b in self.matings:
            count[a[0]] = count.get(a[0], 0) + 1
            count[b[0]] = count.get(b[0], 0) + 1
        return sorted(self.instances, key=lambda i: (-count[i], i))[0]

    def up_axis(self, base: str) -> np.ndarray:
        """The base part's axis that must point up once assembled, in the base part's frame."""
        base_pose = self.poses.get(base, np.eye(4))
        if self.rest_up is not None:
            v = base_pose[:3, :3].T @ np.asarray(self.rest_up, float)
            return v / np.linalg.norm(v)
        # else: away from where the other parts are (legs hang below a table top)
        inv = np.linalg.inv(base_pose)
        centre = self.part(base).corners().mean(axis=0)
        others = [(inv @ self.poses[i])[:3, :3] @ self.part(i).corners().mean(axis=0) + (inv @ self.poses[i])[:3, 3]
                  for i in self.instances if i != base and i in self.poses]
        if not others:
            return np.array([0.0, 0.0, 1.0])
        d = np.mean(others, axis=0) - centre
        return -d / np.linalg.norm(d)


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
    return SimPartType(name, (Box(tuple(size), pose),),
                       tuple(SimHole(np.asarray(p, float), np.asarray(d, float)) for p, d in holes))


def lack_kit() -> SimKit:
    """The built-in IKEA Lack table (Listing 1): part frames at a corner of each box."""
    top = _box_part("table_top", (0.551, 0.551, 0.050), [
        ((0.026, 0.026, 0.050), (0, 0, -1)), ((0.525, 0.026, 0.050), (0, 0, -1)),
        ((0.026, 0.525, 0.050), (0, 0, -1)), ((0.525, 0.525, 0.050), (0, 0, -1))])
    leg = _box_part("leg", (0.400, 0.050, 0.050), [((0.0, 0.025, 0.025), (1, 0, 0))])
    instances = {"table_top": "table_top", **{f"leg_{i}": "leg" for i in range(4)}}
    kit = SimKit({"table_top": top, "leg": leg}, instances)
    kit.poses["table_top"] = np.eye(4)
    for i in range(4):
        kit.poses[f"leg_{i}"] = mate_pose(top, i, leg, 0)
        kit.matings.append((("table_top", i), (f"leg_{i}", 0)))
    return kit


def kit_from_spec(path) -> SimKit:
    """Shapes and holes from a Listing 1 part specification (boxes; other shapes by their bounding box)."""
    from ikeabot.preplan.errors import SpecError
    from ikeabot.preplan.spec import load_kit

    try:
        spec = load_kit(path)
    except SpecError as exc:
        raise KitError(exc.problems) from None
    types = {}
    for p in spec.parts:
        boxes = []
        for s in p.geometry.shapes:
            if s.kind == "box":
                boxes.append(Box(tuple(float(x) for x in s.size), np.asarray(s.pose, float)))
            else:
                lo, hi = np.asarray(s.to_trimesh().bounds, float)
                pose = np.eye(4)
                pose[:3, 3] = (lo + hi) / 2
                boxes.append(Box(tuple(hi - lo), pose))
        holes = tuple(SimHole(np.asarray(h.position, float), np.asarray(h.direction, float)) for h in p.holes)
        types[p.name] = SimPartType(p.name, tuple(boxes), holes)
    return SimKit(types, dict(spec.instances))


def load_assembly(path, kit: SimKit) -> SimKit:
    """The target poses and matings of assembly.json over the shapes of `kit`."""
    import json

    try:
        data = json.loads(open(path, encoding="utf-8").read())
    except (OSError, ValueError) as exc:
        raise KitError([f"{path}: cannot read the assembly ({exc})"]) from None
    problems = []
    parts = data.get("parts")
    if not isinstance(parts, dict) or not parts:
        raise KitError([f"{path}: expected an object \"parts\" with one entry per part instance"])
    instances, poses = {}, {}
    for inst, info in sorted(parts.items()):
        t = info.get("type") if isinstance(info, dict) else None
        if t not in kit.types:
            problems.append(f"{path}: part {inst!r} has type {t!r}, which the kit does not describe "
                            f"(known: {', '.join(sorted(kit.types))}); pass the part specification with --spec")
            continue
        pose = np.asarray(info.get("pose"), float)
        if pose.shape != (4, 4):
            problems.append(f"{path}: part {inst!r}: \"pose\" must be a 4x4 matrix")
            continue
        instances[inst], poses[inst] = t, pose
    matings = []
    for k, m in enumerate(data.get("matings", [])):
        try:
            a, b = (str(m["a"][0]), int(m["a"][1])), (str(m["b"][0]), int(m["b"][1]))
        except (KeyError, TypeError, ValueError, IndexError):
            problems.append(f"{path}: mating {k}: expected {{\"a\": [instance, hole], \"b\": [instance, hole]}}")
            continue
        for inst, hole in (a, b):
            if inst not in instances:
                problems.append(f"{path}: mating {k}: unknown part {inst!r}")
            elif not 0 <= hole < len(kit.types[instances[inst]].holes):
                problems.append(f"{path}: mating {k}: part {inst!r} has no hole {hole}")
        matings.append((a, b))
    if problems:
        raise KitError(problems)
    rest = data.get("rest_up")
    return SimKit(kit.types, instances, poses, matings, None if rest is None else np.asarray(rest, float))
