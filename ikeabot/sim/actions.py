"""From a Task (ikeabot.sim.tasks) to the robots' action state machine (ikeabot.sim.skills.actions).

The skills take plain data — robot handles, body ids, weld names, hole frames in a part's own
frame — and this module supplies it from the kit and the scene:

- grasps: chosen from the part's geometry as it lies (ikeabot.sim.grasps): a pair of opposite faces
  with a horizontal normal that the fingers span, from above — a leg across its narrow side 30 % of
  its length from its attachment hole, the tcp's x axis along that hole's axis (pointing at the
  hole's end, so it is presented standing on it), a panel standing on an edge across its thickness;
  none fits: the step fails with cause `cannot grasp` saying why;
- hand-off station: on that hole's axis, 30 mm short of the part's free end, where
  the taker's Torq ring (an assembly robot) or gripper takes it;
- beliefs and truth: the skills aim at the holes of the part files, each target hole seen with the
  trial's localisation error (`Noise.localization_m`) and each grasp off by `Noise.grasp_offset_m`;
  the screw is captured (or misses) by the TRUE holes (part file + `Noise.hole_pos_m`, the scene's
  hole sites);
- obstacles: every part body (the skills ignore the one being handled); other robots: every other
  robot of the team, for reciprocal avoidance.

- attach: a part whose place, mated to the target where the target is now, lies in the floor fails
  at once with cause `blocked` (no robot can put it there);
- fasten: a screw into a joint between two installed parts (skills.fasten), driven along the
  joint's axis through the thinner part (`screw_entry`), with the tool taken first if it is docked.

A task the robots have no skill for gives a failing action with cause `no skill` and says which.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .skills.status import Skill, Status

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


def _attach_hole(ex, inst: str) -> int:
    """The hole of `inst` by which it joins the assembly: the first hole it mates with in the target."""
    kit = ex.kit
    for a, b in kit.matings:
        for (i, h), _ in ((a, b), (b, a)):
            if i == inst:
                return h
    return 0


def grasp_spec(ex, inst: str, rng):
    """Where and how the fingers close on `inst` as it lies now (ikeabot.sim.grasps), or a Refusal
    with cause `cannot grasp` when no pair of its faces fits the gripper."""
    from .grasps import Gripper, NoGrasp, choose
    from .skills.actions import GraspSpec

    part = ex.kit.part(inst)
    hole = part.holes[_attach_hole(ex, inst)] if part.holes else None
    floor = _floor_under(ex, inst)
    g = choose(part, ex.world.pose(inst), Gripper.youbot(), hole, floor_z=floor, along_hole=GRASP_AT)
    if isinstance(g, NoGrasp):
        return Refusal("cannot grasp", f"{inst}: {g.reason}")
    point, x = np.array(g.point), np.array(g.x_axis)
    if ex.noise.grasp_offset_m > 0:
        point = point + rng.normal(0.0, ex.noise.grasp_offset_m) * -x  # along the part, as it lies
    return GraspSpec(tuple(point), tuple(x))


def _floor_under(ex, inst: str) -> float:
    """The height of what the part rests on: the platform under the base part, else the floor."""
    if ex.scene.platform is not None and inst == ex.kit.base:
        return float(ex.world.model.geom_size[ex.world.model.geom(ex.scene.platform).id][2] * 2)
    return 0.0


def _place_below_floor(ex, part: str, ph: int, target: str, th: int):
    """A Refusal when the part, mated to the target where the target is now, would be inside the floor
    (the chair's seat under a back standing on the floor): no robot can put it there."""
    from .kit import mate_pose

    T = ex.world.pose(target) @ mate_pose(ex.kit.part(target), th, ex.kit.part(part), ph)
    pts = ex.kit.part(part).corners() @ T[:3, :3].T + T[:3, 3]
    depth = -float(pts[:, 2].min())
    if depth > 0.005:
        return Refusal("blocked", f"{part}'s place on {target} is {depth * 1000:.0f} mm below the floor "
                                  f"(the assembly would have to be raised or turned over first)")
    return None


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
        below = _place_below_floor(ex, part, ph, target, th)
        if below is not None:
            return below
        return A.attach(crew.handle(robot), body[part], believed_hole(ex, part, ph, rng, False), body[target],
                        believed_hole(ex, target, th, rng, True), joint,
                        crew.holds[robot].ring[ex.scene.part_body[part]], obstacles, others(robot),
                        true_part_hole=true_hole(ex, part, ph), true_target_hole=true_hole(ex, target, th))
    if task.kind == "fasten":
        return _fasten(task, ex, A, obstacles, others)
    if task.kind == "tool_undock":
        return A.tool_undock(crew.handle(task.robots[0]))
    if task.kind == "tool_dock":
        return A.tool_dock(crew.handle(task.robots[0]))
    if task.kind == "flip":
        return _flip(task, ex, A)
    return Refusal("no skill", f"the robots have no skill for {task.kind} ({task.text()})")


MAX_SCREW_THROUGH = 0.06  # m of a part a screw is driven through to reach a joint (longer: no such screw)
FASTEN_REACH_LEVEL = 0.5  # m: the entry ahead of the base centre for a level screw (the ring's axis toward the robot)
FASTEN_REACH_DOWN = 0.64  # m: the same for a screw going down (as for screwing a leg in)


def screw_entry(ex, part: str, ph: int, target: str, th: int):
    """Where a screw joining hole `ph` of `part` and hole `th` of `target` goes in: (instance it goes
    through first, entry point and direction in that part's frame, mm of it passed through), or a
    Refusal. The screw runs along the joint's axis through the thinner of the two parts into the
    other (the joint between a seat and a post: through the seat); both holes from the part files."""
    options = []
    for outer, oh, inner, ih in ((part, ph, target, th), (target, th, part, ph)):
        po = ex.kit.part(outer)
        hole = po.holes[oh]
        p, d = np.asarray(hole.position, float), -np.asarray(hole.direction, float)  # d: out of `outer` at the joint
        # the screw goes the other way, from `outer`'s far side to the joint and on into `inner`
        through = float(np.max((po.corners() - p) @ -d)) if len(po.corners()) else 0.0
        through = max(through, 0.0)
        options.append((through, outer, tuple(p - through * d), tuple(d)))
    options.sort()
    through, outer, entry, d = options[0]
    if through > MAX_SCREW_THROUGH:
        return Refusal("unreachable", f"a screw joining {part} and {target} there would pass through "
                                      f"{options[0][0] * 1000:.0f} mm of {options[0][1]} or "
                                      f"{options[1][0] * 1000:.0f} mm of {options[1][1]}")
    return outer, entry, d, through


def _fasten(task, ex, A, obstacles, others) -> Skill:
    """A screw driven with the Torq tool into a joint between two installed parts (skills.fasten):
    drive to face the entry, take the tool if it is docked, align, turn, fix, park."""
    from .skills import tool as toolmod
    from .skills.actions import Deferred, _world, drive_to, park
    from .skills.fasten import Fasten
    from .skills.status import Sequence

    crew, world, rng = ex.crew, ex.world, ex.rng
    (robot,) = task.robots
    (part, ph), (target, th) = task.holes
    joint = ex.scene.mate_welds.get(frozenset((part, target)))
    if joint is None:
        return Refusal("no skill", f"{part} and {target} do not mate in the target assembly")
    entry = screw_entry(ex, part, ph, target, th)
    if isinstance(entry, Skill):
        return entry
    outer, point, d, _ = entry
    r = crew.handle(robot)
    body = world.body
    seen = believed_hole(ex, target, th, rng, True)[0] - np.asarray(ex.kit.part(target).holes[th].position, float)
    T_out, T_tgt = world.pose(outer), world.pose(target)
    local_seen = T_out[:3, :3].T @ (T_tgt[:3, :3] @ seen)  # the localisation error, in the outer part's frame
    point = tuple(np.asarray(point) + local_seen)
    spot = lambda: _world(r, body[outer], point)  # noqa: E731
    d_world = T_out[:3, :3] @ np.asarray(d)
    level = abs(float(d_world[2])) < 0.5
    reach = FASTEN_REACH_LEVEL if level else FASTEN_REACH_DOWN
    headings = [float(np.arctan2(d_world[1], d_world[0]))] if level else None
    fasten = Fasten(r, (body[outer], point, d), body[part], believed_hole(ex, part, ph, rng, False)[:2], body[target],
                    believed_hole(ex, target, th, rng, False)[:2], joint, true_part_hole=true_hole(ex, part, ph),
                    true_target_hole=true_hole(ex, target, th))
    return Sequence(
        Deferred(lambda: Sequence() if toolmod.coupled(r) else toolmod.ToolUndock(r)),
        drive_to(r, spot, reach, obstacles, others(robot), headings=headings),
        fasten,
        park(r),
    )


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
