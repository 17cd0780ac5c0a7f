"""Which parts one robot cannot put on their place and two robots can: a part heavier than one robot
carries and no heavier than two carry (the bench's stretcher), and the wrist's load of a panel held by an
upright edge (issue #9 item 6: the chair's back).

    team_placed(kit, asm, build) -> {part type: Verdict | Heavy}   # the types whose attach is a team action
    edge_loads(width, mass, bottom_z) -> Verdict                    # the panel rule, on plain numbers
    heavy(mass) -> Heavy                                            # the weight rule, on plain numbers

The weight rule: a part that weighs more than one youBot's payload (PAYLOAD_KG, 0.5 kg) cannot be carried
by one robot at all (the simulator's executor fails its one-robot pick `too heavy`), and two youBots carry
twice that together (1 kg, the paper's Section IX: they lift the table's top so); so a part of more than
0.5 kg and at most 1 kg gets the two-robot attach, whatever its shape (the bench's stretcher, 0.69 kg: a
bar). One heavier than 1 kg (the stool's seat and shelf, 1.09 kg; the Lack table's top, the base part, is
never attached) is too heavy for the team as well, and keeps its one-robot actions: the executor then fails
it `too heavy` with its weight, the honest cause. The weight rule is about what the team lifts only: how
two robots take the part from where it lies is the simulator's.

A panel (a single box, the gripper spans its thickness, that thickness horizontal at its place, its top
above where a hand reaching down can grasp it) is held by an upright edge, the fingers across its
thickness and the approach in its plane, level or slanted by `t` (positive: down; ikeabot.sim.grasps).
The wrist's pitch joint (A4) then carries, about an axis along the panel's normal (static, the panel
still):

    hand(t)   = (HAND_LEVEL_NM + TOOL_NM) * cos t              (the hand's own links past A4, the Torq tool)
    one hand:  hand(t) + m g (WRIST_BACK cos t + width / 2 - depth(t))    (A4 to the panel's centre of mass)
    two hands: hand(t) + (m g / 2) WRIST_BACK cos t            (one hand on each upright edge, each carrying
                                                                half the weight at its own grip)

Two hands: each carries half the weight where it grips, and the panel's moment about its normal is taken
by the pair (one lifting at each end), not by either wrist; any couple the two grips exert on each other
is statically undetermined and can only be measured (benchmarks/panels.py --team: 1.00-1.11 N·m in
physics for the 0.49 kg back-sized panel held level, the figure here 1.30 without the tool).
`depth(t)`: how far in from the edge the tcp goes (grasps._edge_depth: the palm's corner clears the edge
when slanted). At its place the hand is at least GRIP_ABOVE over the face the panel stands on (the pads
clear of it), and a slant down puts the wrist WRIST_BACK sin t above the tcp, which must stay at most
WRIST_TOP high (the arm straight up); slanted up (t < 0) the wrist is below the hand. The slants tried
are benchmarks/panels.py's: 60 deg down to 45 deg up.

The Torq tool is counted as coupled to the wrist: an assembly robot places a part with it coupled (the
single attach requires it), and the team action leaves the tools as they are (a tool step ordered
after it would not stay so: the dispatcher relaxes orderings that only sequence robot state).

The rule: a panel needs two robots to be placed when no slant reachable at its place keeps one hand's
load within A4's effort (WRIST_EFFORT_NM) and some slant keeps the two-hand load within it, and the
panel weighs no more than two robots carry (2 x PAYLOAD_KG). Its pick and carry stay one robot's
(the pick from the floor may slant the hand steeply down: 60 deg, the shortest lever).

Numbers (the youBot: ikeabot.sim.robot.youbot, ../shared/YOUBOT.md): A4's effort 2 N·m, WRIST_BACK
0.205 m, WRIST_TOP 0.245 + 0.155 + 0.135 = 0.535 m, HAND_LEVEL_NM 0.81 N·m (the gravity moment about
A4 of the links past it with the hand level, from the MuJoCo model: benchmarks/panels.py, tested),
TOOL_NM 0.31 N·m (the tool's 0.08 kg housing at the tcp, 0.20 m from A4, and its 0.05 kg ring 0.10 m
ahead of it). Without the tool the figures agree with benchmarks/panels.py's static torques from the
MuJoCo model within 0.03 N·m (one hand; two hands: benchmarks/panels.py's two-hand column, the same
model on MuJoCo's kinematics). The chair's back (0.45 m wide, 0.49 kg, standing on the seat 0.48 m up):
one hand 2.55 N·m at best (2.33 without the tool; slanted up 45 deg: slanted down the wrist would be
above 0.535 m), two hands 1.14 N·m each at best (45 deg up; 1.61 level): a team place. The bench's
trestle (0.45 kg, on the top 0.04 m up) is placed by one hand slanted 60 deg down (1.84 N·m, 1.68
without the tool): not a team place.

The rule is about strength only: whether two robots also reach the place is the simulator's
(ikeabot.sim.actions._place_team): the chair's back taken from the floor is not (a grip does not change
while it is carried upright), taken from the kit's support (parts.yaml `layout.support`) it is.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

G = 9.81
WRIST_EFFORT_NM = 2.0  # A4's effort (URDF; youbot.JOINT_EFFORT[3])
WRIST_BACK = 0.205  # m: A4's axis behind the tcp along the approach (youbot.TCP_PAST_A4)
WRIST_TOP = 0.535  # m: the highest A4 gets, the arm straight up (shoulder 0.245 m + links 0.155 + 0.135)
HAND_LEVEL_NM = 0.81  # N·m: the links past A4 (arm_link_4, arm_link_5, palm, fingers) about A4, hand level
TOOL_NM = 0.31  # N·m: the Torq tool coupled (0.08 kg at 0.20 m from A4, its ring 0.05 kg at 0.305 m), hand level
GRIP_ABOVE = 0.02  # m: the tcp at least this far above the face the panel stands on (pads 16 mm half height)
PAYLOAD_KG = 0.5  # what one youBot carries (youbot.PAYLOAD_KG; two together 1 kg, the paper's Section IX)
TOP_GRASP_Z = 0.32  # m: a panel whose top is higher is held by an edge (grasps.Gripper top_reach_z + pad_depth)
SPAN = 0.066  # m: the thickest a panel the fingers close across (0.070 m open less the 4 mm margin)
SLANTS_DEG = (60, 45, 30, 15, 0, -15, -30, -45)  # benchmarks/panels.py's (up: the pads hold 1.2 mm at 45)


def edge_depth(t: float) -> float:
    """m the tcp goes in from an upright edge with the approach slanted `t` rad (ikeabot.sim.grasps)."""
    from ikeabot.sim.grasps import Gripper, _edge_depth

    return _edge_depth(Gripper.youbot(), t)[0]


@dataclass(frozen=True)
class Verdict:
    """The rule on one panel at its place: the least load on A4 (N·m) each way, at which slant (deg)."""

    one_hand_nm: float
    one_hand_slant: float
    two_hands_nm: float
    two_hands_slant: float
    mass: float

    @property
    def needs_two(self) -> bool:
        return (self.one_hand_nm > WRIST_EFFORT_NM and self.two_hands_nm <= WRIST_EFFORT_NM
                and self.mass <= 2 * PAYLOAD_KG)

    def text(self) -> str:
        return (f"held by one upright edge, the Torq tool on the wrist, A4 carries {self.one_hand_nm:.2f} N·m at best ({self.one_hand_slant:+.0f} deg), "
                f"two hands {self.two_hands_nm:.2f} N·m each ({self.two_hands_slant:+.0f} deg); A4's effort "
                f"{WRIST_EFFORT_NM:g} N·m")


def load(width: float, mass: float, t_deg: float, hands: int, tool: bool = True) -> float:
    """Static torque (N·m) on each hand's A4 for the panel held by `hands` (1 or 2) upright edges at slant t,
    with the Torq tool coupled to the wrist or not."""
    t = math.radians(t_deg)
    lever = WRIST_BACK * math.cos(t) + (width / 2 - edge_depth(t) if hands == 1 else 0.0)  # to the COM / the grip
    return (HAND_LEVEL_NM + (TOOL_NM if tool else 0.0)) * math.cos(t) + mass * G * lever / hands


def edge_loads(width: float, mass: float, bottom_z: float) -> Verdict:
    """The least A4 load one hand and two hands need to hold a panel `width` m wide (across its upright
    edges) of `mass` kg standing with its bottom `bottom_z` m up, over the slants whose wrist is reachable."""
    tcp = bottom_z + GRIP_ABOVE
    reachable = [t for t in SLANTS_DEG if tcp + WRIST_BACK * math.sin(math.radians(t)) <= WRIST_TOP]
    if not reachable:
        return Verdict(math.inf, math.nan, math.inf, math.nan, mass)
    one = min((load(width, mass, t, 1), t) for t in reachable)
    two = min((load(width, mass, t, 2), t) for t in reachable)
    return Verdict(one[0], one[1], two[0], two[1], mass)


@dataclass(frozen=True)
class Heavy:
    """The weight rule on one part: more than one robot's payload and no more than two robots'."""

    mass: float

    @property
    def needs_two(self) -> bool:
        return PAYLOAD_KG < self.mass <= 2 * PAYLOAD_KG

    def text(self) -> str:
        return (f"it weighs {self.mass:.2f} kg, more than one youBot's {PAYLOAD_KG:g} kg payload and within "
                f"two youBots' {2 * PAYLOAD_KG:g} kg")


def heavy(mass: float) -> Heavy:
    return Heavy(float(mass))


def _masses(kit) -> dict:
    """Each part type's mass as the simulator weighs it (the spec's `mass`/`density`, else its default)."""
    from ikeabot.sim.kit import KitError, kit_from_spec

    if not kit.path or not Path(kit.path).is_file():
        return {}
    try:
        return {name: float(t.mass) for name, t in kit_from_spec(kit.path).types.items()}
    except KitError:
        return {}


def team_placed(kit, asm, build) -> dict:
    """{part type: Verdict | Heavy} for the types attached to the assembly that one robot cannot place and two
    can: by weight (Heavy), else as a panel held by an edge at its place (Verdict)."""
    masses = _masses(kit)
    out = {}
    for p in asm.placed[1:]:
        if p.type in masses and p.type not in out and heavy(masses[p.type]).needs_two:
            out[p.type] = heavy(masses[p.type])
    for t, v in panel_verdicts(kit, asm, build).items():
        if v.needs_two and t not in out:
            out[t] = v
    return out


def panel_verdicts(kit, asm, build) -> dict:
    """{part type: Verdict} for every panel of the assembly held by an edge at its place, judged there as
    the build attaches it (its phase's up: the build's, or the resting pose's after the re-orientation)."""
    masses = _masses(kit)
    placed = {p.instance: p for p in asm.placed}

    def corners(p):
        lo, hi = kit.part(p.type).geometry.bounds
        c = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        return (np.asarray(p.pose, float) @ c.T).T[:, :3]

    out = {}
    for p in asm.placed[1:]:
        part = kit.part(p.type)
        if p.type in out or p.type not in masses or len(part.geometry.shapes) != 1:
            continue
        shape = part.geometry.shapes[0]
        if shape.kind != "box":
            continue
        phase = build.phase.get(p.instance, 1)
        up = np.asarray(build.up if phase == 1 else build.rest.up, float)
        up = up / np.linalg.norm(up)
        axes = np.asarray(p.pose, float)[:3, :3] @ np.asarray(shape.pose, float)[:3, :3]
        size = np.asarray(shape.size, float)
        thin = int(np.argmin(size))
        if size[thin] > SPAN or abs(float(axes[:, thin] @ up)) > math.sin(math.radians(10.0)):
            continue  # not a panel standing on an edge at its place
        floor = min(float((corners(q) @ up).min()) for i, q in placed.items() if build.phase.get(i, 1) <= phase)
        h = corners(p) @ up - floor
        if float(h.max()) <= TOP_GRASP_Z:
            continue  # low enough to be held from above
        across = [k for k in range(3) if k != thin and abs(float(axes[:, k] @ up)) < 0.5]
        if not across:
            continue
        out[p.type] = edge_loads(float(size[across[0]]), masses[p.type], float(h.min()))
    return out
