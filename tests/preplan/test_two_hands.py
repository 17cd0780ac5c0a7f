"""The rule of ikeabot.preplan.two_hands: which parts two robots place together (issue #9 item 6)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from ikeabot.preplan import two_hands
from ikeabot.preplan.two_hands import edge_loads, load

ROOT = Path(__file__).resolve().parents[2]


def test_the_chairs_back_needs_two_hands_at_its_place():
    """0.45 m wide, 0.49 kg, its bottom edge on the seat 0.48 m up: one hand's best is slanted up 45 deg,
    2.33 N·m without the tool (benchmarks/panels.py's MuJoCo figure 2.33), 2.55 with it, over A4's 2 N·m;
    two hands 1.14 N·m each with the tool (half the weight each, at its own grip)."""
    v = edge_loads(0.45, 0.49, 0.48)
    assert load(0.45, 0.49, -45, 1, tool=False) == pytest.approx(2.33, abs=0.03)
    assert v.one_hand_nm == pytest.approx(2.33 + 0.31 * math.cos(math.radians(45)), abs=0.03)
    assert v.one_hand_slant == -45
    assert v.two_hands_nm == pytest.approx((0.81 + 0.31) * math.cos(math.radians(45))
                                           + 0.49 * 9.81 / 2 * 0.205 * math.cos(math.radians(45)), abs=0.01)
    assert v.two_hands_nm == pytest.approx(1.14, abs=0.02)
    assert v.needs_two
    assert f"{v.one_hand_nm:.2f}" in v.text() and f"{v.two_hands_nm:.2f}" in v.text()


def test_a_panel_placed_low_is_one_robots():
    """The bench's trestle (0.45 kg) on the top 0.04 m up: slanted 60 deg down one hand carries 1.68 N·m
    (benchmarks/panels.py 1.68): no team."""
    from ikeabot.sim.kit import kit_from_spec

    t = kit_from_spec(ROOT / "examples/bench/parts.yaml").types["trestle"]
    (g,) = [g for g in t.geoms if g.kind == "box"]
    width = sorted(g.size)[1]
    v = edge_loads(width, t.mass, 0.04)
    assert v.one_hand_slant == 60 and load(width, t.mass, 60, 1, tool=False) == pytest.approx(1.68, abs=0.03)
    assert not v.needs_two


def test_too_heavy_for_two_or_reachable_nowhere_is_not_a_team_place():
    assert not edge_loads(0.45, 1.2, 0.48).needs_two  # more than two youBots carry (1 kg)
    high = edge_loads(0.45, 0.49, 0.70)  # a grip 0.72 m up: even slanted 45 deg up the wrist is at 0.575 m
    assert math.isinf(high.two_hands_nm) and not high.needs_two
    assert edge_loads(0.45, 0.49, 0.60).one_hand_slant < 0  # 0.62 m up: only slanted up


def test_one_hand_carries_the_panel_at_its_centre_two_hands_half_of_it_each_at_their_grips():
    one, two = load(0.45, 0.49, 0.0, 1), load(0.45, 0.49, 0.0, 2)
    hand = two_hands.HAND_LEVEL_NM + two_hands.TOOL_NM
    assert one - hand == pytest.approx(0.49 * 9.81 * (0.205 + 0.225 - 0.02))
    assert two - hand == pytest.approx(0.49 * 9.81 / 2 * 0.205)
    assert load(0.30, 0.49, 0.0, 1) < one and load(0.30, 0.49, 0.0, 2) == pytest.approx(two)


def test_the_hands_own_moment_is_the_models():
    """HAND_LEVEL_NM: the gravity moment about A4 of the youBot model's links past A4 with the hand level."""
    from ikeabot.sim.robot import workcell

    cell = workcell.build(robots=[(0.0, 0.0, 0.0)])
    r, m, d = cell.robots[0], cell.model, cell.data
    d.qpos[r.arm_qadr] = [0.0, 0.0, 0.0, math.pi / 2, 0.0]  # the arm straight up, the hand level
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    link4 = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, r.names.arm_bodies[3])
    jnt = m.body_jntadr[link4]
    arm = np.cross(d.subtree_com[link4] - d.xanchor[jnt], m.body_subtreemass[link4] * np.array([0, 0, -9.81]))
    assert abs(float(arm @ d.xaxis[jnt])) == pytest.approx(two_hands.HAND_LEVEL_NM, abs=0.03)
    tool = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in (r.names.tool, r.names.ring)]
    mass = m.body_subtreemass[tool[0]]  # the tool coupled: at the tcp, its ring 0.10 m ahead along the approach
    ring = m.body_subtreemass[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, r.names.prefix + "ring_carrier")]
    lever = 0.205 - 0.005
    assert 9.81 * ((mass - ring) * lever + ring * (0.205 + 0.10)) == pytest.approx(two_hands.TOOL_NM, abs=0.02)
    assert abs(float((r.tcp_mat()[:, 2])[2])) < 0.05  # (the hand is level)


def _kit(name):
    from ikeabot.assemble.inputs import assembly_from_json
    from ikeabot.preplan.build import plan_build
    from ikeabot.preplan.spec import load_kit

    kit = load_kit(ROOT / "examples" / name / "parts.yaml")
    path = ROOT / "tests/sim/data" / name / "assembly.json"
    asm = assembly_from_json(kit, json.loads(path.read_text()), path)
    return kit, asm, plan_build(kit, asm)


def test_a_part_heavier_than_one_robot_carries_and_within_two_is_a_team_place():
    """The weight rule: more than one youBot's 0.5 kg and at most two youBots' 1 kg (the paper, Section IX)."""
    assert two_hands.heavy(0.69).needs_two  # the bench's stretcher
    assert not two_hands.heavy(0.49).needs_two and not two_hands.heavy(0.5).needs_two  # one robot carries it
    assert two_hands.heavy(1.0).needs_two
    assert not two_hands.heavy(1.093).needs_two  # the stool's seat: too heavy for two
    assert "0.69 kg" in two_hands.heavy(0.69).text()


def test_of_the_example_kits_the_chairs_back_and_the_benchs_stretcher_are_placed_by_two():
    kit, asm, build = _kit("chair")
    team = two_hands.team_placed(kit, asm, build)
    assert set(team) == {"back"} and isinstance(team["back"], two_hands.Verdict)  # by its wrist's load (0.49 kg)
    team = two_hands.team_placed(*_kit("bench"))
    assert set(team) == {"stretcher"} and isinstance(team["stretcher"], two_hands.Heavy)  # by its weight, 0.69 kg
    assert two_hands.team_placed(*_kit("lack_table")) == {}  # its top (1.09 kg) is the base part, never attached
    assert two_hands.team_placed(*_kit("lack_stool")) == {}  # its seat and shelf (1.09 kg): too heavy for two
