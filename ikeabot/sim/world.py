"""The running MuJoCo world: part poses, welds, and the kinematic operations of the steps.

- `grasp(robot, part)`: the part (with whatever is welded to it) moves to the
  robot's gripper site and is welded to the gripper;
- `release(robot, part)`: the gripper weld is switched off;
- `mate(fixed, hole, moving, hole)`: the moving part (the carried one, or the
  smaller subassembly) moves to its mated pose through the hole frames, and
  the weld between the two parts is activated at that relative pose;
- `flip(part)`: the welded subassembly rotates 180° about a virtual hinge:
  90° about its lowest edge, then the hinge moves to the next edge and it
  turns another 90° (paper, Section VIII), in small kinematic increments;
- `settle(t)`: mj_step for t seconds.
"""
from __future__ import annotations

import mujoco
import numpy as np

from .kit import SimKit, mate_pose
from .scene import Scene, quat_of


def axis_rotation(axis, angle: float) -> np.ndarray:
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, axis, angle)
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q)
    return R.reshape(3, 3)


class World:
    def __init__(self, kit: SimKit, scene: Scene):
        self.kit = kit
        self.scene = scene
        self.model = mujoco.MjModel.from_xml_string(scene.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.body = {i: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for i, b in scene.part_body.items()}
        self.qadr = {i: m.jnt_qposadr[m.body_jntadr[b]] for i, b in self.body.items()}
        self.vadr = {i: m.jnt_dofadr[m.body_jntadr[b]] for i, b in self.body.items()}
        self.mocap = {r: m.body_mocapid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b)]
                      for r, b in scene.gripper_body.items()}
        self.eq = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, n)
                   for n in list(scene.mate_weld.values()) + list(scene.hold_weld.values())}
        self.held: dict[str, str] = {}  # part → robot holding it
        self.joined: set[frozenset] = set()  # active mate welds
        self.log: list[str] = []
        mujoco.mj_forward(m, self.data)

    # ------------------------------------------------------------ poses
    def pose(self, inst: str) -> np.ndarray:
        b = self.body[inst]
        T = np.eye(4)
        T[:3, :3] = self.data.xmat[b].reshape(3, 3)
        T[:3, 3] = self.data.xpos[b]
        return T

    def set_pose(self, inst: str, T: np.ndarray) -> None:
        a, v = self.qadr[inst], self.vadr[inst]
        self.data.qpos[a:a + 3] = T[:3, 3]
        self.data.qpos[a + 3:a + 7] = quat_of(T[:3, :3])
        self.data.qvel[v:v + 6] = 0.0

    def gripper_pos(self, robot: str) -> np.ndarray:
        return self.data.mocap_pos[self.mocap[robot]].copy()

    def set_gripper(self, robot: str, pos, R=None) -> None:
        self.data.mocap_pos[self.mocap[robot]] = pos
        if R is not None:
            self.data.mocap_quat[self.mocap[robot]] = quat_of(R)

    def forward(self) -> None:
        mujoco.mj_forward(self.model, self.data)

    def corners(self, insts) -> np.ndarray:
        return np.vstack([self.kit.part(i).corners() @ self.pose(i)[:3, :3].T + self.pose(i)[:3, 3] for i in insts])

    # ------------------------------------------------------------ welds
    def _weld(self, name: str, body1_pose: np.ndarray, body2_pose: np.ndarray, on: bool) -> None:
        e = self.eq[name]
        if on:
            rel = np.linalg.inv(body1_pose) @ body2_pose  # body2 in body1's frame
            self.model.eq_data[e, 0:3] = 0.0
            self.model.eq_data[e, 3:6] = rel[:3, 3]
            self.model.eq_data[e, 6:10] = quat_of(rel[:3, :3])
            self.model.eq_data[e, 10] = 1.0
        self.data.eq_active[e] = on

    def _gripper_pose(self, robot: str) -> np.ndarray:
        T = np.eye(4)
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, self.data.mocap_quat[self.mocap[robot]])
        T[:3, :3] = R.reshape(3, 3)
        T[:3, 3] = self.data.mocap_pos[self.mocap[robot]]
        return T

    def cluster(self, inst: str) -> set[str]:
        """The parts welded to `inst`, directly or through others."""
        seen, todo = {inst}, [inst]
        while todo:
            x = todo.pop()
            for pair in self.joined:
                if x in pair:
                    (y,) = pair - {x}
                    if y not in seen:
                        seen.add(y)
                        todo.append(y)
        return seen

    def move_rigidly(self, insts, delta: np.ndarray) -> None:
        for i in insts:
            self.set_pose(i, delta @ self.pose(i))
        self.forward()

    # ------------------------------------------------------------ operations
    def grasp(self, robot: str, inst: str) -> None:
        giver = self.held.get(inst)
        if giver is not None:
            self.release(giver, inst)
            target = self.gripper_pos(robot)
            how = f"handed from {giver} to {robot}"
        else:
            # the gripper comes to the part and lifts it to carrying height
            target = self.gripper_pos(robot)
            how = f"picked up by {robot}"
        group = self.cluster(inst)
        centre = self.corners([inst]).mean(axis=0)
        delta = np.eye(4)
        delta[:3, 3] = target - centre
        self.move_rigidly(group, delta)
        self._weld(self.scene.hold_weld[(robot, inst)], self._gripper_pose(robot), self.pose(inst), True)
        self.held[inst] = robot
        self.log.append(f"{inst} {how}")

    def release(self, robot: str, inst: str) -> None:
        if self.held.get(inst) == robot:
            self._weld(self.scene.hold_weld[(robot, inst)], None, None, False)
            del self.held[inst]

    def relative_target(self, fixed: str, fixed_hole: int, moving: str, moving_hole: int) -> np.ndarray:
        """The moving part's pose in the fixed part's frame when the two holes are mated.

        From the target assembly if it mates parts of these types at these holes
        (identical parts are interchangeable), else from the hole frames."""
        kit = self.kit
        tf, tm = kit.instances[fixed], kit.instances[moving]
        for a, b in kit.matings:
            for (i, hi), (j, hj) in ((a, b), (b, a)):
                if kit.instances[i] == tf and hi == fixed_hole and kit.instances[j] == tm and hj == moving_hole \
                        and i in kit.poses and j in kit.poses:
                    return np.linalg.inv(kit.poses[i]) @ kit.poses[j]
        return mate_pose(kit.types[tf], fixed_hole, kit.types[tm], moving_hole)

    def mate(self, a: str, a_hole: int, b: str, b_hole: int) -> tuple[str, str]:
        """Join two parts at their holes; returns (fixed, moving)."""
        if b in self.held or (a not in self.held and len(self.cluster(b)) <= len(self.cluster(a))):
            fixed, fh, moving, mh = a, a_hole, b, b_hole
        else:
            fixed, fh, moving, mh = b, b_hole, a, a_hole
        if moving in self.held:
            self.release(self.held[moving], moving)
        target = self.pose(fixed) @ self.relative_target(fixed, fh, moving, mh)
        delta = target @ np.linalg.inv(self.pose(moving))
        self.move_rigidly(self.cluster(moving), delta)
        self._weld(self.scene.mate_weld[frozenset((fixed, moving))], *self._body_order(fixed, moving), True)
        self.joined.add(frozenset((fixed, moving)))
        self.log.append(f"{moving} hole {mh} attached to {fixed} hole {fh}")
        return fixed, moving

    def _body_order(self, x: str, y: str):
        # the weld's body1 is the alphabetically first instance (scene.build_scene)
        a, b = sorted((x, y))
        return self.pose(a), self.pose(b)

    def flip(self, inst: str, robots=(), increments: int = 9, settle_s: float = 0.2) -> None:
        """Turn the subassembly over: two 90° turns about a virtual hinge on the floor."""
        group = sorted(self.cluster(inst))
        for r in robots:  # the team grips the subassembly
            held = [p for p, h in self.held.items() if h == r]
            for p in held:
                self.release(r, p)
        for quarter in range(2):
            c = self.corners(group)
            hinge = np.array([0.0, c[:, 1].min(), c[:, 2].min()])  # the lowest edge on the -y side, along x
            top = c[:, 2].max()
            grips = [np.array([c[:, 0].min() + (c[:, 0].max() - c[:, 0].min()) * (k + 1) / (len(robots) + 1),
                               c[:, 1].max(), top]) for k in range(len(robots))]
            start = {i: self.pose(i) for i in group}
            for step in range(1, increments + 1):
                R = axis_rotation([1.0, 0.0, 0.0], np.pi / 2 * step / increments)
                D = np.eye(4)
                D[:3, :3] = R
                D[:3, 3] = hinge - R @ hinge
                for i in group:
                    self.set_pose(i, D @ start[i])
                for r, g in zip(robots, grips):
                    self.set_gripper(r, D[:3, :3] @ g + D[:3, 3])
                self.forward()
                self.settle(0.01)
            self.settle(settle_s)
            self.log.append(f"{'+'.join(group)} turned 90° about the hinge edge y={hinge[1]:.3f} m, z={hinge[2]:.3f} m")
        for r in robots:
            self.set_gripper(r, self.scene.gripper_home[r])
        self.forward()

    def settle(self, seconds: float) -> None:
        for _ in range(max(1, int(round(seconds / self.model.opt.timestep)))):
            mujoco.mj_step(self.model, self.data)
