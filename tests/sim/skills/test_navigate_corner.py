"""Navigate never cuts a corner into an obstacle: with another robot near, pure pursuit looks 0.4 m
ahead, and a carrot past a corner of the path would take the base straight across the corner,
inside the clearance the planner kept (the Lack run with the team file's starts clipped parts so).
The lookahead is clamped to the free corridor."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ikeabot.sim.robot import workcell
from ikeabot.sim.skills.navigate import Navigate, base_rect, footprint, poly_distance, polys_overlap

from .scenes import P


@pytest.mark.parametrize("other", [(1.9, -0.5, 90.0), (1.6, -0.9, 90.0)])
def test_round_a_corner_with_a_robot_near_the_base_keeps_clear(other):
    """A box whose corner (0.7, 0.45) the path turns round, from (0, 0) to (1.2, 1.6); the second robot
    stands within 1.5 m of the corner (so the pursuit looks 0.4 m ahead), off the path. Before the clamp
    the base's rectangle overlapped the box's footprint on the way round."""
    cell = workcell.build(parts=[P("box", (1.4, 0.8, 0.3), (0.0, 0.85, 0.15), fixed=True)],
                          robots=[(0.0, 0.0, 0.0), other])
    h, o = cell.robots
    box = cell.body("box")
    poly = footprint(cell.model, cell.data, box)
    nav = Navigate(h, (1.2, 1.6, 0.0), obstacles=[box], others=[o])
    overlap, clearance, crowded = False, math.inf, False
    end = cell.t + 30
    while cell.t < end:
        st = nav.tick(cell.t)
        if not st.running:
            break
        cell.step()
        rect = base_rect(*h.base_pose())
        overlap |= polys_overlap(rect, poly) or h.touches(box)
        clearance = min(clearance, float(poly_distance(poly, rect).min()), float(poly_distance(rect, poly).min()))
        crowded |= float(np.linalg.norm(h.base_pose()[:2] - o.base_pose()[:2])) < 1.5
    assert crowded  # the 0.4 m lookahead was in play
    assert st.done, st
    assert not overlap and clearance > 0.02, clearance
    x, y, _ = h.base_pose()
    assert math.hypot(x - 1.2, y - 1.6) < 0.012
    assert cell.guard.writes == 0
