"""Transform maths of relational inference against hand-computed poses."""
import numpy as np

from ikeabot.geometry.transforms import (align_vectors, apply_dirs, apply_points, axis_angle, inverse,
                                         kabsch, make_pose, rotation_about_line, signed_angle)
from ikeabot.preplan.icp import correspond, icp
from ikeabot.preplan.mating import join_transform, second_pair_angles
from ikeabot.preplan.score import ScoringParams

P = ScoringParams()


def test_join_lack_leg_to_top_corner():
    # Lack: top hole at (0.026, 0.026, 0.05) pointing -z; leg hole at its end
    # (0, 0.025, 0.025) pointing +x. The leg must stand on the hole, along +z.
    T = join_transform([0.026, 0.026, 0.05], [0, 0, -1], [0, 0.025, 0.025], [1, 0, 0])
    assert np.allclose(apply_points(T, [[0, 0.025, 0.025]])[0], [0.026, 0.026, 0.05])
    assert np.allclose(apply_dirs(T, [[1, 0, 0]])[0], [0, 0, 1])       # opposite of the top's -z
    # the leg's far end is 0.4 m straight up
    assert np.allclose(apply_points(T, [[0.4, 0.025, 0.025]])[0], [0.026, 0.026, 0.45])


def test_join_antiparallel_directions_need_no_turn():
    T = join_transform([1, 2, 3], [0, 0, 1], [0, 0, 0], [0, 0, -1])
    assert np.allclose(T[:3, :3], np.eye(3))
    assert np.allclose(T[:3, 3], [1, 2, 3])


def test_join_parallel_directions_turn_half_way():
    T = join_transform([0, 0, 0], [0, 0, 1], [0, 0, 0], [0, 0, 1])
    assert np.allclose(apply_dirs(T, [[0, 0, 1]])[0], [0, 0, -1])
    assert np.isclose(np.linalg.det(T[:3, :3]), 1.0)


def test_align_vectors_and_signed_angle():
    R = align_vectors([1, 0, 0], [0, 1, 0])
    assert np.allclose(R @ [1, 0, 0], [0, 1, 0])
    assert np.isclose(signed_angle([1, 0, 0], [0, 1, 0], [0, 0, 1]), np.pi / 2)
    assert np.isclose(signed_angle([1, 0, 0], [0, 1, 0], [0, 0, -1]), -np.pi / 2)


def test_rotation_about_line_keeps_the_line_fixed():
    T = rotation_about_line([1, 1, 0], [0, 0, 1], np.pi / 2)
    assert np.allclose(apply_points(T, [[1, 1, 5]])[0], [1, 1, 5])
    assert np.allclose(apply_points(T, [[2, 1, 0]])[0], [1, 2, 0])


def test_second_pair_resolves_rotation_about_the_axis():
    # A plate with holes at (0,0,0) and (0.2,0,0) (both pointing -z into it)
    # onto a frame with holes at (0,0,0) and (0,0.2,0) pointing +z: joining
    # the first pair leaves a free spin; the second pair fixes it at +90 deg.
    Q = np.array([[0, 0, 0], [0.2, 0, 0]], float)
    E = np.array([[0, 0, -1], [0, 0, -1]], float)
    Pf = np.array([[0, 0, 0], [0, 0.2, 0]], float)
    Df = np.array([[0, 0, 1], [0, 0, 1]], float)
    T0 = join_transform(Pf[0], Df[0], Q[0], E[0])
    phis = second_pair_angles(Pf[0], Df[0], apply_points(T0, Q), apply_dirs(T0, E), Pf, Df, [(1, 1)], P)
    assert len(phis) == 1
    T = rotation_about_line(Pf[0], Df[0], phis[0]) @ T0
    assert np.allclose(apply_points(T, Q), Pf, atol=1e-9)


def test_second_pair_with_mismatched_radius_gives_nothing():
    Q = np.array([[0, 0, 0], [0.3, 0, 0]], float)
    E = np.array([[0, 0, -1], [0, 0, -1]], float)
    Pf = np.array([[0, 0, 0], [0, 0.2, 0]], float)
    Df = np.array([[0, 0, 1], [0, 0, 1]], float)
    T0 = join_transform(Pf[0], Df[0], Q[0], E[0])
    assert second_pair_angles(Pf[0], Df[0], apply_points(T0, Q), apply_dirs(T0, E), Pf, Df, [(1, 1)], P) == []


def test_kabsch_recovers_a_known_pose():
    rng = np.random.default_rng(0)
    src = rng.normal(size=(6, 3))
    T = make_pose(axis_angle([1, 2, 3], 0.7), [0.1, -0.2, 0.3])
    assert np.allclose(kabsch(src, apply_points(T, src)), T, atol=1e-9)


def test_icp_matches_within_threshold_and_refines():
    # four fixed holes on a square; the moving copy is off by 2 mm and 0.2 deg
    Pf = np.array([[0, 0, 0], [0.5, 0, 0], [0, 0.5, 0], [0.5, 0.5, 0]], float)
    Df = np.tile([0, 0, 1.0], (4, 1))
    Q, E = Pf.copy(), -Df
    true = np.eye(4)
    off = make_pose(axis_angle([0, 0, 1], np.radians(0.2)), [0.002, 0, 0])
    allowed = np.ones((4, 4), bool)
    m = icp(Pf, Df, Q, E, allowed, off @ true, P, forced=[(0, 0)])
    assert sorted(m.pairs) == [(0, 0), (1, 1), (2, 2), (3, 3)]
    assert np.allclose(m.transform, true, atol=1e-6)
    assert m.position_errors.max() < 1e-6


def test_icp_leaves_far_holes_free():
    Pf = np.array([[0, 0, 0], [0.5, 0, 0]], float)
    Df = np.tile([0, 0, 1.0], (2, 1))
    Q = np.array([[0, 0, 0], [0.52, 0, 0]], float)    # 20 mm off: beyond the 6 mm threshold
    E = -Df
    pairs = correspond(Pf, Df, Q, E, np.ones((2, 2), bool), P, forced=[(0, 0)])
    assert pairs == [(0, 0)]


def test_icp_requires_opposite_directions():
    Pf = np.array([[0, 0, 0], [0.5, 0, 0]], float)
    Df = np.tile([0, 0, 1.0], (2, 1))
    Q = Pf.copy()
    E = np.array([[0, 0, -1.0], [0, 0, 1.0]])          # second moving hole points the same way
    pairs = correspond(Pf, Df, Q, E, np.ones((2, 2), bool), P, forced=[(0, 0)])
    assert pairs == [(0, 0)]


def test_inverse():
    T = make_pose(axis_angle([0, 1, 0], 0.3), [1, 2, 3])
    assert np.allclose(inverse(T) @ T, np.eye(4))
