"""Seating a screwed joint: once the thread has bitten and been turned home it draws the part onto
the hole's axis and against the face, whatever the robot's alignment left (within the capture).

    weld_seated(model, data, eq, part, part_hole, target, target_hole)

switches the joint weld `eq` on at the relative pose in which the two TRUE holes (position, direction
into the body, each in its own body's frame) coincide, their directions opposite: the part is turned
by the small angle between the axes and moved by the offset between the holes (at most the capture
tolerance, across the axis: a hole's noise is in its face's plane, sim.scene), and MuJoCo's weld constraint pulls it
there. This is the physics of the screw, not a robot's decision: no skill reads the result.

The weld's anchor is the screw itself (the joined holes' point): MuJoCo holds the anchor's position
stiffly and yields a little in rotation under a sustained load (the flip's grip on a leg, the table
standing on its legs). With the anchor at a body's origin (MuJoCo's default) that small rotation swung
the joint itself: in the trials a leg 1.9 mm off its hole when screwed ended 5 mm off after the flip
(a 0.4 deg rotation about the table top's origin, held when the assembly fell asleep), though the weld
was violated by 0.003 mm at its anchor. About the screw, the same rotation leaves the holes together.
"""
from __future__ import annotations

import mujoco
import numpy as np

from ..robot.handle import body_pose


def _turn(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The least rotation taking unit vector a onto unit vector b."""
    v = np.cross(a, b)
    c = float(np.clip(a @ b, -1.0, 1.0))
    s = float(np.linalg.norm(v))
    if s < 1e-12:
        return np.eye(3)
    k = v / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def seated_pose(data, part: int, part_hole, target: int, target_hole) -> np.ndarray:
    """The part's world pose (4×4) with its true hole on the target's, the axes opposite."""
    Tp, Tt = body_pose(data, part), body_pose(data, target)
    a = Tp[:3, :3] @ np.asarray(part_hole[1], float)
    n = Tt[:3, :3] @ np.asarray(target_hole[1], float)
    R = _turn(a / np.linalg.norm(a), -n / np.linalg.norm(n)) @ Tp[:3, :3]
    h = Tt[:3, :3] @ np.asarray(target_hole[0], float) + Tt[:3, 3]
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = h - R @ np.asarray(part_hole[0], float)
    return T


def weld_seated(model, data, eq: int, part: int, part_hole, target: int, target_hole) -> None:
    """Switch weld `eq` (between `part` and `target`, either way round) on at the seated pose, anchored at
    the screw (the target's true hole)."""
    want = seated_pose(data, part, part_hole, target, target_hole)
    b1, b2 = int(model.eq_obj1id[eq]), int(model.eq_obj2id[eq])
    T1 = want if b1 == part else body_pose(data, b1)
    T2 = want if b2 == part else body_pose(data, b2)
    rel = np.linalg.inv(T1) @ T2
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, rel[:3, :3].reshape(9))
    # MuJoCo's weld: body 1's point relpos (eq_data[3:6], body 1's frame) is held on body 2's point anchor
    # (eq_data[0:3], body 2's frame), and body 2's orientation at relquat from body 1's
    Tt = body_pose(data, target)
    screw = Tt[:3, :3] @ np.asarray(target_hole[0], float) + Tt[:3, 3]  # world; on both holes once seated
    anchor = np.linalg.inv(T2) @ np.append(screw, 1.0)
    model.eq_data[eq, 0:3] = anchor[:3]
    model.eq_data[eq, 3:6] = (rel @ anchor)[:3]
    model.eq_data[eq, 6:10] = q
    data.eq_active[eq] = 1
