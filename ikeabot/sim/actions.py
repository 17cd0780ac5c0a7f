"""From a Task (ikeabot.sim.tasks) to the robots' action state machine (ikeabot.sim.skills.actions).

The skills take plain data — robot handles, body ids, weld names, hole frames in a part's own
frame — and this module supplies it from the kit and the scene:

- grasps: a part is gripped 30 % of its length from its attachment hole, 20 mm under its top face
  as it lies, the tcp's x axis along the axis of that hole (pointing at the hole's end, so it is
  presented standing on it), as in the skills' own tests; the fingers close across its narrower horizontal side, which must fit the gripper's
  largest gap (else the step fails with cause `cannot grasp`);
- hand-off station: on that hole's axis, 30 mm short of the part's free end, where
  the taker's Torq ring (an assembly robot) or gripper takes it;
- beliefs and truth: the skills aim at the holes of the part files, each target hole seen with the
  trial's localisation error (`Noise.localization_m`) and each grasp off by `Noise.grasp_offset_m`;
  the screw is captured (or misses) by the TRUE holes (part file + `Noise.hole_pos_m`, the scene's
  hole sites);
- obstacles: every part body (the skills ignore the one being handled); other robots: every other
  robot of the team, for reciprocal avoidance.

A task the robots have no skill for gives a failing action with cause `no skill` and says which.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .skills.status import Skill, Status

PAD_DEPTH = 0.02  # m: how far below a part's top face the middle of the pads closes
GRASP_AT = 0.3  # the grasp's distance from the attachment hole, as a fraction of the part's length
STATION_FROM_END = 0.03  # m: the hand-off station short of the part's free end



@dataclass
class Refusal(Skill):
    """An action that fails at once with a cause of the simulator's own (not a skill's)."""

    cause: str
    detail: str

    def __post_init__(self):
        super().__init__()

    def step(self, t, dt):
        return Status("failed", self.cause, self.detail)


def _max_gap() -> float:
    from .robot import youbot

    return youbot.FINGER_GAP0 + 2 * youbot.FINGER_TRAVEL


def _attach_hole(ex, inst: str) -> int:
    """The hole of `inst` by which it joins the assembly: the first hole it mates with in the target."""
    kit = ex.kit
    for a, b in kit.matings:
        for (i, h), _ in ((a, b), (b, a)):
            if i == inst:
                return h
    return 0


def grasp_spec(ex, inst: str, rng):
    """Where and how the fingers close on `inst`, or a Refusal."""
    from .skills.actions import GraspSpec

    part = ex.kit.part(inst)
    c = part.corners()
    lo, hi = c.min(axis=0), c.max(axis=0)
    hole = part.holes[_attach_hole(ex, inst)] if part.holes else None
    axis = np.asarray(hole.direction, float) if hole is not None else np.array([1.0, 0.0, 0.0])
    horizontal = np.array([axis[0], axis[1], 0.0])
    if np.linalg.norm(horizontal) < 1e-6:  # the hole points up or down as the part lies: grip along x
        horizontal = np.array([1.0, 0.0, 0.0])
    horizontal /= np.linalg.norm(horizontal)
    across = np.array([-horizontal[1], horizontal[0], 0.0])
    width = float(np.ptp(c @ across))
    if width > _max_gap() - 0.004:
        return Refusal("cannot grasp", f"{inst} is {width * 1000:.0f} mm across where the fingers close; the "
                                       f"youBot gripper opens {_max_gap() * 1000:.0f} mm")
    # along the hole's axis, GRASP_AT of the length from the hole (the other end stays free for the
    # Torq ring); the pads (the tcp) PAD_DEPTH under the top face, the finger tips clear of the floor
    point = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, max(hi[2] - PAD_DEPTH, (lo[2] + hi[2]) / 2)])
    if hole is not None:
        hp = np.asarray(hole.position, float)
        length = float(np.max((c - hp) @ horizontal))
        along = hp + GRASP_AT * length * horizontal
        point[:2] = point[:2] + ((along[:2] - point[:2]) @ horizontal[:2]) * horizontal[:2]
    if ex.noise.grasp_offset_m > 0:
        point[:2] += rng.normal(0.0, ex.noise.grasp_offset_m) * horizontal[:2]
    return GraspSpec(tuple(point), tuple(-horizontal))


def station(ex, inst: str):
    """(station point, axis) in the part frame: where a taker takes the part, and the part's axis
    pointing from its attachment hole to its free end."""
    part = ex.kit.part(inst)
    hole = part.holes[_attach_hole(ex, inst)]
    p, a = np.asarray(hole.position, float), np.asarray(hole.direction, float)
    length = float(np.max((part.corners() - p) @ a))
    return tuple(p + max(0.5 * length, length - STATION_FROM_END) * a), tuple(a)


def believed_hole(ex, inst: str, k: int, rng, sensed: bool) -> tuple:
    """The hole as the robot believes it (part file; a sensed part with localisation error)."""
    h = ex.kit.part(inst).holes[k]
    p = np.asarray(h.position, float).copy()
    if sensed and ex.noise.localization_m > 0:
        p += rng.normal(0.0, ex.noise.localization_m, 3) * np.array([1.0, 1.0, 0.5])
    return (p, np.asarray(h.direction, float))


def true_hole(ex, inst: str, k: int) -> tuple:
    h = ex.kit.part(inst).holes[k]
    return (np.asarray(h.position, float) + ex.scene.hole_offsets[(inst, k)], np.asarray(h.direction, float))


def make_action(task, ex) -> Skill:
    from .skills import actions as A

    crew, world, rng = ex.crew, ex.world, ex.rng
    body = world.body
    obstacles = list(body.values())

    def others(*names):
        return [h for n, h in crew.handles.items() if n not in names]

    if task.kind == "pick_up":
        (robot,) = task.robots
        spec = grasp_spec(ex, task.part, rng)
        if isinstance(spec, Skill):
            return spec
        weld = crew.holds[robot].grip[ex.scene.part_body[task.part]]
        return A.pick_up(crew.handle(robot), body[task.part], spec, weld, obstacles, others(robot))
    if task.kind == "hand_off":
        giver, taker = task.robots
        pb = ex.scene.part_body[task.part]
        ring = crew.role(taker) == "assembly"
        taker_weld = (crew.holds[taker].ring if ring else crew.holds[taker].grip)[pb]
        st, axis = station(ex, task.part)
        return A.hand_off(crew.handle(giver), crew.handle(taker), body[task.part], crew.holds[giver].grip[pb],
                          taker_weld, st, axis, obstacles, with_ring=ring)
    if task.kind == "attach":
        (robot,) = task.robots
        (part, ph), (target, th) = task.holes
        joint = ex.scene.mate_welds.get(frozenset((part, target)))
        if joint is None:
            return Refusal("no skill", f"{part} and {target} do not mate in the target assembly")
        return A.attach(crew.handle(robot), body[part], believed_hole(ex, part, ph, rng, False), body[target],
                        believed_hole(ex, target, th, rng, True), joint,
                        crew.holds[robot].ring[ex.scene.part_body[part]], obstacles, others(robot),
                        true_part_hole=true_hole(ex, part, ph), true_target_hole=true_hole(ex, target, th))
    if task.kind == "tool_undock":
        return A.tool_undock(crew.handle(task.robots[0]))
    if task.kind == "tool_dock":
        return A.tool_dock(crew.handle(task.robots[0]))
    if task.kind == "flip":
        return _flip(task, ex, A)
    return Refusal("no skill", f"the robots have no skill for {task.kind} ({task.text()})")


FLIP_REACH = 0.635  # m: a robot's base centre short of its grasp point along the push direction
FLIP_GRIP_FROM_END = 0.2  # m: where on an upright part the fingers close, short of its free end


def _flip(task, ex, A) -> Skill:
    """The team turns the assembly over (Section VIII): each robot docks its Torq tool if it is
    coupled, drives up to its own upright part of the assembly (a leg of the upside-down table) on
    the near side, grasps it near the free end, then all turn the assembly together about the far
    bottom edge (skills.flip.Flip, 2 × 90° for upside down), let go and back off.

    The skills' own `actions.flip` grips every robot on one body; the parts a table is gripped by
    are several bodies (the legs welded to the top), so the grasps are composed here from the same
    skills, one per robot on its own part."""
    from .robot.handle import eq_id
    from .skills import tool as toolmod
    from .skills.actions import Deferred, _facing, _world, park
    from .skills.flip import Flip
    from .skills.grasp import Grasp, Open, Release
    from .skills.navigate import Navigate
    from .skills.reach import Goal, Reach
    from .skills.status import Parallel, Sequence

    crew, world = ex.crew, ex.world
    robots = [crew.handle(r) for r in task.robots]
    cluster = sorted(world.cluster(task.part) - {task.part})
    bodies = [world.body[task.part]] + [world.body[i] for i in cluster]
    pts = world.corners([task.part] + cluster)
    centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
    team = np.mean([h.base_pose()[:2] for h in robots], axis=0)
    d = np.array([centre[0] - team[0], centre[1] - team[1], 0.0])
    if np.linalg.norm(d) < 1e-6:
        d = np.array([1.0, 0.0, 0.0])
    d /= np.linalg.norm(d)
    segments = 2 if task.flip_prop == "upside_down" else 1
    # the upright parts, nearest the robots first, one per robot (spread across the push direction)
    upright = []
    for inst in cluster:
        T = world.pose(inst)
        part = ex.kit.part(inst)
        if not part.holes:
            continue
        hole = part.holes[_attach_hole(ex, inst)]
        a = T[:3, :3] @ np.asarray(hole.direction, float)
        if a[2] > 0.9:  # pointing up from its hole: a leg of the upside-down table
            p = np.asarray(hole.position, float)
            length = float(np.max((part.corners() - p) @ np.asarray(hole.direction, float)))
            local = p + (length - FLIP_GRIP_FROM_END) * np.asarray(hole.direction, float)
            w = T[:3, :3] @ local + T[:3, 3]
            upright.append((float(w[:2] @ d[:2]), inst, local))
    upright.sort()
    near = upright[:max(len(robots), 2)]
    side = np.array([-d[1], d[0], 0.0])
    near.sort(key=lambda x: float(_world_of(world, x[1], x[2])[:2] @ side[:2]))
    if len(near) < len(robots):
        return Refusal("no skill", f"the assembly has {len(near)} upright parts to grip; {len(robots)} robots flip it")
    # robots matched to grips across the push direction, as they stand
    order = sorted(range(len(robots)), key=lambda k: float(robots[k].base_pose()[:2] @ side[:2]))
    grips = [None] * len(robots)
    for rank, k in enumerate(order):
        grips[k] = near[rank if len(near) == len(robots) else round(rank * (len(near) - 1) / max(1, len(robots) - 1))]
    welds = [crew.holds[name].grip[ex.scene.part_body[g[1]]] for name, g in zip(task.robots, grips)]

    def approach(k, r):
        inst, local = grips[k][1], grips[k][2]
        body = world.body[inst]
        gp = lambda: _world(r, body, local)  # noqa: E731
        mates = [o for o in robots if o is not r]
        yaw = float(np.arctan2(d[1], d[0]))
        return Sequence(
            Deferred(lambda: toolmod.ToolDock(r) if toolmod.coupled(r) else Sequence()),
            Deferred(lambda: Navigate(r, (*(gp()[:2] - FLIP_REACH * d[:2]), yaw), obstacles=list(world.body.values()),
                                      others=mates, ignore=bodies, tol=0.004)),
            Open(r),
            Deferred(lambda: Reach(r, Goal(gp() - 0.08 * d, rot=_facing(r, gp())))),
            Deferred(lambda: Reach(r, Goal(gp(), rot=_facing(r, gp())), speed=0.04, tol=0.002)),
            Grasp(r, body, welds[k]),
        )

    def release(k, r):
        return Sequence(Release(r, welds[k]),
                        Deferred(lambda: Reach(r, Goal(r.tcp_pos() - 0.06 * r.tcp_mat()[:, 2], axis=r.tcp_mat()[:, 2]),
                                               whole_body=True, speed=0.08, tol=0.01, tol_deg=5.0)),
                        park(r))

    eqs = lambda: [eq_id(world.model, w) for w in welds]  # noqa: E731
    return Sequence(
        Parallel(*[approach(k, r) for k, r in enumerate(robots)]),
        Deferred(lambda: Flip(robots, bodies, d, welds=eqs(), segments=segments, timeout=60.0 * segments)),
        Parallel(*[release(k, r) for k, r in enumerate(robots)]),
    )


def _world_of(world, inst, local):
    T = world.pose(inst)
    return T[:3, :3] @ np.asarray(local, float) + T[:3, 3]
