"""From a Task (ikeabot.sim.tasks) to the robots' action state machine (ikeabot.sim.skills.actions).

The skills take plain data — robot handles, body ids, weld names, hole frames in a part's own
frame — and this module supplies it from the kit and the scene:

- grasps: chosen from the part's geometry as it lies (ikeabot.sim.grasps): a pair of opposite faces
  with a horizontal normal that the fingers span, from above — a leg across its narrow side 30 % of
  its length from its attachment hole, the tcp's x axis along that hole's axis (pointing at the
  hole's end, so it is presented standing on it), a panel standing on an edge across its thickness,
  by an upright edge with the approach slanted down in its plane (the steepest the pads hold: the
  wrist's load least);
  none fits: the step fails with cause `cannot grasp` saying why;
- hand-off station: on that hole's axis, 30 mm short of the part's free end, where
  the taker's Torq ring (an assembly robot) or gripper takes it (a panel: by its other upright edge,
  `hand_off_side`); a giver that brought the part to the
  taker then waits out of the way of every stance at the assembly the part goes into (`_wait_for`,
  skills.parking);
- beliefs and truth: the skills aim at the holes of the part files, each target hole seen with the
  trial's localisation error (`Noise.localization_m`) and each grasp off by `Noise.grasp_offset_m`;
  the screw is captured (or misses) by the TRUE holes (part file + `Noise.hole_pos_m`, the scene's
  hole sites);
- obstacles: every part body (the skills ignore the one being handled); other robots: every other
  robot of the team, for reciprocal avoidance.

- attach: a part whose place, mated to the target where the target is now, lies in the floor fails
  at once with cause `blocked` (no robot can put it there); a retried attach (the dispatcher's
  attempt 2, 3, ...: the first missed its hole) senses the target afresh and, on a miss, searches
  about the believed hole (skills.search: a spiral of probes, each felt for capture), and says in
  its detail where it was captured; the hand is first raised over the target part (`_over_the_assembly`)
  and the screw ends with the part square with its place (`twist_from_place`); a part held in the
  robot's gripper, not its Torq ring (a panel),
  is placed on its hole and fixed there (skills.place, `_place`);
- pick-up and flip: one that fails lets go of what it gripped (skills.recover.LetGo), so the world
  read back is one the step can be tried again from; a retried pick-up approaches the part from
  another side (60° or more from the approach that failed);
- fasten: a screw into a joint between two installed parts (skills.fasten), driven along the
  joint's axis through the thinner part (`screw_entry`), with the tool taken first if it is docked.

A task the robots have no skill for gives a failing action with cause `no skill` and says which.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .robot.handle import eq_id
from .skills.recover import LetGo
from .skills.status import Skill, Status

GRASP_AT = 0.3  # the grasp's distance from the attachment hole, as a fraction of the part's length
GRASP_AT_SHORT = 0.65  # the same for a short part (`ring_along`): near its free end, so its hole end hangs low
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


def obstacles_of(ex) -> list:
    """The bodies the bases drive around: every part, and the kit's support (a fixture) when it has one."""
    import mujoco

    from .scene import SUPPORT_BODY

    out = list(ex.world.body.values())
    if getattr(ex.scene, "support", None) is not None:
        out.append(mujoco.mj_name2id(ex.world.model, mujoco.mjtObj.mjOBJ_BODY, SUPPORT_BODY))
    return out


def support_for(ex, inst: str):
    """The kit's support (ikeabot.sim.scene.Support) when it serves `inst`'s type, else None."""
    sup = getattr(ex.scene, "support", None)
    return sup if sup is not None and ex.kit.instances[inst] in sup.serves else None


SET_WRIST = 0.48  # m: the highest the wrist of a hand slanted down sets a panel down from (0.535 straight up)
SET_CLEAR = 0.02  # m: a panel carried this far over the support's top before it is lowered onto it


def _attach_hole(ex, inst: str) -> int:
    """The hole of `inst` by which it joins the assembly: the first hole it mates with in the target."""
    kit = ex.kit
    for a, b in kit.matings:
        for (i, h), _ in ((a, b), (b, a)):
            if i == inst:
                return h
    return 0


def _grip_hole(ex, inst: str):
    """The Hole of `inst` a grasp is chosen about (its attachment hole), or None for a part without holes."""
    part = ex.kit.part(inst)
    return part.holes[_attach_hole(ex, inst)] if part.holes else None


def grasp_spec(ex, inst: str, rng):
    """Where and how the fingers close on `inst` as it lies now (an ikeabot.sim.grasps.Grasp, the
    trial's grasp offset added along the part), or a Refusal with cause `cannot grasp` when no pair
    of its faces fits the gripper."""
    import dataclasses

    from .grasps import Gripper, NoGrasp, choose

    part = ex.kit.part(inst)
    hole = _grip_hole(ex, inst)
    at = GRASP_AT_SHORT if ring_along(ex, inst) else GRASP_AT
    gripper = Gripper.youbot()
    sup = support_for(ex, inst)
    if sup is not None:  # to be set down on the support: taken lower on its edge, the wrist SET_WRIST up there
        gripper = dataclasses.replace(gripper,
                                      side_wrist_z=min(gripper.side_wrist_z, SET_WRIST - sup.height - SET_CLEAR))
    g = choose(part, ex.world.pose(inst), gripper, hole, along_hole=at, tilt_deg=None)  # on the floor
    if isinstance(g, NoGrasp):
        return Refusal("cannot grasp", f"{inst}: {g.reason}")
    if ex.noise.grasp_offset_m > 0:
        slip = np.cross(g.approach, g.closing)  # along the part, across the fingers
        point = np.array(g.point) + rng.normal(0.0, ex.noise.grasp_offset_m) * (-np.array(g.x_axis) if g.kind == "top"
                                                                                else slip)
        g = dataclasses.replace(g, point=tuple(point))
    return g


SIDE_REACH = 0.62  # m: an upright edge grasped ahead of the base centre (the hand level; 0.5-0.65 m reach at 0.25 m)
SIDE_PRE = 0.08  # m: the hand level this far short of the grasp before it closes in
SIDE_OUT, SIDE_BELOW = 0.05, 0.05  # m: a slanted hand this far short of and under the grasp before it goes onto it
SIDE_OUT_UP = 0.03  # m: a hand slanted up this far short of the grasp, at its height, before it goes onto it


def onto_edge(robot, part: int, grasp, weld: str, obstacles, others) -> Skill:
    """A robot's gripper onto an upright edge of a part (grasps.choose's "side" grasp) and closed on it:
    drive to face the edge along the approach; the hand level (tcp x down) SIDE_PRE short of it, in; or, for a
    grasp slanted down (`tilt_deg`: the wrist nearer the part's centre of mass), from the stance `side_reach`
    gives, the hand SIDE_OUT short of and SIDE_BELOW under the grasp (the way in along the slanted approach
    would take the wrist past A4's range), then onto it, the edge between the fingers; grasp. A grasp slanted
    UP (the wrist under the hand: a team's grip, `team_grip`) comes from a stance that puts the wrist
    WRIST_FROM_A2_UP from the shoulder (nearer, A4 reaches its range before the hand is slanted up enough), the
    hand SIDE_OUT_UP short of the grasp at its height, then in, both reaches whole-body (the arm reaches a grip
    slanted 30 deg up low on an edge only with the wrist 0.20-0.24 m ahead of the shoulder: the base is placed
    within that by the reach, not by the drive alone)."""
    from .robot.handle import body_pose
    from .skills.actions import Deferred, _facing, _world, close_on, drive_to
    from .skills.status import Sequence

    gp = lambda: _world(robot, part, grasp.point)  # noqa: E731

    def approach():
        return body_pose(robot.data, part)[:3, :3] @ np.asarray(grasp.approach, float)

    def heading():
        a = approach()
        return float(np.arctan2(a[1], a[0]))

    tilt = math.radians(grasp.tilt_deg)
    rot = lambda: slanted(_facing(robot, gp()), tilt)  # noqa: E731

    def pre():
        if tilt == 0:
            return gp() - SIDE_PRE * approach()
        a = approach()
        h = np.array([a[0], a[1], 0.0]) / np.hypot(a[0], a[1])
        if tilt < 0:
            return gp() - SIDE_OUT_UP * h
        return gp() - SIDE_OUT * h - [0.0, 0.0, SIDE_BELOW]

    def reach() -> float:
        if tilt == 0:
            return SIDE_REACH
        return side_reach(float(gp()[2]), tilt, WRIST_FROM_A2 if tilt > 0 else WRIST_FROM_A2_UP)

    return Sequence(
        Deferred(lambda: drive_to(robot, gp, reach(), obstacles, others, headings=[heading()])),
        *close_on(robot, part, weld, pre, gp, rot, whole_body=tilt < 0),
    )


def pick_up_side(robot, part: int, grasp, weld: str, obstacles, others):
    """A tall part (a panel standing on an edge) taken by an upright edge (`onto_edge`), then lifted: LIFT
    straight up for a level grasp, SIDE_LIFT for a slanted one (its wrist is high already)."""
    from .skills.actions import LIFT, Deferred
    from .skills.reach import Goal, Reach
    from .skills.status import Sequence

    level = grasp.tilt_deg == 0

    def lift():
        return Reach(robot, Goal(robot.tcp_pos() + [0, 0, LIFT if level else SIDE_LIFT], rot=robot.tcp_mat()),
                     speed=0.08 if level else 0.05, tol=0.01)

    return Sequence(onto_edge(robot, part, grasp, weld, obstacles, others), Deferred(lift))


SIDE_CARRY = 0.04  # m the taker raises a panel it took by an edge (its lower edge then clears a board lying flat)


def off_the_edge(robot) -> Skill:
    """The open hand that let go of an edge: down along the edge (between the fingers), then out along
    the approach, from where the hand is now."""
    from .skills.reach import Goal, Reach
    from .skills.status import Sequence

    R = robot.tcp_mat()
    a = R[:, 2]
    h = np.array([a[0], a[1], 0.0]) / max(np.hypot(a[0], a[1]), 1e-9)
    low = robot.tcp_pos() - [0.0, 0.0, SIDE_BELOW]
    return Sequence(Reach(robot, Goal(low, rot=R), speed=0.05, tol=0.01),
                    Reach(robot, Goal(low - SIDE_OUT * h, rot=R), speed=0.05, tol=0.01))


def hand_off_side(ex, giver_name: str, taker_name: str, inst: str, giver_weld: str, taker_weld: str,
                  obstacles) -> Skill:
    """A panel the giver holds by one upright edge (pick_up_side) taken by the taker's gripper on the other
    upright edge (grasps.choose, the edge the giver's hand is not on, slanted as steeply as the pads hold:
    the wrist's load least):
    the taker comes onto that edge (`onto_edge`) and grasps; the giver lets go, its open hand goes down
    off the edge and out, and parks; the taker raises the panel SIDE_CARRY."""
    from .grasps import Gripper, NoGrasp, choose
    from .skills.actions import Deferred, park
    from .skills.grasp import Release
    from .skills.reach import Goal, Reach
    from .skills.status import Sequence

    crew, world = ex.crew, ex.world
    giver, taker = crew.handle(giver_name), crew.handle(taker_name)
    body = world.body[inst]
    part = ex.kit.part(inst)
    hole = _grip_hole(ex, inst)

    def take():
        T = world.pose(inst)
        grips = [choose(part, T, Gripper.youbot(), hole, tilt_deg=None, edge=k) for k in (0, 1)]
        if any(isinstance(g, NoGrasp) or g.kind != "side" for g in grips):
            return Refusal("cannot grasp", f"{inst}: it has no second upright edge to take it by")
        # the edge the giver's hand is not on
        g = max(grips, key=lambda g: float(np.linalg.norm(T[:3, :3] @ np.asarray(g.point) + T[:3, 3] - giver.tcp_pos())))
        return onto_edge(taker, body, g, taker_weld, obstacles, [giver])

    def carry():
        return Reach(taker, Goal(taker.tcp_pos() + [0.0, 0.0, SIDE_CARRY], rot=taker.tcp_mat()), speed=0.05, tol=0.01)

    return Sequence(Deferred(take), Release(giver, giver_weld), Deferred(lambda: off_the_edge(giver)), park(giver),
                    Deferred(carry))


SIDE_LIFT = 0.06  # m: a panel lifted this far off the floor by a slanted edge grasp (the wrist is high already)
WRIST_FROM_A2 = 0.18  # m: the wrist (A4) this far from the shoulder (A2) at an edge grasp (0.585 m reach level)
WRIST_FROM_A2_UP = 0.26  # m: the same for a grasp slanted up with the wrist under the shoulder (benchmarks/panels.py
# --support: at 0.18 A4 is at its range before the hand is slanted 30 deg up)


def side_reach(z: float, tilt: float, wrist_from: float = WRIST_FROM_A2) -> float:
    """The grasp point's distance ahead of the base centre for an edge grasp at height `z` with the approach
    slanted `tilt` rad below the horizontal: the wrist `wrist_from` from the shoulder, in the arm's plane."""
    from .robot import youbot
    from .skills.actions import A1_AHEAD

    a2_ahead = A1_AHEAD + youbot.A2_OFFSET[0]
    dz = z + youbot.TCP_PAST_A4 * math.sin(tilt) - A2_HEIGHT
    return a2_ahead + math.sqrt(max(wrist_from ** 2 - dz ** 2, 0.0)) + youbot.TCP_PAST_A4 * math.cos(tilt)


A2_HEIGHT = 0.245  # m: the shoulder (A2) above the floor (docs: YOUBOT.md, 0.245-0.246)


def slanted(level: np.ndarray, tilt: float) -> np.ndarray:
    """A level tcp orientation (x down, z the approach) turned about its y axis so that the approach points
    `tilt` rad below the horizontal (negative: up); the tcp's x axis stays in the vertical plane."""
    c, s = math.cos(tilt), math.sin(tilt)
    x, y, z = level[:, 0], level[:, 1], level[:, 2]
    z2 = c * z + s * x  # x is straight down
    x2 = c * x - s * z
    return np.column_stack([x2, y, z2])


def _by_an_edge(ex, inst: str) -> bool:
    """Whether `inst`, as it is now, is held by an upright edge (grasps.choose gives a "side" grasp: a panel
    standing on an edge, too tall for the hand to come down on)."""
    from .grasps import Gripper, choose

    part = ex.kit.part(inst)
    hole = _grip_hole(ex, inst)
    return getattr(choose(part, ex.world.pose(inst), Gripper.youbot(), hole, tilt_deg=None), "kind", None) == "side"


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


def _mate_joint(ex, part: str, ph: int, target: str, th: int, placing: bool = True):
    """The weld that joins `part` to `target` in the scene, or a Refusal: `no skill` when the two do not
    mate in the target assembly; when `placing`, `blocked` when the part's place is below the floor."""
    joint = ex.scene.mate_welds.get(frozenset((part, target)))
    if joint is None:
        return Refusal("no skill", f"{part} and {target} do not mate in the target assembly")
    if placing:
        below = _place_below_floor(ex, part, ph, target, th)
        if below is not None:
            return below
    return joint


def station(ex, inst: str):
    """(station point, axis) in the part frame: where a taker takes the part, and the part's axis
    pointing from its attachment hole to its free end."""
    part = ex.kit.part(inst)
    hole = part.holes[_attach_hole(ex, inst)]
    p, a = np.asarray(hole.position, float), np.asarray(hole.direction, float)
    length = float(np.max((part.corners() - p) @ a))
    return tuple(p + max(0.5 * length, length - STATION_FROM_END) * a), tuple(a)


RING_STATION_Z = 0.40  # m: the lowest a hand-off station may be for the taker's Torq ring to come down over it
LOW_APPROACH = 0.025  # m: the screw's first stop outside the hole with the ring along the part (4 cm otherwise)


def _held_by_its_ends(ex, giver, inst: str) -> bool:
    """Whether the giver's fingers close along `inst`'s attachment axis (a dowel gripped across its ends)."""
    part = ex.kit.part(inst)
    axis = ex.world.pose(inst)[:3, :3] @ np.asarray(part.holes[_attach_hole(ex, inst)].direction, float)
    return abs(float(giver.tcp_mat()[:, 1] @ axis)) > 0.9


def _mate(ex, inst: str, k: int):
    """(instance, hole) that hole `k` of `inst` mates with in the target assembly, or None."""
    for a, b in ex.kit.matings:
        for (i, h), other in ((a, b), (b, a)):
            if i == inst and h == k:
                return other
    return None


def ring_along(ex, inst: str) -> bool:
    """Whether the Torq ring takes `inst` with its axis along the part (skills.actions.hand_off): a part
    that fits the ring and is so short that, screwed into the hole it mates with where that hole is
    now, the ring would be lower than RING_STATION_Z, too low for its axis to be vertical with the wrist
    under it (the stool's 0.2 m legs into the shelf on the floor; not the Lack's 0.4 m legs, nor the
    stool's posts into the shelf standing on its legs)."""
    from .grasps import ring_fits
    from .robot import youbot

    part = ex.kit.part(inst)
    if not part.holes:
        return False
    k = _attach_hole(ex, inst)
    hole = part.holes[k]
    if not ring_fits(part, hole, youbot.RING_RADIUS)[0]:
        return False
    st, a = station(ex, inst)
    along = float((np.asarray(st) - np.asarray(hole.position, float)) @ np.asarray(a))
    mate = _mate(ex, inst, k)
    z = 0.0
    if mate is not None:
        T = ex.world.pose(mate[0])
        z = float(T[2, :3] @ np.asarray(ex.kit.part(mate[0]).holes[mate[1]].position, float) + T[2, 3])
    return z + along < RING_STATION_Z


def _clear_end(ex, inst: str, margin: float) -> float:
    """How far from its attachment hole along its axis the ring is off the part: its length and `margin`."""
    part = ex.kit.part(inst)
    hole = part.holes[_attach_hole(ex, inst)]
    p, a = np.asarray(hole.position, float), np.asarray(hole.direction, float)
    return float(np.max((part.corners() - p) @ a)) + margin


def _raise_station(giver, part: int, station_local) -> Skill:
    """The giver lifts the part it holds up (hand level as presented) until the hand-off station is
    RING_STATION_Z high: the ring's axis can be vertical only that high (a short leg, presented like
    a long one, would have its end too low)."""
    from .skills.actions import _world
    from .skills.reach import Goal, Reach
    from .skills.status import Sequence

    dz = RING_STATION_Z - float(_world(giver, part, station_local)[2])
    if dz <= 0.005:
        return Sequence()
    return Reach(giver, Goal(giver.tcp_pos() + [0.0, 0.0, dz], rot=giver.tcp_mat()), speed=0.08, tol=0.005)


def _wait_for(ex, giver, taker, inst: str, obstacles):
    """wait() -> where the giver waits after handing `inst` over beside the assembly it goes into: out of
    the way of every stance at that assembly (skills.parking), or None (`inst` mates with nothing)."""
    from .skills import actions as A
    from .skills.parking import wait_pose

    mate = _mate(ex, inst, _attach_hole(ex, inst)) if ex.kit.part(inst).holes else None
    if mate is None:
        return None
    reach = max(A.SCREW_REACH, A.SCREW_LOW_REACH, FASTEN_REACH_DOWN, FASTEN_REACH_LEVEL)  # every stance there

    def wait():
        assembly = [ex.world.body[i] for i in sorted(ex.world.cluster(mate[0]))]
        return wait_pose(giver, assembly, reach, obstacles, [taker])
    return wait


CARRY_CLEAR = 0.02  # m: the hand's lowest point over the part it screws into while the base drives there


def _over_the_assembly(ex, robot: str, target: str):
    """lift() -> how far `robot`'s hand (its wrist, under the Torq ring) must rise for its lowest point to
    pass CARRY_CLEAR over the top of the part `target`, as they are now (0 when it does already): the
    stool's shelf standing 0.25 m up on its legs, which the wrist, reaching over its edge to a post's
    hole, pushed 0.4 m along. Only the target part: the parts already standing on it (the Lack's legs,
    the stool's posts) are kept out of the arm's way by the stance (arm_way_clear), and to clear their
    tops the ring would have to rise out of the arm's reach for the screw. The held part's own end is
    not counted either: the Lack's legs hang lower than the top beside it, and the drive keeps them off it."""
    import mujoco

    world = ex.world
    m, d = world.model, world.data
    names = ex.crew.names[robot]
    hand = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b)
            for b in tuple(names.arm_bodies[-2:]) + (names.palm,) + tuple(names.finger_bodies)]
    geoms = [g for b in hand for g in range(m.body_geomadr[b], m.body_geomadr[b] + m.body_geomnum[b])
             if m.geom_contype[g] or m.geom_conaffinity[g]]

    def lowest(g: int) -> float:  # the geom's bounding box (MuJoCo's geom_aabb) as it lies now
        R = d.geom_xmat[g].reshape(3, 3)
        c = d.geom_xpos[g] + R @ m.geom_aabb[g, :3]
        return float(c[2] - np.abs(R[2]) @ m.geom_aabb[g, 3:])

    def lift() -> float:
        top = float(world.corners([target])[:, 2].max())
        return max(0.0, top + CARRY_CLEAR - min(lowest(g) for g in geoms))
    return lift


def twist_from_place(ex, part: str, ph: int, target: str):
    """twist() -> the signed angle (rad) by which `part` is turned about its hole `ph`'s axis from the nearest
    orientation relative to `target` that its place in the assembly allows (its place's, or one of the
    part's own symmetry turns about that axis: a square leg's quarter turns), as the world has it now:
    what skills.screw squares before it fixes the joint."""
    from .symmetry import symmetries

    kit, world = ex.kit, ex.world
    a = np.asarray(kit.part(part).holes[ph].direction, float)
    place = kit.poses[target][:3, :3].T @ kit.poses[part][:3, :3]  # the part in the target's frame, in place
    goals = [place @ S for S in symmetries(kit.part(part)) if float((S @ a) @ a) > 0.999]

    def twist() -> float:
        rel = world.pose(target)[:3, :3].T @ world.pose(part)[:3, :3]
        best = None
        for G in goals:
            E = G.T @ rel  # ~ a turn about a (the part's own frame)
            v = np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
            psi = float(np.arctan2(0.5 * float(v @ a), 0.5 * (np.trace(E) - 1.0)))
            if best is None or abs(psi) < abs(best):
                best = psi
        return best
    return twist


ARM_CLEAR = 0.30  # m: the arm's way from its A1 axis to a hole keeps this far from parts standing up beside it
TALL = 0.10  # m: a part whose top is this far above the hole stands up in the arm's way (an installed leg)


def arm_way_clear(ex, part: str, target: str, th: int, reach: float, yaw_offset: float):
    """heading_ok(yaw) for the stance that screws `part` into hole `th` of `target` (`reach` m from the
    hole, the base turned `yaw_offset` from facing it): whether the arm's way over the floor, from its A1
    axis to the hole, keeps ARM_CLEAR from every other part standing TALL above the hole (the legs
    already screwed in: an arm reaching past one, or turning the held part by it, pushes the assembly
    along; the chair's third leg did). The parts lying low (the target itself) are under the arm."""
    from .skills.actions import A1_AHEAD
    from .skills.navigate import footprint, poly_distance

    world = ex.world
    hole = np.asarray(ex.kit.part(target).holes[th].position, float)
    seen = {}  # (the physics state it was computed in) -> (hole, the tall parts' footprints): one per state

    def standing(p):
        tall = []
        for inst, b in world.body.items():
            if inst in (part, target):
                continue
            P = world.pose(inst)
            if float((ex.kit.part(inst).corners() @ P[:3, :3].T + P[:3, 3])[:, 2].max()) > p[2] + TALL:
                tall.append(b)
        return [footprint(world.model, world.data, b) for b in tall]

    def ok(yaw: float) -> bool:
        key = (world.time, world.guard.steps, world.guard.writes)  # (a standoff asks for 24 headings in one state)
        if key not in seen:
            T = world.pose(target)
            p = T[:3, :3] @ hole + T[:3, 3]
            seen.clear()
            seen[key] = (p, standing(p))
        p, feet = seen[key]
        if not feet:
            return True
        h = yaw - yaw_offset
        base = p[:2] - reach * np.array([np.cos(h), np.sin(h)])
        a1 = base + A1_AHEAD * np.array([np.cos(yaw), np.sin(yaw)])
        way = a1 + np.linspace(0.0, 1.0, 12)[:, None] * (p[:2] - a1)
        return all(float(poly_distance(fp, way).min()) >= ARM_CLEAR for fp in feet)
    return ok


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


def _attempt(ex) -> int:
    """The attempt (1, 2, ...) of the job whose action is being made: PhysicsExecutor.start records the
    job (StepRecord.attempt = Job.attempt) just before it asks for the action."""
    return ex.records[-1].attempt if getattr(ex, "records", None) else 1


def make_action(task, ex) -> Skill:
    from .skills import actions as A
    from .skills.actions import Deferred
    from .skills.search import Reported, Search
    from .skills.status import Sequence

    crew, world, rng = ex.crew, ex.world, ex.rng
    body = world.body
    obstacles = obstacles_of(ex)

    def others(*names):
        return [h for n, h in crew.handles.items() if n not in names]

    if task.kind == "pick_up":
        (robot,) = task.robots
        g = grasp_spec(ex, task.part, rng)
        if isinstance(g, Skill):
            return g
        weld = crew.holds[robot].grip[ex.scene.part_body[task.part]]
        h = crew.handle(robot)
        if g.kind == "side":
            action = pick_up_side(h, body[task.part], g, weld, obstacles, others(robot))
        else:
            avoid = None
            if _attempt(ex) > 1:  # a retry comes from another side: the approach that failed is kept clear
                x, y, _ = h.base_pose()
                p = world.pose(task.part)[:3, 3]
                avoid = float(np.arctan2(p[1] - y, p[0] - x))
            action = A.pick_up(h, body[task.part], A.GraspSpec(g.point, g.x_axis), weld, obstacles, others(robot),
                               avoid=avoid)
        return LetGo(action, [(h, [eq_id(world.model, weld)])])  # a failed pick leaves the part where it is
    if task.kind == "hand_off":
        giver, taker = task.robots
        pb = ex.scene.part_body[task.part]
        ring = crew.role(taker) == "assembly"
        taker_weld = (crew.holds[taker].ring if ring else crew.holds[taker].grip)[pb]
        st, axis = station(ex, task.part)
        if ring:
            from .grasps import ring_fits
            from .robot import youbot

            part = ex.kit.part(task.part)
            fits, radius = ring_fits(part, part.holes[_attach_hole(ex, task.part)], youbot.RING_RADIUS)
            if not fits:  # (a panel): the taker takes it in its gripper
                ring, taker_weld = False, crew.holds[taker].grip[pb]
            elif _held_by_its_ends(ex, crew.handle(giver), task.part):
                from .grasps import Gripper

                return Refusal("cannot grasp", f"{task.part} is held by its ends, the fingers closing along its axis (it is "
                                               f"{2 * radius * 1000:.0f} mm across; the gripper closes to "
                                               f"{Gripper.youbot().min_gap * 1000:.0f} mm): the Torq ring would pass "
                                               f"over a finger to go over either end, and a second gripper has no face "
                                               f"left to close on")
        if not ring and _by_an_edge(ex, task.part):  # a panel: the taker takes it by its other upright edge
            return hand_off_side(ex, giver, taker, task.part, crew.holds[giver].grip[pb], taker_weld, obstacles)
        g = crew.handle(giver)
        along = ring and ring_along(ex, task.part)
        handoff = A.hand_off(g, crew.handle(taker), body[task.part], crew.holds[giver].grip[pb], taker_weld, st, axis,
                             obstacles, with_ring=ring, ring_along=along,
                             wait=_wait_for(ex, g, crew.handle(taker), task.part, obstacles))
        if not ring or along:  # (the ring's axis along the part: taken as low as the giver holds it)
            return handoff
        return Sequence(Deferred(lambda: _raise_station(g, body[task.part], st)), handoff)
    if task.kind == "place_team":
        return _place_team(task, ex)
    if task.kind == "attach":
        (robot,) = task.robots
        (part, ph), (target, th) = task.holes
        joint = _mate_joint(ex, part, ph, target, th)
        if isinstance(joint, Refusal):
            return joint
        ring_weld = crew.holds[robot].ring[ex.scene.part_body[part]]
        if not world.data.eq_active[eq_id(world.model, ring_weld)] and crew.held_parts().get(robot) == part:
            return _place(ex, robot, part, ph, target, th, joint, obstacles, others)  # in the gripper (a panel)
        handle = crew.handle(robot)
        axis = world.pose(part)[:3, :3] @ np.asarray(ex.kit.part(part).holes[ph].direction, float)
        along = float(world.data.xmat[handle.ring_body].reshape(3, 3)[:, 0] @ axis) > 0.5  # as it was taken
        search = Search.spiral() if _attempt(ex) > 1 else None  # a retry feels around the hole (skills.search)
        action = A.attach(crew.handle(robot), body[part], believed_hole(ex, part, ph, rng, False), body[target],
                          believed_hole(ex, target, th, rng, True), joint,
                          crew.holds[robot].ring[ex.scene.part_body[part]], obstacles, others(robot),
                          true_part_hole=true_hole(ex, part, ph), true_target_hole=true_hole(ex, target, th),
                          search=search, ring_along=along, lift=_over_the_assembly(ex, robot, target),
                          heading_ok=arm_way_clear(ex, part, target, th, A.SCREW_LOW_REACH if along else A.SCREW_REACH,
                                                   A.LOW_YAW if along else 0.0), twist=twist_from_place(ex, part, ph, target),
                          clear_end=_clear_end(ex, part, 0.03 if along else 0.05),  # (the wrist above: as low as it goes)
                          **({"approach": LOW_APPROACH} if along else {}))
        return action if search is None else Reported(action, search)
    if task.kind == "fasten":
        return _fasten(task, ex, obstacles, others)
    if task.kind == "tool_undock":
        return A.tool_undock(crew.handle(task.robots[0]))
    if task.kind == "tool_dock":
        return A.tool_dock(crew.handle(task.robots[0]))
    if task.kind == "flip":
        return _flip(task, ex, A)
    return Refusal("no skill", f"the robots have no skill for {task.kind} ({task.text()})")


TEAM_TCP_LOW = 0.13  # m: the lowest tcp of a level hand (skills.flip_grips.H_MIN)
TEAM_TCP_HIGH = 0.50  # m: the highest the team's level hands carry a panel (the wrist at most 0.535 m: H_MAX 0.533)


def team_grip(part, pose, hole, edge: int, z: float, tilt_deg: float = 0.0):
    """A grasp on upright edge `edge` (grasps.choose: 0 the one farther from `hole`, 1 the other) of `part`
    standing at `pose`, level or slanted `tilt_deg` (negative: up), with the tcp `z` m up; a NoGrasp when the
    part offers no upright edge."""
    import dataclasses

    from .grasps import Gripper, NoGrasp, choose

    g = choose(part, pose, Gripper.youbot(), hole, tilt_deg=tilt_deg, edge=edge)
    if isinstance(g, NoGrasp) or g.kind != "side":
        return g if isinstance(g, NoGrasp) else NoGrasp("it is held from above, not by an upright edge")
    up = np.asarray(pose, float)[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    p = np.asarray(g.point, float)
    now = float(np.asarray(pose, float)[2, :3] @ p + pose[2, 3])
    return dataclasses.replace(g, point=tuple(float(v) for v in p + (z - now) * up))


def _at_place(ex, part: str, target: str) -> tuple[float, float]:
    """(its bottom's height, its height) of `part` at its place on `target`, the target where it is now."""
    T = ex.world.pose(target) @ (np.linalg.inv(ex.kit.poses[target]) @ ex.kit.poses[part])
    z = (ex.kit.part(part).corners() @ T[:3, :3].T + T[:3, 3])[:, 2]
    return float(z.min()), float(z.max() - z.min())


def team_heights(ex, part: str, target: str):
    """(h, None): the height h above the part's bottom edge of both robots' level grips, when a level hand reaches
    a grip there both with the part standing on the floor (TEAM_TCP_LOW up at least) and carried LIFT_OVER over
    its place on `target` where that is now (TEAM_TCP_HIGH at most); else (None, why)."""
    from .robot import youbot

    bottom, tall = _at_place(ex, part, target)
    hi = min(TEAM_TCP_HIGH - LIFT_OVER - bottom, tall - 0.03)
    if hi >= TEAM_TCP_LOW:
        return (TEAM_TCP_LOW + hi) / 2, None
    top = A2_HEIGHT + youbot.L2 + youbot.L3
    drop = youbot.TCP_PAST_A4 * math.sin(math.radians(45.0))  # the wrist under the tcp, slanted 45 deg up
    held = (f"at most {hi * 1000:.0f} mm above that edge" if hi > 0 else
            f"{-hi * 1000:.0f} mm below that edge or lower, off the part")
    return None, (f"its place on {target} has its bottom edge {bottom:.2f} m up; carried {LIFT_OVER:g} m over it, a "
                  f"level hand on an upright edge must hold it {held} (the tcp at most {TEAM_TCP_HIGH:.2f} m up: the "
                  f"wrist reaches {top:.3f} m with the arm straight up), and standing on the floor beside its place a "
                  f"grip that low is under the {TEAM_TCP_LOW:.2f} m a level hand reaches down to; slanted down the "
                  f"wrist is higher still, and slanted 45 deg up (the wrist {drop:.3f} m under the hand) it would be "
                  f"{max(top - bottom - LIFT_OVER, 0.0) * 1000:.0f} mm over the floor with {part} standing there; "
                  f"taken from a support instead, by grips slanted up, the wrists' span ({TEAM_WRIST_LOW:g}-"
                  f"{TEAM_WRIST_HIGH:g} m) needs one at least "
                  f"{bottom + TEAM_LIFT - (TEAM_WRIST_HIGH - TEAM_WRIST_LOW):.2f} m high (the kit declares none for "
                  f"{part}: layout.support)")


STAGE_OUT = 0.05  # m: a panel set down for the team stands this far clear of the target beside its place
LIFT_OVER = 0.05  # m: the team carries the panel's bottom this far over its place before lowering it on


def set_down(robot, part: int, weld: str, stage_fn, obstacles, others) -> Skill:
    """The robot, holding `part` by an upright edge, stands it at stage_fn() (the part's pose there, 4x4: on the
    floor, or on the kit's support): it first raises the part until its bottom is SET_CLEAR over where it will
    stand, when it is lower (the support's top), drives to the stance from which its hand, holding the part as it
    does now, is where it will be with the part there as high over it as it is held (facing along the
    approach, `side_reach`), brings it there (whole body), lowers it on, lets go, takes the open hand down off
    the edge and out (as the giver of hand_off_side), and parks."""
    from .robot.handle import body_pose
    from .skills.actions import Deferred, drive_to, park
    from .skills.flip import corners
    from .skills.grasp import Release
    from .skills.reach import Goal, Reach
    from .skills.status import Sequence

    plan = {}

    def tcp_pose():
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = robot.tcp_mat(), robot.tcp_pos()
        return T

    def bottom() -> float:
        return float(corners(robot.model, robot.data, {part})[:, 2].min())

    def rise():
        goal = np.array(stage_fn(), float)
        T = body_pose(robot.data, part)
        local = (corners(robot.model, robot.data, {part}) - T[:3, 3]) @ T[:3, :3]  # its corners in its own frame
        low = float((local @ goal[:3, :3].T)[:, 2].min()) + goal[2, 3]  # its bottom standing there
        plan["goal"], plan["low"] = goal, low
        up = low + SET_CLEAR - bottom()
        if up <= 0.0:
            return Sequence()  # (high enough already)
        return Reach(robot, Goal(robot.tcp_pos() + [0.0, 0.0, up], rot=robot.tcp_mat()), whole_body=True, speed=0.05,
                     tol=0.005, tol_deg=2.0, timeout=20.0)

    def stance():
        T = body_pose(robot.data, part)
        plan["lift"] = max(bottom() - plan["low"], 0.0)
        goal = plan["goal"].copy()
        goal[2, 3] += plan["lift"]
        at = goal @ np.linalg.inv(T) @ tcp_pose()
        plan["at"] = at
        a = at[:3, 2]
        tilt = math.asin(float(np.clip(-a[2], -1.0, 1.0)))
        return drive_to(robot, at[:3, 3], side_reach(float(at[2, 3]), tilt), obstacles, others, ignore=[part],
                        headings=[math.atan2(a[1], a[0])])

    def bring():
        at = plan["at"]
        return Reach(robot, Goal(at[:3, 3], rot=at[:3, :3]), whole_body=True, speed=0.05, tol=0.005, tol_deg=2.0,
                     timeout=20.0)

    def lower():
        down = max(0.0, plan["lift"] - 0.002)
        return Reach(robot, Goal(robot.tcp_pos() - [0.0, 0.0, down], rot=robot.tcp_mat()), whole_body=True,
                     speed=0.03, tol=0.004, tol_deg=2.0, timeout=10.0)

    return Sequence(Deferred(rise), Deferred(stance), Deferred(bring), Deferred(lower), Release(robot, weld),
                    Deferred(lambda: off_the_edge(robot)),
                    park(robot))


def on_support(place: np.ndarray, part_corners: np.ndarray, support) -> np.ndarray:
    """The pose (4x4) at which a panel whose place is `place` stands on the kit's support for the team: turned
    as at its place, its footprint's centre over the support's top centre, its bottom on that top."""
    R = place[:3, :3]
    world = np.asarray(part_corners, float) @ R.T
    c = (world.max(axis=0) + world.min(axis=0)) / 2
    top = support.pose()[:3, 3]
    T = np.array(place, float)
    T[:3, 3] = [top[0] - c[0], top[1] - c[1], top[2] - float(world[:, 2].min())]
    return T


def staging_pose(place: np.ndarray, part_corners: np.ndarray, target_corners: np.ndarray) -> np.ndarray:
    """The pose (4x4) at which a panel whose place is `place` stands on the floor beside it for the team: moved
    along its horizontal normal (its thinnest axis, the way away from the target's centre) until it is
    STAGE_OUT clear of the target's corners (world, N x 3), and down onto the floor. `part_corners`: the
    part's corners in its own frame."""
    R = place[:3, :3]
    local = np.asarray(part_corners, float)
    thin = int(np.argmin(np.ptp(local, axis=0)))
    n = R[:, thin].copy()
    n[2] = 0.0
    n /= np.linalg.norm(n)
    world = local @ R.T + place[:3, 3]
    centre = world.mean(axis=0)
    if float((centre - np.asarray(target_corners, float).mean(axis=0)) @ n) < 0:
        n = -n
    shift = float((np.asarray(target_corners) @ n).max() - (world @ n).min()) + STAGE_OUT
    T = np.array(place, float)
    T[:3, 3] += shift * n
    T[2, 3] -= float(world[:, 2].min())
    return T


def place_together(robots, part: int, kpart, hole, h: float, welds, end: np.ndarray, seat, obstacles,
                   tilt_deg: float = 0.0, via=None, lift: float | None = None) -> Skill:
    """Two robots place `part` (its kit type `kpart`, standing free) at pose `end` (4x4) together: each takes
    the upright edge on its side (robots[0] the one nearer its hand; `team_grip`, `h` m above the part's bottom
    edge, level or slanted `tilt_deg`, negative up; `onto_edge`), then skills.place_team carries it along
    `team_path`: (from a support, `via`: the point beside its place it is carried to first, TEAM_CLEAR over
    where it stands) straight up until its bottom is `lift` (LIFT_OVER) over its bottom at `end`, over to above
    `end`, and down onto it; `seat` (skills.place_team.Seat) makes the joint, and on a miss the team feels about
    the hole (skills.place_team.FeelAbout, skills.search's spiral); both let go, back out and park."""
    from .grasps import NoGrasp
    from .robot.handle import body_pose
    from .skills.actions import Deferred
    from .skills.flip import corners
    from .skills.place_team import slanted_reach, team_place
    from .skills.search import Search

    m, d = robots[0].model, robots[0].data
    lift = LIFT_OVER if lift is None else lift

    def bottom() -> float:
        return float(corners(m, d, {part})[:, 2].min())

    def build():
        T = body_pose(d, part)
        edges = [team_grip(kpart, T, hole, e, bottom() + h, tilt_deg) for e in (0, 1)]
        if any(isinstance(g, NoGrasp) for g in edges):
            return Refusal("cannot grasp", "the part has no two upright edges to take it by")
        where = [T[:3, :3] @ np.asarray(g.point) + T[:3, 3] for g in edges]
        first = int(np.argmin([np.linalg.norm(w - robots[0].tcp_pos()) for w in where]))
        mine = [edges[first], edges[1 - first]]
        grips = [(onto_edge(r, part, g, w, obstacles, [o for o in robots if o is not r]), w)
                 for r, g, w in zip(robots, mine, welds)]
        end_bottom = float((kpart.corners() @ end[:3, :3].T + end[:3, 3])[:, 2].min())

        def path():
            return team_path(body_pose(d, part)[:3, 3], bottom(), end[:3, 3], end_bottom, via, lift)

        def axis():  # the target hole's axis in the world, into the target
            return body_pose(d, seat.target)[:3, :3] @ np.asarray(seat.target_hole[1], float)

        return team_place(robots, part, grips, path, lambda: end[:3, :3], seat,
                          stance=slanted_reach(tilt_deg) if tilt_deg < 0 else None, search=Search.spiral(),
                          axis_fn=axis)

    return Deferred(build)


TEAM_CLEAR = 0.03  # m: a panel taken from a support is carried this far over the support's top to beside its place


def team_path(p0, bottom0: float, end, end_bottom: float, via=None, lift: float = LIFT_OVER) -> list:
    """The team's waypoints for the part frame's origin (world), from `p0` (its bottom `bottom0` m up) to `end`
    (its bottom then `end_bottom` up): with `via` (x, y), first TEAM_CLEAR up and over to there at that height;
    then straight up until the bottom is `lift` over `end_bottom`, over to above `end`, down onto it. Points
    that repeat the one before are left out."""
    p0, end = np.asarray(p0, float), np.asarray(end, float)
    pts = []
    here = p0.copy()
    if via is not None:
        here = here + [0.0, 0.0, TEAM_CLEAR]
        pts.append(here.copy())
        here = np.array([via[0], via[1], here[2]])
        pts.append(here.copy())
    up = end_bottom + lift - bottom0 - (here[2] - p0[2])
    pts.append(here + [0.0, 0.0, up])
    pts.append(end + [0.0, 0.0, lift])
    pts.append(end.copy())
    out = []
    for q in pts:
        if not out and np.linalg.norm(q - p0) < 1e-6 or out and np.linalg.norm(q - out[-1]) < 1e-6:
            continue
        out.append(q)
    return out


def _place_team(task, ex) -> Skill:
    """A panel one robot cannot put on its place (ikeabot.preplan.two_hands: its weight on one wrist there is
    more than A4 holds) placed by two robots together (skills.place_team): robot[0] holds it as picked.
    With the kit's support for its type (layout.support, ikeabot.sim.scene.Support), robot[0] sets it down
    standing on the support (`set_down`, `on_support`; it was picked lower on its edge for that, grasp_spec),
    and the team's grips are slanted TEAM_TILT up on the two upright edges at the one height whose wrists are
    within TEAM_WRIST_LOW..TEAM_WRIST_HIGH both on the support and carried TEAM_LIFT over its place
    (`team_support_height`); the team carries it TEAM_CLEAR over the support to beside its place
    (`staging_pose`), up, over and down. Without a support, the grips are level at one height that a level
    hand reaches both with the panel standing on the floor beside its place and at its place (`team_heights`),
    and robot[0] sets it down there. When no grip reaches both, the step fails `unreachable` saying why,
    before anything moves. Each robot takes the upright edge on its side (`team_grip`, `onto_edge`), and
    together they carry it onto its hole (skills.place_team: the path's last point 1 mm outside the hole as
    they believe it), where the joint is made as a single robot's place makes it (the capture on the true
    holes, `missed hole` outside it); both let go, back out and park. The Torq tools stay as they are."""
    from .skills.actions import Deferred
    from .skills.place_team import Seat
    from .skills.status import Sequence

    crew, world, rng = ex.crew, ex.world, ex.rng
    holder, helper = task.robots
    (part, ph), (target, th) = task.holes
    joint = _mate_joint(ex, part, ph, target, th)
    if isinstance(joint, Refusal):
        return joint
    sup = support_for(ex, part)
    tilt, lift = (TEAM_TILT, TEAM_LIFT) if sup is not None else (0.0, LIFT_OVER)
    h, why = team_support_height(ex, part, target, sup) if sup is not None else team_heights(ex, part, target)
    if h is None:
        return Refusal("unreachable", f"two robots cannot place {part}: {why}")
    if crew.held_parts().get(holder) != part:
        return Refusal("dropped part", f"{holder} does not hold {part}")
    robots = [crew.handle(holder), crew.handle(helper)]
    body = world.body
    obstacles = obstacles_of(ex)
    kpart = ex.kit.part(part)
    rel = np.linalg.inv(ex.kit.poses[target]) @ ex.kit.poses[part]
    seen = believed_hole(ex, target, th, rng, True)
    welds = [crew.holds[r].grip[ex.scene.part_body[part]] for r in (holder, helper)]

    def place_now() -> np.ndarray:
        """The part at its place on the target where it is now, its hole on the target's hole as believed,
        1 mm outside it."""
        Tt = world.pose(target)
        T = Tt @ rel
        off = Tt[:3, :3] @ (np.asarray(seen[0]) - np.asarray(ex.kit.part(target).holes[th].position, float))
        n = Tt[:3, :3] @ np.asarray(seen[1], float)
        T[:3, 3] += off - 0.001 * n
        return T

    def beside():
        return staging_pose(place_now(), kpart.corners(), world.corners([target]))

    def stage():
        return on_support(place_now(), kpart.corners(), sup) if sup is not None else beside()

    def team():
        seat = Seat(robots[0], body[part], true_hole(ex, part, ph), body[target], true_hole(ex, target, th), joint)
        via = tuple(beside()[:2, 3]) if sup is not None else None
        return place_together(robots, body[part], kpart, _grip_hole(ex, part), h, welds, place_now(), seat, obstacles,
                              tilt_deg=tilt, via=via, lift=lift)

    return Sequence(set_down(robots[0], body[part], welds[0], stage, obstacles, [robots[1]]), Deferred(team))


TEAM_TILT = -30.0  # deg: the team's grips from a support, slanted up (the wrist under the hand: 0.1025 m)
TEAM_LIFT = 0.03  # m: carried from a support, the panel's bottom this far over its place before it is lowered on
TEAM_WRIST_LOW, TEAM_WRIST_HIGH = 0.14, 0.50  # m: the wrists of grips slanted TEAM_TILT up, at the support and
# over the place (benchmarks/panels.py --support: reached from 0.13 and to 0.535, A4 at its range below)


def team_support_height(ex, part: str, target: str, support):
    """(h, None): the height above the part's bottom edge of both robots' grips slanted TEAM_TILT up when the
    part stands on `support` (its top `support.height` up) and when it is carried TEAM_LIFT over its place on
    `target` where that is now: the middle of the heights whose wrists are within TEAM_WRIST_LOW..TEAM_WRIST_HIGH
    at both (and whose pads are on the part); else (None, why)."""
    from .robot import youbot

    bottom, tall = _at_place(ex, part, target)
    drop = youbot.TCP_PAST_A4 * math.sin(math.radians(-TEAM_TILT))  # the wrist under the tcp
    lo = max(TEAM_WRIST_LOW + drop - support.height, 0.03)
    hi = min(TEAM_WRIST_HIGH + drop - bottom - TEAM_LIFT, tall - 0.03)
    if lo <= hi:
        return (lo + hi) / 2, None
    return None, (f"its place on {target} has its bottom edge {bottom:.2f} m up and the support is "
                  f"{support.height:.2f} m high: grips slanted {-TEAM_TILT:g} deg up (the wrist {drop:.3f} m under "
                  f"the hand) would need to be at least {lo * 1000:.0f} mm above the part's bottom edge for the wrists "
                  f"to be {TEAM_WRIST_LOW:g} m up on the support, and at most {hi * 1000:.0f} mm for them to be at "
                  f"most {TEAM_WRIST_HIGH:g} m up {TEAM_LIFT:g} m over the place (the support would have to be at "
                  f"least {bottom + TEAM_LIFT - (TEAM_WRIST_HIGH - TEAM_WRIST_LOW):.2f} m high)")


PLACE_REACH = 0.55  # m: the target hole ahead of the base centre when a part held in the gripper is placed


def _place(ex, robot: str, part: str, ph: int, target: str, th: int, joint: str, obstacles, others) -> Skill:
    """A part held in the robot's gripper (a panel: the Torq ring does not go over it) put on its place
    (skills.place): drive to the stance from which the hand, holding the part as it does now, reaches the
    part at its place (held by an upright edge: facing along the grasp's approach, `side_reach`; else the
    target hole PLACE_REACH ahead), bring the part's hole onto it with
    the part turned as at its place (the target's pose now times the two parts' relative pose in the
    assembly), fix the joint, let go, park. The joint's other screws are a later `fasten` step."""
    from .skills.actions import Deferred, _world, drive_to, park
    from .skills.place import Place
    from .skills.status import Sequence

    crew, world, rng = ex.crew, ex.world, ex.rng
    r = crew.handle(robot)
    body = world.body
    rel = np.linalg.inv(ex.kit.poses[target]) @ ex.kit.poses[part]  # the part in the target's frame, in place
    seen = believed_hole(ex, target, th, rng, True)
    place = Place(r, body[part], believed_hole(ex, part, ph, rng, False), body[target], seen, joint,
                  crew.holds[robot].grip[ex.scene.part_body[part]], true_part_hole=true_hole(ex, part, ph),
                  true_target_hole=true_hole(ex, target, th), rot=lambda: world.pose(target)[:3, :3] @ rel[:3, :3])
    T_tcp = np.eye(4)
    T_tcp[:3, :3], T_tcp[:3, 3] = r.tcp_mat(), r.tcp_pos()
    hand = np.linalg.inv(world.pose(part)) @ T_tcp  # the tcp in the part's frame, as the robot holds it

    def stance() -> Skill:
        """Where the tcp will be with the part at its place: the base facing along its approach, as for
        taking a panel by its edge (side_reach), or, for a part held from above, PLACE_REACH from the hole."""
        at = world.pose(target) @ rel @ hand
        a = at[:3, 2]
        if abs(float(a[2])) > 0.95:  # the approach (nearly) vertical: a part held from above
            return drive_to(r, lambda: _world(r, body[target], seen[0]), PLACE_REACH, obstacles, others(robot),
                            ignore=[body[part]])
        from .robot import youbot

        wrist = at[:3, 3] - youbot.TCP_PAST_A4 * a
        top = A2_HEIGHT + youbot.L2 + youbot.L3  # the wrist with the arm straight up
        if wrist[2] > top:
            return Refusal("unreachable", f"{part} held by its edge as it is: at its place on {target} the hand would be "
                                          f"{at[2, 3]:.2f} m up and the wrist (A4) {wrist[2]:.2f} m, above the {top:.3f} m "
                                          f"it reaches with the arm straight up (held lower on an upright edge, "
                                          f"slanted up, its weight on the wrist is more than A4's "
                                          f"{youbot.JOINT_EFFORT[3]:g} N·m: docs/robots.md, Limits)")
        tilt = math.asin(float(np.clip(-a[2], -1.0, 1.0)))
        return drive_to(r, at[:3, 3], side_reach(float(at[2, 3]), tilt), obstacles, others(robot), ignore=[body[part]],
                        headings=[math.atan2(a[1], a[0])])

    return Sequence(Deferred(stance), place, park(r))


MAX_SCREW_THROUGH = 0.06  # m of a part a screw is driven through to reach a joint (longer: no such screw)
FASTEN_REACH_LEVEL = 0.5  # m: the entry ahead of the base centre for a level screw (the ring's axis toward the robot)
FASTEN_REACH_DOWN = 0.64  # m: the same for a screw going down (as for screwing a leg in)
FASTEN_REACH_UP = 0.68  # m: the same for a screw going up from under a part (the ring under it, the arm behind)
FASTEN_BACK_OFF = 0.15  # m the ring (and the base with it) backs out along the screw's axis before the arm parks
UP_SCREW_DOWN = 0.04  # m: after a screw that went up from under a part, the ring down off it before the base backs out


def screw_entry(ex, part: str, ph: int, target: str, th: int, on_floor=None):
    """Where a screw joining hole `ph` of `part` and hole `th` of `target` goes in: (instance it goes
    through first, entry point and direction in that part's frame, mm of it passed through), or a
    Refusal. The screw runs along the joint's axis through the thinner of the two parts into the
    other (the joint between a seat and a post: through the seat); both holes from the part files.
    `on_floor(outer, entry, d)`: whether that way in starts under the floor (entry_on_the_floor); such a way
    is not taken (a refusal `blocked` when no other is)."""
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
    floor = [o[1] for o in options if on_floor is not None and on_floor(o[1], o[2], o[3])]
    usable = [o for o in options if o[0] <= MAX_SCREW_THROUGH and o[1] not in floor]
    if not usable:
        detail = (f"a screw joining {part} and {target} there would pass through {options[0][0] * 1000:.0f} mm of "
                  f"{options[0][1]} or {options[1][0] * 1000:.0f} mm of {options[1][1]}")
        if floor:
            return Refusal("blocked", f"{detail}, and through {floor[0]} it would go in from {floor[0]}'s face on the "
                                      f"floor, under it (it could be driven only with {floor[0]} turned over)")
        return Refusal("unreachable", detail)
    through, outer, entry, d = usable[0]
    return outer, entry, d, through


ENTRY_FLOOR = 0.005  # m: a screw's entry this close to the floor, going up, is on a face the part rests on


def entry_on_the_floor(ex):
    """on_floor(outer, entry, d) for screw_entry: whether a screw going in at `entry` (outer's frame) along
    `d` would start from under the floor, on the face `outer` rests on, as the world has it now."""
    def on_floor(outer: str, entry, d) -> bool:
        T = ex.world.pose(outer)
        return (float(T[2, :3] @ np.asarray(entry, float) + T[2, 3]) <= ENTRY_FLOOR
                and float(T[2, :3] @ np.asarray(d, float)) > 0.5)
    return on_floor


def nearest_side_heading(corners, point, T) -> float:
    """The heading (rad, world) facing into a part across the upright side of its box (its corners in its own
    frame, its pose T) that is nearest `point` (its own frame): a screw going up from under the part is driven
    from outside that side, the arm under the part no farther in than the ring (the chair's back's second
    screw, 15 mm in from the seat's rear edge, beside a leg)."""
    lo, hi = np.asarray(corners, float).min(axis=0), np.asarray(corners, float).max(axis=0)
    up = T[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    best = None
    for k in range(3):
        if abs(float(up[k])) > 0.5:
            continue  # (the part's vertical axis: no side there)
        for bound, sign in ((lo[k], -1.0), (hi[k], 1.0)):
            gap = abs(float(point[k]) - float(bound))
            if best is None or gap < best[0]:
                n = np.zeros(3)
                n[k] = sign
                best = (gap, T[:3, :3] @ n)  # the side's outward normal, world
    n = best[1]
    return float(np.arctan2(-n[1], -n[0]))


def _fasten(task, ex, obstacles, others) -> Skill:
    """A screw driven with the Torq tool into a joint between two installed parts (skills.fasten):
    drive to face the entry, take the tool if it is docked, align, turn, fix, park."""
    from .skills import tool as toolmod
    from .skills.actions import Deferred, _world, drive_to, park
    from .skills.fasten import Fasten
    from .skills.status import Sequence

    crew, world, rng = ex.crew, ex.world, ex.rng
    (robot,) = task.robots
    (part, ph), (target, th) = task.holes
    joint = _mate_joint(ex, part, ph, target, th, placing=False)
    if isinstance(joint, Refusal):
        return joint
    entry = screw_entry(ex, part, ph, target, th, on_floor=entry_on_the_floor(ex))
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
    reach = FASTEN_REACH_LEVEL if level else FASTEN_REACH_DOWN if d_world[2] < 0 else FASTEN_REACH_UP
    headings = [float(np.arctan2(d_world[1], d_world[0]))] if level else None
    if not level and d_world[2] > 0:  # going up from under the part: from outside its nearest side, facing in
        headings = [nearest_side_heading(ex.kit.part(outer).corners(), np.asarray(point), T_out)]
    fasten = Fasten(r, (body[outer], point, d), body[part], believed_hole(ex, part, ph, rng, False)[:2], body[target],
                    believed_hole(ex, target, th, rng, False)[:2], joint, true_part_hole=true_hole(ex, part, ph),
                    true_target_hole=true_hole(ex, target, th))
    def back_off():  # the ring back out along the screw's axis, the base with it, clear of the assembly
        from .skills.fasten import ring_frame
        from .skills.reach import Goal, Reach

        ring = r.data.xpos[r.ring_body].copy()
        out = -(world.pose(outer)[:3, :3] @ np.asarray(d))
        axis = r.data.xmat[r.ring_body].reshape(3, 3)[:, 0].copy()
        if out[2] < -0.5:  # (a screw that went up from under the part: the ring down off it, then the base back out)
            x, y, yaw = r.base_pose()
            back = -np.array([math.cos(yaw), math.sin(yaw), 0.0])
            down = ring + UP_SCREW_DOWN * out
            return Sequence(Reach(r, Goal(down, axis=axis), frame=ring_frame(r), whole_body=True, speed=0.04, tol=0.01,
                                  tol_deg=5.0, timeout=10.0),
                            Reach(r, Goal(down + FASTEN_BACK_OFF * back, axis=axis), frame=ring_frame(r),
                                  whole_body=True, speed=0.06, tol=0.01, tol_deg=5.0, timeout=20.0))
        return Reach(r, Goal(ring + FASTEN_BACK_OFF * out, axis=axis),
                     frame=ring_frame(r), whole_body=True, speed=0.06, tol=0.01, tol_deg=5.0, timeout=20.0)

    return Sequence(
        Deferred(lambda: Sequence() if toolmod.coupled(r) else toolmod.ToolUndock(r)),
        drive_to(r, spot, reach, obstacles, others(robot), headings=headings),
        fasten,
        Deferred(back_off),
        park(r),
    )


def _left_to_turn(ex, inst: str, segments: int):
    """(segments, direction or None) still to turn for `inst` to stand as assembled, as the robots see it
    lying now: its up axis (ikeabot.sim.verify.part_up_axis) within 45° of vertical: 0; lying on its
    side: one segment, tipped over the edge its up axis points away from (so that it comes up); else
    `segments` in any direction."""
    from .verify import part_up_axis

    up = ex.world.pose(inst)[:3, :3] @ part_up_axis(ex.kit, inst)
    if up[2] > np.cos(np.radians(45.0)):
        return 0, None
    if abs(float(up[2])) < np.cos(np.radians(45.0)) and segments > 1:
        return 1, (-float(up[0]), -float(up[1]))
    return segments, None


def _flip(task, ex, A) -> Skill:
    """The team turns the assembly over (Section VIII) with skills.flip_team: each robot docks its
    Torq tool if it is coupled; then for every 90° segment (two for `upside_down`, one for
    `on_its_side`) the robots stand at the two sides of the flip, grip the assembly where that
    segment's arc stays within their arms' reach (skills.flip_grips), turn it together about the
    hinge edge (skills.flip.Flip), let go and back off; the hinge moves to the next edge.

    The assembly is the flipped part with everything welded to it; any part of it can be gripped
    (each robot has a grasp weld on every part)."""
    from .skills.flip_team import team_flip

    crew, world = ex.crew, ex.world
    robots = [crew.handle(r) for r in task.robots]
    if len(robots) < 2:
        return Refusal("no skill", f"a flip needs two robots, {task.text()} has {len(robots)}")
    cluster = sorted(world.cluster(task.part) - {task.part})
    insts = [task.part] + cluster
    bodies = [world.body[i] for i in insts]
    inst_of = {world.body[i]: i for i in insts}

    def weld_of(k, body):
        return crew.holds[task.robots[k]].grip[ex.scene.part_body[inst_of[body]]]

    segments = 2 if task.flip_prop == "upside_down" else 1
    direction = None
    if _attempt(ex) > 1:  # a retry turns what is left: a failed segment may have left it on its side
        segments, direction = _left_to_turn(ex, task.part, segments)
        if segments == 0:
            from .skills.status import Sequence
            return Sequence()  # (it came to rest turned over: nothing left to do)
    flip = team_flip(robots, bodies, weld_of, segments, obstacles=obstacles_of(ex), timeout=60.0,
                     direction=direction)
    holds = [(r, [eq_id(world.model, weld_of(k, b)) for b in bodies]) for k, r in enumerate(robots)]
    return LetGo(flip, holds)  # a failed flip lets go of the assembly: it can be tried again
