"""A team flip with a fresh grasp for every 90° segment (Section VIII).

    team_flip(robots, bodies, weld_of, segments=2, obstacles=(), direction=None) -> Skill

`robots`: RobotHandles (two or more; they share two sides); `bodies`: the assembly's body ids;
`weld_of(k, body)`: robot k's grasp weld name on `body`; `obstacles`: every part body (the bases
drive around the assembly, not through it).

First every robot whose Torq tool is coupled docks it. The flip direction (one of the assembly's
horizontal box axes, either way) and which robot takes which side are chosen when the flip starts,
for the shortest drives. Then for each segment:

1. the hinge is the assembly's bottom edge furthest along the direction (flip.hinge);
2. each robot's grip is the best side grip for THIS segment's arc (flip_grips.side_grips): the
   robots stand across the flip direction, the approach along the hinge axis, so the turn is the
   wrist's roll, the arc the arm's height and the base driving along;
3. they drive to their stances, open, come in 8 cm along the approach, close (grasp welds);
4. flip.Flip turns the assembly about the hinge, each tcp on its arc, paces matched, until the
   grips' reach (`stop_deg`, ≤ 90°);
5. they let go and back off along the approach; the assembly settles on the next face by its own
   weight when the grips stopped short of 90° (a grip on a part that ends lying on the floor must
   let go before its lower finger meets the floor); the segment fails with 'dropped part' if
   the assembly did not come to rest turned by about 90°.

When the grips of step 2 stop short of the segment's tipping angle (where the centre of mass passes
over the hinge, `tipping_deg`; let go before it, the assembly would fall back: the stool's shelf
with its 0.2 m legs tips at 76°, its leg grips reach 59°), the segment is turned in two parts: after
step 4 the robots re-grasp one at a time, the one nearest the hinge first, while the others hold the
assembly where it is; each takes the best grip for the rest of the turn (side_grips of the tilted
assembly, which must reach `TIP_MARGIN` past the tipping angle), and Flip turns it on from there.

So one continuous grasp never has to cover 180° (the second segment would turn a rigid hand to
point back at its own robot): the re-grasp between segments is the paper's "the position of the
virtual hinge is then updated to the next corner" with the arm's starting shape chosen anew.
"""
from __future__ import annotations

import math

import numpy as np

from ..robot.handle import body_pose, eq_id
from . import tool as toolmod
from .actions import Deferred
from .flip import Flip, hinge
from .flip_grips import PRE_GRASP, comfortable_reach, side_grips
from .grasp import Grasp, Open, Release
from .navigate import Navigate
from .reach import Goal, MoveJoints, Reach
from .status import DONE, RUNNING, Parallel, Sequence, Skill, failed

TIP_MARGIN = 4.0  # deg past its tipping angle the assembly is let go of short of 90° (it falls onto its side)
BACK_OFF = 0.40  # m: along the approach after letting go (clear of what lies above the hand before the arm rises)
UNLOAD = 0.012  # m: the hand lowered after letting go of an assembly that rests on its lower finger
FINGERS_OUT = 0.07  # m: the fingers (46 mm past the palm, 15 mm past the tcp) off the part
PARK = (0.0, 0.0, 0.0, 0.0, 0.0)


def _name(r) -> str:
    return r.names.prefix.rstrip("/")


def flip_directions(model, data, bodies) -> list[np.ndarray]:
    """The horizontal axes of the assembly's largest box geom, both ways (the edges it can tip over)."""
    best, axes = -1.0, None
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) in set(bodies) and model.geom_type[g] == 6:  # mjGEOM_BOX
            vol = float(np.prod(model.geom_size[g]))
            if vol > best:
                best, axes = vol, data.geom_xmat[g].reshape(3, 3).copy()
    out = []
    for k in range(3):
        a = axes[:, k] if axes is not None else np.eye(3)[:, k]
        h = np.array([a[0], a[1], 0.0])
        if np.linalg.norm(h) > 0.9:
            h /= np.linalg.norm(h)
            out += [h, -h]
    return out or [np.array([1.0, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0])]


def tipping_deg(model, data, bodies, hinge) -> float:
    """The turn about `hinge` = (point, axis) at which the bodies' centre of mass passes over the hinge
    (turning about axis = up × direction takes the top toward direction)."""
    point, axis = np.asarray(hinge[0], float), np.asarray(hinge[1], float)
    mass = np.array([model.body_mass[b] for b in bodies])
    com = (mass[:, None] * np.array([data.xipos[b] for b in bodies])).sum(axis=0) / mass.sum()
    ahead = np.cross(axis, [0.0, 0.0, 1.0])  # = direction
    r = com - point
    return math.degrees(math.atan2(-float(r @ ahead), float(r[2])))


class _Plan:
    """What is decided when the flip starts: the direction and each robot's side."""

    def __init__(self):
        self.direction = None
        self.sides = None


class Settle(Skill):
    """Waits until the assembly rests (every body slower than 1 cm/s and 2°/s for 0.3 s); then checks it
    turned by about `expect_deg` about `axis` since `start_R` (else 'dropped part')."""

    def __init__(self, robots, bodies, axis_fn, start_fn, expect_deg: float = 90.0, timeout: float = 8.0):
        super().__init__()
        self.r, self.bodies = robots[0], list(bodies)
        self.axis_fn, self.start_fn = axis_fn, start_fn
        self.expect, self.timeout = expect_deg, timeout
        self.still_since = None

    def step(self, t, dt):
        d = self.r.data
        v = max(float(np.linalg.norm(d.cvel[b][3:])) for b in self.bodies)
        w = max(float(np.linalg.norm(d.cvel[b][:3])) for b in self.bodies)
        if v < 0.01 and w < math.radians(2.0):
            self.still_since = t if self.still_since is None else self.still_since
        else:
            self.still_since = None
        if self.still_since is not None and t - self.still_since >= 0.3:
            turned = self.turned()
            if abs(turned - self.expect) > 8.0:
                return failed("dropped part", f"the assembly came to rest turned {turned:.0f} deg, not "
                                              f"{self.expect:.0f} deg (it fell back or over)")
            return DONE
        if self.elapsed(t) > self.timeout:
            return failed("timeout", f"the assembly did not come to rest in {self.timeout:g} s")
        return RUNNING

    def turned(self) -> float:
        return _turned(self.r.data.xmat[self.bodies[0]].reshape(3, 3), self.start_fn())


def team_flip(robots, bodies, weld_of, segments: int = 2, obstacles=(), direction=None, rate_deg: float = 6.0,
              timeout: float = 60.0) -> Skill:
    robots, bodies = list(robots), [int(b) for b in bodies]
    plan = _Plan()
    if direction is not None:
        d = np.array([direction[0], direction[1], 0.0])
        plan.direction = d / np.linalg.norm(d)

    def dock(r):
        return Deferred(lambda: toolmod.ToolDock(r) if toolmod.coupled(r) else Sequence())

    def decide():
        m, d = robots[0].model, robots[0].data
        pts = np.array([d.xpos[b] for b in bodies])
        centre = pts.mean(axis=0)
        best = None
        for dirn in ([plan.direction] if plan.direction is not None else flip_directions(m, d, bodies)):
            s = np.cross([0.0, 0.0, 1.0], dirn)
            for order in ((1, -1), (-1, 1)):
                sides = [order[k % 2] for k in range(len(robots))]
                cost = sum(float(np.linalg.norm(r.base_pose()[:2] - (centre[:2] + side * 0.9 * s[:2])))
                           for r, side in zip(robots, sides))
                if best is None or cost < best[0]:
                    best = (cost, dirn, sides)
        _, plan.direction, plan.sides = best
        return Sequence()

    steps = [Parallel(*[dock(r) for r in robots]), Deferred(decide)]
    for k in range(segments):
        steps.append(Deferred(lambda k=k: _segment(robots, bodies, weld_of, plan, obstacles, rate_deg, timeout, k)))
    return Sequence(*steps)


def _segment(robots, bodies, weld_of, plan, obstacles, rate_deg, timeout, k):
    m, d = robots[0].model, robots[0].data
    # the assembly may have turned a little about the vertical as it came down: the edge it tips over
    # now is the one nearest the flip's direction
    direction = max(flip_directions(m, d, bodies), key=lambda v: float(v @ plan.direction))
    h = hinge(m, d, bodies, direction)
    why: dict = {}
    grips = side_grips(m, d, bodies, direction, h, why)
    chosen = _choose(robots, plan.sides, grips, why, k)
    if not isinstance(chosen, list):
        return chosen  # failed: no grip
    stop = min(g.stop_deg for g in chosen)
    tip = tipping_deg(m, d, bodies, h)
    split = stop < 89.5 and stop < tip + TIP_MARGIN  # let go there it would fall back: re-grasp partway
    hold = {"grips": list(chosen), "welds": [weld_of(i, g.body) for i, g in enumerate(chosen)], "end": stop}
    start_R = {}

    def point_of(g):
        T = body_pose(d, g.body)
        return T[:3, :3] @ np.asarray(g.point) + T[:3, 3]

    def approach(i, r, g):
        mates = [o for o in robots if o is not r]
        a = np.asarray(g.approach)
        weld = hold["welds"][i]
        return Sequence(
            Navigate(r, g.stance, obstacles=list(obstacles), others=mates, tol=0.004),
            Open(r),
            # planned arm move, then whole body: a base a few mm off the arm plane is corrected by the base
            Deferred(lambda: Reach(r, Goal(point_of(g) - PRE_GRASP * a, rot=g.rot()), speed=0.12, tol=0.02,
                                   tol_deg=4.0)),
            Deferred(lambda: Reach(r, Goal(point_of(g) - PRE_GRASP * a, rot=g.rot()), whole_body=True, speed=0.06,
                                   tol=0.003)),
            Deferred(lambda: Reach(r, Goal(point_of(g), rot=g.rot()), whole_body=True, speed=0.04, tol=0.002)),
            Grasp(r, g.body, weld),
        )

    def release(i, r, last=True):
        def out_of_jaws():  # first straight out along the approach as it is now (it turned with the assembly)
            a = r.tcp_mat()[:, 2]
            return Reach(r, Goal(r.tcp_pos() - FINGERS_OUT * a, axis=a), whole_body=True, speed=0.08, tol=0.01,
                         tol_deg=8.0, timeout=6.0)

        def back_off():  # then level, clear of whatever lies above the hand, before the arm rises
            a = r.tcp_mat()[:, 2]
            h = np.array([a[0], a[1], 0.0]) / max(1e-9, float(np.hypot(a[0], a[1])))
            return Reach(r, Goal(r.tcp_pos() - (BACK_OFF - FINGERS_OUT) * h, axis=a), whole_body=True, speed=0.15,
                         tol=0.02, tol_deg=8.0, timeout=8.0)

        def unload():  # the assembly set down on its own feet: the lower finger out from under it
            return Reach(r, Goal(r.tcp_pos() - [0.0, 0.0, UNLOAD], axis=r.tcp_mat()[:, 2]), whole_body=True,
                         speed=0.02, tol=0.004, tol_deg=8.0, timeout=4.0)

        steps = [Release(r, hold["welds"][i])]
        if last and hold["end"] >= 89.5 and abs(float(r.tcp_mat()[2, 1])) > 0.7:  # fingers one above the other
            steps.append(Deferred(unload))
        return Sequence(*steps, Deferred(out_of_jaws), Deferred(back_off), MoveJoints(r, PARK))

    def flip(stop_deg):
        eqs = [eq_id(m, w) for w in hold["welds"]]
        return Flip(robots, bodies, direction, welds=eqs, segments=1, rate_deg=rate_deg, timeout=timeout,
                    stop_deg=stop_deg, stance=comfortable_reach)

    def first():
        start_R["R"] = d.xmat[bodies[0]].reshape(3, 3).copy()
        return flip(stop)

    def regrasp(i):
        """Robot i lets go and takes the best grip for the rest of the turn; the others hold."""
        r = robots[i]

        def take():
            turned = _turned(d.xmat[bodies[0]].reshape(3, 3), start_R["R"])
            hn = hinge(m, d, bodies, direction)
            why2: dict = {}
            need = max(1.0, tip + TIP_MARGIN - turned)
            later = side_grips(m, d, bodies, direction, hn, why2, turn_deg=90.0 - turned, min_deg=min(need, 45.0))
            held = [g for j, g in enumerate(hold["grips"]) if j != i]
            options = [g for g in later[plan.sides[i]] if g.stop_deg >= need and _apart(g, held)]
            if not options:
                return failed("unreachable", f"{_name(r)}: turned {turned:.0f} of 90 deg (segment {k + 1}), no grip "
                                             f"on its side takes the assembly past its tipping angle ({tip:.0f} deg; "
                                             f"rejected: {_rejected(why2, plan.sides[i]) or 'none'})")
            g = options[0]
            hold["grips"][i] = g
            hold["welds"][i] = weld_of(i, g.body)
            return approach(i, r, g)

        return Sequence(release(i, r, last=False), Deferred(take))

    def rest():
        turned = _turned(d.xmat[bodies[0]].reshape(3, 3), start_R["R"])
        more = min(g.stop_deg for g in hold["grips"])
        hold["end"] = turned + more
        return flip(more)

    steps = [Parallel(*[approach(i, r, g) for i, (r, g) in enumerate(zip(robots, chosen))]), Deferred(first)]
    if split:
        # the robot whose grip is nearest the hinge (the most force to hold with) lets go first
        for i in sorted(range(len(robots)), key=lambda j: chosen[j].lever_m):
            steps.append(Deferred(lambda i=i: regrasp(i)))
        steps.append(Deferred(rest))
    steps += [
        Parallel(*[Deferred(lambda i=i, r=r: release(i, r)) for i, r in enumerate(robots)]),
        Settle(robots, bodies, lambda: h[1], lambda: start_R["R"]),
    ]
    return Sequence(*steps)


def _choose(robots, sides, grips, why, k):
    """Each robot's grip for segment k: the best on its side not within 0.1 m of one already taken."""
    chosen = []
    for r, side in zip(robots, sides):
        options = [g for g in grips[side] if _apart(g, chosen)]
        if not options:
            return failed("unreachable", f"{_name(r)}: no part of the assembly to hold on its side for segment "
                                         f"{k + 1} (rejected: {_rejected(why, side) or 'no box geoms'})")
        chosen.append(options[0])
    return chosen


GRIP_APART = 0.1  # m: two robots' grips on one body at least this far apart


def _apart(g, taken) -> bool:
    """Whether grip g is not within GRIP_APART of a grip already taken on the same body (points in the
    body's frame: the distance is the same in the world's)."""
    return all(g.body != c.body or np.linalg.norm(np.asarray(g.point) - np.asarray(c.point)) > GRIP_APART
               for c in taken)


def _rejected(why, side) -> str:
    """The side_grips rejections on one side, counted: "3 not upright, 1 too high"."""
    return ", ".join(f"{n} {reason}" for reason, n in sorted(why.get(side, {}).items()))


def _turned(R, R0) -> float:
    """Degrees R is turned from R0."""
    Q = R @ R0.T
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(Q) - 1.0) / 2.0))))
