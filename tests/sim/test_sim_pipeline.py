"""The pipelined world (ikeabot.sim.world, ikeabot.sim.stepper): physics on a second thread, the
controllers on a copy of the state at the tick boundary. The same physics as the sequential world, a
command one tick later, deterministic, and the guard as strict."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ikeabot.sim.executor import robot_entries
from ikeabot.sim.robot.handle import RobotHandle
from ikeabot.sim.scene import CONTROL_STEPS, build_scene
from ikeabot.sim.world import World

from .helpers import kit_of, kit_program
from .test_sim_guard_unstable import stiff_arm_joint


@pytest.fixture(scope="module")
def scene():
    kit, program = kit_of("lack_table"), kit_program("lack_table")
    return build_scene(kit, robot_entries(program))


def _world(scene, pipelined: bool, prepare=None) -> World:
    w = World(scene, pipelined=pipelined)
    if prepare is not None:
        prepare(w)
    w.seal()
    return w


def _robot(world) -> RobotHandle:
    name, _, _, names, _ = world.scene.robots[0]
    return RobotHandle(world.model, world.data, names)


def _drive(world, ticks: int, command_at: int, log=None) -> None:
    """Tick `ticks` times; from tick `command_at` on the first robot's base is commanded to 0.3 m/s."""
    h = _robot(world)
    for k in range(ticks):
        if k == command_at:
            h.set_base_velocity(0.3, 0.0, 0.0)
        world.step()
        if log is not None:
            log.append(float(world.data.qvel[h.base_dofs[0]]))


def test_a_command_takes_effect_one_tick_later(scene):
    seq, pip = _world(scene, False), _world(scene, True)
    try:
        v_seq, v_pip = [], []
        _drive(seq, 8, 3, v_seq)
        _drive(pip, 8, 3, v_pip)
        # sequential: the tick the command is written in already moves the base
        assert abs(v_seq[2]) < 1e-6 and v_seq[3] > 0.01
        # pipelined: that tick's physics was already running from the state before; the next one moves it
        assert abs(v_pip[3]) < 1e-6 and v_pip[4] > 0.01
        # and then the same motion, one tick behind (to the millimetre per second: the arms settle
        # under gravity at the start in both, one tick apart)
        assert np.allclose(v_pip[4:8], v_seq[3:7], atol=1e-3)
        assert seq.time == pytest.approx(pip.time) == pytest.approx(8 * CONTROL_STEPS * seq.model.opt.timestep)
        assert seq.teleports == pip.teleports == 0
    finally:
        pip.close()


def test_pipelined_runs_are_deterministic(scene):
    a, b = _world(scene, True), _world(scene, True)
    try:
        _drive(a, 30, 2)
        _drive(b, 30, 2)
        assert a.data.qpos.tobytes() == b.data.qpos.tobytes()
        assert a.data.qvel.tobytes() == b.data.qvel.tobytes()
        assert a.guard.steps == b.guard.steps == 30 * CONTROL_STEPS
    finally:
        a.close()
        b.close()


def test_a_weld_switched_on_by_a_controller_reaches_physics(scene):
    """Weld switches and poses (data.eq_active, model.eq_data) are commands too: handed to physics."""
    w = _world(scene, True)
    try:
        e = next(iter(w.weld.values()))
        w.step(2)
        a, b = next(iter(w.weld))
        w.join(a, b)
        w.step()
        assert w._phys.eq_active[e] == 1
        assert np.array_equal(w._phys_model.eq_data[e], w.model.eq_data[e])
        assert w.data.eq_active[e] == 1 and w.weld_active(a, b)
    finally:
        w.close()


def test_a_controller_writing_qpos_is_counted(scene):
    w = _world(scene, True)
    try:
        w.step(2)
        h = _robot(w)
        w.data.qpos[h.base_qadr[0]] += 0.1
        w.step()
        assert w.guard.unaccounted == 1 and w.teleports == 1
    finally:
        w.close()


def test_a_state_write_after_seal_is_counted_and_physics_goes_on_from_it(scene):
    w = _world(scene, True)
    try:
        w.step(3)
        h = _robot(w)
        name = next(mujoco.mj_id2name(w.model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in h.base_joints)
        x = float(w.data.qpos[h.base_qadr[0]]) + 0.2
        w.write_state(name, qpos=[x])
        assert w.guard.writes == 1 and w.teleports == 1
        w.step(2)
        assert float(w.data.qpos[h.base_qadr[0]]) == pytest.approx(x, abs=1e-3)  # the tick in flight was dropped
        assert w.guard.unaccounted == 0
    finally:
        w.close()


def test_warnings_are_counted_once_each_pipelined(scene):
    w = World(scene, pipelined=True)
    stiff_arm_joint(w)  # (edits the model before seal: the physics thread's copy has it)
    w.seal()
    try:
        w.step()
        w.step()
        n = w.guard.warnings["BADQACC"]
        assert n >= 1 and w.unstable is not None and w.unstable.kind == "unstable"
        assert int(w.data.warning.number.sum()) == 0  # counted and cleared where the guard reads them
        first = w.unstable
        w.step()
        assert w.unstable is first
        assert w.guard.warnings["BADQACC"] > n  # the next tick's are counted again, not lost
    finally:
        w.close()


def test_closed_world_steps_sequentially(scene):
    w = _world(scene, True)
    w.step(2)
    w.close()
    t = w.time
    w.step()
    assert w.time == pytest.approx(t + CONTROL_STEPS * w.model.opt.timestep)
    assert w.teleports == 0


@pytest.mark.parametrize("pipelined", [True, False])
def test_a_pick_up_runs_in_either_mode(pipelined):
    """`ikeabot simulate`'s executor in both modes: the tool taken and a leg picked at the same time, zero
    teleports; the pipelined run's one tick of latency changes the durations by little."""
    from ikeabot.sim.execute import Options, simulate

    from .helpers import DATA, program_of

    program = program_of(DATA / "lack_table" / "blueprint.abpl", text=(DATA / "lack_table" / "blueprint.abpl")
                         .read_text() + "step undock_tool(assembly_robot[0]);\nstep pick_up_leg(delivery_robot[0], leg[0]);\n")
    report = simulate(program, kit_of("lack_table"), None, Options(pipelined=pipelined))
    undock, pick = report.steps
    assert undock["ok"] and pick["ok"], report.causes
    assert report.teleports == 0 and report.guard == []
    assert 8.0 < undock["duration_s"] < 10.0 and 15.0 < pick["duration_s"] < 25.0  # (8.9 s, 19.4 s sequentially)


def test_close_ends_the_physics_thread(scene):
    import threading
    import time

    def physics_threads():
        return sum(t.name == "ikeabot-physics" and t.is_alive() for t in threading.enumerate())

    n = physics_threads()
    w = _world(scene, True)
    w.step()
    assert physics_threads() == n + 1
    w.close()
    for _ in range(100):
        if physics_threads() == n:
            break
        time.sleep(0.01)
    assert physics_threads() == n
