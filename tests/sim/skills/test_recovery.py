"""Recovery from a missed hole: the compliant search of a retried attachment (ikeabot.sim.skills.search).

A leg in the Torq ring whose true hole is off where the robot believes it: the plain attach misses,
the attach with a search finds the hole by probing offsets (each felt for capture) and screws the
leg in; a hole farther off than the search goes fails with the probes it tried."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ikeabot.sim.robot.handle import eq_id
from ikeabot.sim.skills.search import Reported, Search

from .test_assembly_steps import _attach, handed_off  # noqa: F401 - the module's fixture, reused
from .scenes import relative


def test_spiral_is_nearest_first_and_leaves_no_gap():
    s = Search.spiral(pitch=0.004, radius=0.014)
    r = [math.hypot(*p) for p in s.offsets]
    assert r == sorted(r) and r[0] == pytest.approx(0.004) and max(r) <= 0.014 + 1e-12
    assert (0.0, 0.0) not in s.offsets and len(set(s.offsets)) == len(s.offsets) == 36
    # every point within 12 mm is within pitch/sqrt(2) (2.8 mm, under the 4 mm capture) of a probe or the centre
    rng = np.random.default_rng(0)
    nodes = np.vstack([[0.0, 0.0], np.array(s.offsets)])
    for p in rng.uniform(-0.012, 0.012, (500, 2)):
        if np.hypot(*p) <= 0.012:
            assert np.min(np.linalg.norm(nodes - p, axis=1)) <= 0.004 / math.sqrt(2) + 1e-9
    with pytest.raises(ValueError, match="pitch"):
        Search.spiral(pitch=0.0)


def test_search_is_spent_in_order():
    s = Search.spiral(pitch=0.005, radius=0.005)
    got = [s.next() for _ in range(s.probes)]
    assert got == list(s.offsets) and s.next() is None
    assert "no capture at any of 4 probes within 5 mm" in s.summary()


def test_a_missed_hole_is_found_by_the_search(handed_off):  # noqa: F811
    cell = handed_off.fork()
    true_hole = ((-0.2, 0.0, 0.008), (1.0, 0.0, 0.0))  # 8 mm off where the robot believes it is
    search = Search.spiral()
    offsets = search.offsets
    at = _attach(cell, true_part_hole=true_hole, search=search)
    (st,) = cell.run([Reported(at, search)], 120.0)
    assert st.done, st
    assert search.offsets == offsets  # fixed before the search started: it never read the true hole
    assert search.tried >= 1 and search.captured_at is not None
    assert "captured at probe" in st.detail
    screw = at.parts[1]
    assert screw.result["capture_lateral_m"] <= 0.004  # the probe it stopped at is within the capture
    assert screw.result["turns"] == pytest.approx(12.0, abs=0.05)
    d, m = cell.data, cell.model
    assert d.eq_active[eq_id(m, cell.joints[("leg", "top")])]
    for _ in range(100):  # the thread has drawn the leg onto the TRUE hole (skills.seat)
        cell.step()
    lateral, axial, angle = screw.capture_error()
    assert lateral < 0.001 and abs(axial) < 0.001 and math.degrees(angle) < 0.5
    assert cell.guard.writes == 0


def test_a_hole_beyond_the_search_fails_with_its_probes(handed_off):  # noqa: F811
    cell = handed_off.fork()
    true_hole = ((-0.2, 0.0, 0.03), (1.0, 0.0, 0.0))  # 30 mm off: farther than the 14 mm searched
    search = Search.spiral()
    at = _attach(cell, true_part_hole=true_hole, search=search)
    (st,) = cell.run([Reported(at, search)], 300.0)
    assert st.failed and st.cause == "missed hole", st
    assert search.tried == search.probes == 36
    assert "no capture at any of 36 probes within 14 mm" in st.detail
    assert not cell.data.eq_active[eq_id(cell.model, cell.joints[("leg", "top")])]
