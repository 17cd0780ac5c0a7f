"""A KUKA youBot (holonomic base, 5-DOF arm, parallel gripper) and its Torq tool, as MjSpec elements.

Figures and their sources are in ../shared/YOUBOT.md and docs/robots.md. Use:

    spec = mujoco.MjSpec.from_string(scene_xml)          # or build the scene in the spec
    names = add_robot(spec, "robot_0/", (x, y, yaw_deg))  # as many as needed, distinct prefixes
    holds = add_holds(spec, names, ["part_leg_0", ...])   # inactive grasp welds, one per part body
    exclude_self(spec, names)                             # no self-collision within one robot
    model = spec.compile()

`add_robot` adds, under `prefix`:

- the base body (`base`): planar joints `base_x`, `base_y` (slides along the START heading's
  x/y axes) and `base_yaw` (hinge), each driven by a velocity actuator with a force limit; a
  0.570 × 0.360 × 0.100 m box of 22 kg whose centre (`base_link`) is 0.084 m above the floor;
  the four mecanum wheels are visual only (see docs/robots.md);
- the arm: joints `a1`…`a5` (yaw, pitch, pitch, pitch, roll) in the "upright = 0" convention,
  position actuators `a1`…`a5` with forcerange from the URDF efforts (9.5, 9.5, 6, 2, 1 N·m);
- the gripper: slide joints `finger_l`, `finger_r` (0 … 0.030 m each, gap 0.010 … 0.070 m)
  coupled by a joint equality, one position actuator `gripper` (ctrl = finger travel in metres),
  high-friction pads `pad_l`/`pad_r`; site `tcp` between the pads (z = approach, y = closing);
- the Torq tool: a separate free body `tool` whose frame coincides with `tcp` when coupled, with
  a ring 0.10 m ahead of the tcp whose axis is (x − z)/√2 in the tool frame (vertical when the
  approach points 45° up, which keeps the wrist torque of a held 0.5 kg leg within A4's 2 N·m
  and the fingers clear of the leg) (`ring_slide` along the ring axis and `ring_spin` about it), actuators
  `ring_slide` (position, m) and `ring_spin` (velocity, rad/s, ±3 N·m as in Section VII); welds
  `tool_dock` (tool ↔ base plate, ACTIVE at start) and `tool_couple` (tool ↔ wrist, inactive).

Collision bits: robot geoms have contype 4 and conaffinity 7, so they touch a floor or part whose
contype has bit 1 or 2 (the scene's floor is contype 2, parts contype 1) and each other. The Torq
tool and its ring have no contacts (the ring's elastic cables are modelled by a weld, see
skills/screw.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

# --- figures (docs/robots.md lists the sources) ---
BASE_SIZE = (0.570, 0.360, 0.100)
BASE_MASS = 22.0
BASE_Z = 0.084  # base_link above the floor (URDF: wheel radius 0.05 + 0.034)
WHEEL_XY = (0.228, 0.158)
WHEEL_R = 0.05
WHEEL_MASS = 0.4
ARM_MOUNT = (0.143, 0.0, 0.046)  # arm_link_0 on base_link
A1_OFFSET = (0.024, 0.0, 0.096)  # arm_joint_1 on arm_link_0
A2_OFFSET = (0.033, 0.0, 0.019)  # A2 0.033 radial from A1, 0.245 m above the floor
L2, L3 = 0.155, 0.135
A5_OFFSET = 0.081  # A5 (roll) frame past A4 (Webots)
FINGER_BASE = 0.093  # finger bodies past the A5 frame: tips 0.081 + 0.093 + 0.046 = 0.220 past A4
FINGER_LEN = 0.046
TCP_PAST_A4 = 0.205  # tcp site: middle of the pads
LINK_MASS = (0.845, 2.412, 1.155, 0.934, 0.877, 0.251)  # arm_link_0..5 (URDF "Alu data sheet")
PALM_MASS = 0.1
FINGER_MASS = 0.03  # Webots (URDF 0.01 is a placeholder)
JOINT_RANGE = ((-2.9496, 2.9496), (-1.1345, 1.5708), (-2.6354, 2.5482), (-1.7890, 1.7890), (-2.9234, 2.9234))
JOINT_EFFORT = (9.5, 9.5, 6.0, 2.0, 1.0)  # N·m (URDF)
JOINT_SPEED = math.pi / 2  # rad/s (URDF, Webots)
ARM_KP = (200.0, 200.0, 120.0, 60.0, 20.0)  # position servo gains (N·m/rad), ours
ARM_ARMATURE = (0.1, 0.1, 0.05, 0.03, 0.02)  # reflected rotor inertia, ours (rotor inertia not found)
ARM_DAMPING = 1.0  # URDF placeholder
FINGER_TRAVEL = 0.030  # per finger (LUHbots modified gripper; gap up to 0.07 m for 0.05 m legs)
FINGER_GAP0 = 0.010  # gap with both fingers at 0
FINGER_FORCE = 10.0  # N (URDF says 1 N; see docs/robots.md)
PAD_FRICTION = (2.0, 0.02, 0.001)
PAYLOAD_KG = 0.5  # per robot: the paper rates two youBots together at 1 kg (Section IX)
BASE_SPEED = 0.8  # m/s (LUHbots)
BASE_YAW_RATE = 1.6  # rad/s (LUHbots)
BASE_FORCE = 300.0  # N per planar axis, ours
BASE_TORQUE = 100.0  # N·m, ours
TOOL_MASS = 0.10  # housing; Torq figures not given in the paper
RING_OFFSET = 0.10  # ring centre past the tcp, along the approach
RING_TILT = math.pi / 4  # ring axis cos·x − sin·z in the tool frame: vertical with the approach 45° up
RING_RADIUS = 0.040
RING_TORQUE = 3.0  # N·m (Section VII)
RING_STROKE = 0.03  # ring travel along its axis each way
DOCK_POS = (0.167, 0.25, 0.03)  # tool frame on the base_link frame: on a plate on the base's left side

ROBOT_CONTYPE = 4
ROBOT_CONAFFINITY = 7


@dataclass(frozen=True)
class RobotNames:
    """Names of one robot's elements in the compiled model (all carry the prefix)."""

    prefix: str
    start: tuple[float, float, float]  # x, y, yaw (degrees) at build time
    base: str
    base_joints: tuple[str, str, str]
    base_actuators: tuple[str, str, str]
    arm_joints: tuple[str, ...]
    arm_actuators: tuple[str, ...]
    arm_bodies: tuple[str, ...]
    fingers: tuple[str, str]  # finger joints
    finger_bodies: tuple[str, str]
    pads: tuple[str, str]  # pad geoms
    gripper_actuator: str
    palm: str  # the body grasp welds attach to
    tcp: str  # site
    tool: str
    tool_frame: str  # site on the tool that must meet the tcp to couple
    ring: str  # ring body (the leg is welded to it)
    ring_actuators: tuple[str, str]  # (slide, spin)
    ring_joints: tuple[str, str]
    tool_dock: str  # weld tool ↔ base
    tool_couple: str  # weld tool ↔ palm
    bodies: tuple[str, ...] = field(default=())  # every body of the robot except the tool


@dataclass(frozen=True)
class Holds:
    """The inactive grasp welds of one robot: part body → weld name."""

    grip: dict  # palm ↔ part
    ring: dict  # Torq ring ↔ part


def _quat_yaw(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def _geom(body, name, gtype, size, pos=(0, 0, 0), quat=None, mass=None, rgba=(0.9, 0.5, 0.1, 1), collide=True,
          friction=None, fromto=None):
    g = body.add_geom()
    g.name = name
    g.type = gtype
    g.size = list(size) + [0.0] * (3 - len(size))
    if fromto is not None:
        g.fromto = list(fromto)
    else:
        g.pos = list(pos)
        if quat is not None:
            g.quat = list(quat)
    if mass is not None:
        g.mass = mass
    g.rgba = list(rgba)
    if collide:
        g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
        g.group = 3
    else:
        g.contype, g.conaffinity = 0, 0
        g.group = 2
    if friction is not None:
        g.friction = list(friction)
        g.condim = 4
    return g


def _joint(body, name, jtype, axis, rng=None, damping=0.0, armature=0.0, degree=False):
    """`rng` in SI units (rad, m); `degree`: the spec's compiler reads hinge ranges in degrees."""
    j = body.add_joint()
    j.name = name
    j.type = jtype
    j.axis = list(axis)
    if rng is not None:
        scale = 180.0 / math.pi if degree and jtype == mujoco.mjtJoint.mjJNT_HINGE else 1.0
        j.range = [v * scale for v in rng]
        j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    j.damping = [damping, 0.0, 0.0]
    j.armature = armature
    return j


def _position(spec, name, joint, kp, force, ctrl, dampratio=1.0):
    a = spec.add_actuator()
    a.name = name
    a.target = joint
    a.trntype = mujoco.mjtTrn.mjTRN_JOINT
    a.set_to_position(kp=kp, dampratio=dampratio)
    a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    a.forcerange = [-force, force]
    a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    a.ctrlrange = list(ctrl)
    return a


def _velocity(spec, name, joint, kv, force, ctrl):
    a = spec.add_actuator()
    a.name = name
    a.target = joint
    a.trntype = mujoco.mjtTrn.mjTRN_JOINT
    a.set_to_velocity(kv=kv)
    a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    a.forcerange = [-force, force]
    a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    a.ctrlrange = [-ctrl, ctrl]
    return a


def add_robot(spec: mujoco.MjSpec, prefix: str, start=(0.0, 0.0, 0.0)) -> RobotNames:
    """Add one youBot (and its docked Torq tool) to `spec`, at `start` = (x m, y m, yaw degrees)."""
    if not prefix:
        raise ValueError("add_robot: a non-empty prefix is needed to keep several robots apart")
    p = prefix
    x, y, yaw_deg = (float(v) for v in start)
    yaw = math.radians(yaw_deg)
    G = mujoco.mjtGeom
    J = mujoco.mjtJoint

    base = spec.worldbody.add_body()
    base.name = p + "base"
    base.pos = [x, y, BASE_Z]
    base.quat = _quat_yaw(yaw)
    jx = _joint(base, p + "base_x", J.mjJNT_SLIDE, (1, 0, 0))
    jy = _joint(base, p + "base_y", J.mjJNT_SLIDE, (0, 1, 0))
    jz = _joint(base, p + "base_yaw", J.mjJNT_HINGE, (0, 0, 1))
    for j in (jx, jy, jz):
        j.armature = 0.5
    grey, dark, orange = (0.25, 0.25, 0.28, 1), (0.1, 0.1, 0.1, 1), (0.95, 0.55, 0.1, 1)
    _geom(base, p + "base_box", G.mjGEOM_BOX, [s / 2 for s in BASE_SIZE], mass=BASE_MASS, rgba=grey)
    for sx in (-1, 1):
        for sy in (-1, 1):
            _geom(base, f"{p}wheel_{'f' if sx > 0 else 'r'}{'l' if sy > 0 else 'r'}", G.mjGEOM_CYLINDER,
                  [WHEEL_R, 0.025], pos=(sx * WHEEL_XY[0], sy * WHEEL_XY[1], -0.034),
                  quat=[math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0], mass=WHEEL_MASS, rgba=dark,
                  collide=False)
    _geom(base, p + "link0", G.mjGEOM_CYLINDER, [0.07, 0.048],
          pos=(ARM_MOUNT[0] + 0.024, 0, ARM_MOUNT[2] + 0.048), mass=LINK_MASS[0], rgba=orange)
    # dock plate (steel plate of Section VII.A.1) under the docked tool
    _geom(base, p + "dock_plate", G.mjGEOM_BOX, [0.06, 0.003, 0.05],
          pos=(DOCK_POS[0], BASE_SIZE[1] / 2 + 0.003, 0.0), mass=0.1, rgba=(0.6, 0.6, 0.65, 1), collide=False)
    base.add_site(name=p + "dock", pos=list(DOCK_POS), size=[0.01, 0, 0])

    link1 = base.add_body()
    link1.name = p + "link1"
    link1.pos = [ARM_MOUNT[0] + A1_OFFSET[0], 0, ARM_MOUNT[2] + A1_OFFSET[2]]
    link2 = link1.add_body()
    link2.name = p + "link2"
    link2.pos = list(A2_OFFSET)
    link3 = link2.add_body()
    link3.name = p + "link3"
    link3.pos = [0, 0, L2]
    link4 = link3.add_body()
    link4.name = p + "link4"
    link4.pos = [0, 0, L3]
    link5 = link4.add_body()
    link5.name = p + "link5"
    link5.pos = [0, 0, A5_OFFSET]
    axes = ((0, 0, 1), (0, 1, 0), (0, 1, 0), (0, 1, 0), (0, 0, 1))
    arm_joints = tuple(f"{p}a{i + 1}" for i in range(5))
    for k, (body, axis) in enumerate(zip((link1, link2, link3, link4, link5), axes)):
        _joint(body, arm_joints[k], J.mjJNT_HINGE, axis, JOINT_RANGE[k], ARM_DAMPING, ARM_ARMATURE[k],
               degree=spec.compiler.degree)
    _geom(link1, p + "link1_g", G.mjGEOM_CAPSULE, [0.045], fromto=(0, 0, -0.02, A2_OFFSET[0], 0, A2_OFFSET[2]),
          mass=LINK_MASS[1], rgba=orange)
    _geom(link2, p + "link2_g", G.mjGEOM_CAPSULE, [0.035], fromto=(0, 0, 0, 0, 0, L2), mass=LINK_MASS[2],
          rgba=orange)
    _geom(link3, p + "link3_g", G.mjGEOM_CAPSULE, [0.03], fromto=(0, 0, 0, 0, 0, L3), mass=LINK_MASS[3],
          rgba=orange)
    _geom(link4, p + "link4_g", G.mjGEOM_CAPSULE, [0.028], fromto=(0, 0, 0, 0, 0, A5_OFFSET - 0.01),
          mass=LINK_MASS[4], rgba=orange)
    _geom(link5, p + "link5_g", G.mjGEOM_CYLINDER, [0.03, 0.015], pos=(0, 0, 0.015), mass=LINK_MASS[5], rgba=dark)
    _geom(link5, p + "palm", G.mjGEOM_BOX, [0.025, 0.047, 0.0265], pos=(0, 0, 0.0665), mass=PALM_MASS, rgba=dark)
    tcp = TCP_PAST_A4 - A5_OFFSET
    link5.add_site(name=p + "tcp", pos=[0, 0, tcp], size=[0.006, 0, 0])

    fingers, fbodies, pads = [], [], []
    for side, sign in (("l", 1), ("r", -1)):
        fb = link5.add_body()
        fb.name = f"{p}finger_{side}_body"
        fb.pos = [0, sign * FINGER_GAP0 / 2, FINGER_BASE]
        _joint(fb, f"{p}finger_{side}", J.mjJNT_SLIDE, (0, sign, 0), (0, FINGER_TRAVEL), 2.0, 0.01)
        _geom(fb, f"{p}finger_{side}_g", G.mjGEOM_BOX, [0.010, 0.005, FINGER_LEN / 2],
              pos=(0, sign * 0.009, FINGER_LEN / 2), mass=FINGER_MASS, rgba=grey)
        _geom(fb, f"{p}pad_{side}", G.mjGEOM_BOX, [0.010, 0.002, 0.016],
              pos=(0, sign * 0.002, FINGER_LEN - 0.016), mass=0.002, rgba=(0.1, 0.6, 0.2, 1), friction=PAD_FRICTION)
        fingers.append(f"{p}finger_{side}")
        fbodies.append(fb.name)
        pads.append(f"{p}pad_{side}")
    eq = spec.add_equality()
    eq.name = p + "finger_couple"
    eq.type = mujoco.mjtEq.mjEQ_JOINT
    eq.name1, eq.name2 = fingers[1], fingers[0]
    eq.data = [0, 1, 0, 0, 0] + [0] * 7

    base_acts = (p + "base_x", p + "base_y", p + "base_yaw")
    _velocity(spec, base_acts[0], jx.name, 2000.0, BASE_FORCE, BASE_SPEED)
    _velocity(spec, base_acts[1], jy.name, 2000.0, BASE_FORCE, BASE_SPEED)
    _velocity(spec, base_acts[2], jz.name, 500.0, BASE_TORQUE, BASE_YAW_RATE)
    for k in range(5):
        _position(spec, arm_joints[k], arm_joints[k], ARM_KP[k], JOINT_EFFORT[k], JOINT_RANGE[k])
    _position(spec, p + "gripper", fingers[0], 300.0, FINGER_FORCE, (0, FINGER_TRAVEL))

    # --- the Torq tool, docked on the base plate ---
    c, s = math.cos(yaw), math.sin(yaw)
    dock_world = np.array([x + c * DOCK_POS[0] - s * DOCK_POS[1], y + s * DOCK_POS[0] + c * DOCK_POS[1],
                           BASE_Z + DOCK_POS[2]])
    tool_quat = _tool_dock_quat(yaw)
    tool = spec.worldbody.add_body()
    tool.name = p + "tool"
    tool.pos = list(dock_world)
    tool.quat = list(tool_quat)
    tool.add_freejoint(name=p + "tool_free")
    metal = (0.55, 0.55, 0.6, 1)
    _geom(tool, p + "tool_handle", G.mjGEOM_BOX, [0.008, 0.012, 0.02], mass=0.03, rgba=metal, collide=False)
    _geom(tool, p + "tool_housing", G.mjGEOM_BOX, [0.012, 0.05, 0.012], pos=(0, 0, 0.012 - 0.02 + 0.0),
          mass=TOOL_MASS - 0.05, rgba=(0.2, 0.2, 0.2, 1), collide=False)
    tool.add_site(name=p + "tool_frame", pos=[0, 0, 0], size=[0.006, 0, 0])
    slide = tool.add_body()
    slide.name = p + "ring_carrier"
    slide.pos = [0, 0, RING_OFFSET]
    slide.quat = [math.cos(RING_TILT / 2), 0.0, math.sin(RING_TILT / 2), 0.0]  # ring axis = tool x turned about y
    _joint(slide, p + "ring_slide", J.mjJNT_SLIDE, (1, 0, 0), (-RING_STROKE, RING_STROKE), 5.0, 0.05)
    _geom(slide, p + "ring_carrier_g", G.mjGEOM_SPHERE, [0.004], mass=0.01, rgba=metal, collide=False)
    ring = slide.add_body()
    ring.name = p + "ring"
    _joint(ring, p + "ring_spin", J.mjJNT_HINGE, (1, 0, 0), None, 0.05, 0.01)
    n = 10
    for k in range(n):
        a0, a1 = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
        _geom(ring, f"{p}ring_{k}", G.mjGEOM_CAPSULE, [0.005],
              fromto=(0, RING_RADIUS * math.cos(a0), RING_RADIUS * math.sin(a0),
                      0, RING_RADIUS * math.cos(a1), RING_RADIUS * math.sin(a1)),
              mass=0.004, rgba=(0.8, 0.7, 0.4, 1), collide=False)
    ring.add_site(name=p + "ring_centre", pos=[0, 0, 0], size=[0.005, 0, 0])
    _position(spec, p + "ring_slide", p + "ring_slide", 2000.0, 40.0, (-RING_STROKE, RING_STROKE))
    _velocity(spec, p + "ring_spin", p + "ring_spin", 1.0, RING_TORQUE, 4 * math.pi)

    dock = spec.add_equality()
    dock.name = p + "tool_dock"
    dock.type = mujoco.mjtEq.mjEQ_WELD
    dock.objtype = mujoco.mjtObj.mjOBJ_BODY
    dock.name1, dock.name2 = base.name, tool.name
    rel = _dock_relpose()
    dock.data = [0, 0, 0, *rel, 1.0, 0.0]
    dock.active = True
    couple = spec.add_equality()
    couple.name = p + "tool_couple"
    couple.type = mujoco.mjtEq.mjEQ_WELD
    couple.objtype = mujoco.mjtObj.mjOBJ_BODY
    couple.name1, couple.name2 = link5.name, tool.name
    couple.data = [0, 0, 0, 0, 0, tcp, 1, 0, 0, 0, 1.0, 0.0]
    couple.active = False
    for e in (dock, couple):
        e.solref = [0.004, 1]
        e.solimp = [0.99, 0.999, 0.001, 0.5, 2]

    bodies = (base.name, link1.name, link2.name, link3.name, link4.name, link5.name, *fbodies)
    return RobotNames(
        prefix=p, start=(x, y, yaw_deg), base=base.name, base_joints=(jx.name, jy.name, jz.name),
        base_actuators=base_acts, arm_joints=arm_joints, arm_actuators=arm_joints,
        arm_bodies=(link1.name, link2.name, link3.name, link4.name, link5.name),
        fingers=(fingers[0], fingers[1]), finger_bodies=(fbodies[0], fbodies[1]), pads=(pads[0], pads[1]),
        gripper_actuator=p + "gripper", palm=link5.name, tcp=p + "tcp", tool=tool.name,
        tool_frame=p + "tool_frame", ring=ring.name, ring_actuators=(p + "ring_slide", p + "ring_spin"),
        ring_joints=(p + "ring_slide", p + "ring_spin"), tool_dock=dock.name, tool_couple=couple.name,
        bodies=bodies)


def _tool_dock_rot() -> np.ndarray:
    """The docked tool's orientation in the base frame: approach (z) down, ring axis (x) along the base's x."""
    return np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])


def dock_in_base() -> np.ndarray:
    """The docked tool frame (4×4) in the base body's frame."""
    T = np.eye(4)
    T[:3, :3] = _tool_dock_rot()
    T[:3, 3] = DOCK_POS
    return T


def _dock_relpose() -> list[float]:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, _tool_dock_rot().reshape(9))
    return [*DOCK_POS, *q]


def _tool_dock_quat(yaw: float) -> np.ndarray:
    Rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1.0]])
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, (Rz @ _tool_dock_rot()).reshape(9))
    return q


def add_holds(spec: mujoco.MjSpec, robot: RobotNames, bodies) -> Holds:
    """Inactive welds palm ↔ body and Torq ring ↔ body for every body in `bodies` (the parts)."""
    grip, ring = {}, {}
    for b in bodies:
        for table, frame, tag in ((grip, robot.palm, "grip"), (ring, robot.ring, "ring")):
            e = spec.add_equality()
            e.name = f"{robot.prefix}{tag}__{b}"
            e.type = mujoco.mjtEq.mjEQ_WELD
            e.objtype = mujoco.mjtObj.mjOBJ_BODY
            e.name1, e.name2 = frame, b
            e.active = False
            e.solref = [0.004, 1]
            e.solimp = [0.99, 0.999, 0.001, 0.5, 2]
            table[b] = e.name
    return Holds(grip, ring)


def exclude_self(spec: mujoco.MjSpec, robot: RobotNames) -> None:
    """No contacts between two bodies of the same robot (parent-child pairs are filtered anyway)."""
    bodies = robot.bodies
    for i, a in enumerate(bodies):
        for b in bodies[i + 1:]:
            ex = spec.add_exclude()
            ex.bodyname1, ex.bodyname2 = a, b


def add_robots(spec: mujoco.MjSpec, starts, part_bodies=(), prefix="robot_{}/") -> list[tuple[RobotNames, Holds]]:
    """N robots at `starts` [(x, y, yaw_deg)...], prefixes `prefix.format(k)`, with holds on `part_bodies`."""
    out = []
    for k, start in enumerate(starts):
        names = add_robot(spec, prefix.format(k), start)
        holds = add_holds(spec, names, list(part_bodies))
        exclude_self(spec, names)
        out.append((names, holds))
    return out


def arm_fk(q) -> np.ndarray:
    """The tcp pose (4×4) in the base_link frame for arm angles q (5,), upright = 0; for tests and planning."""
    def rz(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def ry(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])

    def tr(v):
        T = np.eye(4)
        T[:3, 3] = v
        return T

    T = tr((ARM_MOUNT[0] + A1_OFFSET[0], 0, ARM_MOUNT[2] + A1_OFFSET[2])) @ rz(q[0])
    T = T @ tr(A2_OFFSET) @ ry(q[1]) @ tr((0, 0, L2)) @ ry(q[2]) @ tr((0, 0, L3)) @ ry(q[3])
    T = T @ tr((0, 0, A5_OFFSET)) @ rz(q[4]) @ tr((0, 0, TCP_PAST_A4 - A5_OFFSET))
    return T
