"""Action state machines composed from the skills, with the same `tick(t) -> Status` interface.

Built from plain data (body ids, welds by name, hole frames in the part frame), so the physics
executor can build one per job from a kit and a job and tick all running ones every control step
in one world:

    pick_up(robot, part, grasp, obstacles, others)            -> Skill
    hand_off(giver, taker, part, giver_weld, taker_weld, station, axis, obstacles)
    attach(robot, part, part_hole, target, target_hole, joint_weld, ring_weld, obstacles, others)
    flip(robots, assembly, grasps, welds, direction)
    tool_undock(robot), tool_dock(robot)

`robot` arguments are robot.handle.RobotHandle; `part`/`target`/`assembly` are body ids;
`obstacles` the body ids of parts the base must drive around (the held part is ignored);
`others` the other robots (reciprocal avoidance). A grasp is a `Grasp` below (where on the part
the fingers close, and which part axis the tcp's x axis follows). Failures carry the skills'
causes ('missed hole', 'dropped part', 'joint limit', 'singular', 'unreachable', 'blocked',
'timeout').
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..robot import youbot
from ..robot.handle import RobotHandle, body_pose
from . import tool as toolmod
from .grasp import Grasp as GraspSkill
from .grasp import Open
from .handoff import HandOff
from .navigate import Navigate, base_rect, footprint, polys_overlap
from .reach import Goal, MoveJoints, Reach
from .screw import Screw, hole_world
from .status import DONE, RUNNING, Call, Sequence, Skill, failed

A1_AHEAD = youbot.ARM_MOUNT[0] + youbot.A1_OFFSET[0]  # A1 axis ahead of the base centre
PICK_REACH = 0.40  # grasp point ahead of the base centre for a pick from the floor
LIFT = 0.15  # straight up after the grasp, before the part is turned
PRESENT = (0.55, 0.16)  # part held up, tcp (ahead of the base centre, height), approach horizontal
TURN = (0.55, 0.28)  # where the part is turned up before it is lowered to PRESENT
SCREW_REACH = 0.64  # target hole ahead of the base centre when screwing
HANDOFF_REACH = 0.65  # part ahead of the taker's base centre (Torq ring)
HANDOFF_LOW_REACH = 0.42  # the same with the ring's axis along the part (the wrist above the ring)
SCREW_LOW_REACH = 0.48  # the target hole ahead of the base centre, the same
GIVER_LEAVES = 0.5  # m the giver backs away after handing a part over where the taker stood
LOW_BACK_OFF = 0.25  # m the base backs away from the assembly after screwing a part held that way
LOW_CARRY_Z = 0.25  # m: the ring's height while the base drives with a part held that way (as high as it goes)
LOW_YAW = 0.3  # rad the base is turned from facing the part, the same: A1 turned back (its range is ±169°)
HANDOFF_GRIP_REACH = 0.55  # the same for a taker that grips with its fingers
PARK = (0.0, 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class GraspSpec:
    point: tuple[float, float, float]  # where the tcp goes, part frame
    x_axis: tuple[float, float, float] = (-1.0, 0.0, 0.0)  # part-frame direction the tcp x axis follows
    approach_height: float = 0.10  # pre-grasp above the grasp point


def heading_to(frm, to) -> float:
    return math.atan2(to[1] - frm[1], to[0] - frm[0])


def standoff(robot: RobotHandle, point, reach: float, obstacles=(), ignore=(), headings=None, others=(),
             heading_ok=None, yaw_offset: float = 0.0):
    """A base pose (x, y, yaw) with `point` `reach` m straight ahead (or, with `yaw_offset`, that far
    along a heading the base's yaw is turned `yaw_offset` rad from), clear of the obstacles' footprints
    and of other robots (and for which `heading_ok(yaw)` holds); the one nearest the robot. None if
    there is none."""
    m, d = robot.model, robot.data
    polys = [footprint(m, d, b) for b in obstacles if b not in set(ignore)]
    for o in others:
        polys.append(base_rect(*o.base_pose(), grow=0.05))
    polys = [p for p in polys if len(p)]
    here = robot.base_pose()
    best = None
    for h in headings if headings is not None else np.radians(np.arange(0, 360, 15)):
        x, y = point[0] - reach * math.cos(h), point[1] - reach * math.sin(h)
        yaw = h + yaw_offset
        if heading_ok is not None and not heading_ok(yaw):
            continue
        if any(polys_overlap(base_rect(x, y, yaw, 0.02), p) for p in polys):
            continue
        cost = math.hypot(x - here[0], y - here[1]) + 0.1 * abs((yaw - here[2] + math.pi) % (2 * math.pi) - math.pi)
        if best is None or cost < best[0]:
            best = (cost, (x, y, float(yaw)))
    return None if best is None else best[1]


class Deferred(Skill):
    """Builds a skill from the state when it starts (a standoff computed where the part is then)."""

    def __init__(self, build):
        super().__init__()
        self.build = build
        self.skill = None

    def step(self, t, dt):
        if self.skill is None:
            self.skill = self.build()
            if not isinstance(self.skill, Skill):
                return self.skill  # a failed Status
        return self.skill.tick(t)


def drive_to(robot, point, reach, obstacles, others, ignore=(), headings=None, heading_ok=None,
             yaw_offset: float = 0.0) -> Skill:
    def build():
        pose = standoff(robot, point() if callable(point) else point, reach, obstacles, ignore, headings, others,
                        heading_ok, yaw_offset)
        if pose is None:
            return failed("blocked", f"{robot.names.prefix.rstrip('/')}: no free place for the base within "
                                     f"reach of the part")
        return Navigate(robot, pose, obstacles=obstacles, others=others, ignore=ignore)
    return Deferred(build)


DRIVE_IN = 0.35  # m: a stance at an assembly is driven into straight along its heading from this far back


def drive_in(robot, point, reach, obstacles, others, ignore=(), heading_ok=None, yaw_offset: float = 0.0):
    """Drive to the stance with `point` `reach` ahead (standoff), by way of the pose `DRIVE_IN` farther
    back on the same heading when that is free: the base turns there, away from the assembly, and comes
    in straight, the arm (and the part it holds out) moving only along its own way to the point (turning
    beside the chair's seat, a part held in the ring swept a leg already screwed in, and the seat with it)."""
    pose = standoff(robot, point, reach, obstacles, ignore, None, others, heading_ok, yaw_offset)
    if pose is None:
        return failed("blocked", f"{robot.names.prefix.rstrip('/')}: no free place for the base within "
                                 f"reach of the part")
    h = pose[2] - yaw_offset
    back = (pose[0] - DRIVE_IN * math.cos(h), pose[1] - DRIVE_IN * math.sin(h), pose[2])
    m, d = robot.model, robot.data
    polys = [footprint(m, d, b) for b in obstacles if b not in set(ignore)]
    polys = [p for p in polys if len(p)] + [base_rect(*o.base_pose(), grow=0.05) for o in others]
    steps = []
    if not any(polys_overlap(base_rect(*back, 0.02), p) for p in polys):
        steps.append(Navigate(robot, back, obstacles=obstacles, others=others, ignore=ignore, tol=0.03))
    steps.append(Navigate(robot, pose, obstacles=obstacles, others=others, ignore=ignore))
    return Sequence(*steps)


def _world(robot, body, local):
    T = body_pose(robot.data, body)
    return T[:3, :3] @ np.asarray(local, float) + T[:3, 3]


def _down_rot(x_world) -> np.ndarray:
    x = np.array([x_world[0], x_world[1], 0.0])
    x /= np.linalg.norm(x)
    z = np.array([0.0, 0.0, -1.0])
    return np.column_stack([x, np.cross(z, x), z])


def _facing(robot: RobotHandle, point) -> np.ndarray:
    """tcp orientation with the approach horizontal from the robot's A1 axis toward `point`, tcp x down
    (the only horizontal approaches a 5-DOF arm has there)."""
    x, y, yaw = robot.base_pose()
    a1 = np.array([x + A1_AHEAD * math.cos(yaw), y + A1_AHEAD * math.sin(yaw)])
    z = np.array([point[0] - a1[0], point[1] - a1[1], 0.0])
    z /= np.linalg.norm(z)
    xdown = np.array([0.0, 0.0, -1.0])
    return np.column_stack([xdown, np.cross(z, xdown), z])


def forward_rot(robot: RobotHandle) -> np.ndarray:
    """tcp orientation with the approach straight ahead of the base and the tcp x axis down."""
    yaw = robot.base_pose()[2]
    z = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    x = np.array([0.0, 0.0, -1.0])
    return np.column_stack([x, np.cross(z, x), z])


def ahead(robot: RobotHandle, dist: float, height: float) -> np.ndarray:
    x, y, yaw = robot.base_pose()
    return np.array([x + dist * math.cos(yaw), y + dist * math.sin(yaw), height])


def present(robot: RobotHandle) -> Skill:
    """The part held up in front of the base, the tcp's x axis down (a leg stands on its hole end)."""
    return Sequence(
        Deferred(lambda: Reach(robot, Goal(ahead(robot, *TURN), rot=forward_rot(robot)), speed=0.12, tol=0.01)),
        Deferred(lambda: Reach(robot, Goal(ahead(robot, *PRESENT), rot=forward_rot(robot)), speed=0.08)))


def close_on(robot: RobotHandle, part: int, weld: str, pre, at, rot, whole_body: bool = False) -> list[Skill]:
    """The last of every grasp's approach: open, the tcp to pre() turned rot(), slowly onto at(), grasp (the
    weld only with both fingers in contact). `pre`, `at`, `rot`: evaluated when each reach starts."""
    return [Open(robot),
            Deferred(lambda: Reach(robot, Goal(pre(), rot=rot()), whole_body=whole_body)),
            Deferred(lambda: Reach(robot, Goal(at(), rot=rot()), speed=0.04, tol=0.002, whole_body=whole_body)),
            GraspSkill(robot, part, weld)]


def pick_up(robot: RobotHandle, part: int, grasp: GraspSpec, weld: str, obstacles=(), others=(),
            avoid: float | None = None) -> Skill:
    """Drive beside the part, grasp it from above at `grasp`, lift it, hold it up in front (`present`).
    `avoid`: a heading (rad) to keep more than 60° away from (a retry: the approach that failed)."""
    gp = lambda: _world(robot, part, grasp.point)  # noqa: E731

    def rot():
        T = body_pose(robot.data, part)
        return _down_rot(T[:3, :3] @ np.asarray(grasp.x_axis, float))

    def roll_ok(h: float) -> bool:
        """The wrist roll the grasp needs from this heading is within A5's ±167.5° (with a margin): with
        the hand pointing down and A5 at 0 the tcp's x axis points back along the heading."""
        x = rot()[:, 0]
        back = np.array([-math.cos(h), -math.sin(h)])
        roll = math.atan2(back[0] * x[1] - back[1] * x[0], back @ x[:2])
        if avoid is not None and abs((h - avoid + math.pi) % (2 * math.pi) - math.pi) < math.radians(60):
            return False
        return abs(roll) < youbot.JOINT_RANGE[4][1] - 0.35

    return Sequence(
        drive_to(robot, gp, PICK_REACH, obstacles, others, heading_ok=roll_ok),
        *close_on(robot, part, weld, lambda: gp() + [0, 0, grasp.approach_height], gp, rot),
        Deferred(lambda: Reach(robot, Goal(gp() + [0, 0, LIFT], rot=rot()), speed=0.08, tol=0.01)),
        present(robot),
    )


def hand_off(giver: RobotHandle, taker: RobotHandle, part: int, giver_weld: str, taker_weld: str,
             station, axis=(1.0, 0.0, 0.0), obstacles=(), with_ring: bool = True, ring_along: bool = False,
             wait=None) -> Skill:
    """The taker drives to face the part the giver holds up (from the giver's far side), takes the Torq
    tool if it needs it and has not, and takes the part; the giver lets go and backs off.

    `ring_along`: the ring's axis along the part's (from its hole to its free end), the hand pointing
    45° down with the wrist above the ring — the posture for a short part whose ring station is too low
    for the wrist to be below it; the arm reaches it turned back over the base (A1 near ±169°), so the
    taker stands turned `LOW_YAW` from facing the part, nearer (`HANDOFF_LOW_REACH`); the giver came to
    the taker beside the assembly and leaves it room: to `wait()` (a base pose out of the way of every
    stance at the assembly, skills.parking), or without one `GIVER_LEAVES` straight back."""
    def where():
        p = _world(giver, part, station)
        gx, gy, _ = giver.base_pose()
        h = heading_to((p[0], p[1]), (gx, gy)) + math.pi  # continue from the giver through the part
        return p, h

    def drive():
        p, h = where()
        yaw = (h + 2 * math.pi) % (2 * math.pi) - math.pi + (LOW_YAW if ring_along else 0.0)  # facing back at the giver
        reach = (HANDOFF_LOW_REACH if ring_along else HANDOFF_REACH) if with_ring else HANDOFF_GRIP_REACH
        pose = (p[0] + reach * math.cos(h), p[1] + reach * math.sin(h), yaw)
        if ring_along:  # the giver has come to the taker: where it stands, or the nearest free turn of it
            tx, ty, _ = taker.base_pose()
            h = heading_to((p[0], p[1]), (tx, ty))
            pose = standoff(taker, p, reach, obstacles, [part], [h + math.pi + a for a in _TURNS], [giver],
                            yaw_offset=LOW_YAW) or pose
        elif standoff(taker, p, reach, obstacles, [part], [h + math.pi], [giver], yaw_offset=0.0) is None:
            # straight through the part from the giver is taken (a part lying there): the free place
            # nearest the taker up to 60° round the part from it
            pose = standoff(taker, p, reach, obstacles, [part], [h + math.pi + a for a in _TURNS], [giver]) or pose
        return Navigate(taker, pose, obstacles=obstacles, others=[giver], ignore=[part])

    def meet():
        """The giver brings the part to where the taker stands (`ring_along`: a short part, taken from
        above, needs no way past the giver's hand): the part `HANDOFF_LOW_REACH` (else `HANDOFF_REACH`)
        from the taker toward the giver, or turned round the taker as far as 60° where that is taken, the
        giver facing the taker with the part held `PRESENT` ahead. The taker need not cross the rows of
        parts."""
        tx, ty, _ = taker.base_pose()
        gx, gy, _ = giver.base_pose()
        u = heading_to((tx, ty), (gx, gy))
        d = HANDOFF_LOW_REACH if ring_along else HANDOFF_REACH
        for a in _TURNS:
            meet_at = (tx + d * math.cos(u + a), ty + d * math.sin(u + a), 0.0)
            pose = standoff(giver, meet_at, PRESENT[0], obstacles, [part], [u + a + math.pi], [taker])
            if pose is not None:
                return Navigate(giver, pose, obstacles=obstacles, others=[taker], ignore=[part])
        return Sequence()  # no free place: the taker goes to the giver

    met = []  # whether the giver came to the taker (then it leaves the taker room)

    def brought():
        met.append(True)
        return Sequence(Deferred(meet), Deferred(drive))

    if ring_along:
        steps = [brought()]
    elif with_ring:  # the taker comes to the giver's far side; when it cannot get there, the giver brings it
        steps = [Otherwise(Deferred(drive), brought, when=("blocked", "timeout"))]
    else:
        steps = [Deferred(drive)]
    if with_ring:
        steps.append(Deferred(lambda: Sequence() if toolmod.coupled(taker) else toolmod.ToolUndock(taker)))
    steps.append(HandOff(giver, taker, part, giver_weld, taker_weld, station, axis, with_ring=with_ring,
                         ring_along=ring_along))
    steps.append(park(giver))
    if with_ring:  # the giver came to the taker beside the assembly: it leaves the taker room to drive
        def leave():
            if not met:
                return Sequence()
            x, y, yaw = giver.base_pose()
            goal = wait() if wait is not None else None
            if goal is None:
                goal = (x - GIVER_LEAVES * math.cos(yaw), y - GIVER_LEAVES * math.sin(yaw), yaw)
            return Navigate(giver, goal, obstacles=obstacles, others=[taker], tol=0.05, timeout=20.0)
        steps.append(Untroubled(Deferred(leave)))
    return Sequence(*steps)


class Otherwise(Skill):
    """`first`; if it fails with one of the causes `when`, the skill `then()` builds instead (its failure
    is the action's)."""

    def __init__(self, first: Skill, then, when=("blocked",)):
        super().__init__()
        self.first, self.then, self.when = first, then, tuple(when)
        self.second = None

    def step(self, t, dt):
        if self.second is None:
            st = self.first.tick(t)
            if not (st.failed and st.cause in self.when):
                return st
            self.second = self.then()
        return self.second.tick(t)


class Untroubled(Skill):
    """A courtesy move whose failure does not fail the action (the part is already where it must be)."""

    def __init__(self, skill: Skill):
        super().__init__()
        self.skill = skill

    def step(self, t, dt):
        st = self.skill.tick(t)
        return DONE if st.failed else st


_TURNS = [math.radians(a) for a in (0, 15, -15, 30, -30, 45, -45, 60, -60)]


def park(robot: RobotHandle) -> Skill:
    """The arm straight up (q = 0, the upright pose): out of the way, the smallest footprint."""
    return MoveJoints(robot, PARK)


def _heading_vec(robot) -> np.ndarray:
    yaw = robot.base_pose()[2]
    return np.array([math.cos(yaw), math.sin(yaw), 0.0])


def attach(robot: RobotHandle, part: int, part_hole, target: int, target_hole, joint_weld: str, ring_weld: str,
           obstacles=(), others=(), true_part_hole=None, true_target_hole=None, ring_along: bool = False,
           clear_end: float = 0.45, heading_ok=None, lift=None, **screw) -> Skill:
    """With the part in the Torq ring: drive to face the target hole, align, screw, fix, pull the ring
    off over the part's end (the base helps), and park the arm. `ring_along`: the part was taken with
    the ring's axis along it (hand_off): the base stands nearer and turned as for that hand-off.
    `clear_end`: how far from its hole along its axis the ring is off the part (its length and a margin).
    `heading_ok(yaw)`: which stances may be taken (the arm's way to the hole clear of the assembly); the
    stance is driven into straight along its heading (`drive_in`). `lift()`: how far the hand must rise to
    pass over the part it screws into (sim/actions: the wrist, under the ring, pushed the stool's shelf
    standing 0.25 m up along); the ring rises that much before the base drives."""
    def hole_point():
        return hole_world(robot.data, target, target_hole)[0]

    def lift_off():
        d = robot.data
        p, a = hole_world(d, part, part_hole)
        ring = d.xpos[robot.ring_body]
        # beyond the part's far end along its axis: the ring's distance from the hole plus clearance
        along = float((ring - p) @ a)
        frame = _ring_frame(robot)
        keep = d.xmat[robot.ring_body].reshape(3, 3)[:, 0].copy()  # the ring's axis as it is (±a)
        return Reach(robot, Goal(ring + a * max(0.05, clear_end - along), axis=keep), frame=frame, whole_body=True,
                     speed=0.06, tol=0.01, tol_deg=5.0, timeout=20.0)

    def back_off():
        """(ring_along) The base backs LOW_BACK_OFF straight away from the assembly it stood close to (turned,
        0.48 m from the hole), so that the next drive or turn does not begin against it."""
        x, y, yaw = robot.base_pose()
        goal = (x - LOW_BACK_OFF * math.cos(yaw), y - LOW_BACK_OFF * math.sin(yaw), yaw)
        return Navigate(robot, goal, obstacles=obstacles, others=others, tol=0.03, timeout=15.0)

    def carry():
        """The ring up before the base drives: (ring_along) to LOW_CARRY_Z, the part hangs from it, its end
        down near the floor as it was taken, and would sweep the target part (the shelf) along; else by
        `lift()`."""
        d = robot.data
        ring = d.xpos[robot.ring_body].copy()
        dz = LOW_CARRY_Z - ring[2] if ring_along else lift()
        if dz < 0.005:
            return Sequence()
        keep = d.xmat[robot.ring_body].reshape(3, 3)[:, 0].copy()
        return Reach(robot, Goal(ring + [0.0, 0.0, dz], axis=keep), frame=_ring_frame(robot),
                     speed=0.08, tol=0.01, tol_deg=3.0, plan=False)

    return Sequence(
        *([Deferred(carry)] if ring_along or lift is not None else []),
        Deferred(lambda: drive_in(robot, hole_point(), SCREW_LOW_REACH if ring_along else SCREW_REACH, obstacles,
                                  others, ignore=[part], heading_ok=heading_ok,
                                  yaw_offset=LOW_YAW if ring_along else 0.0)),
        Screw(robot, part, part_hole, target, target_hole, joint_weld, ring_weld, true_part_hole=true_part_hole,
              true_target_hole=true_target_hole, **screw),
        Deferred(lift_off),
        park(robot),
        *([Untroubled(Deferred(back_off))] if ring_along else []),
    )


def _ring_frame(robot):
    from .reach import Frame
    from .screw import frame_from_axis
    d = robot.data
    R = d.xmat[robot.ring_body].reshape(3, 3)
    return Frame.held(robot, frame_from_axis(d.xpos[robot.ring_body], R[:, 0]), axis=(1.0, 0.0, 0.0))


def tool_undock(robot: RobotHandle) -> Skill:
    return Sequence(toolmod.ToolUndock(robot), park(robot))


def tool_dock(robot: RobotHandle) -> Skill:
    return Sequence(toolmod.ToolDock(robot), park(robot))


def flip(robots, bodies, grasp_points, welds, direction, segments: int = 1, obstacles=(), rate_deg: float = 6.0,
         standoff_reach: float = 0.635) -> Skill:
    """Each robot drives to face its grasp point along `direction` (a horizontal unit vector, where the
    assembly's top tips to), grasps it with the approach along `direction` (tcp x down), then all turn
    the assembly together (flip.Flip, `segments` × 90°), let go and back off.

    `bodies`: the assembly's bodies (the first is the frame of `grasp_points`, one per robot);
    `welds`: each robot's grasp weld name for bodies[0]."""
    from .flip import Flip
    from ..robot.handle import eq_id
    from .grasp import Release

    d = np.array([direction[0], direction[1], 0.0])
    d /= np.linalg.norm(d)
    yaw = math.atan2(d[1], d[0])
    main = bodies[0]
    others = list(robots)

    def approach(r, k):
        gp = lambda: _world(r, main, grasp_points[k])  # noqa: E731
        mates = [o for o in others if o is not r]
        return Sequence(
            Deferred(lambda: Navigate(r, (*(gp()[:2] - standoff_reach * d[:2]), yaw), obstacles=obstacles,
                                      others=mates, ignore=bodies, tol=0.004)),
            *close_on(r, main, welds[k], lambda: gp() - 0.08 * d, gp, lambda: _facing(r, gp())),
        )

    def release(r, k):
        return Sequence(Release(r, welds[k]),
                        Deferred(lambda: Reach(r, Goal(r.tcp_pos() - 0.06 * r.tcp_mat()[:, 2], axis=r.tcp_mat()[:, 2]),
                                               whole_body=True, speed=0.08, tol=0.01, tol_deg=5.0)),
                        park(r))

    from .status import Parallel
    eqs = lambda: [eq_id(robots[0].model, w) for w in welds]  # noqa: E731
    return Sequence(
        Parallel(*[approach(r, k) for k, r in enumerate(robots)]),
        Deferred(lambda: Flip(robots, bodies, d, welds=eqs(), segments=segments, rate_deg=rate_deg)),
        Parallel(*[release(r, k) for k, r in enumerate(robots)]),
    )
