"""Verification from physics: read the assembled state back from the simulation and judge it.

Nothing here trusts the dispatcher's symbolic state for what physics can tell:

- *joined holes*: a pair of holes is joined when the weld between their parts is active (the
  screwing skill switched it on) AND the two true hole sites agree geometrically (within
  `Tolerances.hole_m` and their inward axes opposite within `hole_deg`) at the end;
- *orientation*: a part with a re-orientation property (`upside_down`, `on_its_side`) has it True
  unless its up axis (the assembly's `rest_up`, in the part's frame) is within `upright_deg` of
  vertical;
- *held*: a robot's `…holding` is the part its grasp weld holds, if any; a part is `carried` while
  held and `installed` when it is joined to the base part;
- the blueprint's goals are evaluated on that state with abpl's reference semantics (every
  binding of a goal's roots searched, conditions tested with `abpl.ir.evaluate.holds`).

Besides the goals: every part's position and angle error against `assembly.json` (after the best
assignment of identical parts to target places, relative to the base part); the base part upright;
standing on its feet (the parts lowest in the target resting pose touch the floor or platform,
nothing else does); nothing dropped (every part joined to the base, none still held); nothing
moving after `stable_s` of settling.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from abpl.ir.evaluate import distinct_ok, holds, symbol_members
from abpl.ir.model import Program, Root

from .kit import SimKit
from .mapping import Mapping
from .symmetry import angle_error_deg, symmetries


@dataclass(frozen=True)
class Tolerances:
    hole_m: float = 0.004  # hole sites of a joined pair this close ...
    hole_deg: float = 5.0  # ... with their axes opposite within this
    position_m: float = 0.02  # a part this far from its target place fails
    upright_deg: float = 5.0
    floor_m: float = 0.006  # a foot this close to the floor touches it
    stable_s: float = 1.0
    drift_m: float = 0.005


@dataclass
class Check:
    name: str
    ok: bool
    detail: str

    def to_json(self) -> dict:
        return {"name": self.name, "ok": self.ok, "detail": self.detail}


@dataclass
class Verdict:
    goal_met: bool
    checks: list[Check]
    parts: dict  # instance -> {"pos_error_m", "angle_error_deg", "place"}
    joined: list  # [((inst, hole), (inst, hole))] read from physics
    state: tuple = field(repr=False, default=())

    @property
    def ok(self) -> bool:
        return self.goal_met and all(c.ok for c in self.checks)

    def failures(self) -> list[str]:
        out = [] if self.goal_met else ["goal not met"]
        return out + [f"{c.name}: {c.detail}" for c in self.checks if not c.ok]


# ------------------------------------------------------------------ reading physics
def joined_holes(world, kit: SimKit, tol: Tolerances) -> list[tuple[tuple[str, int], tuple[str, int]]]:
    out = []
    cos = np.cos(np.radians(tol.hole_deg))
    for a, b in world.active_joins():
        for ha in range(len(kit.part(a).holes)):
            pa, da = world.hole_frame(a, ha)
            for hb in range(len(kit.part(b).holes)):
                pb, db = world.hole_frame(b, hb)
                if np.linalg.norm(pa - pb) <= tol.hole_m and float(np.dot(da, db)) <= -cos:
                    out.append(((a, ha), (b, hb)))
    return out


def is_upright(world, kit: SimKit, inst: str, tol: Tolerances) -> tuple[bool, float]:
    up = world.pose(inst)[:3, :3] @ part_up_axis(kit, inst)
    tilt = float(np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0))))
    return tilt <= tol.upright_deg, tilt


def part_up_axis(kit: SimKit, inst: str) -> np.ndarray:
    """World up of the assembled furniture at rest, in the part's own frame."""
    if inst == kit.base:
        return kit.up_axis()
    up = kit.up_axis()  # in the base frame
    rel = np.linalg.inv(kit.poses[kit.base]) @ kit.poses[inst]
    return rel[:3, :3].T @ up


def physical_state(program: Program, mapping: Mapping, kit: SimKit, world, crew, fallback: tuple,
                   tol: Tolerances) -> tuple[tuple, list]:
    """The program's state as physics has it; variables physics cannot tell keep `fallback`."""
    state = list(fallback)
    joined = joined_holes(world, kit, tol)
    partner = {}
    for x, y in joined:
        partner[x], partner[y] = y, x
    for spot, hole in mapping.spot_of.items():
        v = program.var_of(spot, "attached_to")
        other = partner.get(hole)
        state[v] = mapping.spot_at.get(other) if other is not None else None
    base_cluster = world.cluster(kit.base)
    held = crew.held_parts() if crew is not None else {}
    held_by = {}
    for robot, inst in held.items():
        held_by[inst] = robot
    for obj, inst in mapping.part_of.items():
        for prop in mapping.flip_props:
            v = program.var_of(obj, prop)
            if v is not None:
                state[v] = not is_upright(world, kit, inst, tol)[0]
        v = program.var_of(obj, "installed")
        if v is not None:
            state[v] = inst in base_cluster
        v = program.var_of(obj, "carried")
        if v is not None:
            state[v] = inst in held_by
    for var in program.variables:
        if var.prop == "holding":
            robot = mapping.robot_of(program, var.object)
            if robot is not None:
                inst = held.get(mapping.robots[robot])
                state[var.id] = mapping.object_of.get(inst) if inst is not None else None
    return tuple(state), joined


# ------------------------------------------------------------------ goals
def goal_holds(program: Program, goal, state: tuple) -> bool:
    """Some binding of the goal's roots satisfies every condition (depth first, each condition
    tested as soon as its roots are bound)."""
    roots = goal.roots()
    position = {r: i for i, r in enumerate(roots)}
    ready: dict[int, list] = {}
    for cond in goal.pre:
        needed = [position[r] for r in _roots(cond) if r in position]
        ready.setdefault(max(needed, default=-1), []).append(cond)

    def ok(i, b):
        return all(holds(program, c, b, state) for c in ready.get(i, ()))

    def extend(i, b) -> bool:
        if i == len(roots):
            return True
        root = roots[i]
        if root.kind == "param":
            cands = program.objects_of_type(goal.params[root.index].type)
        else:
            cands = symbol_members(program, goal.symbols[root.index], b)
        for o in cands:
            b[root] = o
            if distinct_ok(goal, b) and ok(i, b) and extend(i + 1, b):
                return True
            del b[root]
        return False

    return ok(-1, {}) and extend(0, {})


def _roots(cond) -> set:
    out = set()
    for term in (cond.left, cond.right):
        obj = getattr(term, "obj", term)
        root = getattr(obj, "root", None)
        if root is not None and root.kind != "world":
            out.add(root)
    return out


# ------------------------------------------------------------------ geometry against the target
def part_errors(world, kit: SimKit) -> dict:
    """Per instance: position and angle error against its target place relative to the base part,
    identical parts assigned to the places they fit best (Hungarian assignment per type). The angle
    is the least over the part's own symmetry turns (a square leg turned 90° about its axis by the
    screwing is where it belongs: ikeabot/sim/symmetry.py)."""
    from scipy.optimize import linear_sum_assignment

    base_now = world.pose(kit.base)
    base_target = kit.poses[kit.base]
    out = {kit.base: {"pos_error_m": 0.0, "angle_error_deg": 0.0, "place": kit.base}}
    by_type: dict[str, list[str]] = {}
    for inst, t in kit.order:
        if inst != kit.base:
            by_type.setdefault(t, []).append(inst)
    for t, insts in by_type.items():
        places = list(insts)
        rel_now = {i: np.linalg.inv(base_now) @ world.pose(i) for i in insts}
        rel_target = {p: np.linalg.inv(base_target) @ kit.poses[p] for p in places}
        centre = kit.types[t].corners().mean(axis=0)
        syms = symmetries(kit.types[t])
        cost = np.zeros((len(insts), len(places)))
        for r, i in enumerate(insts):
            ci = rel_now[i][:3, :3] @ centre + rel_now[i][:3, 3]
            for c, p in enumerate(places):
                cp = rel_target[p][:3, :3] @ centre + rel_target[p][:3, 3]
                cost[r, c] = np.linalg.norm(ci - cp)
        rows, cols = linear_sum_assignment(cost)
        for r, c in zip(rows, cols):
            i, p = insts[r], places[c]
            da = angle_error_deg(rel_target[p][:3, :3], rel_now[i][:3, :3], syms)
            out[i] = {"pos_error_m": round(float(cost[r, c]), 6), "angle_error_deg": round(da, 3), "place": p}
    return out


def feet(kit: SimKit, margin: float = 0.005) -> list[str]:
    """The parts lowest in the target resting pose (what stands on the floor)."""
    up = kit.rest_up if kit.rest_up is not None else kit.poses[kit.base][:3, :3] @ kit.up_axis()
    heights = {i: float(np.min((kit.part(i).corners() @ kit.poses[i][:3, :3].T + kit.poses[i][:3, 3]) @ up))
               for i in kit.instances}
    low = min(heights.values())
    return sorted(i for i, h in heights.items() if h <= low + margin)


def verify(program: Program, mapping: Mapping, kit: SimKit, world, crew, fallback: tuple,
           tol: Tolerances = Tolerances(), settle=None) -> Verdict:
    """Judge the final physical state. `settle(seconds)` runs physics on (robots holding still)."""
    state, joined = physical_state(program, mapping, kit, world, crew, fallback, tol)
    goal_met = all(goal_holds(program, g, state) for g in program.goals)
    checks = []
    errors = part_errors(world, kit)
    far = [f"{i} {e['pos_error_m'] * 1000:.0f} mm from {e['place']}'s place" for i, e in errors.items()
           if e["pos_error_m"] > tol.position_m]
    worst = max(errors.values(), key=lambda e: e["pos_error_m"])
    checks.append(Check("parts in place", not far, "; ".join(far) if far else
                        f"every part within {tol.position_m * 1000:.0f} mm of its place (worst "
                        f"{worst['pos_error_m'] * 1000:.1f} mm)"))
    up, tilt = is_upright(world, kit, kit.base, tol)
    checks.append(Check("upright", up, f"{kit.base}'s up axis is {tilt:.1f}° from vertical"))
    cluster = world.cluster(kit.base)
    loose = sorted(set(kit.instances) - cluster)
    held = crew.held_parts() if crew is not None else {}
    problems = [f"{i} is not joined to {kit.base}" for i in loose] + [f"{r} still holds {i}" for r, i in held.items()]
    checks.append(Check("nothing dropped", not problems, "; ".join(problems) if problems else
                        f"all {len(kit.instances)} parts joined to {kit.base}"))
    touching = _touching(world, tol.floor_m)
    want = feet(kit)
    missing = [i for i in want if i not in touching]
    extra = sorted(i for i in touching if i not in want and i in cluster)
    checks.append(Check("on its feet", not missing and not extra,
                        f"{len(want) - len(missing)} of {len(want)} feet ({', '.join(want)}) on the ground"
                        + (f"; not touching: {', '.join(missing)}" if missing else "")
                        + (f"; also touching: {', '.join(extra)}" if extra else "")))
    if settle is not None:
        before = {i: world.pose(i)[:3, 3].copy() for i in cluster}
        settle(tol.stable_s)
        drift = max(float(np.linalg.norm(world.pose(i)[:3, 3] - before[i])) for i in cluster)
        checks.append(Check("stable", drift <= tol.drift_m,
                            f"over {tol.stable_s:g} s the assembly moved {drift * 1000:.1f} mm"))
    return Verdict(goal_met, checks, {i: {k: v for k, v in e.items()} for i, e in sorted(errors.items())},
                   joined, state)


def _touching(world, margin: float) -> set[str]:
    """Parts whose lowest point is within `margin` of what supports it (the floor, or the platform
    where a point is above it). Geometric, so parts asleep in MuJoCo's island sleeping count too."""
    import mujoco

    top, lo, hi = 0.0, None, None
    g = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_GEOM, "platform")
    if g >= 0:
        c, h = world.model.geom_pos[g], world.model.geom_size[g]
        top, lo, hi = c[2] + h[2], c[:2] - h[:2], c[:2] + h[:2]
    out = set()
    for inst in world.body:
        p = world.corners([inst])
        ground = np.zeros(len(p))
        if lo is not None:
            over = np.all((p[:, :2] >= lo) & (p[:, :2] <= hi), axis=1)
            ground[over] = top
        if np.any(p[:, 2] - ground <= margin):
            out.add(inst)
    return out
