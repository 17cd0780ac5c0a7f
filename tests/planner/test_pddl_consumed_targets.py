"""analysis/consumed_targets.py: reference properties pointing into targets each pointed at once,
and the adl PDDL that keeps "someone points here" as a fact (no derived predicate, no old value).

- On Lack (the blueprint and the scaled benchmark) it finds `Leg.hole.attached_to` with the
  table holes as targets (consumed through their own `attached_to`); the flip's four reads are
  existential; the emitted flip reads `(abpl_attached_to_pointed hole)` and the domain has no
  derived predicate; each broken premise of the pattern makes it find nothing.
- Its claim, checked against the reference semantics on every state of a breadth-first search of
  hypothesis-drawn members of the Lack-like family of test_pddl_holder_writes.py (holders with or
  without an arm, parts with or without a sub-object, 1-3 holders and parts, optional release,
  holders that keep the part, first-write and reading actions, goals reading with == and !=):
  (a) a target pointed at has its own property set, (b) no target is pointed at twice.
- On drawn members where the pattern holds, every planning route agrees with the reference
  search (abpl.testing.differential: Fast Downward seq-opt on both profiles, its cost-0 unlink
  steps dropped when the plan is read back, plans executed, the native optimal plan's PDDL
  round trip with its unlink steps written in).
"""

from __future__ import annotations

import sys
from collections import deque
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.analysis.consumed_targets import consumed_targets
from abpl.backends.pddl import emit_model, emit_pddl, read_pddl_plan, write_pddl_plan
from abpl.backends.pddl.syntax import Exists, atoms
from abpl.driver import compile_text
from abpl.ir.evaluate import apply_effects, bindings, holds
from abpl.planner.external import fast_downward_script
from abpl.testing.differential import check_program

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_pddl_holder_writes import Family  # noqa: E402

HAS_FD = fast_downward_script() is not None


def _lack_text(k: int) -> str:
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from planner import lack_text
    return lack_text(k)


def consumed_holds(f: Family) -> bool:
    """The premises of the pattern in the family's terms: the attach fills the top's hole (W),
    nothing writes None into the parts' property (W), no `!=` read of it (R)."""
    return f.top_write and not f.detach and not (f.ne_goal and f.parts > 1)


def test_lack_attachments_point_into_consumed_table_holes(programs):
    for program in (programs["lack"], compile_text(_lack_text(3), "lack3.abpl").program):
        (ct,) = consumed_targets(program)
        assert (ct.prop, ct.owner_type, ct.path, ct.target_prop) == ("attached_to", "Leg", ("hole",), "attached_to")
        assert ct.writes == (("attach_leg_to_top", 2),)
        legs, tops = program.objects_of_type("Leg"), program.objects_of_type("TableTop")
        assert ct.objects == {program.objects[o].member("hole").objects[0] for o in legs}
        assert ct.targets == {h for t in tops for h in program.objects[t].member("hole").objects}
        assert sorted(r.element for s, r in ct.exists_reads if s == "flip_table") == [0, 1, 2, 3]


def test_lack_flip_reads_pointed_holes(programs):
    domain, problem = emit_model(programs["lack"], "adl")
    assert not domain.derived and problem.metric
    flip = next(a for a in domain.actions if a.name == "flip_table")
    assert flip.params == () and flip.cost == 1
    pointed = {a.args for a in atoms(flip.pre) if a.pred == "abpl_attached_to_pointed"}
    assert pointed == {(f"table_top_hole_{i}",) for i in range(4)}
    unsplit, _ = emit_model(programs["lack"], "adl", split=False)  # (emitted split in two stages: test_pddl_split)
    attach = next(a for a in unsplit.actions if a.name == "attach_leg_to_top")
    assert [v.name for v in attach.params] == ["?leg", "?table_top_hole_0", "?robot_arm", "?leg_hole"]  # no old value
    unlink = next(a for a in domain.actions if a.name == "abpl_unlink_attached_to")
    assert unlink.cost == 0 and len(unlink.params) == 2
    domain, _ = emit_model(compile_text(_lack_text(2), "lack2.abpl").program, "adl")
    flip = next(a for a in domain.actions if a.name == "flip_table")
    # two tables: the four holes are bound by their table (`nth_hole_K`), one binding each: one `exists`
    assert [v.name for v in flip.params] == ["?table_top"] and isinstance(flip.pre, Exists) and not domain.derived
    domain, problem = emit_model(programs["lack"], "strips")  # strips: unchanged (no action costs)
    assert not problem.metric and all(a.cost is None for a in domain.actions)


@pytest.mark.parametrize("broken", [dict(top_write=False), dict(detach=True), dict(ne_goal=True, parts=2)])
def test_each_broken_premise_finds_nothing(broken):
    family = Family(**broken)
    assert not consumed_holds(family)
    assert consumed_targets(family.program()) == ()
    assert consumed_targets(Family().program())  # the intact family does


def _check_claim(program, ct, limit: int = 20_000) -> int:
    """Breadth-first search of the reference semantics; asserts (a) and (b) in every state."""
    cls = sorted(ct.objects)
    pvar = {x: program.var_of(x, ct.prop) for x in cls}
    init = program.initial_state()
    seen, queue = {init}, deque([init])
    grounded = [(a, b) for a in program.actions for b in bindings(program, a)]
    while queue:
        s = queue.popleft()
        pointed = [s[pvar[x]] for x in cls if s[pvar[x]] is not None]
        assert len(pointed) == len(set(pointed)), "a target pointed at twice"
        for y in pointed:
            assert y in ct.targets, "a pointer outside the targets"
            assert s[program.var_of(y, ct.target_prop)] is not None, "a pointed target whose property is None"
        if len(seen) >= limit:
            continue
        for a, b in grounded:
            if all(holds(program, c, b, s) for c in a.pre):
                t = apply_effects(program, a, b, s)
                if t not in seen:
                    seen.add(t)
                    queue.append(t)
    return len(seen)


families = st.builds(Family, holders=st.integers(1, 3), parts=st.integers(1, 3), tops=st.integers(1, 2),
                     holes=st.integers(1, 2), arm=st.booleans(), part_sub=st.booleans(),
                     acquire_needs_none=st.booleans(), writer_clears=st.booleans(), release=st.booleans(),
                     detach=st.booleans(), top_write=st.booleans(), place=st.booleans(), finish=st.booleans(),
                     ne_goal=st.booleans())


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(families)
def test_claim_holds_in_every_reachable_state(family):
    program = family.program()
    found = consumed_targets(program)
    if consumed_holds(family):
        assert [c.prop for c in found] == ["attached_to"]
    for ct in found:
        assert _check_claim(program, ct) > 1


def test_the_claim_check_fails_where_the_pattern_does():
    # without the attach filling the top's hole, one hole can get two parts: the check sees it
    program = Family(top_write=False, holders=2, parts=2, tops=1, holes=1).program()
    assert consumed_targets(program) == ()
    from abpl.analysis.consumed_targets import ConsumedTargets
    holes = frozenset(h for t in program.objects_of_type("Top") for h in program.objects[t].member("hole").objects)
    parts = frozenset(program.objects[o].member("hole").objects[0] for o in program.objects_of_type("Part"))
    fake = ConsumedTargets("attached_to", "Part", ("hole",), parts, "attached_to", holes, (("attach", 1),), ())
    with pytest.raises(AssertionError, match="twice|None"):
        _check_claim(program, fake)


def test_written_plans_carry_unlinks_and_read_back_without_them():
    # one holder keeps its part (writer_clears=False) and attaches it twice: the second write unlinks
    family = Family(holders=1, parts=1, tops=2, holes=1, writer_clears=False, finish=False)
    program = family.program()
    assert consumed_targets(program)
    top = program.objects_of_type("Top")
    holder, part = program.objects_of_type("Holder")[0], program.objects_of_type("Part")[0]
    from abpl.ir.model import Root
    from abpl.planner.task import PlanStep

    def step(name, *objs):
        a = program.action(name)
        b = next(b for b in bindings(program, a) if all(b[Root.param(i)] == o for i, o in enumerate(objs)))
        return PlanStep(name, tuple((r, b[r]) for r in a.roots()))
    steps = [step("acquire", holder, part), step("attach", holder, part, top[1]), step("attach", holder, part, top[0])]
    text = write_pddl_plan(program, steps, "adl")
    lines = text.splitlines()
    assert [x[1:].split()[0].rstrip(")") for x in lines[:4]] == ["acquire", "attach", "abpl_unlink_attached_to", "attach"]
    assert lines[2] == "(abpl_unlink_attached_to part_0_hole top_1_hole_0)"
    back = read_pddl_plan(program, text, "adl")
    assert [s.action for s in back] == ["acquire", "attach", "attach"]
    assert "abpl_unlink" not in write_pddl_plan(program, steps, "strips")


@pytest.mark.skipif(not HAS_FD, reason="Fast Downward (up-fast-downward) is not installed")
def test_fast_downward_solves_two_lack_tables_without_axioms():
    from abpl.planner.validate import execute_plan
    program = compile_text(_lack_text(2), "lack2.abpl").program
    domain, problem = emit_pddl(program, "adl")
    assert ":derived-predicates" not in domain and ":action-costs" in domain
    from abpl.planner.external import run_fast_downward
    fd = run_fast_downward(domain, problem, "lama-first", timeout=300, memory_mb=3000)
    assert fd.status == "solved", fd.message
    steps = read_pddl_plan(program, fd.plan_text, "adl")
    assert len(steps) == 18 and execute_plan(program, steps).ok


@pytest.mark.skipif(not HAS_FD, reason="Fast Downward (up-fast-downward) is not installed")
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(families.filter(lambda f: consumed_holds(f) and f.holders * f.parts * f.tops * f.holes <= 12))
def test_every_route_agrees_on_the_family(family):
    program = family.program()
    assert consumed_targets(program)
    report = check_program(program, fd=True, time_limit=20.0, fd_timeout=60.0, max_states=100_000)
    assert report.reference_complete
    assert not _pddl_timeouts(report)
    assert report.ok, (report.disagreements, family.text())


def _pddl_timeouts(report) -> list[str]:
    """The PDDL routes that ran out of time (the native routes' time limits, which a loaded machine
    can hit on the members whose holders keep their part, are the native planner's tests' business)."""
    return [r for r in report.timeouts if not r.startswith("native")]


@pytest.mark.skipif(not HAS_FD, reason="Fast Downward (up-fast-downward) is not installed")
@pytest.mark.parametrize("family", [Family(), Family(writer_clears=False, holders=1, parts=2, tops=2, holes=1),
                                    Family(holders=3, parts=2, holes=2, place=True, release=True),
                                    Family(arm=False, part_sub=False, parts=2, holes=1, tops=2),
                                    Family(acquire_needs_none=False, parts=2, holes=2, finish=True)])
def test_every_route_agrees_on_fixed_members(family):
    program = family.program()
    assert consumed_targets(program)
    report = check_program(program, fd=True, time_limit=20.0, fd_timeout=60.0)
    assert report.reference_complete and not _pddl_timeouts(report)
    assert report.ok, (report.disagreements, family.text())
