"""PDDL backend: native plans validate on the emitted PDDL (unified-planning), Fast Downward and
pyperplan agree with the native planner, plans map back, the text is stable (goldens)."""

from __future__ import annotations

import pytest

from abpl.backends.pddl import PlanFileError, emit_model, emit_pddl, equivalent_plans, read_pddl_plan, write_pddl_plan
from abpl.backends.pddl.printer import print_domain, print_problem
from abpl.backends.pddl.syntax import inline_derived
from abpl.ir.model import Root
from abpl.planner.external import run_fast_downward, run_pyperplan
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.validate import execute_plan

from planner_cases import GOLDENS, SOLVABLE


def validator_pddl(program, profile: str) -> tuple[str, str]:
    """The emitted domain and problem for unified-planning's validator, which has no derived
    predicates: the adl profile's are inlined (syntax.inline_derived, PDDL's own semantics)."""
    domain, problem = emit_model(program, profile)
    return print_domain(inline_derived(domain), problem), print_problem(problem)


def up_validate(domain: str, problem: str, plan_text: str, tmp_path) -> str:
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import PlanValidator, get_environment

    get_environment().credits_stream = None
    d, p, pl = tmp_path / "d.pddl", tmp_path / "p.pddl", tmp_path / "plan"
    d.write_text(domain)
    p.write_text(problem)
    pl.write_text(plan_text)
    reader = PDDLReader()
    problem_ = reader.parse_problem(str(d), str(p))
    plan_ = reader.parse_plan(problem_, str(pl))
    with PlanValidator(problem_kind=problem_.kind) as validator:
        return validator.validate(problem_, plan_).status.name


@pytest.mark.parametrize("profile", ["adl", "strips"])
@pytest.mark.parametrize("name", sorted(SOLVABLE))
def test_native_plans_validate_against_emitted_pddl(programs, name, profile, tmp_path):
    program = programs[name]
    for optimal in (False, True):
        result = plan(program, SearchConfig(optimal=optimal))
        assert result.solved
        domain, problem = validator_pddl(program, profile)
        text = write_pddl_plan(program, result.plan, profile)
        assert up_validate(domain, problem, text, tmp_path) == "VALID"
        back = read_pddl_plan(program, text, profile)
        assert equivalent_plans(program, back, result.plan)
        assert execute_plan(program, back).ok


def test_corrupted_plan_is_invalid(programs, tmp_path):
    program = programs["gripper"]
    result = plan(program)
    domain, problem = validator_pddl(program, "adl")
    lines = write_pddl_plan(program, result.plan).splitlines()
    assert up_validate(domain, problem, "\n".join(lines[1:]) + "\n", tmp_path) == "INVALID"
    assert not execute_plan(program, read_pddl_plan(program, "\n".join(lines[1:]))).ok


@pytest.mark.parametrize("profile", ["adl", "strips"])
@pytest.mark.parametrize("name", ["lack", "gripper", "lack_broken"])
def test_fast_downward_optimal_length_matches_native_optimal(programs, name, profile):
    program = programs[name]
    native = plan(program, SearchConfig(optimal=True))
    domain, problem = emit_pddl(program, profile)
    fd = run_fast_downward(domain, problem, "seq-opt-lmcut", timeout=300)
    assert fd.status == "solved", fd.message
    steps = read_pddl_plan(program, fd.plan_text, profile)
    assert execute_plan(program, steps).ok
    assert len(steps) == len(native.plan)


def test_fast_downward_satisficing_plan_maps_back(programs):
    program = programs["gripper"]
    domain, problem = emit_pddl(program, "adl")
    fd = run_fast_downward(domain, problem, "lama-first", timeout=300)
    assert fd.status == "solved", fd.message
    assert execute_plan(program, read_pddl_plan(program, fd.plan_text)).ok


@pytest.mark.parametrize("name", ["gripper", "exclusive"])
def test_pyperplan_on_strips_profile(programs, name):
    program = programs[name]
    domain, problem = emit_pddl(program, "strips")
    res = run_pyperplan(domain, problem, timeout=300)
    if name == "exclusive":
        assert res.status == "unsolvable"
        return
    assert res.status == "solved", res.message
    steps = read_pddl_plan(program, res.plan_text, "strips")
    assert execute_plan(program, steps).ok


def test_fast_downward_proves_unsolvable(programs):
    domain, problem = emit_pddl(programs["exclusive"], "adl")
    assert run_fast_downward(domain, problem, "lama-first", timeout=300).status == "unsolvable"


@pytest.mark.parametrize("profile", ["adl", "strips"])
@pytest.mark.parametrize("name", ["lack", "gripper"])
def test_pddl_goldens(programs, name, profile, golden):
    domain, problem = emit_pddl(programs[name], profile)
    assert emit_pddl(programs[name], profile) == (domain, problem)  # deterministic
    golden(GOLDENS / f"{name}.{profile}.domain.pddl", domain)
    golden(GOLDENS / f"{name}.{profile}.problem.pddl", problem)


def test_pddl_is_larger_than_abpl(programs):
    text = SOLVABLE["lack"].read_text()
    domain, problem = emit_pddl(programs["lack"], "adl")
    assert len(domain) + len(problem) > 2 * len(text)


@pytest.mark.parametrize("bad, message", [
    ("(fly robot_0)", "unknown action"),
    ("(pick_up_leg robot_0)", "takes 2 or 3 arguments"),
    ("(pick_up_leg chair_7 robot_0_arm)", "unknown object"),
    ("(pick_up_leg leg_0 robot_0)", "`robot_0` is not the `arm` of an object"),
    ("(pick_up_leg leg_0 robot_0_arm)\n(flip_table)", "line 2: .* does not apply"),
    ("pick_up_leg robot_0", "expected"),
])
def test_malformed_plans_are_rejected(programs, bad, message):
    with pytest.raises(PlanFileError, match=message):
        read_pddl_plan(programs["lack"], bad + "\n")


def test_plan_file_formats(programs):
    program = programs["lack"]
    text = "; a comment\n0.000: (pick_up_leg leg_0 robot_0_arm) [1]\n(PICK_UP_LEG leg_1 robot_1_arm leg_1_hole)\n"
    steps = read_pddl_plan(program, text)  # the second step in the strips profile's layout
    assert [s.action for s in steps] == ["pick_up_leg", "pick_up_leg"]
    robots = [dict(s.binding)[Root.param(0)] for s in steps]  # the robot, recovered from its arm
    assert [program.objects[r].path for r in robots] == ["robot[0]", "robot[1]"]
