"""Instability is detected, not a silent success: MuJoCo's warnings are counted by the guard, and a run
whose physics diverges fails with cause `unstable`, naming the step, the physics step and the time."""
from __future__ import annotations

import mujoco
import numpy as np

from ikeabot.sim.execute import Options, simulate
from ikeabot.sim.executor import robot_entries
from ikeabot.sim.guard import WARNINGS
from ikeabot.sim.scene import CONTROL_STEPS, build_scene
from ikeabot.sim.world import World

from .helpers import kit_of, kit_program


def stiff_arm_joint(world):
    """prepare(world): a spring of 1e9 N·m/rad on the first robot's shoulder (A2), 1 rad from where the arm
    is. Its period (about 10 µs for the arm's inertia) is far below the 4 ms step: the explicit spring
    force diverges in the first steps (BADQACC)."""
    m = world.model
    j = next(j for j in range(m.njnt) if (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or "").endswith("/a2"))
    m.jnt_stiffness[j] = 1e9
    m.qpos_spring[m.jnt_qposadr[j]] = world.data.qpos[m.jnt_qposadr[j]] + 1.0


def test_a_diverging_scene_fails_with_unstable():
    kit, program = kit_of("lack_table"), kit_program("lack_table")
    report = simulate(program, kit, None, Options(prepare=stiff_arm_joint))
    assert not report.success and not report.goal_met
    assert report.warnings["BADQACC"] >= 1
    failed = [s for s in report.steps if not s["ok"]]
    assert failed and failed[0]["cause"] == "unstable", report.steps
    first = failed[0]
    assert "BADQACC" in first["detail"] and "physics step" in first["detail"] and "t = " in first["detail"]
    assert "(joint delivery_robot_0/" in first["detail"]  # where MuJoCo found it (the first bad DOF of that robot)
    assert first["end_s"] < 0.1  # found at once, not after the run had gone on on a diverged state
    assert any(f"step {first['step']} " in c and "unstable" in c for c in report.causes), report.causes
    data = report.to_json()
    assert data["warnings"]["BADQACC"] == report.warnings["BADQACC"]
    assert [c["name"] for c in data["checks"]] == ["physics stable"] and not data["checks"][0]["ok"]
    assert report.teleports == 0  # no auto-reset put the bodies back behind the guard's back
    assert any("unstable" in e for e in data["guard_events"])


def test_a_stable_world_has_no_warnings():
    kit, program = kit_of("lack_table"), kit_program("lack_table")
    world = World(build_scene(kit, robot_entries(program)))
    world.seal()
    world.step(50)
    assert world.guard.steps == 50 * CONTROL_STEPS
    assert world.unstable is None
    assert world.guard.warnings == dict.fromkeys(WARNINGS, 0)
    assert np.isfinite(world.data.qacc).all()


def test_warnings_are_counted_once_each():
    """A warning MuJoCo raises is counted and cleared: the next physics call does not count it again."""
    kit, program = kit_of("lack_table"), kit_program("lack_table")
    world = World(build_scene(kit, robot_entries(program)))
    stiff_arm_joint(world)
    world.seal()
    world.step()
    n = world.guard.warnings["BADQACC"]
    assert n >= 1 and world.unstable is not None and world.unstable.kind == "unstable"
    assert int(world.data.warning.number.sum()) == 0
    first = world.unstable
    world.step()
    assert world.unstable is first  # the first instability is the one reported
