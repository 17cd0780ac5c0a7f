"""The build: in which orientation the team builds the assembly, and which parts it attaches
before and which after the re-orientation (the paper's preplanner builds the Lack table upside
down and plans a flip, Section VIII).

Decided from geometry alone. The base part lies on the floor in some orientation (world up `U`,
a direction in the assembly frame); the parts attached so far rest with it. A part can be
attached next when

- the part it joins by its first mating is already attached (its `attach` action needs it),
- its place lies above the floor: no point lower than the lowest point of what is attached so
  far (`FLOOR_TOL`), and
- the grown assembly still stands: its centre of mass lies over its support on the floor (the
  points within `FLOOR_TOL` of the floor) so that it must tilt by at least `MIN_TIP_DEG` before
  it tips over (statically: a table top beside which a leg sticks out sideways still stands, a
  seat with its back attached but not its legs, lying on its face, does not), and
- its attach's fastener can go in (ikeabot.preplan.screws: a bolt through a pass-through hole
  does not enter from the face the assembly rests on).

Candidate build orientations are the resting pose of the finished furniture (no re-orientation),
how the base part lies at the start (its own frame, z up: the Lack top, holes up), and the base
part's other stable poses (trimesh). The first that works is chosen, in this order:

1. one orientation for every part, the resting one (nothing to turn);
2. one orientation for every part, another one: the team re-orients the finished assembly at
   the end (a flip past 135 degrees, a tip onto its feet between 45 and 135);
3. two orientations: parts are attached in the build orientation while they can be, then the
   team re-orients the partial assembly into the resting pose (it must stand there too) and
   attaches the rest (a chair: legs into the seat lying upside down, flip, the back on top).

Every further mating between parts already in place (a ``fasten``) is made in the first phase, not
before its parts are attached, in which its fastener can be driven in (ikeabot.preplan.screws): a
screw whose way in starts at the face the assembly rests on waits for the re-orientation (the
bench, built upside down: a trestle's second screw goes in through the top from its seat face, on
the floor until the flip). The matings of a pair of part types share one phase (the blueprint's
actions are per type). A candidate in which some fastener cannot be driven in any phase is not
taken; when that leaves none, plan_build raises InfeasibleError naming the fastener and why.

If none works otherwise, the base part's own frame and a re-orientation at the end are kept (as
before), and `reason` says why the build cannot keep every part above the floor.

The chosen orientation becomes the frame of `assembly.json` (`transform`: the input assembly
frame, the base part's, turned so the build's up is +z); the blueprint gives the base part the
re-orientation's property and each attach the phase it belongs to.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError

from ..geometry.transforms import apply_points
from . import screws as screwing
from . import stable
from .errors import InfeasibleError
from .stable import MIN_PROBABILITY, Rest, part_mass, strictly_inside

FLOOR_TOL = 0.002
"""m: a part this far below the floor still counts as on it (touching faces)."""
MIN_TIP_DEG = 0.5
"""A partial assembly stands when it must tilt at least this far before its centre of mass
leaves its support: statically, as long as nothing pushes it (the bookshelf's 18 mm side standing
1 m high on its edge tips at 1.0 degree and stands, in the simulation too; a round leg lying on
the floor, or a centre of mass beside the support, does not)."""
ROBUST_TIP_DEG = 10.0
"""A build whose every step must tilt at least this far to tip (a top lying flat: 80 degrees; a
table top standing on its 50 mm edge: 5) is preferred to one that balances on an edge, whatever
their re-orientations."""
SAME_DEG = 5.0
"""Orientations closer than this are one candidate."""
FLIP_DEG, TIP_DEG = 135.0, 45.0


def reorientation_for(tilt_deg: float) -> str | None:
    """``flip`` past FLIP_DEG, ``tip`` past TIP_DEG, else None."""
    if tilt_deg > FLIP_DEG:
        return "flip"
    if tilt_deg > TIP_DEG:
        return "tip"
    return None


def _angle(u, v) -> float:
    return float(np.degrees(np.arccos(np.clip(np.dot(u, v), -1.0, 1.0))))


def rotation_to_z(u: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector u to +z (a half turn about x for -z)."""
    u = np.asarray(u, float) / np.linalg.norm(u)
    z = np.array([0.0, 0.0, 1.0])
    c = float(u @ z)
    if c < -1 + 1e-9:
        return np.diag([1.0, -1.0, -1.0])
    v = np.cross(u, z)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1 + c)


@dataclass(frozen=True, eq=False)
class Build:
    """The chosen build. Directions are in the input assembly frame unless named ``*_build``."""

    rest: Rest                        # the finished furniture's resting pose (input frame)
    up: np.ndarray                    # world up during the build (phase 1), input frame
    phase: dict = field(default_factory=dict)   # instance -> 1 (before the re-orientation) or 2 (after)
    feasible: bool = True             # every part's place above the floor, every step standing
    reason: str = ""                  # why not, when not feasible
    mating_phase: tuple = ()          # per mating of the assembly: the phase it is made in (empty: its parts')

    def phase_of_mating(self, k: int, mating) -> int:
        """The phase mating number `k` (`mating`, the assembly's) is made in."""
        if k < len(self.mating_phase):
            return self.mating_phase[k]
        return max(self.phase.get(mating.a[0], 1), self.phase.get(mating.b[0], 1))

    @property
    def rotation(self) -> np.ndarray:
        return rotation_to_z(self.up)

    @property
    def transform(self) -> np.ndarray:
        """4x4: input assembly frame -> build frame (z up as the assembly stands during the build)."""
        T = np.eye(4)
        T[:3, :3] = self.rotation
        return T

    @property
    def rest_up(self) -> np.ndarray:
        """World up of the resting pose in the build frame."""
        return self.rotation @ self.rest.up

    @property
    def tilt_deg(self) -> float:
        return _angle(self.up, self.rest.up)

    @property
    def reorientation(self) -> str | None:
        return reorientation_for(self.tilt_deg)

    @property
    def rest_transform(self) -> np.ndarray:
        """4x4: build frame -> resting world frame."""
        return np.asarray(self.rest.transform) @ np.linalg.inv(self.transform)

    @property
    def between(self) -> bool:
        """True when some parts are attached after the re-orientation (two phases)."""
        return any(p == 2 for p in self.phase.values())

    @property
    def steps_after(self) -> bool:
        """True when some part is attached or some mating made after the re-orientation."""
        return self.between or any(p == 2 for p in self.mating_phase)

    def placed_in_build_frame(self, asm):
        """`asm` with every pose expressed in the build frame."""
        from dataclasses import replace
        T = self.transform
        return replace(asm, placed=tuple(replace(p, pose=T @ p.pose) for p in asm.placed))


class _Model:
    """Points, masses and centres of the placed parts, and the order in which they can join."""

    def __init__(self, kit, asm):
        self.order = [p.instance for p in asm.placed]
        self.base = self.order[0]
        self.points, self.mass, self.com = {}, {}, {}
        for p in asm.placed:
            part = kit.part(p.type)
            mesh = part.geometry.mesh
            verts = np.asarray(mesh.convex_hull.vertices if len(mesh.vertices) > 64 else mesh.vertices, float)
            self.points[p.instance] = apply_points(p.pose, verts)
            self.mass[p.instance] = part_mass(part.geometry)
            self.com[p.instance] = apply_points(p.pose, np.asarray(part.center, float)[None])[0]
        self.parent = {}
        for m in asm.matings:   # the part a part joins by its first mating (its attach action's)
            self.parent.setdefault(m.b[0], m.a[0])
        self.screws = screwing.screws(kit, asm)
        self.attach_screw = {asm.matings[s.mating].b[0]: s for s in self.screws if s.verb == "attach"}

    def floor(self, members, up) -> float:
        return min(float((self.points[i] @ up).min()) for i in members)

    def above(self, inst, members, up) -> bool:
        return float((self.points[inst] @ up).min()) >= self.floor(members, up) - FLOOR_TOL

    def tip_deg(self, members, up) -> float:
        """How far the assembly `members`, resting with world up `up`, must tilt before its centre
        of mass leaves its support (0 when it does not stand)."""
        up = np.asarray(up, float)
        e1 = np.cross(up, [1.0, 0.0, 0.0])
        if np.linalg.norm(e1) < 1e-6:
            e1 = np.cross(up, [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(up, e1)
        pts = np.vstack([self.points[i] for i in members])
        h = pts @ up
        floor = float(h.min())
        support = pts[h <= floor + FLOOR_TOL]
        masses = np.array([self.mass[i] for i in members])
        com = (np.array([self.com[i] for i in members]) * masses[:, None]).sum(0) / masses.sum()
        flat = np.stack([support @ e1, support @ e2], axis=1)
        try:
            hull = ConvexHull(flat)
        except (QhullError, ValueError):
            return 0.0   # support on a line or a point: it does not stand
        c2 = np.array([com @ e1, com @ e2])
        margin = float(-(hull.equations[:, :2] @ c2 + hull.equations[:, 2]).max())
        if margin <= 0:
            return 0.0
        height = max(float(com @ up) - floor, 1e-6)
        return float(np.degrees(np.arctan2(margin, height)))

    def stands(self, members, up) -> bool:
        return self.tip_deg(members, up) >= MIN_TIP_DEG

    def grow(self, members, up) -> tuple[list, float]:
        """Attach, in the search's order, every part that can be attached with world up `up`,
        until none can: the grown member list, and the least tipping angle on the way."""
        members = list(members)
        least = self.tip_deg(members, up)
        grew = True
        while grew:
            grew = False
            for inst in self.order:
                if inst in members or self.parent.get(inst) not in members or not self.above(inst, members, up):
                    continue
                if not screwing.can_drive(self.attach_screw[inst], up, self.floor(members, up)):
                    continue
                tip = self.tip_deg(members + [inst], up)
                if tip >= MIN_TIP_DEG:
                    members.append(inst)
                    least = min(least, tip)
                    grew = True
        return members, least


def base_orientations(kit, asm) -> list[np.ndarray]:
    """World up directions (assembly frame) in which the base part rests stably on its own, most
    probable first."""
    base = asm.placed[0]
    part = kit.part(base.type)
    hull = part.geometry.mesh.convex_hull.copy()
    hull.apply_transform(base.pose)
    com = strictly_inside(hull, apply_points(base.pose, np.asarray(part.center, float)[None])[0])
    if com is None:
        return []
    with np.errstate(divide="ignore", invalid="ignore"):   # trimesh on thin or degenerate faces
        transforms, probs = trimesh.poses.compute_stable_poses(hull, center_mass=com, sigma=0.0, n_samples=1)
    ups = [(float(p), np.asarray(T, float)[2, :3]) for T, p in zip(transforms, probs)]
    ups.sort(key=lambda x: -x[0])
    return [u / np.linalg.norm(u) for p, u in ups if p >= MIN_PROBABILITY]


def plan_build(kit, asm, rest: Rest | None = None) -> Build:
    """The build orientation and phases of assembly `asm` (see the module docstring)."""
    rest = rest if rest is not None else stable.resting_pose(kit, asm)
    model = _Model(kit, asm)
    everyone = set(model.order)
    rest_up = np.asarray(rest.up, float)
    own = np.array([0.0, 0.0, 1.0])
    candidates = []
    for u in [rest_up, own] + base_orientations(kit, asm):
        if all(_angle(u, c) > SAME_DEG for c in candidates):
            candidates.append(u)
    options = []   # (rank, Build)
    undrivable = []   # why candidates whose parts all fit were not taken (a fastener no phase can drive)
    for k, u in enumerate(candidates):
        tilt = _angle(u, rest_up)
        if SAME_DEG < tilt <= TIP_DEG or model.tip_deg([model.base], u) < MIN_TIP_DEG:
            continue   # a small tilt is no re-orientation the team has an action for
        first, least = model.grow([model.base], u)
        turns = 0 if tilt <= SAME_DEG else 1
        if set(first) == everyone:          # one orientation for every part
            rank, phase = (least < ROBUST_TIP_DEG, turns, 0, k), {i: 1 for i in first}
        else:
            if turns == 0 or model.tip_deg(first, rest_up) < MIN_TIP_DEG:
                continue
            members, after = model.grow(first, rest_up)   # the re-orientation in between
            phase = {i: (1 if i in first else 2) for i in members}
            if set(members) != everyone or not _uniform_by_type(asm, phase):
                continue
            rank = (min(least, after) < ROBUST_TIP_DEG, turns, 1, k)
        ups = {1: u, 2: rest_up} if turns else {1: u}
        matings = _mating_phases(model, asm, phase, ups)
        if isinstance(matings, str):
            undrivable.append(matings)
            continue
        options.append((rank, Build(rest, u, phase, mating_phase=matings)))
    if options:
        return min(options, key=lambda o: o[0])[1]
    if undrivable:
        raise InfeasibleError([f"{kit.path}: no build can drive every fastener: {undrivable[0]}"
                               + (f" (and in {len(undrivable) - 1} other build orientation"
                                  f"{'s' if len(undrivable) > 2 else ''} a fastener cannot be driven either)"
                                  if len(undrivable) > 1 else "")])
    first, _ = model.grow([model.base], own)
    stuck = [i for i in model.order if i not in first]
    return Build(rest, own, {i: 1 for i in model.order}, feasible=False,
                 reason=("no build orientation keeps every part's place above the floor with the assembly "
                         f"standing; lying as at the start, {', '.join(stuck)} cannot be attached"))


def _mating_phases(model: _Model, asm, phase: dict, ups: dict) -> tuple | str:
    """Per mating, the phase it is made in: an attach its part's; a fasten the first phase, not
    before both its parts are attached, in which its fastener can be driven (`ups`: phase -> world
    up), the same for every fasten between the same two part types (the latest they need). A
    reason (str) when some fastener can be driven in none."""
    members = {p: [i for i, ph in phase.items() if ph <= p] for p in ups}
    floors = {p: model.floor(members[p], up) for p, up in ups.items()}
    types = {p.instance: p.type for p in asm.placed}
    need, out = {}, []
    for s in model.screws:
        m = asm.matings[s.mating]
        start = max(phase[m.a[0]], phase[m.b[0]])
        if s.verb == "attach":
            out.append(start)
            continue
        ok = [p for p in sorted(ups) if p >= start and screwing.can_drive(s, ups[p], floors[p])]
        if not ok:
            return _cannot(model, asm, s, ups, floors, start)
        out.append(ok[0])
        key = (types[m.a[0]], types[m.b[0]])
        need[key] = max(need.get(key, 1), ok[0])
    for s in model.screws:   # the fastens of a pair of types share the latest phase any of them needs
        m = asm.matings[s.mating]
        if s.verb == "fasten":
            p = need[(types[m.a[0]], types[m.b[0]])]
            if not screwing.can_drive(s, ups[p], floors[p]):
                return _cannot(model, asm, s, {p: ups[p]}, floors, p)
            out[s.mating] = p
    return tuple(out)


def _cannot(model, asm, s, ups, floors, start) -> str:
    when = {1: "as built", 2: "after the re-orientation"}
    reasons = [f"{when[p]}: {screwing.why_not(s, ups[p], floors[p])}" for p in sorted(ups) if p >= start]
    return f"{screwing.describe(asm, s)} cannot be driven ({'; '.join(reasons)})"


def _uniform_by_type(asm, phase) -> bool:
    """The blueprint's actions are per part type: the instances of a type (other than the base)
    must all be attached in the same phase, and so must every mating between two types."""
    types = {p.instance: p.type for p in asm.placed}
    base = asm.placed[0].instance
    seen: dict = {}
    for inst, ph in phase.items():
        if inst != base and seen.setdefault(("part", types[inst]), ph) != ph:
            return False
    for m in asm.matings:
        ph = max(phase[m.a[0]], phase[m.b[0]])
        if seen.setdefault(("mating", types[m.a[0]], types[m.b[0]]), ph) != ph:
            return False
    return True
