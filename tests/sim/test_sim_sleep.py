"""Island sleeping in the kit scene: parts at rest sleep (the speed-up), robots and tools never do, and a
sleeping part wakes and follows a weld switched on to an awake robot (the failure that kept it off)."""
from __future__ import annotations

import mujoco
import numpy as np

from ikeabot.sim.crew import Crew
from ikeabot.sim.robot.handle import eq_id, weld_now
from ikeabot.sim.scene import build_scene
from ikeabot.sim.world import World

from .helpers import kit_of

ROBOTS = [("delivery_robot[0]", (-1.0, -1.2, 90.0)), ("assembly_robot[0]", (0.2, -1.2, 90.0))]


def resting_world(sleep: bool = True):
    kit = kit_of("lack_table")
    scene = build_scene(kit, ROBOTS)
    if not sleep:
        scene.spec.option.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    world = World(scene)
    crew = Crew(world, scene)
    world.seal()
    world.step(50)  # 1 s: the parts settle and fall asleep
    return world, crew


def awake(world, body: int) -> bool:
    return bool(world.data.body_awake[body])


def test_parts_at_rest_sleep_and_robots_do_not():
    world, crew = resting_world()
    assert world.model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP
    assert not any(awake(world, b) for b in world.body.values())
    for h in crew.handles.values():
        assert awake(world, h.base_body) and awake(world, h.tool_body)
    assert world.data.ncon == 0  # the sleeping parts' floor contacts are not computed
    assert world.teleports == 0 and world.guard.jumps == 0


def grab_and_turn(world, crew):
    """The delivery robot's grasp weld switched on to leg_0 where it lies, then the base turns 0.5 s."""
    h, holds = crew.handles["delivery_robot[0]"], crew.holds["delivery_robot[0]"]
    leg = world.body["leg_0"]
    asleep = not awake(world, leg)
    weld_now(world.model, world.data, eq_id(world.model, holds.grip[world.scene.part_body["leg_0"]]))
    start = world.data.xpos[leg].copy()
    h.set_base_velocity(0.0, 0.0, 0.5)
    world.step(25)
    return asleep, awake(world, leg), world.data.xpos[leg] - start


def test_a_sleeping_part_follows_a_weld_as_if_it_had_been_awake():
    asleep, woken, moved = grab_and_turn(*resting_world(sleep=True))
    assert asleep and woken
    never_slept, _, reference = grab_and_turn(*resting_world(sleep=False))
    assert not never_slept
    assert np.linalg.norm(reference) > 0.002  # the weld dragged it (the arm's servos give way to the floor)
    assert np.linalg.norm(moved - reference) < 2e-4  # the same motion as without sleeping
