"""Collision counting (ikeabot.sim.crew.Crew.count_collisions): a control step whose contacts are the
same geom pairs, in the same order, with the same welds on as the last one's is not looked at again.
That shortcut must count exactly what the full count counts: here, tick by tick, against a second
Crew made to count every step in full, while a robot drives into the table and the other robot."""
from __future__ import annotations

import numpy as np

from ikeabot.sim.crew import Crew
from ikeabot.sim.executor import robot_entries
from ikeabot.sim.scene import build_scene
from ikeabot.sim.world import World

from .helpers import kit_of, kit_program


def test_the_shortcut_counts_what_the_full_count_counts():
    kit, program = kit_of("lack_table"), kit_program("lack_table")
    scene = build_scene(kit, robot_entries(program))
    world = World(scene)
    crew, full = Crew(world, scene), Crew(world, scene)
    world.seal()
    robot = crew.handle(scene.robots[0][0])
    robot.set_base_velocity(0.4, 0.0, 0.0)  # (the delivery robot, facing +x: the table, then the other robot)
    same_contacts = 0
    last = None
    for _ in range(400):
        world.step()
        crew.count_collisions()
        full._last_contacts = None  # (every step counted in full)
        full.count_collisions()
        assert crew.collisions == full.collisions and crew._touching == full._touching
        assert crew.collision_log == full.collision_log
        geoms = world.data.contact.geom.tobytes() if world.data.ncon else None
        same_contacts += geoms is not None and geoms == last
        last = geoms
    assert crew.collisions >= 1, "nothing was touched: the comparison would prove nothing"
    assert same_contacts >= 10, "no step repeated the last one's contacts: the shortcut was not taken"
    assert np.isfinite(world.data.qpos).all()
