"""Shared test scenes for the skills (workcells, grasp specs, hole frames)."""
from __future__ import annotations

import numpy as np

from ikeabot.sim.robot import workcell
from ikeabot.sim.skills import actions

P = workcell.Part
LEG = (0.4, 0.05, 0.05)
LEG_HOLE = ((-0.2, 0.0, 0.0), (1.0, 0.0, 0.0))  # leg frame at its centre: the hole end is −x, axis +x
TOP_HOLE = ((-0.2495, -0.2495, 0.025), (0.0, 0.0, -1.0))  # a corner hole on the top's upper face
LEG_GRASP = actions.GraspSpec((-0.2 + 0.12, 0.0, 0.005), x_axis=(-1.0, 0.0, 0.0))  # 0.12 m from the hole end
RING_STATION = (-0.2 + 0.37, 0.0, 0.0)  # where the Torq ring takes the leg (0.03 m from its top end)


def leg_and_top():
    """A leg on the floor in front of robot 0, a fixed 0.551 m table top with a corner hole, robot 1
    (the Torq robot) to the side."""
    return workcell.build(parts=[P("leg", LEG, (0.5, 0.0, 0.025)),
                                 P("top", (0.551, 0.551, 0.05), (1.3, 1.3, 0.025), fixed=True)],
                          robots=[(0.0, 0.0, 0.0), (1.2, -0.4, 90.0)], joints=[("leg", "top")])


def relative(cell, a: str, b: str) -> np.ndarray:
    from ikeabot.sim.robot.handle import body_pose

    return np.linalg.inv(body_pose(cell.data, cell.body(a))) @ body_pose(cell.data, cell.body(b))
