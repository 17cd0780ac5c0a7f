"""Verification from physics: assembled worlds built at set-up (before the guard is sealed) and judged."""
from __future__ import annotations

import numpy as np
import pytest

from ikeabot.sim.kit import rotation_between
from ikeabot.sim.mapping import build_mapping
from ikeabot.sim.scene import build_scene, quat_of
from ikeabot.sim.verify import Tolerances, goal_holds, joined_holes, verify
from ikeabot.sim.world import World

from .helpers import kit_of, kit_program


def assembled_world(name, shift=None, upright=True, join=True):
    """The kit's target assembly standing on the floor (set-up writes, then sealed); `shift`:
    (instance, offset) moves one part off its place before the joints are welded."""
    kit = kit_of(name)
    world = World(build_scene(kit, []))
    R = rotation_between(np.asarray(kit.rest_up, float), np.array([0.0, 0.0, 1.0])) if upright else np.eye(3)
    T = np.eye(4)
    T[:3, :3] = R
    poses = {i: T @ kit.poses[i] for i in kit.instances}
    low = min(float((kit.part(i).corners() @ p[:3, :3].T + p[:3, 3])[:, 2].min()) for i, p in poses.items())
    for i, p in poses.items():
        p[2, 3] -= low - 0.0005
        if shift is not None and shift[0] == i:
            p[:3, 3] += shift[1]
        world.write_state(world.scene.part_body[i], qpos=np.concatenate([p[:3, 3], quat_of(p[:3, :3])]))
    if join:
        for a, b in kit.matings:
            world.join(a[0], b[0])
    world.seal()
    return kit, world


def settle(world):
    return lambda seconds: world.step(max(1, int(seconds / world.control_dt)))


def test_an_assembled_lack_table_is_verified_from_physics():
    kit, world = assembled_world("lack_table")
    program = kit_program("lack_table")
    m = build_mapping(program, kit)
    v = verify(program, m, kit, world, None, program.initial_state(), settle=settle(world))
    assert v.goal_met, v.failures()
    assert v.ok, v.failures()
    assert len(v.joined) == 4
    assert all(e["pos_error_m"] < 0.002 for e in v.parts.values())
    assert world.teleports == 0


def test_upside_down_is_read_from_the_orientation():
    kit, world = assembled_world("lack_table", upright=False)
    program = kit_program("lack_table")
    v = verify(program, build_mapping(program, kit), kit, world, None, program.initial_state())
    assert not v.goal_met  # table_top.upside_down == False fails: the top lies holes up
    assert not {c.name: c for c in v.checks}["upright"].ok


def test_a_leg_off_its_hole_is_not_joined_and_the_goal_fails():
    kit, world = assembled_world("lack_table", shift=("leg_2", np.array([0.02, 0.0, 0.0])))
    program = kit_program("lack_table")
    v = verify(program, build_mapping(program, kit), kit, world, None, program.initial_state())
    assert len(v.joined) == 3  # the weld is on, but the holes do not agree
    assert not v.goal_met
    assert not v.ok


def test_parts_without_welds_are_dropped_parts():
    kit, world = assembled_world("lack_table", join=False)
    program = kit_program("lack_table")
    v = verify(program, build_mapping(program, kit), kit, world, None, program.initial_state())
    assert joined_holes(world, kit, Tolerances()) == []
    checks = {c.name: c for c in v.checks}
    assert not checks["nothing dropped"].ok and "leg_0 is not joined" in checks["nothing dropped"].detail
    assert not v.goal_met


@pytest.mark.parametrize("name", ["lack_stool", "bench"])
def test_other_kits_assembled_meet_their_goals(name):
    kit, world = assembled_world(name)
    program = kit_program(name)
    v = verify(program, build_mapping(program, kit), kit, world, None, program.initial_state())
    assert v.goal_met, v.failures()


def test_goal_evaluation_searches_bindings():
    program = kit_program("lack_table")
    state = list(program.initial_state())
    assert not goal_holds(program, program.goals[0], tuple(state))
