"""The native planner: plans, optimality, determinism, unsolvability, limits."""

from __future__ import annotations

import pytest

from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.task import step_text
from abpl.planner.validate import execute_plan

from planner_cases import SOLVABLE


@pytest.mark.parametrize("mode", ["auto", "lazy"])
@pytest.mark.parametrize("name", sorted(SOLVABLE))
def test_plans_execute_and_reach_the_goal(programs, name, mode):
    program = programs[name]
    for optimal in (False, True):
        result = plan(program, SearchConfig(optimal=optimal), mode=mode)
        assert result.solved, result.message
        assert execute_plan(program, result.plan).ok


@pytest.mark.parametrize("name", ["lack", "gripper", "lack_broken"])
def test_lazy_and_ground_optimal_lengths_agree(programs, name):
    program = programs[name]
    a = plan(program, SearchConfig(optimal=True), mode="ground")
    b = plan(program, SearchConfig(optimal=True), mode="lazy")
    assert a.mode == "ground" and b.mode == "lazy"
    assert len(a.plan) == len(b.plan)


def test_known_optimal_lengths(programs):
    assert len(plan(programs["lack"], SearchConfig(optimal=True)).plan) == 9
    assert len(plan(programs["lack_broken"], SearchConfig(optimal=True)).plan) == 7
    assert len(plan(programs["shelf"], SearchConfig(optimal=True)).plan) == 12
    # gripper with two grippers, four balls: pick, pick, move, drop, drop, move back, … = 11
    assert len(plan(programs["gripper"], SearchConfig(optimal=True)).plan) == 11


def test_deterministic(programs):
    for name in ("lack", "gripper", "shelf"):
        a = [step_text(programs[name], s) for s in plan(programs[name]).plan]
        b = [step_text(programs[name], s) for s in plan(programs[name]).plan]
        assert a == b


def test_relaxed_unreachable_goal_is_named(programs):
    result = plan(programs["no_flip"])
    assert result.status == "unsolvable"
    assert result.unreachable == ("goal `upright`: `t.upside_down == False` can never hold",)


def test_exhausted_state_space_proves_unsolvable(programs):
    for optimal in (False, True):
        for symmetry in (False, True):
            result = plan(programs["exclusive"], SearchConfig(optimal=optimal, symmetry=symmetry))
            assert result.status == "unsolvable"
            assert "exhausted" in result.message
            assert result.unreachable == ("goal `both`: its conditions can never hold together",) or \
                result.unreachable == ()


def test_time_limit_stops_the_search(programs):
    result = plan(programs["shelf"], SearchConfig(time_limit=0.0))
    assert result.status == "timeout" and result.plan is None


def test_memory_limit_stops_the_search(programs):
    result = plan(programs["shelf"], SearchConfig(memory_limit_mb=1.0))
    assert result.status == "memout"
