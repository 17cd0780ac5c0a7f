"""A part's own symmetries in the angle error: a square leg turned 90° about its axis is in place;
turned end for end (its hole at the other end) or tilted, it is not."""
import numpy as np

from ikeabot.sim.kit import SimHole, _box_part
from ikeabot.sim.symmetry import angle_error_deg, symmetries


def rot(axis, deg):
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    x, y, z = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.array([[c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
                     [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
                     [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)]])


def leg():  # 50 x 50 x 400 mm (part frame at a corner), one hole at the bottom end, pointing down its axis
    return _box_part("leg", (0.05, 0.05, 0.4), [((0.025, 0.025, 0.0), (0.0, 0.0, -1.0))])


def test_a_square_leg_has_its_four_turns_about_its_axis():
    syms = symmetries(leg())
    assert len(syms) == 4 and np.allclose(syms[0], np.eye(3))
    for S in syms:
        assert np.allclose(S @ [0, 0, 1], [0, 0, 1])  # every one keeps the axis (the hole at one end)


def test_angle_error_is_the_least_over_the_symmetries():
    syms = symmetries(leg())
    target = rot([1, 0, 0], 30)
    assert angle_error_deg(target, target @ rot([0, 0, 1], 90), syms) < 1e-6  # a quarter turn: in place
    assert abs(angle_error_deg(target, target @ rot([0, 0, 1], 100), syms) - 10) < 1e-6  # 10° past one
    assert abs(angle_error_deg(target, target @ rot([1, 0, 0], 180), syms) - 180) < 1e-6  # end for end
    assert abs(angle_error_deg(target, target @ rot([0, 0, 1], 90)) - 90) < 1e-6  # without them: plain


def test_holes_break_a_shapes_symmetry():
    plain = _box_part("plate", (0.3, 0.2, 0.02), [])
    holed = _box_part("plate", (0.3, 0.2, 0.02), [((0.25, 0.1, 0.02), (0.0, 0.0, 1.0))])
    assert len(symmetries(plain)) == 4  # a box with three different sides: the identity and three half turns
    assert len(symmetries(holed)) == 1
    assert isinstance(holed.holes[0], SimHole)
