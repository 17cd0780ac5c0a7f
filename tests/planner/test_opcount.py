"""Operator counting (planner/opcount.py): equal to its reference LP, admissible, h* on Lack.

Admissibility is tested against true goal distances: on generated programs and the
planner cases, h of every state on an optimal plan of length L found by A* is at most the
steps left (a suffix of an optimal plan is optimal), with L checked against the reference
breadth-first search (generated programs) or A* with LM-cut on the ground space (the
planner cases); where the reference proves a task unsolvable, so does the lazy A*.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from abpl.driver import compile_text
from abpl.ir.evaluate import apply_effects
from abpl.planner.instantiate import compile_action
from abpl.planner.opcount import Clique, flow_roots, matching, needed
from abpl.planner.optimal_space import OptimalLazySpace
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.validate import execute_plan
from abpl.testing.differential import reference_search
from abpl.testing.generate import program_text
from planner_cases import walk_states

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from planner import gripper_text, lack_text, shelf_text  # noqa: E402


def _program(text: str, name: str = "t.abpl"):
    result = compile_text(text, name)
    assert result.ok, [d.message for d in result.errors]
    return result.program


def _states_on(program, steps):
    """The concrete states along a plan (initial state first)."""
    state = program.initial_state()
    out = [state]
    for step in steps:
        state = apply_effects(program, program.action(step.action), step.as_dict(), state)
        out.append(state)
    assert execute_plan(program, steps).final_state == state
    return out


def _assert_admissible_along_optimal_plan(program, space=None, optimal=None, complete=True):
    """optimal: the optimal length (default: the reference breadth-first search's)."""
    space = space or OptimalLazySpace(program)
    if optimal is None:
        optimal, complete = reference_search(program, max_states=20_000)
    h0 = space.opcount(program.initial_state())
    if optimal is None:
        if complete:
            assert plan(program, SearchConfig(optimal=True, time_limit=60), mode="lazy").status == "unsolvable"
        return None
    assert h0 <= optimal
    res = plan(program, SearchConfig(optimal=True, time_limit=60), mode="lazy")
    assert res.solved and len(res.plan) == optimal
    for i, state in enumerate(_states_on(program, res.plan)):
        assert space.opcount(state) <= optimal - i
    return h0, optimal


def test_matching_and_needed():
    assert matching([{1, 2}, {1}, {1}]) == 2
    assert matching([{1, 2}, {2, 3}, {3, 1}]) == 3
    assert matching([set(), set()]) == 0
    # two conditions that both could be met by the one fact of variable 0 holding 5
    cl = Clique(({0: frozenset({5, 6}), 1: frozenset({5})}, {0: frozenset({5}), 1: frozenset({5})}),
                frozenset({(0, 5), (0, 6), (1, 5)}))
    assert needed(cl, (5, 0)) == 1
    assert needed(cl, (5, 5)) == 0
    assert needed(cl, (0, 0)) == 2


def test_flow_roots_of_the_flip_are_the_table_only():
    program = _program(lack_text(2))
    flip = next(a for a in program.actions if a.name == "flip_table")
    ca = compile_action(program, flip)
    roots = flow_roots(ca)
    assert [flip.params[ca.cs.roots[i].index].name for i in roots] == ["table_top"]
    attach = compile_action(program, next(a for a in program.actions if a.name == "attach_leg_to_top"))
    assert flow_roots(attach) == frozenset(range(len(attach.cs.roots)))  # every root is in an effect


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_lack_initial_value_is_the_optimal_length(k):
    program = _program(lack_text(k))
    space = OptimalLazySpace(program)
    h = space.opcount(program.initial_state())
    assert h == 9 * k == space.opcount.reference_value(program.initial_state())
    flips = [op for op in space.opcount.ops if program.actions[op.action].name == "flip_table"]
    assert len(flips) == k and all(space.opcount.once[space.opcount.ops.index(op)] for op in flips)


@pytest.mark.parametrize("name", ["lack", "gripper", "shelf", "lack_broken", "no_flip", "exclusive"])
def test_matches_the_reference_lp_on_walked_states(programs, name):
    program = programs[name]
    space = OptimalLazySpace(program)
    for state in walk_states(program, space.successors, n=25):
        assert space.opcount(state) == space.opcount.reference_value(state)


@pytest.mark.parametrize("name", ["lack", "gripper", "lack_broken"])
def test_admissible_on_the_planner_cases(programs, name):
    """The optimum from A* with LM-cut on the ground space (a different heuristic; its lengths
    are checked against Fast Downward in test_pddl.py): the reference search is slow here."""
    program = programs[name]
    ground = plan(program, SearchConfig(optimal=True, time_limit=60), mode="ground")
    assert ground.solved
    _assert_admissible_along_optimal_plan(program, optimal=len(ground.plan))


def test_admissible_on_shelf(programs):
    """Six holes, a take and an insert each: 12 (test_search.py; the ground space needs seconds
    for its 8^6 goal forms, the reference search minutes)."""
    assert _assert_admissible_along_optimal_plan(programs["shelf"], optimal=12) == (12, 12)


def test_admissible_on_an_unsolvable_case(programs):
    assert _assert_admissible_along_optimal_plan(programs["exclusive"]) is None


def test_dead_end_is_infinite(programs):
    program = programs["no_flip"]  # nothing writes upside_down: the goal row has no achiever
    assert OptimalLazySpace(program).opcount(program.initial_state()) == math.inf


@pytest.mark.parametrize("seed", range(40))
def test_admissible_on_generated_programs(seed):
    program = _program(program_text(seed), f"gen{seed}.abpl")
    space = OptimalLazySpace(program)
    for state in walk_states(program, space.successors, n=8, seed=seed):
        assert space.opcount(state) == space.opcount.reference_value(state)
    _assert_admissible_along_optimal_plan(program, space)


@pytest.mark.parametrize("text,k,length", [(lack_text, 3, 27), (gripper_text, 2, 11), (shelf_text, 3, 12)])
def test_optimal_lazy_search_on_scaled_domains(text, k, length):
    program = _program(text(k))
    res = plan(program, SearchConfig(optimal=True, time_limit=120), mode="lazy")
    assert res.solved and len(res.plan) == length
    assert execute_plan(program, res.plan).ok


def test_lack_three_tables_expands_only_the_plan():
    """h = h* along the way, ties to the lower h: A* expands one state per step."""
    program = _program(lack_text(3))
    res = plan(program, SearchConfig(optimal=True, time_limit=120))
    assert res.mode == "lazy" and res.solved and len(res.plan) == 27
    assert res.expanded == 27


def _random_symmetric_lp(seed: int):
    """min 1.x, A x <= b, x >= 0 with A built from a random block repeated over a few copies
    (plus a coupling row over all copies): symmetric, so the reduction merges the copies."""
    import numpy as np

    rng = np.random.default_rng(seed)
    n_var, n_row, copies = int(rng.integers(2, 5)), int(rng.integers(1, 4)), int(rng.integers(1, 4))
    block = rng.choice([-2.0, -1.0, 0.0, 0.0, 1.0], size=(n_row, n_var))
    need = -rng.integers(0, 3, size=n_row).astype(float)
    a = np.kron(np.eye(copies), block)
    b = np.tile(need, copies)
    coupling = -np.ones((1, n_var * copies))
    a = np.vstack([a, coupling])
    b = np.append(b, -float(rng.integers(0, 4)))
    if seed % 3 == 0:  # break the symmetry of one copy
        a[0, 0] -= 1.0
    return a, b


@pytest.mark.parametrize("seed", range(30))
def test_lp_reduction_keeps_the_optimum(seed):
    import numpy as np
    from scipy.optimize import linprog

    from abpl.planner.lp_reduce import reduce_lp

    a, b = _random_symmetric_lp(seed)
    rows, cols = np.nonzero(a)
    full = linprog(np.ones(a.shape[1]), A_ub=a, b_ub=b, bounds=(0, None), method="highs")
    red_a, red_b, cost = reduce_lp(rows.astype(np.int64), cols.astype(np.int64), a[rows, cols], b, *a.shape)
    red = linprog(cost, A_ub=red_a, b_ub=red_b, bounds=(0, None), method="highs")
    assert red.status == full.status
    if full.status == 0:
        assert abs(red.fun - full.fun) < 1e-7
    assert red_a.shape[1] <= a.shape[1]


@pytest.mark.parametrize("seed", range(0, 40, 3))
def test_deferred_evaluation_keeps_optimal_lengths(seed):
    """A* evaluating the LP when a state is popped (search.py, defer_heuristic) finds plans as
    short as A* evaluating every generated state, and evaluates no more states."""
    program = _program(program_text(seed), f"gen{seed}.abpl")
    lazy = plan(program, SearchConfig(optimal=True, time_limit=60), mode="lazy")
    eager = plan(program, SearchConfig(optimal=True, time_limit=60, deferred=False), mode="lazy")
    assert lazy.status == eager.status
    if lazy.solved:
        assert len(lazy.plan) == len(eager.plan)
        assert execute_plan(program, lazy.plan).ok
    assert lazy.evaluated <= eager.evaluated


def test_deferred_evaluation_on_lack():
    program = _program(lack_text(2))
    lazy = plan(program, SearchConfig(optimal=True, time_limit=60))
    eager = plan(program, SearchConfig(optimal=True, time_limit=60, deferred=False))
    assert len(lazy.plan) == len(eager.plan) == 18
    assert lazy.evaluated < eager.evaluated
