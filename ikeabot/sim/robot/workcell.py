"""A small world for the skills' tests and benchmark: a floor, box parts, youBots.

The kit scene of `ikeabot simulate` is built by ikeabot/sim/scene.py; this one only exists so the
robot and its skills can be exercised alone:

    cell = build(parts=[Part("leg", (0.4, 0.05, 0.05), (1.0, 0.0, 0.025))], robots=[(0, 0, 0)])
    cell.step()                      # one control period (CONTROL_DT) of physics, guarded
    cell.robots[0], cell.body("leg"), cell.guard.writes
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..scene import CONTROL_STEPS, TIMESTEP  # the kit scene's physics step and control rate
from . import youbot
from .handle import PhysicsGuard, RobotHandle

CONTROL_DT = CONTROL_STEPS * TIMESTEP  # skills tick every CONTROL_STEPS physics steps (50 Hz), as in the kit scene


@dataclass(frozen=True)
class Part:
    name: str
    size: tuple[float, float, float]  # full extents (m)
    pos: tuple[float, float, float]  # centre in the world
    yaw_deg: float = 0.0
    mass: float | None = None  # else density 500 kg/m³ (particle board)
    fixed: bool = False  # welded to the world (no free joint)
    euler_deg: tuple[float, float, float] | None = None  # full orientation instead of yaw
    extra: tuple = ()  # more boxes in the part frame: ((full size), (centre)), e.g. handles


@dataclass
class Cell:
    model: mujoco.MjModel
    data: mujoco.MjData
    robots: list[RobotHandle]
    holds: list[youbot.Holds]
    guard: PhysicsGuard
    joints: dict = field(default_factory=dict)  # (part a, part b) → weld name, inactive

    @property
    def t(self) -> float:
        return float(self.data.time)

    def step(self, dt: float = CONTROL_DT) -> None:
        self.guard.step(max(1, round(dt / self.model.opt.timestep)))

    def fork(self) -> "Cell":
        """An independent copy of this world as it is now (its own model, since welds edit eq_data),
        with new handles and a fresh guard: one state, two continuations (tests)."""
        import copy

        model = copy.deepcopy(self.model)
        data = mujoco.MjData(model)
        mujoco.mj_copyData(data, model, self.data)
        robots = [RobotHandle(model, data, r.names) for r in self.robots]
        return Cell(model, data, robots, self.holds, PhysicsGuard(model, data), self.joints)

    def body(self, name: str) -> int:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            raise KeyError(name)
        return i

    def run(self, skills, limit: float) -> list:
        """Tick every skill each control period until all are done or failed, or `limit` sim seconds."""
        statuses = [None] * len(skills)
        end = self.t + limit
        while self.t < end:
            for k, s in enumerate(skills):
                if statuses[k] is None or statuses[k].running:
                    statuses[k] = s.tick(self.t)
            if all(not st.running for st in statuses):
                break
            self.step()
        return statuses


def build(parts=(), robots=(), joints=()) -> Cell:
    """`robots`: start poses (x, y, yaw_deg); `joints`: (part a, part b) pairs that get an inactive weld."""
    spec = mujoco.MjSpec()
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10
    floor = spec.worldbody.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [5, 5, 0.05]
    floor.contype, floor.conaffinity = 2, 1
    light = spec.worldbody.add_light()
    light.pos = [0, 0, 3]
    light.dir = [0, 0, -1]
    for p in parts:
        b = spec.worldbody.add_body()
        b.name = p.name
        b.pos = list(p.pos)
        e = [math.radians(v) for v in (p.euler_deg or (0.0, 0.0, p.yaw_deg))]
        q = np.zeros(4)
        mujoco.mju_euler2Quat(q, np.array(e), "xyz")
        b.quat = list(q)
        if not p.fixed:
            b.add_freejoint(name=p.name)
        g = b.add_geom()
        g.name = p.name
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = [s / 2 for s in p.size]
        if p.mass is not None:
            g.mass = p.mass
        else:
            g.density = 500.0
        g.contype, g.conaffinity = 1, 2 | 4
        g.friction = [0.9, 0.005, 0.0001]
        g.rgba = [0.85, 0.8, 0.7, 1]
        for k, (size, pos) in enumerate(p.extra):
            e = b.add_geom()
            e.name = f"{p.name}_{k + 1}"
            e.type = mujoco.mjtGeom.mjGEOM_BOX
            e.size = [v / 2 for v in size]
            e.pos = list(pos)
            e.density = 500.0 if p.mass is None else 50.0
            e.contype, e.conaffinity = 1, 2 | 4
            e.rgba = [0.7, 0.6, 0.5, 1]
    names = [p.name for p in parts if not p.fixed]
    added = youbot.add_robots(spec, robots, names)
    joint_names = {}
    for a, b in joints:
        e = spec.add_equality()
        e.name = f"joint__{a}__{b}"
        e.type = mujoco.mjtEq.mjEQ_WELD
        e.objtype = mujoco.mjtObj.mjOBJ_BODY
        e.name1, e.name2 = a, b
        e.active = False
        e.solref = [0.004, 1]
        e.solimp = [0.99, 0.999, 0.001, 0.5, 2]
        joint_names[(a, b)] = e.name
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    handles = [RobotHandle(model, data, n) for n, _ in added]
    for h in handles:  # servo setpoints = where the joints are (nothing moves at t = 0)
        h.set_arm(h.arm_q())
    return Cell(model, data, handles, [hd for _, hd in added], PhysicsGuard(model, data), joint_names)
