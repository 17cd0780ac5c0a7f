"""LM-cut (planner/lmcut.py): equal to its reference, between h_max and the optimal length."""

from __future__ import annotations

import pytest

from abpl.analysis.structure import Structure
from abpl.planner.ground import ground
from abpl.planner.heuristics import HMax, RelaxedTask
from abpl.planner.lmcut import LMCut, reference_lmcut
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.space import SuccessorGenerator
from abpl.testing.differential import reference_search
from abpl.driver import compile_text
from abpl.testing.generate import program_text
from planner_cases import walk_states

SMALL = ["lack", "gripper", "lack_broken"]  # shelf: its goal has thousands of ground forms


def _task(program):
    return ground(program, None, Structure.of(program), symmetric=True)


@pytest.mark.parametrize("name", SMALL)
def test_lmcut_matches_the_reference_and_dominates_hmax(programs, name):
    program = programs[name]
    task = _task(program)
    rt = RelaxedTask(task)
    lm, hm = LMCut(task, rt), HMax(task, rt)
    for state in walk_states(program, SuccessorGenerator(task), n=30):
        h = lm(state)
        assert h == reference_lmcut(task, state, rt)
        assert h >= hm(state)


def test_lmcut_is_the_optimal_length_on_one_lack_table(programs):
    task = _task(programs["lack"])
    assert LMCut(task)(task.init) == 9  # pick and attach four legs, flip: every step a landmark


def test_dead_end_is_infinite(programs):
    task = _task(programs["no_flip"])
    assert LMCut(task)(task.init) == float("inf") == reference_lmcut(task, task.init)


@pytest.mark.parametrize("seed", range(12))
def test_lmcut_is_admissible_on_generated_programs(seed):
    result = compile_text(program_text(seed), f"gen{seed}.abpl")
    assert result.ok
    program = result.program
    optimal, complete = reference_search(program, max_states=20_000)
    task = _task(program)
    rt = RelaxedTask(task)
    h = LMCut(task, rt)(task.init)
    assert h == reference_lmcut(task, task.init, rt)
    assert h >= HMax(task, rt)(task.init)
    if optimal is not None:
        assert h <= optimal
    elif complete:
        res = plan(program, SearchConfig(optimal=True, time_limit=30), mode="ground")
        assert res.status == "unsolvable"


@pytest.mark.parametrize("name,length", [("lack", 9), ("gripper", 11)])
def test_optimal_ground_search_with_lmcut(programs, name, length):
    res = plan(programs[name], SearchConfig(optimal=True, time_limit=60), mode="ground")
    assert res.solved and len(res.plan) == length
