"""ICP refinement when the matched holes are collinear with their axes (a
rail joined end to end between two legs): Kabsch cannot see the rotation
about that line, so the refinement must keep it from the proposed pose
(which the holes' allowed ``angles`` chose) instead of returning an
arbitrary one."""
import numpy as np

from ikeabot.geometry.transforms import apply_points, make_pose, rotation_about_line
from ikeabot.preplan.icp import icp, refine_pose
from ikeabot.preplan.score import ScoringParams

# a rail along y with a hole at each end, axes along the rail
Q = np.array([[0.0, -0.12, 0.0], [0.0, 0.12, 0.0]])
E = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])
OFF_AXIS = np.array([[0.05, 0.0, 0.0], [0.0, 0.0, 0.05]])


def _proposed(spin_deg, shift):
    """The rail turned about its own axis by ``spin_deg`` and displaced
    slightly along and across it."""
    T = rotation_about_line([0, 0, 0], [0, 1, 0], np.radians(spin_deg))
    return make_pose(None, shift) @ T


def test_refinement_keeps_the_rotation_about_the_line():
    lever = 0.05
    src = np.concatenate([[q, q + lever * e] for q, e in zip(Q, E)])
    dst = src.copy()                       # the fixed holes: the rail's place, unturned
    for spin in (30.0, 90.0, 150.0):
        T = _proposed(spin, [0.0, 0.002, 0.003])
        R = refine_pose(T, src, dst)
        # the holes land on their partners ...
        assert np.allclose(apply_points(R, src), dst, atol=1e-6)
        # ... and the rail keeps the turn about its axis the proposal had
        want = rotation_about_line([0, 0, 0], [0, 1, 0], np.radians(spin))
        assert np.allclose(apply_points(R, OFF_AXIS), apply_points(want, OFF_AXIS), atol=1e-6)


def test_icp_keeps_an_allowed_rotation_of_a_rail_between_two_holes():
    P, D = Q.copy(), -E                    # fixed holes facing the rail's
    allowed = np.ones((2, 2), bool)
    params = ScoringParams()
    for spin in (0.0, 180.0, 45.0):
        T0 = _proposed(spin, [0.0, 0.001, 0.002])
        m = icp(P, D, Q, E, allowed, T0, params, forced=[(0, 0)])
        assert sorted(m.pairs) == [(0, 0), (1, 1)]
        assert np.all(m.position_errors < 1e-6)
        want = rotation_about_line([0, 0, 0], [0, 1, 0], np.radians(spin))
        assert np.allclose(apply_points(m.transform, OFF_AXIS), apply_points(want, OFF_AXIS), atol=1e-6)


def test_non_collinear_holes_are_refined_by_kabsch():
    # a third hole off the line fixes the rotation: the refinement recovers it
    Q3 = np.vstack([Q, [[0.05, 0.0, 0.0]]])
    E3 = np.vstack([E, [[0.0, 0.0, 1.0]]])
    lever = 0.05
    src = np.concatenate([[q, q + lever * e] for q, e in zip(Q3, E3)])
    R = refine_pose(_proposed(20.0, [0.0, 0.002, 0.0]), src, src)
    assert np.allclose(R, np.eye(4), atol=1e-6)
