"""PDDL goals: a goal whose binding is forced and exact is stated ground in `(:goal …)`; a goal
with a real choice keeps its `reach_GOAL` action. Both validate (unified-planning), Fast
Downward solves the ground encoding, and its plans map back and execute."""

from __future__ import annotations

import importlib.util
import random
import re

import pytest

from abpl.analysis.goal_binding import forced_binding, ground_binding, is_exact
from abpl.backends.pddl import emit_pddl, equivalent_plans, read_pddl_plan, write_pddl_plan
from abpl.driver import compile_text
from abpl.ir.evaluate import holds
from abpl.planner.external import fast_downward_script, run_fast_downward
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.validate import execute_plan, goals_unmet

from planner_cases import ROOT
from test_pddl import up_validate, validator_pddl

_spec = importlib.util.spec_from_file_location("abpl_bench_planner", ROOT / "benchmarks" / "planner.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)

needs_fd = pytest.mark.skipif(fast_downward_script() is None, reason="up-fast-downward is not installed")


def compile_(text: str):
    result = compile_text(text, "x.abpl")
    assert result.ok, [d.message for d in result.errors]
    return result.program


def with_goal(text: str, goal: str) -> str:
    """The program text with its (last) goal replaced."""
    return text[:text.rindex("\ngoal ") + 1] + goal + "\n"


TWO_ROOMS = """type Room {}
type Ball { property(Room) at = None; }
group room(Room) [2] {}
group ball(Ball) [2] {}
action put(b(Ball), r(Room)) { pre { b.at == None; } post { b.at = r; } }
"""

GROUND = {
    "lack1": bench.lack_text(1),
    "lack2": bench.lack_text(2),
    "gripper2": bench.gripper_text(2),
    "shelf1": bench.shelf_text(1),
    "shelf2": bench.shelf_text(2),
}
CHOICE = {
    # a single parameter with two candidates
    "one_of_two_tables": with_goal(bench.lack_text(2), "goal g(t(TableTop)) { t.upside_down == False; }"),
    # the elements are told apart by the conditions
    "asymmetric": with_goal(bench.lack_text(2),
                            "goal g(t(TableTop) [2]) { t[0].upside_down == False; t[1].upside_down == True; }"),
    # fewer elements than objects
    "two_of_four_balls": with_goal(bench.gripper_text(2),
                                   "goal delivered(b(Ball) [2]) { b[0].at == room_b; b[1].at == room_b; }"),
    # fewer symbols than members
    "two_of_four_holes": with_goal(bench.shelf_text(2),
                                   "goal filled(b(Board)) { b.hole[0].attached_to != None; "
                                   "b.hole[1].attached_to != None; }"),
    # forced, but the balls and the rooms are only symmetric together: ball_0 in room_1 and
    # ball_1 in room_0 also satisfies it
    "swap_only_together": TWO_ROOMS + "goal g(b(Ball) [2]) { b[0].at == room[0]; b[1].at == room[1]; }\n",
}


def reach_actions(domain: str) -> dict[str, str]:
    """reach_ action name -> its parameter list."""
    return dict(re.findall(r"\(:action (reach_\w+)\n\s*:parameters \(([^)]*)\)", domain))


@pytest.mark.parametrize("profile", ["adl", "strips"])
@pytest.mark.parametrize("name", sorted(GROUND))
def test_forced_exact_goals_are_ground(name, profile):
    program = compile_(GROUND[name])
    assert all(ground_binding(program, g) is not None for g in program.goals)
    domain, problem = emit_pddl(program, profile)
    goal = problem[problem.index("(:goal"):]
    reach = reach_actions(domain)
    if name.startswith("shelf") and profile == "adl":
        # the holes' attached_to is only compared with None (analysis/none_only.py): a flag, so
        # `!= None` is a negated binary fact, stated in the goal (no value to read)
        n_holes = int(name[-1]) * 2
        assert not reach
        assert goal.count("(not (attached_to ") == n_holes and "?" not in goal
        return
    if name.startswith("shelf"):
        # `hole.attached_to != None` reads the value into a variable (strips: `ne`; adl too, as
        # Fast Downward multiplies a negated multi-valued goal fact out into a disjunction of
        # the other values): one one-value action per hole, none with a goal root as parameter
        n_holes = int(name[-1]) * 2
        assert sorted(reach) == sorted(f"reach_filled_{i}" for i in range(n_holes))
        assert all(re.fullmatch(r"\?board_hole_\d+_attached_to - object", p) for p in reach.values())
        assert goal == "(:goal (and " + " ".join(f"(goal_filled_{i})" for i in range(n_holes)) + "))\n)\n"
        return
    assert not reach
    assert "goal_" not in goal and "?" not in goal
    if name.startswith("gripper"):
        assert all(f"(at ball_{i} room_b)" in goal for i in range(4))
    if name.startswith("lack"):
        neg = "(not (upside_down table_top_{}))" if profile == "adl" else "(not_upside_down table_top_{})"
        assert all(neg.format(i) in goal for i in range(int(name[-1])))


@pytest.mark.parametrize("profile", ["adl", "strips"])
@pytest.mark.parametrize("name", sorted(CHOICE))
def test_goals_with_a_choice_keep_the_reach_action(name, profile):
    program = compile_(CHOICE[name])
    goal = program.goals[0]
    assert ground_binding(program, goal) is None
    assert (forced_binding(program, goal) is not None) == (name in ("asymmetric", "swap_only_together"))
    assert is_exact(goal) == (name not in ("asymmetric", "swap_only_together"))
    domain, problem = emit_pddl(program, profile)
    assert list(reach_actions(domain)) == [f"reach_{goal.name}"]
    # (the lock of an action split in two stages, split.py, is part of the goal where there is one)
    assert f"(:goal (and (goal_{goal.name})))" in problem or f"(:goal (and (goal_{goal.name}) (abpl_free)))" in problem


def _perturbed_states(program, state, n=60, seed=0):
    """The state and variants of it with a few variables changed at random."""
    rng = random.Random(seed)
    out = [state]
    for _ in range(n):
        s = list(state)
        for var in rng.sample(program.variables, min(len(program.variables), rng.randint(1, 3))):
            s[var.id] = rng.choice(program.domain(var))
        out.append(tuple(s))
    return out


@pytest.mark.parametrize("name", sorted(GROUND))
def test_ground_goal_holds_exactly_when_some_binding_does(name):
    program = compile_(GROUND[name])
    result = plan(program)
    assert result.solved
    state = program.initial_state()
    from abpl.ir.evaluate import apply_effects
    for step in result.plan:
        state = apply_effects(program, program.action(step.action), step.as_dict(), state)
    seen = set()
    for s in _perturbed_states(program, state) + _perturbed_states(program, program.initial_state(), 20, 1):
        native = not goals_unmet(program, s)
        ground = all(all(holds(program, c, ground_binding(program, g), s) for c in g.pre) for g in program.goals)
        assert native == ground
        seen.add(native)
    assert seen == {True, False}


@pytest.mark.parametrize("profile", ["adl", "strips"])
@pytest.mark.parametrize("name", ["lack1", "gripper2", "shelf1", "one_of_two_tables", "two_of_four_balls"])
def test_native_plans_validate_against_emitted_pddl(name, profile, tmp_path):
    program = compile_({**GROUND, **CHOICE}[name])
    domain, problem = validator_pddl(program, profile)
    # unified-planning's validator evaluates an existential precondition by enumerating every
    # binding: the flip of two tables quantifies 8 hole variables over 16 spots (16^8 bindings;
    # it ran for over 20 minutes). There the plan is checked by reading it back and executing it
    # against the program, and by the validator on the strips profile (parameters, no exists).
    validator = not (name == "one_of_two_tables" and profile == "adl")
    for optimal in (False, True):
        result = plan(program, SearchConfig(optimal=optimal))
        assert result.solved
        text = write_pddl_plan(program, result.plan, profile)
        if validator:
            assert up_validate(domain, problem, text, tmp_path) == "VALID"
        assert equivalent_plans(program, read_pddl_plan(program, text, profile), result.plan)
        if result.plan and validator:  # without its last step the plan leaves the goal unmet
            lines = text.splitlines()
            last = max(i for i, line in enumerate(lines) if not line.startswith("(reach_"))
            cut = "\n".join(lines[:last] + lines[last + 1:]) + "\n"
            assert up_validate(domain, problem, cut, tmp_path) == "INVALID"


@needs_fd
@pytest.mark.parametrize("name, text", [("gripper4", bench.gripper_text(4)), ("lack1", bench.lack_text(1)),
                                        ("shelf4", bench.shelf_text(4))])
def test_fast_downward_solves_ground_goals(name, text):
    program = compile_(text)
    domain, problem = emit_pddl(program, "adl")
    assert all(not params or "board_hole" in params for params in reach_actions(domain).values())
    fd = run_fast_downward(domain, problem, "lama-first", timeout=120, memory_mb=4000)
    assert fd.status == "solved", fd.message
    steps = read_pddl_plan(program, fd.plan_text)
    assert steps and all(not s.action.startswith("reach_") for s in steps)
    assert execute_plan(program, steps).ok


@pytest.mark.parametrize("profile", ["adl", "strips"])
def test_ground_goal_comparing_properties_reads_values_in_one_action(profile, tmp_path):
    program = compile_(TWO_ROOMS + "goal g(b(Ball) [2]) { b[0].at == b[1].at; b[0].at != None; b[1].at != None; }\n")
    assert ground_binding(program, program.goals[0]) is not None
    domain, problem = validator_pddl(program, profile)
    # one action per group of conditions sharing a value
    assert reach_actions(domain) == {"reach_g_0": "?ball_0_at - object", "reach_g_1": "?ball_1_at - object"}
    assert "(:goal (and (goal_g_0) (goal_g_1)))" in problem
    assert "(at ball_1 ?ball_0_at)" in domain
    result = plan(program)
    assert result.solved
    text = write_pddl_plan(program, result.plan, profile)
    assert [line.split()[0] for line in text.splitlines()[-2:]] == ["(reach_g_0", "(reach_g_1"]
    assert up_validate(domain, problem, text, tmp_path) == "VALID"
    assert equivalent_plans(program, read_pddl_plan(program, text, profile), result.plan)
