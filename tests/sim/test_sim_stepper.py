"""ikeabot.sim.stepper.Stepper: the physics thread's hand-over between ticks, its errors, its end."""
from __future__ import annotations

import gc
import threading
import time

import mujoco
import pytest

from ikeabot.sim.stepper import Stepper

XML = "<mujoco><option timestep='0.01'/><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>"


def _physics_threads() -> int:
    return sum(t.name == "ikeabot-physics" and t.is_alive() for t in threading.enumerate())


def _wait_for(n: int) -> int:
    for _ in range(200):
        if _physics_threads() == n:
            break
        time.sleep(0.01)
    return _physics_threads()


def test_each_exchange_hands_over_once_between_two_steps():
    model = mujoco.MjModel.from_xml_string(XML)
    data = mujoco.MjData(model)
    seen = []
    s = Stepper(model, data, 3, lambda: seen.append(round(float(data.time), 6)))
    try:
        s.start()
        for _ in range(4):
            s.exchange()  # the step in flight is done and handed over; the next is under way
        s.join()
        assert seen == [0.03, 0.06, 0.09, 0.12]  # the handover saw each step's end, before the next began
        assert data.time == pytest.approx(0.15) and not s.busy
        with pytest.raises(RuntimeError):
            s.exchange()  # nothing in flight
    finally:
        s.close()


def test_a_handover_error_reaches_the_caller_and_the_stepper_starts_again():
    model = mujoco.MjModel.from_xml_string(XML)
    data = mujoco.MjData(model)
    calls = []

    def handover():
        calls.append(1)
        if len(calls) == 2:
            raise ValueError("handover failed")

    s = Stepper(model, data, 1, handover)
    try:
        s.start()
        s.exchange()
        with pytest.raises(ValueError, match="handover failed"):
            s.exchange()
        assert not s.busy
        t = float(data.time)
        s.start()  # the thread waits for the next start: no step was taken after the failed handover
        s.join()
        assert float(data.time) == pytest.approx(t + 0.01)
    finally:
        s.close()


def test_a_stepper_dropped_with_a_step_in_flight_ends_its_thread():
    model = mujoco.MjModel.from_xml_string(XML)
    data = mujoco.MjData(model)
    n = _physics_threads()
    s = Stepper(model, data, 2)
    s.start()
    assert _physics_threads() == n + 1
    del s
    gc.collect()
    assert _wait_for(n) == n
