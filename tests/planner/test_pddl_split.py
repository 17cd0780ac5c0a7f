"""Actions split into two stages under a lock (abpl/backends/pddl/split.py).

Lack's attach grounds (arm, leg) and (leg, table hole) apart; generated programs where a split
is made agree with the reference search on every route (Fast Downward seq-opt on the split
domain: the same optimal lengths; plans read back and executed; the native plan written with
both stages and read back); plan files whose stages do not pair up are errors with a line.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.backends.pddl import PlanFileError, emit_model, emit_pddl, equivalent_plans, read_pddl_plan, write_pddl_plan
from abpl.backends.pddl.emit import action_splits
from abpl.backends.pddl.split import FREE, split_actions
from abpl.backends.pddl.syntax import ActionDef, And, Atom, Domain, Not, Predicate, Problem, TypedVar, atoms
from abpl.driver import compile_text
from abpl.planner.external import fast_downward_script
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.validate import execute_plan
from abpl.testing.differential import check_program
from abpl.testing.generate import program_text

HAS_FD = fast_downward_script() is not None


def _lack(k: int):
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from planner import lack_text
    return compile_text(lack_text(k), f"lack{k}.abpl").program


def _action(domain, name):
    return next(a for a in domain.actions if a.name == name)


def test_lack_attach_is_two_stages():
    program = _lack(2)
    unsplit, _ = emit_model(program, "adl", split=False)
    domain, problem = emit_model(program, "adl")
    (sp,) = action_splits(program, "adl").values()
    whole = _action(unsplit, "attach_leg_to_top")
    assert sp.name == "attach_leg_to_top" and sp.finish == "abpl_finish_attach_leg_to_top"
    assert sp.params == tuple(v.name for v in whole.params)
    assert sp.first == ("?leg", "?robot_arm") and sp.second == ("?leg", "?table_top_hole_0", "?leg_hole")
    first, second = _action(domain, sp.name), _action(domain, sp.finish)
    assert first.cost == 1 and second.cost == 0
    # the hand in stage 1, the holes in stage 2; together the unsplit action's effects
    assert {a.pred for a in atoms(first.eff)} == {"holding", "abpl_free", "abpl_attach_leg_to_top_args"}
    lock = {"abpl_free", "abpl_attach_leg_to_top_args"}
    assert {x for x in first.eff.items + second.eff.items if not {a.pred for a in atoms(x)} & lock} == set(whole.eff.items)
    # the lock: stage 1 and the actions that do not commute with it (the pick-up writes the hand);
    # the flip and the unlinks touch no hand, so they may run between the stages; the goal and
    # the initial state have it
    locked = {a.name for a in domain.actions if FREE in atoms(a.pre)}
    assert locked == {"attach_leg_to_top", "pick_up_leg"}
    assert FREE in problem.init and FREE in atoms(problem.goal)
    # the strips profile is not split
    assert not action_splits(program, "strips")
    assert "abpl_finish" not in emit_pddl(program, "strips")[0]


def test_lack_one_table_golden_is_split_and_ground_counts_fall():
    """(The split pays from one table on: stage 1 has 2 arms x 4k legs, stage 2 4k legs x 4k holes.)"""
    from abpl.backends.pddl.split import _estimate, _plan_split, _Sizes
    for k in (1, 4):
        unsplit, problem = emit_model(_lack(k), "adl", split=False)
        sizes = _Sizes(unsplit, problem)
        whole = _action(unsplit, "attach_leg_to_top")
        types = {v.name: v.type for v in whole.params + getattr(whole.pre, "vars", ())}
        lits = list(getattr(whole.pre, "body", whole.pre).items) + list(whole.eff.items)
        assert _estimate(sizes, types, lits) == 2 * 4 * k * 4 * k
        pre1, eff1, pre2, eff2, _ = _plan_split(whole, sizes)
        assert _estimate(sizes, types, pre1 + eff1) == 2 * 4 * k
        assert _estimate(sizes, types, pre2 + eff2) == 4 * k * 4 * k


def _toy(pre, eff, params=("?a", "?b")):
    act = ActionDef("act", tuple(TypedVar(p, "t") for p in params), And(tuple(pre)), And(tuple(eff)))
    preds = tuple(Predicate(p, ()) for p in ("p", "q", "r", "s"))
    domain = Domain("d", (("t", "object"),), (), preds, (act,))
    objs = tuple(TypedVar(f"o{i}", "t") for i in range(6))
    return domain, Problem("p", "d", objs, (), And(()))


def test_a_predicate_written_on_both_sides_is_not_split():
    a, b = "?a", "?b"
    # independent halves (p over ?a, q over ?b): split
    domain, problem = _toy([Atom("p", (a,)), Atom("q", (b,))], [Not(Atom("p", (a,))), Atom("q", (a,)), Not(Atom("q", (b,)))])
    assert not split_actions(domain, problem, frozenset({"act"}))[2]  # q written over ?a and ?b: one block, no gain
    domain, problem = _toy([Atom("p", (a,)), Atom("q", (b,))], [Not(Atom("p", (a,))), Not(Atom("q", (b,)))])
    d2, p2, splits = split_actions(domain, problem, frozenset({"act"}))
    assert [(s.first, s.second) for s in splits] in ([(("?a",), ("?b",))], [(("?b",), ("?a",))])
    assert FREE in p2.init and len(d2.actions) == 2
    assert not split_actions(domain, problem, frozenset())[2]  # only the eligible (ABPL) actions


def _has_split(seed: int) -> bool:
    r = compile_text(program_text(seed), f"gen{seed}.abpl")
    return r.ok and bool(action_splits(r.program, "adl"))


def test_generated_programs_get_splits():
    assert sum(map(_has_split, range(100))) >= 5  # (29 of seeds 0-299 when written)


@pytest.mark.skipif(not HAS_FD, reason="Fast Downward (up-fast-downward) is not installed")
@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(st.integers(min_value=0, max_value=5_000).filter(_has_split))
def test_every_route_agrees_on_generated_programs_with_splits(seed):
    program = compile_text(program_text(seed), f"gen{seed}.abpl").program
    report = check_program(program, fd=True, time_limit=20.0, fd_timeout=60.0, max_states=100_000)
    assert report.reference_complete
    assert not [r for r in report.timeouts if not r.startswith("native")]
    assert report.ok, (seed, report.disagreements)


def test_native_plan_round_trip_on_lack():
    program = _lack(2)
    result = plan(program, SearchConfig(time_limit=20))
    assert result.solved
    text = write_pddl_plan(program, result.plan, "adl")
    lines = text.splitlines()
    firsts = [i for i, x in enumerate(lines) if x.startswith("(attach_leg_to_top ")]
    assert len(firsts) == 8 and all(lines[i + 1].startswith("(abpl_finish_attach_leg_to_top ") for i in firsts)
    back = read_pddl_plan(program, text, "adl")
    assert equivalent_plans(program, back, result.plan) and execute_plan(program, back).ok


@pytest.mark.parametrize("edit, message", [
    # (no second stage at all: not a split plan, so the first stages have too few arguments)
    (lambda ls: [x for x in ls if not x.startswith("(abpl_finish")], "takes 4 or 5 arguments .*, found 2"),
    (lambda ls: [x for x in ls if not x.startswith("(abpl_finish") or "leg_0" not in x], "the next step must be"),
    (lambda ls: [x for x in ls if not x.startswith("(attach_leg_to_top")], "without its first"),
    (lambda ls: ls[:[i for i, x in enumerate(ls) if x.startswith("(attach_leg_to_top")][1] + 1], "the plan ends before"),
    (lambda ls: [x.replace("(abpl_finish_attach_leg_to_top leg_0 ", "(abpl_finish_attach_leg_to_top leg_1 ") for x in ls],
     "its first stage"),
])
def test_stages_that_do_not_pair_up_are_errors_with_a_line(edit, message):
    program = _lack(1)
    text = write_pddl_plan(program, plan(program, SearchConfig(time_limit=20)).plan, "adl")
    assert "(abpl_finish_attach_leg_to_top leg_0 " in text
    with pytest.raises(PlanFileError, match=rf"line \d+: .*{message}"):
        read_pddl_plan(program, "\n".join(edit(text.splitlines())), "adl")


def test_lock_free_steps_between_the_stages_read_back_before_them(programs):
    """gripper: `move` touches no gripper, so a planner may put it between `drop` and its
    second stage; read back, the move comes first (the same states after the pair)."""
    program = programs["gripper"]
    (sp,) = action_splits(program, "adl").values()
    assert sp.name == "drop" and "move" in sp.between and "pick" not in sp.between
    result = plan(program, SearchConfig(time_limit=20))
    lines = write_pddl_plan(program, result.plan, "adl").splitlines()
    i = next(i for i, x in enumerate(lines) if x.startswith("(move ") and lines[i + 1].startswith("(drop "))
    swapped = lines[:i] + [lines[i + 1], lines[i]] + lines[i + 2:]  # (drop b g) (move a b) (abpl_finish_drop …)
    back = read_pddl_plan(program, "\n".join(swapped), "adl")
    assert equivalent_plans(program, back, result.plan)
    # a step that waits for the lock (another pick) between the stages is an error
    j = next(j for j, x in enumerate(lines) if x.startswith("(pick "))
    k = next(k for k, x in enumerate(lines) if x.startswith("(drop "))
    bad = lines[:k + 1] + [lines[j]] + lines[k + 1:]
    with pytest.raises(PlanFileError, match=r"line \d+: .*the next step must be `abpl_finish_drop`"):
        read_pddl_plan(program, "\n".join(bad), "adl")


def test_a_derived_condition_goes_with_the_predicates_its_definition_reads():
    from abpl.backends.pddl.syntax import Derived
    a, b = "?a", "?b"

    def task(body_pred):
        act = ActionDef("act", (TypedVar(a, "t"), TypedVar(b, "t")), And((Atom("p", (a,)), Atom("d", (b,)))),
                        And((Not(Atom("p", (a,))), Atom("r", (b,)))))
        preds = tuple(Predicate(x, (TypedVar("?x", "object"),)) for x in ("p", "q", "r", "d"))
        derived = (Derived(Predicate("d", (TypedVar("?x", "object"),)), Atom(body_pred, ("?x",))),)
        objs = tuple(TypedVar(f"o{i}", "t") for i in range(6))
        return Domain("x", (("t", "object"),), (), preds, (act,), derived), Problem("x", "x", objs, (), And(()))
    # d reads q, which the action does not write: d may go with r (?b), p with ?a: split
    assert split_actions(*task("q"), frozenset({"act"}))[2]
    # d reads p, which stage 1 would write before stage 2 read d: d stays with p, no gain, no split
    assert not split_actions(*task("p"), frozenset({"act"}))[2]
