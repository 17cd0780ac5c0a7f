"""Optimised heuristics against their naive fixpoint definitions."""

from __future__ import annotations

import math

import pytest

from abpl.planner.ground import ground
from abpl.planner.heuristics import HAdd, HFF, HMax, reference_hadd, reference_hmax
from abpl.planner.lazy import LazySpace
from abpl.planner.space import SuccessorGenerator

from planner_cases import walk_states


@pytest.mark.parametrize("name", ["lack", "gripper", "lack_broken", "exclusive", "no_flip"])
def test_hmax_hadd_match_naive_and_hff_is_between(programs, name):
    program = programs[name]
    task = ground(program, None)
    hmax, hadd, hff = HMax(task), HAdd(task), HFF(task)
    for state in walk_states(program, SuccessorGenerator(task), n=30, seed=1):
        assert hmax(state) == reference_hmax(task, state)
        assert hadd(state) == reference_hadd(task, state)
        if hmax(state) == math.inf:
            assert hff(state) == math.inf
        else:
            assert hmax(state) <= hff(state) <= hadd(state)
        h, helpful = hff.evaluate(state)
        assert all(task.operators[o].applicable(state) for o in helpful)


@pytest.mark.parametrize("name", ["lack", "gripper"])
def test_lifted_heuristic_agrees_on_dead_ends_and_goals(programs, name):
    program = programs[name]
    task = ground(program, None)
    lazy = LazySpace(program)
    hmax = HMax(task)
    for state in walk_states(program, SuccessorGenerator(task), n=20, seed=2):
        h, helpful = lazy.heuristic(state)
        assert (h == math.inf) == (hmax(state) == math.inf)
        assert (h == 0) == task.is_goal(state) == lazy.is_goal(state)
        succ_labels = {lab for lab, _ in lazy.successors(state)}
        assert helpful <= succ_labels | {lab for lab in helpful if lab not in succ_labels and False}


@pytest.mark.parametrize("name", ["lack", "gripper", "shelf", "lack_broken", "exclusive", "no_flip"])
@pytest.mark.parametrize("optimal", [False, True])
def test_lifted_heuristic_skip_unchanged_actions_is_exact(programs, name, optimal):
    """Skipping an action in a relaxed layer when no fact added since its last binding
    matches its read keys gives the same h and helpful actions as binding every action in
    every layer (the reference exploration)."""
    program = programs[name]
    fast = LazySpace(program, optimal=optimal)
    ref = LazySpace(program, optimal=optimal)
    ref.skip_unchanged = False
    for state in walk_states(program, fast.successors, n=30, seed=3):
        assert fast.heuristic(state) == ref.heuristic(state)
    assert ref.skipped == 0
    if name == "lack":
        assert fast.skipped > 0  # the shortcut is exercised, not vacuous
