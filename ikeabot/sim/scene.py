"""The MuJoCo scene of a kit and a robot team, built with MuJoCo's model-editing API (MjSpec).

- a floor (and, with `Layout.platform`, the paper's raised platform of Section IX under the base
  part);
- one free body per part instance at its start pose: the base part where the assembly grows, in
  its assembly-frame orientation (the Lack top upside down, holes up), the others lying on the
  floor in a row in front of it, each moved and turned by the trial's noise
  (`Noise.part_pos_m`, `part_yaw_deg`); a site per hole at its *true* position (the part file's
  plus `Noise.hole_pos_m`), named `hole:<instance>:<k>`; masses from the kit (ikeabot.sim.kit);
- one robot per team entry, added by the robot model (ikeabot.sim.crew adapts ikeabot.sim.robot)
  with the name prefix `<robot name>/` at its start pose, its Torq tool docked on its base;
- an inactive weld per pair of parts whose types mate in the target assembly (`mate:<a>:<b>`,
  a < b), switched on by the screwing skill at the relative pose the parts have then.

Everything that varies per run (noise draws) is decided here, from the seed, before the model
exists; `Scene` records it. After this, nothing writes a part's or a robot's position
(ikeabot.sim.world counts).
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from .kit import SimKit, rotation_between
from .noise import Noise

TIMESTEP = 0.005  # s, physics step (4 ms until the 5 ms step passed every sim test and the whole Lack run)
CONTROL_STEPS = 4  # physics steps per control step (controllers run at 50 Hz)
FRICTION = (0.9, 0.02, 0.0005)
WELD_SOLREF = (2 * TIMESTEP, 1.0)  # as stiff as MuJoCo keeps stable (a joint at (0.01, 1) sagged > 4 mm under the standing table)
WELD_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
FLOOR_CONTYPE, FLOOR_CONAFFINITY = 2, 1  # collision bits (ikeabot.sim.robot.youbot: robots 4 / 7)
PART_CONTYPE, PART_CONAFFINITY = 1, 2 | 4  # parts touch the floor and the robots, not each other (welds join them)
PART_RGBA = ((0.85, 0.78, 0.62, 1), (0.55, 0.42, 0.30, 1), (0.70, 0.70, 0.72, 1), (0.45, 0.55, 0.40, 1),
             (0.75, 0.55, 0.45, 1), (0.50, 0.50, 0.62, 1))


def mj_name(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_./:\[\]-]", "_", text) or "x"


def quat_of(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, float).reshape(9))
    return q


def yaw_matrix(deg: float) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Support:
    """A fixture of the work cell (a kit's `layout.support`, ikeabot.sim.kit): a fixed box standing on the floor,
    `at` (x, y) its centre, turned `yaw_deg`, `size` (length along its yaw, depth, height), on which a panel of
    one of the types `serves` is set down for two robots to take it by its upright edges (ikeabot.sim.actions
    `_place_team`). Parts rest on it as on the floor."""

    at: tuple[float, float]
    yaw_deg: float
    size: tuple[float, float, float]
    serves: tuple[str, ...]

    @property
    def height(self) -> float:
        return self.size[2]

    def pose(self) -> np.ndarray:
        """Its top face's centre and orientation (4x4, world)."""
        T = np.eye(4)
        T[:3, :3] = yaw_matrix(self.yaw_deg)
        T[:3, 3] = [self.at[0], self.at[1], self.size[2]]
        return T


SUPPORT_BODY = "fixture:support"


@dataclass(frozen=True)
class Layout:
    gap: float = 0.45  # m between parts lying side by side (a base is 0.36 m wide)
    front: float = 0.9  # m between the base part and the first row of parts (room for a robot)
    row_length: float = 3.6  # m of parts in one row before the next row starts
    row_gap: float = 0.9  # m between rows
    platform: bool = False  # the raised platform of Section IX under the base part
    platform_height: float = 0.10  # m (the paper does not give it)
    as_built: tuple[str, ...] = ()  # part types that wait turned as they stand in the build (a panel on its edge)
    support: Support | None = None  # a fixed box to set a panel on for two robots to re-grip it (a kit's layout)


@dataclass(frozen=True)
class Scene:
    spec: mujoco.MjSpec = field(repr=False)
    part_body: dict  # instance -> body name
    start_poses: dict  # instance -> 4x4 world pose at the start (noise included)
    hole_sites: dict  # (instance, hole) -> site name
    hole_offsets: dict  # (instance, hole) -> true position minus the part file's (m, part frame)
    mate_welds: dict  # frozenset({a, b}) -> weld name
    robots: tuple  # (robot name, prefix, (x, y, yaw_deg), RobotNames, Holds) per robot
    platform: str | None = None  # geom name of the platform
    support: Support | None = None  # the kit's re-grip fixture (body SUPPORT_BODY), or None

    def xml(self) -> str:
        return self.spec.to_xml()


def start_layout(kit: SimKit, layout: Layout, side: int = -1) -> dict[str, np.ndarray]:
    """Nominal start poses: the base part in its assembly-frame orientation with its footprint's
    centre at the origin, resting on the floor (or the platform); the other parts lying in their own
    frame (the types in `layout.as_built`: turned as they stand in the build, the assembly frame, so that a
    panel's grasp on its edge serves at its place too) turned so their longer horizontal side runs along x, side by side in rows along x on the
    `side` (-1: -y, +1: +y) of the base, `layout.gap` apart: a robot can drive up to the middle of
    each part from either long side without touching another."""
    poses = {}
    base = kit.base
    B = np.eye(4)
    B[:3, :3] = kit.poses.get(base, np.eye(4))[:3, :3]
    c = kit.part(base).corners() @ B[:3, :3].T
    lift = layout.platform_height if layout.platform else 0.0
    B[:3, 3] = [-(c[:, 0].max() + c[:, 0].min()) / 2, -(c[:, 1].max() + c[:, 1].min()) / 2, lift - c[:, 2].min()]
    poses[base] = B
    edge = (c[:, 1].min() if side < 0 else c[:, 1].max()) + B[1, 3]
    rows, row, width = [], [], 0.0
    for inst, _ in kit.order:
        if inst == base:
            continue
        R0 = kit.poses[inst][:3, :3] if kit.instances[inst] in layout.as_built and inst in kit.poses else np.eye(3)
        pc = kit.part(inst).corners()
        ext = np.ptp(pc @ R0.T, axis=0)
        R = (np.eye(3) if ext[0] >= ext[1] else yaw_matrix(90.0)) @ R0
        size = (R @ pc.T).T
        w = float(np.ptp(size[:, 0]))
        if row and width + w > layout.row_length:
            rows.append(row)
            row, width = [], 0.0
        row.append((inst, R, size))
        width += w + layout.gap
    if row:
        rows.append(row)
    y = edge + side * layout.front
    for row in rows:
        total = sum(float(np.ptp(sz[:, 0])) for _, _, sz in row) + layout.gap * (len(row) - 1)
        x = -total / 2
        depth = max(float(np.ptp(sz[:, 1])) for _, _, sz in row)
        for inst, R, sz in row:
            T = np.eye(4)
            T[:3, :3] = R
            near = sz[:, 1].max() if side < 0 else sz[:, 1].min()
            T[:3, 3] = [x - sz[:, 0].min(), y - near + side * (depth - float(np.ptp(sz[:, 1]))) / 2, -sz[:, 2].min()]
            poses[inst] = T
            x += float(np.ptp(sz[:, 0])) + layout.gap
        y += side * (depth + layout.row_gap)
    return poses


def default_robot_starts(names, kit: SimKit) -> list[tuple[float, float, float]]:
    """Robots without a start pose in the team file wait beside the base part, facing it."""
    c = kit.part(kit.base).corners()
    half = float(np.max(c.max(axis=0) - c.min(axis=0))) / 2
    out = []
    for k, _ in enumerate(names):
        side = -1 if k % 2 == 0 else 1
        out.append((side * (half + 0.75 + 0.7 * (k // 2)), 0.0, 0.0 if side < 0 else 180.0))
    return out


def noisy_start(kit: SimKit, nominal: dict, noise: Noise, rng: np.random.Generator) -> dict:
    """Each part other than the base moved (x, y) and turned about the vertical through its centre."""
    out = {}
    for inst, _ in kit.order:
        T = nominal[inst].copy()
        if inst != kit.base and (noise.part_pos_m > 0 or noise.part_yaw_deg > 0):
            centre = T[:3, :3] @ kit.part(inst).corners().mean(axis=0) + T[:3, 3]
            R = yaw_matrix(rng.normal(0.0, noise.part_yaw_deg) if noise.part_yaw_deg > 0 else 0.0)
            D = np.eye(4)
            D[:3, :3] = R
            D[:3, 3] = centre - R @ centre
            if noise.part_pos_m > 0:
                D[:2, 3] += rng.normal(0.0, noise.part_pos_m, 2)
            T = D @ T
        out[inst] = T
    return out


def mating_pairs(kit: SimKit) -> list[tuple[str, str]]:
    """Pairs of instances (a < b) whose types mate somewhere in the target assembly."""
    kinds = {frozenset((kit.instances[a[0]], kit.instances[b[0]])) for a, b in kit.matings}
    insts = [i for i, _ in kit.order]
    out = []
    for i, a in enumerate(insts):
        for b in insts[i + 1:]:
            if frozenset((kit.instances[a], kit.instances[b])) in kinds:
                out.append(tuple(sorted((a, b))))
    return out


def build_scene(kit: SimKit, robots, noise: Noise = Noise(), seed: int = 0, layout: Layout = Layout(),
                add_robot=None) -> Scene:
    """The scene spec. `robots`: [(name, (x, y, yaw_deg) or None)]; `add_robot(spec, prefix, start,
    part_bodies) -> (names, holds)` adds one robot model (ikeabot.sim.crew.add_robot by default)."""
    if add_robot is None:
        from .crew import add_robot
    rng = np.random.default_rng(seed)
    spec = mujoco.MjSpec()
    spec.modelname = "ikeabot"
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    # the constraint solver's matrices dense: MuJoCo's 'auto' picks sparse from 60 dofs on (the Lack scene
    # has 66, most of them parts that sleep); dense computes the same physics (to rounding: 1e-10 in a
    # velocity over a run's ticks) in 0.75-0.8x the solver's time (benchmarks/sim_options.py)
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    # island sleeping: a part at rest (velocities under opt.sleep_tolerance for 10 steps) leaves the
    # pipeline, with its floor contacts, until a contact with an awake body, an active weld to one
    # or a write wakes it (MuJoCo: computation/index.rst, Sleeping). Robots and their Torq tools have
    # actuators and never sleep; the welds the skills switch on wake what they join (tests/sim).
    spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.55, 0.55, 0.55]
    spec.stat.center = [0.0, -0.5, 0.3]
    spec.stat.extent = 3.0
    world = spec.worldbody
    tex = spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                           rgb1=[0.32, 0.34, 0.36], rgb2=[0.26, 0.28, 0.30], width=512, height=512)
    spec.add_material(name="floor", textures=["", "grid"], texrepeat=[8, 8], reflectance=0.05)
    del tex
    world.add_light(name="sun", pos=[0, -1, 4], dir=[0, 0.25, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, diffuse=[0.8, 0.8, 0.8])
    world.add_light(name="fill", pos=[2, 2, 3], dir=[-0.5, -0.5, -1], diffuse=[0.3, 0.3, 0.3])
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[6, 6, 0.05], material="floor",
                   friction=list(FRICTION), contype=FLOOR_CONTYPE, conaffinity=FLOOR_CONAFFINITY)
    given = [tuple(p) for _, p in robots if p is not None and any(abs(float(x)) > 1e-12 for x in p)]
    side = 1 if given and np.mean([p[1] for p in given]) < 0 else -1  # parts away from where robots wait
    layout = replace(layout, **dict(kit.layout))  # the kit's own `layout:` (ikeabot.sim.kit)
    nominal = start_layout(kit, layout, side)
    platform = None
    if layout.platform:
        c = kit.part(kit.base).corners() @ nominal[kit.base][:3, :3].T + nominal[kit.base][:3, 3]
        half = (c.max(axis=0) - c.min(axis=0))[:2] / 2 * 0.8
        platform = "platform"
        world.add_geom(name=platform, type=mujoco.mjtGeom.mjGEOM_BOX,
                       size=[half[0], half[1], layout.platform_height / 2],
                       pos=[0, 0, layout.platform_height / 2], rgba=[0.3, 0.3, 0.35, 1], friction=list(FRICTION),
                       contype=FLOOR_CONTYPE, conaffinity=FLOOR_CONAFFINITY)
    if layout.support is not None:  # a fixed body (no joint), colliding as the floor does
        sup = layout.support
        body = world.add_body(name=SUPPORT_BODY, pos=[sup.at[0], sup.at[1], sup.height / 2],
                              quat=quat_of(yaw_matrix(sup.yaw_deg)).tolist())
        body.add_geom(name=SUPPORT_BODY, type=mujoco.mjtGeom.mjGEOM_BOX, size=(np.asarray(sup.size) / 2).tolist(),
                      rgba=[0.35, 0.4, 0.45, 1], friction=list(FRICTION), contype=FLOOR_CONTYPE,
                      conaffinity=FLOOR_CONAFFINITY)
    start = noisy_start(kit, nominal, noise, rng)
    part_body, hole_sites, hole_offsets = {}, {}, {}
    colours = {t: PART_RGBA[k % len(PART_RGBA)] for k, t in enumerate(dict.fromkeys(t for _, t in kit.order))}
    for inst, t in kit.order:
        part = kit.part(inst)
        name = f"part:{inst}"
        part_body[inst] = name
        T = start[inst]
        body = world.add_body(name=name, pos=T[:3, 3].tolist(), quat=quat_of(T[:3, :3]).tolist())
        body.add_freejoint(name=name)
        density = part.mass / max(part.volume(), 1e-12)
        for k, g in enumerate(part.geoms):
            kw = dict(name=f"{name}:{k}", pos=g.pose[:3, 3].tolist(), quat=quat_of(g.pose[:3, :3]).tolist(),
                      density=density, rgba=list(colours[t]), friction=list(FRICTION), condim=4,
                      contype=PART_CONTYPE, conaffinity=PART_CONAFFINITY)
            if g.kind == "box":
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=(np.asarray(g.size) / 2).tolist(), **kw)
            elif g.kind == "cylinder":
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[g.size[0], g.size[1] / 2, 0], **kw)
            else:
                mesh = f"mesh:{inst}:{k}"
                spec.add_mesh(name=mesh, uservert=np.asarray(g.vertices, float).reshape(-1).tolist(),
                              userface=np.asarray(g.faces, int).reshape(-1).tolist())
                body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh, **kw)
        for k, h in enumerate(part.holes):
            off = rng.normal(0.0, noise.hole_pos_m, 3) if noise.hole_pos_m > 0 else np.zeros(3)
            axis = np.asarray(h.direction, float) / np.linalg.norm(h.direction)
            off = off - float(off @ axis) * axis  # drilled off in its face's plane: the mouth stays on the face
            hole_offsets[(inst, k)] = off
            site = f"hole:{inst}:{k}"
            hole_sites[(inst, k)] = site
            body.add_site(name=site, pos=(np.asarray(h.position, float) + off).tolist(),
                          quat=quat_of(rotation_between(np.array([0.0, 0.0, 1.0]), np.asarray(h.direction, float))).tolist(),
                          size=[max(h.diameter / 2, 0.003), 0, 0], rgba=[0.9, 0.2, 0.2, 1], group=3)
    mate_welds = {}
    for a, b in mating_pairs(kit):
        name = f"mate:{a}:{b}"
        mate_welds[frozenset((a, b))] = name
        spec.add_equality(name=name, type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
                          name1=part_body[a], name2=part_body[b], active=False,
                          solref=list(WELD_SOLREF), solimp=list(WELD_SOLIMP))
    names = [n for n, _ in robots]
    defaults = default_robot_starts(names, kit)
    placed = []
    for k, (name, pose) in enumerate(robots):
        has = pose is not None and any(abs(float(x)) > 1e-12 for x in pose)  # (0, 0, 0): the team file's default
        pose = tuple(float(x) for x in (pose if has else defaults[k]))
        prefix = re.sub(r"[^A-Za-z0-9_]+", "_", name).strip("_") + "/"
        names_, holds = add_robot(spec, prefix, pose, list(part_body.values()))
        placed.append((name, prefix, pose, names_, holds))
    return Scene(spec, part_body, start, hole_sites, hole_offsets, mate_welds, tuple(placed), platform,
                 layout.support)
