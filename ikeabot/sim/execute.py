"""Executing a dispatched recipe in MuJoCo and checking the assembled result physically.

The dispatcher (ikeabot.dispatch) decides who does what and binds every
open argument; here each executed step, in order of completion, is replayed
on the symbolic state and its *effects* drive the physics:

- a robot's `…holding` becoming a part: the robot grasps it (a hand-off if
  another robot held it); becoming None: it lets go;
- an attachment spot's `attached_to` becoming another spot: the two parts are
  mated at those holes and welded;
- a part's `upside_down` (configurable) changing: the welded subassembly is
  flipped about a virtual hinge.

After every step the world settles for a short while. At the end the checks
are: every joined pair sits at its mated relative pose, the base part's up
axis points up, the parts joined to it (the legs) are the only ones on the
floor and each touches it, and nothing drifts over 2 s of simulation.

ABPL objects map to kit instances by name: `leg[2]` → `leg_2`, `table_top` →
`table_top`; a part's attachment spots (sub-objects with an `attached_to`
property), in declaration order, are its holes 0, 1, ….
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import mujoco
import numpy as np

from abpl.ir.evaluate import apply_effects
from abpl.ir.model import Program

from .kit import KitError, SimKit
from .scene import build_scene
from .world import World

FLIP_PROPS = ("upside_down",)


@dataclass
class Check:
    name: str
    ok: bool
    detail: str

    def to_json(self) -> dict:
        return {"name": self.name, "ok": self.ok, "detail": self.detail}


@dataclass
class Tolerances:
    position_m: float = 0.005
    angle_deg: float = 2.0
    upright_deg: float = 5.0
    floor_m: float = 0.005
    drift_m: float = 0.005
    drift_deg: float = 1.0
    stable_s: float = 2.0
    settle_s: float = 0.25


@dataclass
class SimResult:
    ok: bool
    steps: list[dict] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    dispatch: object = None
    xml: str = ""
    report: str = ""  # the dispatcher's failure report, if the recipe cannot run
    world: World | None = None

    def to_json(self) -> dict:
        return {"ok": self.ok, "steps": self.steps, "checks": [c.to_json() for c in self.checks],
                "problems": self.problems, "report": self.report or None,
                "makespan": None if self.dispatch is None else self.dispatch.makespan}

    def render(self) -> str:
        lines = []
        for s in self.steps:
            lines.append(f"  step {s['step'] + 1}: {s['grounded']}")
            for op in s["physics"]:
                lines.append(f"      {op}")
        for c in self.checks:
            lines.append(f"{'ok  ' if c.ok else 'FAIL'} {c.name}: {c.detail}")
        lines.extend(self.problems)
        lines.append("simulation: " + ("assembled and standing" if self.ok else "FAILED"))
        return "\n".join(lines)


def instance_name(path: str) -> str:
    return re.sub(r"\[(\d+)\]", r"_\1", path)


class Mapping:
    """ABPL objects ↔ kit instances and holes."""

    def __init__(self, program: Program, kit: SimKit, robots):
        self.part_of: dict[int, str] = {}
        self.spot_of: dict[int, tuple[str, int]] = {}
        self.robots = {r: program.objects[r].path for r in robots}
        problems = []
        for o in program.objects[1:]:
            if "." in o.path or o.id in self.robots:
                continue
            name = instance_name(o.path)
            if name not in kit.instances:
                continue
            self.part_of[o.id] = name
            spots = [s for m in o.members for s in m.objects if program.var_of(s, "attached_to") is not None]
            holes = kit.part(name).holes
            if len(spots) > len(holes):
                problems.append(f"{o.path} has {len(spots)} attachment spots but kit part {name!r} has {len(holes)} holes")
            for k, s in enumerate(spots):
                self.spot_of[s] = (name, k)
        missing = sorted(set(kit.instances) - set(self.part_of.values()))
        if missing:
            problems.append(f"kit parts {', '.join(missing)} have no object in the blueprint "
                            f"(expected objects named like {', '.join(p.replace('_', '[', 1) + ']' if '_' in p else p for p in missing)})")
        if problems:
            raise KitError(problems)

    def robot_of(self, program: Program, obj: int) -> str | None:
        while obj is not None:
            if obj in self.robots:
                return self.robots[obj]
            obj = program.objects[obj].parent
        return None


def simulate(program: Program, kit: SimKit, dispatch_result=None, tolerances: Tolerances | None = None,
             flip_props=FLIP_PROPS) -> SimResult:
    from ikeabot.dispatch import dispatch
    from ikeabot.dispatch.allocate import Allocator

    tol = tolerances or Tolerances()
    result = dispatch_result or dispatch(program)
    alloc = Allocator(program)
    mapping = Mapping(program, kit, alloc.robots)
    base = kit.base()
    scene = build_scene(kit, [program.objects[r].path for r in alloc.robots], base)
    world = World(kit, scene)
    out = SimResult(False, dispatch=result, xml=scene.xml, world=world)
    world.settle(tol.settle_s)
    state = program.initial_state()
    for ex in sorted(result.timeline.executions, key=lambda e: (e.end, e.step)):
        action = program.action(ex.action)
        new = apply_effects(program, action, result.bindings[ex.step], state)
        before = len(world.log)
        _physics(program, mapping, world, state, new, ex, flip_props)
        world.settle(tol.settle_s)
        out.steps.append({"step": ex.step, "grounded": ex.grounded, "start": ex.start, "end": ex.end,
                          "physics": world.log[before:]})
        state = new
    if result.failure is not None:
        first = result.failure.first
        out.problems.append(f"the recipe stops at step {first.step + 1} `{first.text}`: {first.message}")
        out.report = result.failure.render()
        return out
    out.checks = check_assembly(program, mapping, world, state, base, tol)
    out.ok = all(c.ok for c in out.checks)
    return out


def _physics(program, mapping: Mapping, world: World, old, new, ex, flip_props) -> None:
    changed = [v for v in program.variables if old[v.id] != new[v.id]]
    grasps, releases, mates, flips = [], [], [], []
    for v in changed:
        robot = mapping.robot_of(program, v.object)
        if robot is not None and not v.type.is_bool:
            if new[v.id] in mapping.part_of:
                grasps.append((robot, mapping.part_of[new[v.id]]))
            if old[v.id] in mapping.part_of:
                releases.append((robot, mapping.part_of[old[v.id]]))
        elif v.object in mapping.spot_of and new[v.id] in mapping.spot_of:
            pair = frozenset((v.object, new[v.id]))
            if pair not in [p for p, _ in mates]:
                mates.append((pair, (mapping.spot_of[v.object], mapping.spot_of[new[v.id]])))
        elif v.type.is_bool and v.prop in flip_props and v.object in mapping.part_of:
            flips.append(mapping.part_of[v.object])
    for robot, part in grasps:
        world.grasp(robot, part)
    for _, ((a, ha), (b, hb)) in mates:
        world.mate(a, ha, b, hb)
    for robot, part in releases:
        if world.held.get(part) == robot:
            world.release(robot, part)
            world.log.append(f"{robot} lets go of {part}")
    for part in flips:
        world.flip(part, robots=ex.robots)


def _angle_deg(R: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))))


def check_assembly(program, mapping: Mapping, world: World, state, base: str, tol: Tolerances) -> list[Check]:
    checks = []
    # 1. mated relative poses, from the final symbolic state
    pairs = set()
    for v in program.variables:
        if v.object in mapping.spot_of and state[v.id] in mapping.spot_of:
            pairs.add(tuple(sorted((mapping.spot_of[v.object], mapping.spot_of[state[v.id]]))))
    worst_p, worst_a, bad = 0.0, 0.0, []
    for (a, ha), (b, hb) in sorted(pairs):
        want = world.relative_target(a, ha, b, hb)
        have = np.linalg.inv(world.pose(a)) @ world.pose(b)
        dp = float(np.linalg.norm(have[:3, 3] - want[:3, 3]))
        da = _angle_deg(want[:3, :3].T @ have[:3, :3])
        worst_p, worst_a = max(worst_p, dp), max(worst_a, da)
        if dp > tol.position_m or da > tol.angle_deg:
            bad.append(f"{b} at {a} hole {ha}: off by {dp * 1000:.1f} mm, {da:.2f}°")
    checks.append(Check("mated poses", bool(pairs) and not bad,
                        f"{len(pairs)} joints, worst {worst_p * 1000:.2f} mm / {worst_a:.3f}°" + ("; " + "; ".join(bad) if bad else "")
                        if pairs else "no parts are attached"))
    group = sorted(world.cluster(base))
    # 2. upright
    up = world.pose(base)[:3, :3] @ world.kit.up_axis(base)
    tilt = float(np.degrees(np.arccos(np.clip(up[2], -1, 1))))
    checks.append(Check("upright", tilt <= tol.upright_deg, f"{base}'s up axis is {tilt:.2f}° from vertical"))
    # 3. standing on its legs: only the joined parts touch the floor, each of them does
    legs = [i for i in group if i != base]
    low = {i: float(world.corners([i])[:, 2].min()) for i in group}
    touching = _floor_contacts(world)
    off = [i for i in legs if low[i] > tol.floor_m or i not in touching]
    checks.append(Check("on its legs", bool(legs) and not off and base not in touching and low[base] > tol.floor_m,
                        f"{len([i for i in legs if i in touching])} of {len(legs)} legs touch the floor "
                        f"(lowest points {', '.join(f'{i} {low[i] * 1000:.1f} mm' for i in legs)}); "
                        f"{base} {'touches' if base in touching else 'is'} {'the floor' if base in touching else f'{low[base]:.3f} m above it'}"))
    # 4. stable for a while
    before = {i: world.pose(i) for i in group}
    world.settle(tol.stable_s)
    drift = max(float(np.linalg.norm(world.pose(i)[:3, 3] - before[i][:3, 3])) for i in group)
    turn = max(_angle_deg(before[i][:3, :3].T @ world.pose(i)[:3, :3]) for i in group)
    checks.append(Check("stable", drift <= tol.drift_m and turn <= tol.drift_deg,
                        f"over {tol.stable_s:g} s the assembly moved {drift * 1000:.2f} mm and turned {turn:.3f}°"))
    return checks


def _floor_contacts(world: World) -> set[str]:
    m, d = world.model, world.data
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    body_inst = {b: i for i, b in world.body.items()}
    out = set()
    for k in range(d.ncon):
        c = d.contact[k]
        if floor in (c.geom1, c.geom2):
            other = c.geom2 if c.geom1 == floor else c.geom1
            inst = body_inst.get(int(m.geom_bodyid[other]))
            if inst is not None and c.dist < 0.002:
                out.add(inst)
    return out
