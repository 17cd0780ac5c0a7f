"""The MJCF scene of a kit: a floor, one free body per part, a mocap gripper per robot, welds.

Parts collide with the floor only (contype/conaffinity), so parts that are
joined or carried through one another do not fight their weld constraints.
Every pair of parts has a weld (`mate:A:B`) and every robot/part pair one
(`hold:R:P`), all inactive; the executor turns them on and sets their
relative pose when parts are attached or picked up.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from .kit import SimKit

TIMESTEP = 0.002
WELD_SOLREF = "0.004 1"
WELD_SOLIMP = "0.99 0.999 0.001"


def mj_name(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", text).strip("_") or "x"


def quat_of(R: np.ndarray) -> np.ndarray:
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, float).reshape(9))
    return q


@dataclass
class Scene:
    xml: str
    part_body: dict[str, str]  # instance → body name
    gripper_body: dict[str, str]  # robot path → mocap body name
    mate_weld: dict[frozenset, str] = field(default_factory=dict)  # {inst a, inst b} → weld name
    hold_weld: dict[tuple[str, str], str] = field(default_factory=dict)  # (robot, inst) → weld name
    start_poses: dict[str, np.ndarray] = field(default_factory=dict)
    gripper_home: dict[str, np.ndarray] = field(default_factory=dict)


def initial_layout(kit: SimKit, base: str, gap: float = 0.12) -> dict[str, np.ndarray]:
    """Parts scattered on the floor: the base part as it starts (the assembly frame's
    orientation, e.g. a table top upside down) at the origin, the others lying in
    their own frame in rows in front of it."""
    poses = {}
    base_pose = np.eye(4)
    base_pose[:3, :3] = kit.poses.get(base, np.eye(4))[:3, :3]
    corners = kit.part(base).corners() @ base_pose[:3, :3].T
    base_pose[:3, 3] = [-corners[:, 0].mean(), -corners[:, 1].mean(), -corners[:, 2].min()]
    poses[base] = base_pose
    y = (corners[:, 1] + base_pose[1, 3]).min() - gap
    for inst in sorted(i for i in kit.instances if i != base):
        c = kit.part(inst).corners()
        T = np.eye(4)
        T[:3, 3] = [-c[:, 0].mean(), y - c[:, 1].max(), -c[:, 2].min()]
        poses[inst] = T
        y -= (c[:, 1].max() - c[:, 1].min()) + gap
    return poses


def build_scene(kit: SimKit, robots: list[str], base: str) -> Scene:
    start = initial_layout(kit, base)
    lines = ['<mujoco model="ikeabot">',
             f'  <option timestep="{TIMESTEP}" integrator="implicitfast"/>',
             '  <default><geom friction="0.9 0.005 0.0001" condim="3"/></default>',
             '  <worldbody>',
             '    <geom name="floor" type="plane" size="5 5 0.05" contype="2" conaffinity="1"/>']
    part_body = {}
    for inst in sorted(kit.instances):
        part = kit.part(inst)
        body = f"part_{mj_name(inst)}"
        part_body[inst] = body
        T = start[inst]
        q = quat_of(T[:3, :3])
        lines.append(f'    <body name="{body}" pos="{_v(T[:3, 3])}" quat="{_v(q)}">')
        lines.append(f'      <freejoint name="{body}"/>')
        for k, box in enumerate(part.boxes):
            bq = quat_of(box.pose[:3, :3])
            lines.append(f'      <geom name="{body}_{k}" type="box" size="{_v(np.asarray(box.size) / 2)}" '
                         f'pos="{_v(box.pose[:3, 3])}" quat="{_v(bq)}" density="{part.density:g}" '
                         f'contype="1" conaffinity="2"/>')
        lines.append("    </body>")
    gripper_body, home = {}, {}
    for k, robot in enumerate(robots):
        body = f"gripper_{mj_name(robot)}"
        gripper_body[robot] = body
        home[robot] = np.array([-1.0, -0.4 + 0.8 * k, 0.7])
        lines.append(f'    <body name="{body}" mocap="true" pos="{_v(home[robot])}">'
                     f'<site name="site_{mj_name(robot)}" size="0.02"/></body>')
    lines.append("  </worldbody>")
    lines.append("  <equality>")
    mate, hold = {}, {}
    insts = sorted(kit.instances)
    for i, a in enumerate(insts):
        for b in insts[i + 1:]:
            name = f"mate_{mj_name(a)}__{mj_name(b)}"
            mate[frozenset((a, b))] = name
            lines.append(f'    <weld name="{name}" body1="{part_body[a]}" body2="{part_body[b]}" '
                         f'active="false" solref="{WELD_SOLREF}" solimp="{WELD_SOLIMP}"/>')
    for robot in robots:
        for inst in insts:
            name = f"hold_{mj_name(robot)}__{mj_name(inst)}"
            hold[(robot, inst)] = name
            lines.append(f'    <weld name="{name}" body1="{gripper_body[robot]}" body2="{part_body[inst]}" '
                         f'active="false" solref="{WELD_SOLREF}" solimp="{WELD_SOLIMP}"/>')
    lines.append("  </equality>")
    lines.append("</mujoco>")
    return Scene("\n".join(lines) + "\n", part_body, gripper_body, mate, hold, start, home)


def _v(values) -> str:
    return " ".join(f"{float(x):.9g}" for x in values)
