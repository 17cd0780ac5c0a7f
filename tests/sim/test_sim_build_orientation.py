"""The scene of a kit built in the preplanner's build orientation (ikeabot.preplan.build): the base
part lies as the build needs it (the bench's top and the chair's seat upside down), every part the
build attaches before the re-orientation has its place above the floor, and the base at rest stays
so in physics (nothing written after sealing)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from ikeabot.sim.scene import Layout, build_scene

from .helpers import DATA, kit_of, program_of


def _build(name):
    """assembly.json's build entry (tests/sim/data/lack_table predates it: nothing after the flip)."""
    return json.loads((DATA / name / "assembly.json").read_text()).get("build", {"after_reorientation": []})


@pytest.mark.parametrize("name", ["chair", "bench", "lack_table"])
def test_the_parts_places_are_above_the_floor_as_the_base_lies(name):
    kit = kit_of(name)
    scene = build_scene(kit, [], layout=Layout(), add_robot=lambda *a: None)
    base = scene.start_poses[kit.base]
    frame = base @ np.linalg.inv(kit.poses[kit.base])        # the assembly frame in the world at the start
    after = set(_build(name)["after_reorientation"])
    for inst in kit.instances:
        T = frame @ kit.poses[inst]
        low = float((kit.part(inst).corners() @ T[:3, :3].T + T[:3, 3])[:, 2].min())
        if inst in after:   # the chair's back: under the upside-down seat until the flip
            assert low < -0.1, inst
        else:
            assert low > -0.003, (inst, low)
    # upside down as the build needs it (the Lack top holes up, as before)
    up_world = base[:3, :3] @ (kit.poses[kit.base][:3, :3].T @ np.asarray(kit.rest_up))
    assert up_world[2] == pytest.approx(-1.0, abs=1e-6)


@pytest.mark.parametrize("name, part, onto", [("chair", "leg_0", "seat"), ("bench", "trestle_0", "top")])
def test_an_attach_before_the_flip_is_not_refused_and_the_base_rests(name, part, onto):
    """The attach that was `blocked` (its place in the floor) is now a real action; the base part
    lying upside down stays so for 2 s of physics, with no teleports."""
    from ikeabot.sim.actions import Refusal, make_action
    from ikeabot.sim.executor import PhysicsExecutor
    from ikeabot.sim.tasks import Task

    kit = kit_of(name)
    ex = PhysicsExecutor(program_of(DATA / name / "blueprint.abpl"), kit)
    (a, b), = [m for m in kit.matings if {m[0][0], m[1][0]} == {part, onto}][:1]
    holes = (a, b) if a[0] == part else (b, a)
    action = make_action(Task("attach", ("assembly_robot[0]",), part, onto, holes), ex)
    assert not isinstance(action, Refusal), getattr(action, "detail", "")
    start = ex.world.pose(kit.base).copy()
    while ex.now < 2.0:
        ex.crew.hold_idle(set())
        ex.world.step()
    end = ex.world.pose(kit.base)
    assert np.linalg.norm(end[:3, 3] - start[:3, 3]) < 0.005
    assert np.allclose(end[:3, :3], start[:3, :3], atol=0.01)
    assert ex.world.teleports == 0
