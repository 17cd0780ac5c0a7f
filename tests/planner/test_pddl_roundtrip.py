"""Plans through the PDDL compiled with the parameter analyses, on hypothesis-generated programs:
a native plan written as PDDL (either profile) reads back as an equivalent plan (same actions,
same states visited) that executes against the program; a step of a plan read back names every
root of its action."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.backends.pddl import PddlUnsupported, emit_pddl, equivalent_plans, read_pddl_plan, write_pddl_plan
from abpl.driver import compile_text
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.validate import execute_plan
from abpl.testing.generate import generate


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(min_value=0, max_value=100_000))
def test_native_plans_round_trip_through_pddl(seed):
    result = compile_text(generate(seed).text(), f"gen{seed}.abpl")
    assert result.ok
    program = result.program
    res = plan(program, SearchConfig(time_limit=20))
    if not res.solved:
        return
    for profile in ("adl", "strips"):
        try:
            emit_pddl(program, profile)
        except PddlUnsupported:
            continue
        back = read_pddl_plan(program, write_pddl_plan(program, res.plan, profile), profile)
        assert equivalent_plans(program, back, res.plan)
        assert execute_plan(program, back).ok
        for step in back:
            assert {r for r, _ in step.binding} == set(program.action(step.action).roots())


# Programs that exercise one compilation each, checked on every route by the differential
# checker (reference BFS, native, Fast Downward seq-opt-lmcut on both profiles when installed).
CASES = {
    # one root bound through its sub-object, its distinct partner used bare: the
    # difference is tested on both roots' sub-objects
    "replaced_and_bare": """type Spot { property(Object) at = None; }
type Leg { object hole(Spot) {} property(bool) used = False; }
group leg(Leg) [2] {}
action pair(l(Leg) [2]) { pre { l[0].hole.at == None; l[1].used == False; } post { l[1].used = True; } }
goal g(l(Leg) [2]) { l[0].used == True; l[1].used == True; }
""",
    # a fixed symbol family whose owner is a parameter (two boards): nth_hole_K relations
    "fixed_family_two_owners": """type Spot { property(Object) at = None; }
type Pin { object end(Spot) {} }
type Board { group hole(Spot) [2] {} property(bool) done = False; }
group board(Board) [2] {}
group pin(Pin) [4] {}
action put(p(Pin), b(Board)) { pre { b.hole[0].at == None; } post { b.hole[0].at = p.end; p.end.at = b.hole[0]; } }
action finish(p(Pin) [2], b(Board)) {
  pre { p[0].end.at == b.hole[1]; p[1].end.at == b.hole[0]; b.done == False; }
  post { b.done = True; }
}
goal g(b(Board) [2]) { b[0].done == True; b[1].done == True; }
""",
}


def test_compilation_cases_agree_on_every_route():
    from abpl.planner.external import fast_downward_script
    from abpl.testing.differential import check_program

    for name, text in CASES.items():
        result = compile_text(text, f"{name}.abpl")
        assert result.ok, (name, [d.message for d in result.errors])
        report = check_program(result.program, fd=fast_downward_script() is not None)
        assert report.ok and not report.unsupported and not report.timeouts, (
            name, [f"{d.kind}: {d.detail}" for d in report.disagreements])
