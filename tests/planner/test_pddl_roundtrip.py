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
