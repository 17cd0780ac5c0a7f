"""The robots of the MuJoCo backend: the KUKA youBot model and a handle on it in a running world.

- youbot: `add_robot(spec, prefix, (x, y, yaw_deg))` adds a youBot (planar base, 5-DOF arm,
  parallel gripper) and its docked Torq tool to an MjSpec and returns its `RobotNames`;
  `add_holds(spec, names, part_bodies)` the inactive grasp welds (palm and Torq ring ↔ each part);
  `exclude_self` no self-collision; `arm_fk` the arm's forward kinematics; the figures and their
  sources as constants (docs/robots.md).
- handle: `RobotHandle(model, data, names)` reads the state and writes only `ctrl`; `weld_now` /
  `weld_off` switch welds at the current relative pose; `PhysicsGuard` steps and counts writes to
  qpos/qvel/mocap.
- workcell: small worlds (floor, boxes, robots) for the skills' tests and benchmark.
"""
