"""The quotient search (planner/quotient.py): representatives per colour class, weighted h_FF."""

from __future__ import annotations

import importlib.util

import pytest

from abpl.analysis.structure import Structure
from abpl.analysis.symmetry import Canonicalizer
from abpl.driver import compile_text
from abpl.planner.lazy import LazySpace
from abpl.planner.planner import plan
from abpl.planner.quotient import QuotientSpace
from abpl.analysis.schema_symmetry import order_constraints, reference_order_constraints
from abpl.planner.search import SearchConfig
from abpl.planner.validate import execute_plan
from planner_cases import ROOT, SOLVABLE, UNSOLVABLE, walk_states

_spec = importlib.util.spec_from_file_location("bench_planner", ROOT / "benchmarks" / "planner.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)
SCALED = [(name, k) for name in ("lack", "gripper", "shelf") for k in (1, 2, 3)]


def scaled(name: str, k: int):
    result = compile_text(bench.DOMAINS[name](k), f"{name}{k}.abpl")
    assert result.ok
    return result.program


def spaces(program):
    st = Structure.of(program)
    return QuotientSpace.build(program, st, Canonicalizer(program, st)), LazySpace(program, st)


@pytest.mark.parametrize("name", sorted(SOLVABLE))
def test_quotient_plans_execute_and_reach_the_goal(programs, name):
    program = programs[name]
    res = plan(program, SearchConfig(time_limit=60), mode="quotient")
    assert res.solved and res.mode in ("quotient", "lazy")
    assert execute_plan(program, res.plan).ok


@pytest.mark.parametrize("name,k", SCALED)
def test_quotient_plans_on_scaled_domains(name, k):
    program = scaled(name, k)
    res = plan(program, SearchConfig(time_limit=60), mode="quotient")
    assert res.solved and res.mode == "quotient"
    assert execute_plan(program, res.plan).ok


@pytest.mark.parametrize("name", sorted(UNSOLVABLE))
def test_unsolvable_falls_back_to_the_complete_search(programs, name):
    res = plan(programs[name], SearchConfig(time_limit=60), mode="quotient")
    assert res.status == "unsolvable"


def test_deterministic():
    program = scaled("lack", 3)
    a = plan(program, mode="quotient")
    b = plan(program, mode="quotient")
    assert a.plan == b.plan and a.expanded == b.expanded


@pytest.mark.parametrize("name,k", SCALED + [("lack", 6), ("gripper", 6), ("shelf", 6)])
def test_initial_h_is_the_lifted_h_ff(name, k):
    """Where every class is symmetric, the weighted quotient h_FF is the concrete h_FF."""
    program = scaled(name, k)
    q, lazy = spaces(program)
    assert q.heuristic(program.initial_state())[0] == lazy.heuristic(program.initial_state())[0]


@pytest.mark.parametrize("name,k", [("lack", 3), ("gripper", 3), ("shelf", 3)])
def test_memoised_h_equals_a_fresh_evaluation(name, k):
    program = scaled(name, k)
    q, _ = spaces(program)
    states = walk_states(program, q.successors, n=60, seed=1)
    for s in states:
        q.heuristic(s)
    assert q.memo_hits > 0
    for s in states:
        fresh, _ = spaces(program)
        assert q.heuristic(s)[0] == fresh.heuristic(s)[0]


@pytest.mark.parametrize("name,k", [("lack", 2), ("gripper", 2), ("shelf", 3)])
def test_exact_goal_test_agrees_with_binding_the_goal(name, k):
    program = scaled(name, k)
    q, lazy = spaces(program)
    assert q.exact_goal
    res = plan(program, mode="quotient")
    states = walk_states(program, lazy.successors, n=80, seed=2)
    from abpl.planner.validate import apply_effects
    s = program.initial_state()
    for step in res.plan:
        s = apply_effects(program, program.action(step.action), step.as_dict(), s)
        states.append(s)
    assert any(lazy.is_goal(s) for s in states)
    for s in states:
        assert q.is_goal(s) == lazy.is_goal(s)


@pytest.mark.parametrize("name,k", [("lack", 2), ("gripper", 2), ("shelf", 2)])
def test_quotient_successors_reach_every_class_of_successor(name, k):
    """Successors over the representatives cover every colour signature of the full successors."""
    program = scaled(name, k)
    q, lazy = spaces(program)
    for s in walk_states(program, lazy.successors, n=40, seed=3):
        colour = q.context(s).colour
        full = {q.signature(lab, colour) for lab, _ in lazy.successors(s, symmetry=False)}
        mine = {q.signature(lab, colour) for lab, _ in q.successors(s)}
        assert mine <= full
        assert len(mine) == len({(ai, b) for ai, b in mine})
        assert {sig[0] for sig in full} == {sig[0] for sig in mine}


def test_order_constraints_match_the_reference(programs):
    schemas = [sc for p in programs.values() for sc in list(p.actions) + list(p.goals)]
    for name, k in SCALED + [("shelf", 5)]:
        p = scaled(name, k)
        schemas.extend(list(p.actions) + list(p.goals))
    for sc in schemas:
        assert order_constraints(sc) == reference_order_constraints(sc), sc.name


@pytest.mark.parametrize("name", sorted(SOLVABLE))
def test_deferring_free_roots_keeps_the_bindings(programs, name):
    program = programs[name]
    _, lazy = spaces(program)
    from abpl.planner.bind import Query, StateView
    for s in walk_states(program, lazy.successors, n=30, seed=4):
        view = StateView(program, s)
        for ca in lazy.actions:
            a = set(lazy.binder.bindings(ca.cs, view))
            b = set(lazy.binder.bindings(ca.cs, view, Query(defer_free=True)))
            assert a == b


def test_a_goal_with_a_real_choice_has_no_quotient():
    text = bench.lack_text(2).replace("goal assembly(table_top(TableTop) [2])", "goal assembly(table_top(TableTop))")
    text = text.replace("  table_top[1].upside_down == False;\n", "").replace("table_top[0].", "table_top.")
    result = compile_text(text, "one_of_two.abpl")
    assert result.ok, [d.message for d in result.errors]
    q, _ = spaces(result.program)
    assert q is None
    res = plan(result.program, mode="quotient")
    assert res.solved and res.mode == "lazy" and execute_plan(result.program, res.plan).ok


def test_plans_do_not_depend_on_the_hash_seed():
    import os
    import subprocess
    import sys
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import importlib.util as u; "
            "s = u.spec_from_file_location('b', sys.argv[1] + '/benchmarks/planner.py'); b = u.module_from_spec(s); "
            "s.loader.exec_module(b); from abpl.driver import compile_text; from abpl.planner.planner import plan; "
            "from abpl.planner.task import step_text; "
            "[print([step_text(p, x) for x in plan(p).plan]) for p in "
            "(compile_text(b.DOMAINS[d](3), d).program for d in ('lack', 'gripper', 'shelf'))]")
    outs = set()
    for seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        proc = subprocess.run([sys.executable, "-c", code, str(ROOT)], capture_output=True, text=True, env=env,
                              check=True)
        outs.add(proc.stdout)
    assert len(outs) == 1 and outs.pop().count("pick") > 0


def test_fast_exactness_matches_the_reference(programs):
    from abpl.analysis.goal_binding import is_exact, reference_is_exact
    schemas = [sc for p in programs.values() for sc in list(p.actions) + list(p.goals)]
    for name, k in SCALED + [("shelf", 5), ("gripper", 5)]:
        p = scaled(name, k)
        schemas.extend(list(p.actions) + list(p.goals))
    assert any(is_exact(sc) for sc in schemas) and not all(is_exact(sc) for sc in schemas)
    for sc in schemas:
        assert is_exact(sc) == reference_is_exact(sc), sc.name


@pytest.mark.parametrize("name,k,seed", [("lack", 2, 5), ("lack", 3, 6), ("gripper", 3, 7), ("shelf", 3, 8)])
def test_from_walked_states_the_quotient_plans_like_the_complete_search(name, k, seed):
    """From states along random walks: the quotient search solves what the complete search
    solves, and its plans execute from there and reach the goal."""
    from abpl.planner.search import search
    from abpl.planner.validate import apply_effects, false_conditions, goals_unmet
    program = scaled(name, k)
    q, lazy = spaces(program)
    canon = Canonicalizer(program)
    for start in walk_states(program, lazy.successors, n=12, seed=seed)[1:]:
        q.init = lazy.init = start
        mine = search(q, None, SearchConfig(time_limit=60))
        full = search(lazy, canon, SearchConfig(time_limit=60))
        assert mine.solved == full.solved
        s = start
        for step in mine.plan or ():
            action = program.action(step.action)
            assert not false_conditions(program, action, step.as_dict(), s)
            s = apply_effects(program, action, step.as_dict(), s)
        assert not mine.solved or goals_unmet(program, s) == ()


@pytest.mark.parametrize("name,k", [("lack", 3), ("gripper", 3), ("shelf", 3)])
def test_memoised_successors_match_a_fresh_binding(name, k):
    """Bindings reused from an isomorphic quotient give the same successors up to symmetry:
    as many, applicable, with the same colour signatures."""
    from abpl.planner.validate import false_conditions
    program = scaled(name, k)
    q, lazy = spaces(program)
    states = walk_states(program, lazy.successors, n=60, seed=9)
    for s in states:
        q.successors(s)
    assert q.succ_hits > 0
    for s in states:
        fresh, _ = spaces(program)
        colour = q.context(s).colour
        mine, theirs = q.successors(s), fresh.successors(s)
        assert sorted(q.signature(lab, colour) for lab, _ in mine) == \
            sorted(q.signature(lab, colour) for lab, _ in theirs)
        for lab, _ in mine:
            step = q.step(lab)
            assert not false_conditions(program, program.action(step.action), step.as_dict(), s)
