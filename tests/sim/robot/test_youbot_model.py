"""The youBot model: figures from ../shared/YOUBOT.md, kinematics, actuation, welds, write guard."""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from ikeabot.sim.robot import handle, workcell, youbot


@pytest.fixture(scope="module")
def cell():
    return workcell.build(parts=[workcell.Part("leg", (0.4, 0.05, 0.05), (1.2, 0.0, 0.025))],
                          robots=[(0.0, 0.0, 0.0), (0.0, 1.2, 90.0)])


def test_joint_ranges_and_effort(cell):
    m = cell.model
    h = cell.robots[0]
    ranges = [tuple(np.round(m.jnt_range[j], 4)) for j in h.arm_joints]
    assert ranges == [(-2.9496, 2.9496), (-1.1345, 1.5708), (-2.6354, 2.5482), (-1.789, 1.789), (-2.9234, 2.9234)]
    assert [float(m.actuator_forcerange[a][1]) for a in h.arm_act] == [9.5, 9.5, 6.0, 2.0, 1.0]
    axes = [tuple(m.jnt_axis[j]) for j in h.arm_joints]
    assert axes == [(0, 0, 1), (0, 1, 0), (0, 1, 0), (0, 1, 0), (0, 0, 1)]
    fingers = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f) for f in h.names.fingers]
    assert [tuple(m.jnt_range[f]) for f in fingers] == [(0.0, 0.03), (0.0, 0.03)]


def test_ranges_in_a_degree_spec():
    spec = mujoco.MjSpec.from_string("<mujoco><worldbody/></mujoco>")  # MJCF default: angles in degrees
    names = youbot.add_robot(spec, "r/", (0, 0, 0))
    m = spec.compile()
    a2 = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, names.arm_joints[1])
    assert np.allclose(m.jnt_range[a2], (-1.1345, 1.5708))


def test_masses_and_dimensions(cell):
    m = cell.model
    h = cell.robots[0]
    box = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, h.names.prefix + "base_box")
    assert np.allclose(2 * m.geom_size[box], youbot.BASE_SIZE)
    assert m.geom_bodyid[box] == h.base_body
    arm = sum(m.body_mass[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b)] for b in h.names.arm_bodies)
    assert arm == pytest.approx(sum(youbot.LINK_MASS[1:]) + youbot.PALM_MASS)
    assert m.body_mass[h.base_body] == pytest.approx(22.0 + 4 * 0.4 + youbot.LINK_MASS[0] + 0.1)
    a2 = m.body(h.names.arm_bodies[1])
    d = cell.data
    assert d.xpos[a2.id][2] == pytest.approx(0.245, abs=1e-3)  # A2 above the floor
    a1 = m.body(h.names.arm_bodies[0])
    assert d.xpos[a1.id][0] - d.xpos[h.base_body][0] == pytest.approx(0.167, abs=1e-6)  # 0.143 + 0.024
    # upright tip: A2 + 0.155 + 0.135 + 0.220
    tips = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in h.names.pads]
    top = max(d.geom_xpos[g][2] + m.geom_size[g][2] for g in tips)
    assert top == pytest.approx(0.245 + 0.155 + 0.135 + 0.220, abs=1e-3)


def test_fk_matches_model(cell):
    h = cell.robots[0]
    d = cell.data
    model = cell.model
    q = np.array([0.4, 0.7, 0.8, -0.5, 1.0])
    scratch = mujoco.MjData(model)
    scratch.qpos[:] = d.qpos
    scratch.qpos[h.arm_qadr] = q
    mujoco.mj_kinematics(model, scratch)
    T = youbot.arm_fk(q)
    base = np.array([0, 0, youbot.BASE_Z])
    assert np.allclose(T[:3, 3] + base, scratch.site_xpos[h.tcp_site], atol=1e-9)
    assert np.allclose(T[:3, :3], scratch.site_xmat[h.tcp_site].reshape(3, 3), atol=1e-9)


def test_servo_and_base_motion_without_writes():
    cell = workcell.build(robots=[(0.5, -0.5, 30.0)])
    h = cell.robots[0]
    q = np.array([0.3, 0.5, 0.6, 0.4, -0.2])
    for _ in range(150):  # ramp the setpoint at the joint speed limit, as the skills do
        cmd = h.arm_cmd()
        h.set_arm(cmd + np.clip(q - cmd, -youbot.JOINT_SPEED * 0.01, youbot.JOINT_SPEED * 0.01))
        h.set_base_velocity(0.2, 0.1, 0.0)
        cell.step()
    assert np.allclose(h.arm_q(), q, atol=0.05)
    v = h.base_velocity()
    assert v[:2] == pytest.approx([0.2, 0.1], abs=0.01)
    x, y, yaw = h.base_pose()
    assert math.degrees(yaw) == pytest.approx(30.0, abs=1.0)
    assert cell.guard.writes == 0


def test_guard_counts_a_write():
    cell = workcell.build(parts=[workcell.Part("box", (0.1, 0.1, 0.1), (1.0, 0.0, 0.05))], robots=[(0, 0, 0)])
    cell.step()
    assert cell.guard.writes == 0
    cell.data.qpos[-7] += 0.01  # a teleport of the box
    cell.step()
    assert cell.guard.writes == 1


def test_weld_now_keeps_pose():
    cell = workcell.build(parts=[workcell.Part("box", (0.05, 0.05, 0.05), (0.5, 0.0, 0.3), mass=0.2)],
                          robots=[(0, 0, 0)])
    h = cell.robots[0]
    box = cell.body("box")
    eq = handle.eq_id(cell.model, cell.holds[0].grip["box"])
    rel0 = np.linalg.inv(handle.body_pose(cell.data, h.palm_body)) @ handle.body_pose(cell.data, box)
    handle.weld_now(cell.model, cell.data, eq)
    for _ in range(100):
        cell.step()
    rel = np.linalg.inv(handle.body_pose(cell.data, h.palm_body)) @ handle.body_pose(cell.data, box)
    assert np.allclose(rel[:3, 3], rel0[:3, 3], atol=2e-3)  # held in the air, not dropped, no jump
    assert cell.data.xpos[box][2] > 0.25


def test_tool_starts_docked(cell):
    h = cell.robots[0]
    d = cell.data
    dock = handle.eq_id(cell.model, h.names.tool_dock)
    assert d.eq_active[dock] == 1
    rel = np.linalg.inv(handle.body_pose(d, h.base_body)) @ handle.body_pose(d, h.tool_body)
    assert np.allclose(rel[:3, 3], youbot.DOCK_POS, atol=1e-6)
