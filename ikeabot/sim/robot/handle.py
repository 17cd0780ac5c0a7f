"""A robot in a compiled model: ids resolved once, state READ from physics, only `ctrl` WRITTEN.

    h = RobotHandle(model, data, names)        # names: youbot.RobotNames
    h.base_pose()                               # (x, y, yaw) in the world
    h.set_base_velocity(vx, vy, wz)             # world-frame command (clipped to the actuator range)
    h.arm_q(); h.set_arm(q)                     # joint angles / position setpoints
    h.tcp_pos(); h.tcp_mat()
    h.jacobian(body, point, base=True)          # (jacp, jacr) over [base_x, base_y, base_yaw, a1..a5]
    h.finger_contacts(body_id)                  # (left pad touches, right pad touches)

Equality switching (the only model edit skills make, allowed by the physics rule): `weld_now`
sets a weld's relpose to the CURRENT relative pose of its two bodies and switches it on, so
nothing jumps; `weld_off` switches it off.

`PhysicsGuard` steps the world and counts writes to qpos/qvel/mocap made between its steps
(`writes`, must stay 0): after each `mj_step` it keeps a copy of what physics produced and,
before the next one, compares.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from . import youbot


def _id(model, objtype, name: str) -> int:
    i = mujoco.mj_name2id(model, objtype, name)
    if i < 0:
        raise KeyError(f"no {objtype.name[6:].lower()} named {name!r} in the model")
    return i


class RobotHandle:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, names: youbot.RobotNames):
        O = mujoco.mjtObj
        self.model, self.data, self.names = model, data, names
        self.base_body = _id(model, O.mjOBJ_BODY, names.base)
        self.palm_body = _id(model, O.mjOBJ_BODY, names.palm)
        self.tool_body = _id(model, O.mjOBJ_BODY, names.tool)
        self.ring_body = _id(model, O.mjOBJ_BODY, names.ring)
        self.tcp_site = _id(model, O.mjOBJ_SITE, names.tcp)
        self.tool_site = _id(model, O.mjOBJ_SITE, names.tool_frame)
        self.base_joints = [_id(model, O.mjOBJ_JOINT, j) for j in names.base_joints]
        self.arm_joints = [_id(model, O.mjOBJ_JOINT, j) for j in names.arm_joints]
        self.base_act = [_id(model, O.mjOBJ_ACTUATOR, a) for a in names.base_actuators]
        self.arm_act = np.array([_id(model, O.mjOBJ_ACTUATOR, a) for a in names.arm_actuators])
        self.grip_act = _id(model, O.mjOBJ_ACTUATOR, names.gripper_actuator)
        self.ring_act = [_id(model, O.mjOBJ_ACTUATOR, a) for a in names.ring_actuators]
        ring_joints = [_id(model, O.mjOBJ_JOINT, j) for j in names.ring_joints]
        self.ring_qadr = [int(model.jnt_qposadr[j]) for j in ring_joints]
        finger_joints = [_id(model, O.mjOBJ_JOINT, j) for j in names.fingers]
        self.finger_qadr = [int(model.jnt_qposadr[j]) for j in finger_joints]
        self.pad_geoms = [_id(model, O.mjOBJ_GEOM, g) for g in names.pads]
        self.finger_bodies = [_id(model, O.mjOBJ_BODY, b) for b in names.finger_bodies]
        self.own_bodies = {_id(model, O.mjOBJ_BODY, b) for b in names.bodies}
        self.base_qadr = [int(model.jnt_qposadr[j]) for j in self.base_joints]
        self.base_dofs = [int(model.jnt_dofadr[j]) for j in self.base_joints]
        self.arm_qadr = np.array([int(model.jnt_qposadr[j]) for j in self.arm_joints])
        self.arm_dofs = np.array([int(model.jnt_dofadr[j]) for j in self.arm_joints])
        self.dofs = np.array(self.base_dofs + list(self.arm_dofs))
        self.arm_range = np.array([model.jnt_range[j] for j in self.arm_joints])
        self.start_yaw = np.radians(names.start[2])
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        # per-tick reads and writes without look-ups: the start heading's cos/sin, the ctrl ranges
        self._cs = (float(np.cos(self.start_yaw)), float(np.sin(self.start_yaw)))
        self._range = {int(a): (float(lo), float(hi)) for a, (lo, hi) in
                       ((a, model.actuator_ctrlrange[a]) for a in [*self.base_act, self.grip_act, *self.ring_act])}
        self._arm_lo = model.actuator_ctrlrange[self.arm_act][:, 0].copy()
        self._arm_hi = model.actuator_ctrlrange[self.arm_act][:, 1].copy()
        d0 = self.base_dofs[0]
        self._base_dof_slice = slice(d0, d0 + 3) if self.base_dofs == [d0, d0 + 1, d0 + 2] else self.base_dofs

    def scratch(self) -> mujoco.MjData:
        """A private MjData for planning (never stepped, never the simulation's state)."""
        if getattr(self, "_scratch", None) is None:
            self._scratch = mujoco.MjData(self.model)
        return self._scratch

    # --- base ---
    def base_pose(self) -> np.ndarray:
        """(x, y, yaw) of the base centre in the world."""
        p = self.data.xpos[self.base_body]
        R = self.data.xmat[self.base_body]  # row-major 3×3: R[1, 0] is entry 3
        return np.array([p[0], p[1], math.atan2(R[3], R[0])])

    def base_velocity(self) -> np.ndarray:
        """(vx, vy, wz) in the world frame."""
        qv = self.data.qvel[self._base_dof_slice]
        c, s = self._cs
        return np.array([c * qv[0] - s * qv[1], s * qv[0] + c * qv[1], qv[2]])

    def set_base_velocity(self, vx: float, vy: float, wz: float) -> None:
        c, s = self._cs
        self._ctrl(self.base_act[0], c * vx + s * vy)
        self._ctrl(self.base_act[1], -s * vx + c * vy)
        self._ctrl(self.base_act[2], wz)

    def set_base_joint_velocity(self, qv) -> None:
        """Velocities of the planar joints themselves (slides along the start heading's axes, yaw)."""
        for a, v in zip(self.base_act, qv):
            self._ctrl(a, v)

    def stop_base(self) -> None:
        self.set_base_velocity(0.0, 0.0, 0.0)

    # --- arm ---
    def arm_q(self) -> np.ndarray:
        return self.data.qpos[self.arm_qadr]  # (a copy: fancy indexing)

    def arm_cmd(self) -> np.ndarray:
        return self.data.ctrl[self.arm_act]  # (a copy)

    def set_arm(self, q) -> None:
        self.data.ctrl[self.arm_act] = np.clip(np.asarray(q, float), self._arm_lo, self._arm_hi)

    def tcp_pos(self) -> np.ndarray:
        return self.data.site_xpos[self.tcp_site].copy()

    def tcp_mat(self) -> np.ndarray:
        return self.data.site_xmat[self.tcp_site].reshape(3, 3).copy()

    def jacobian(self, body: int, point, base: bool = True):
        """Translational and rotational Jacobians (3×k each) of a world point fixed to `body`, over the
        base's planar joints (when `base`) and the five arm joints."""
        mujoco.mj_jac(self.model, self.data, self._jacp, self._jacr, np.asarray(point, float), body)
        cols = self.dofs if base else self.arm_dofs
        return self._jacp[:, cols], self._jacr[:, cols]  # (fancy indexing copies)

    # --- gripper ---
    def finger_travel(self) -> float:
        return float(self.data.qpos[self.finger_qadr[0]])

    def gap(self) -> float:
        q = self.data.qpos[self.finger_qadr]
        return float(youbot.FINGER_GAP0 + q[0] + q[1])

    def set_gripper(self, travel: float) -> None:
        self._ctrl(self.grip_act, travel)

    def gripper_cmd(self) -> float:
        return float(self.data.ctrl[self.grip_act])

    def finger_contacts(self, body: int) -> tuple[bool, bool]:
        """Whether each pad (or finger) touches `body`."""
        left = right = False
        d = self.data
        for k in range(d.ncon):
            c = d.contact[k]
            b1, b2 = self.model.geom_bodyid[c.geom[0]], self.model.geom_bodyid[c.geom[1]]
            for own, other in ((b1, b2), (b2, b1)):
                if other != body:
                    continue
                if own == self.finger_bodies[0]:
                    left = True
                elif own == self.finger_bodies[1]:
                    right = True
        return left, right

    def touches(self, body: int) -> bool:
        """Whether any geom of this robot (base, arm, gripper) touches `body`."""
        d = self.data
        for k in range(d.ncon):
            c = d.contact[k]
            b1, b2 = self.model.geom_bodyid[c.geom[0]], self.model.geom_bodyid[c.geom[1]]
            if (b1 == body and b2 in self.own_bodies) or (b2 == body and b1 in self.own_bodies):
                return True
        return False

    # --- Torq ring ---
    def ring_angle(self) -> float:
        return float(self.data.qpos[self.ring_qadr[1]])

    def ring_slide(self) -> float:
        return float(self.data.qpos[self.ring_qadr[0]])

    def set_ring(self, slide: float, spin_rate: float) -> None:
        self._ctrl(self.ring_act[0], slide)
        self._ctrl(self.ring_act[1], spin_rate)

    def _ctrl(self, act: int, value: float) -> None:
        lo, hi = self._range[act]
        self.data.ctrl[act] = min(max(float(value), lo), hi)


# --- equalities and reading bodies ---

def eq_id(model, name: str) -> int:
    return _id(model, mujoco.mjtObj.mjOBJ_EQUALITY, name)


def weld_now(model, data, eq: int) -> None:
    """Switch weld `eq` on at the current relative pose of its bodies (body2 in body1's frame)."""
    b1, b2 = int(model.eq_obj1id[eq]), int(model.eq_obj2id[eq])
    R1 = data.xmat[b1].reshape(3, 3)
    pos = R1.T @ (data.xpos[b2] - data.xpos[b1])
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, (R1.T @ data.xmat[b2].reshape(3, 3)).reshape(9))
    model.eq_data[eq, 0:3] = 0.0
    model.eq_data[eq, 3:6] = pos
    model.eq_data[eq, 6:10] = q
    data.eq_active[eq] = 1


def weld_off(data, eq: int) -> None:
    data.eq_active[eq] = 0


def body_pose(data, body: int) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = data.xmat[body].reshape(3, 3)
    T[:3, 3] = data.xpos[body]
    return T


class PhysicsGuard:
    """Steps the world; counts writes to qpos, qvel or mocap made by anyone between two steps."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self.model, self.data = model, data
        self.writes = 0
        self._seen = None

    def _snapshot(self):
        d = self.data
        return d.qpos.copy(), d.qvel.copy(), d.mocap_pos.copy(), d.mocap_quat.copy()

    def check(self) -> int:
        """Count a write if the state differs from what the last step left; returns the total."""
        if self._seen is not None:
            now = self._snapshot()
            if any(not np.array_equal(a, b) for a, b in zip(now, self._seen)):
                self.writes += 1
        return self.writes

    def step(self, n: int = 1) -> None:
        self.check()
        for _ in range(n):
            mujoco.mj_step(self.model, self.data)
        self._seen = self._snapshot()
