"""The scene builder on every example kit, and the zero-teleport guard."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ikeabot.sim.noise import Noise
from ikeabot.sim.scene import Layout, build_scene
from ikeabot.sim.world import World

from .helpers import KITS, kit_of

ROBOTS = [("delivery_robot[0]", (-1.0, -1.2, 90.0)), ("assembly_robot[0]", (0.2, -1.2, 90.0))]


@pytest.mark.parametrize("name", KITS)
def test_scene_of_every_kit_rests_with_its_robots(name):
    kit = kit_of(name)
    scene = build_scene(kit, ROBOTS, Noise.paper(), seed=4)
    world = World(scene)
    m = world.model
    assert len(world.body) == len(kit.instances)
    for inst in kit.instances:  # masses from the kit
        assert abs(world.mass(inst) - kit.part(inst).mass) < 1e-3 * max(1.0, kit.part(inst).mass)
    assert len(scene.robots) == 2 and all(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, names.base) >= 0
                                          for *_, names, _ in scene.robots)
    world.seal()
    start = {i: world.pose(i)[:3, 3].copy() for i in kit.instances}
    world.step(50)  # 1 s
    for inst in kit.instances:  # resting on the floor, nothing flew
        assert np.linalg.norm(world.pose(inst)[:3, 3] - start[inst]) < 0.01, inst
        assert world.corners([inst])[:, 2].min() > -0.005
    assert world.teleports == 0 and world.guard.jumps == 0


def test_lack_scene_parts_real_masses_and_layout():
    kit = kit_of("lack_table")
    world = World(build_scene(kit, ROBOTS))
    assert abs(sum(world.mass(i) for i in kit.instances) - 2.3) < 0.1
    top = world.pose("table_top")
    assert top[2, 2] > 0.99  # upside down as the preplanner's frame has it: holes up
    # the legs lie in a row, far enough apart for a base (0.36 m wide) between them
    xs = sorted(world.pose(f"leg_{k}")[0, 3] for k in range(4))
    assert min(b - a for a, b in zip(xs, xs[1:])) > 0.8


def test_noise_moves_parts_and_holes_deterministically():
    kit = kit_of("lack_table")
    a = build_scene(kit, [], Noise.paper(), seed=1)
    b = build_scene(kit, [], Noise.paper(), seed=1)
    c = build_scene(kit, [], Noise.none(), seed=1)
    assert np.allclose(a.start_poses["leg_1"], b.start_poses["leg_1"])
    assert not np.allclose(a.start_poses["leg_1"], c.start_poses["leg_1"])
    assert np.allclose(a.start_poses["table_top"], c.start_poses["table_top"])  # the base is where it grows
    assert np.linalg.norm(a.hole_offsets[("table_top", 0)]) > 0 and not np.any(c.hole_offsets[("table_top", 0)])


def test_platform():
    kit = kit_of("lack_table")
    world = World(build_scene(kit, [], layout=Layout(platform=True)))
    assert world.corners(["table_top"])[:, 2].min() == pytest.approx(0.10, abs=1e-6)
    world.seal()
    world.step(25)
    assert world.corners(["table_top"])[:, 2].min() == pytest.approx(0.10, abs=0.003)


# ----------------------------------------------------------------- the guard
def sealed_lack_world():
    world = World(build_scene(kit_of("lack_table"), []))
    world.seal()
    world.step(5)
    return world


def test_physics_alone_makes_no_teleports():
    world = sealed_lack_world()
    world.step(25)
    assert world.teleports == 0 and world.guard.jumps == 0


def test_a_direct_qpos_write_is_counted():
    world = sealed_lack_world()
    adr = world.model.jnt_qposadr[mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_JOINT, "part:leg_0")]
    world.data.qpos[adr] += 0.5  # what the old simulator's grasp did
    world.step()
    assert world.guard.unaccounted == 1 and world.teleports == 1
    assert "qpos of part:leg_0" in world.guard.events[0].what
    assert world.guard.jumps == 1  # and, independently, the continuity check saw the 0.5 m jump


def test_writes_through_the_door_count_after_sealing():
    world = World(build_scene(kit_of("lack_table"), []))
    world.write_state("part:leg_0", qvel=np.zeros(6))  # set-up: free
    world.seal()
    assert world.teleports == 0
    world.write_state("part:leg_0", qvel=np.array([0.0, 0.0, 1.0, 0, 0, 0]))
    assert world.teleports == 1 and world.guard.writes == 1


def test_a_weld_switched_on_far_away_is_a_jump():
    world = sealed_lack_world()
    e = world.weld[frozenset(("leg_0", "table_top"))]
    world.model.eq_data[e, 3:6] = [0.0, 0.0, 1.5]  # a relative pose far from where the parts are
    world.data.eq_active[e] = 1
    world.step(10)
    assert world.guard.jumps >= 1
