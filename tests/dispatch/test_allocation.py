"""Dynamic allocation: interchangeable robots by type and role, priorities, teams, precondition re-checks."""
from __future__ import annotations

from abpl.driver import compile_text
from ikeabot.dispatch import dispatch
from ikeabot.dispatch.allocate import Allocator
from ikeabot.dispatch.command import compile_program
from ikeabot.dispatch.core import Claim, Ledger
from ikeabot.dispatch.policy import propose

from .helpers import BLUEPRINT, PLAN_RECIPE, TEAM2, TEAM4, TEAM_BLUEPRINT, TEAM_RECIPE, check_run, compiled


def test_the_planners_recipe_reaches_206_s_with_two_robots():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    kept = dispatch(program, keep_robots=True)
    dynamic = dispatch(program)
    assert kept.ok and dynamic.ok
    assert kept.makespan == 284.0  # robot[0] three legs, robot[1] one
    assert dynamic.makespan == 206.0  # two legs each
    check_run(dynamic)
    legs = {r: sum(1 for e in dynamic.timeline.for_robot(r) if e.action == "attach_leg_to_top")
            for r in dynamic.timeline.robots}
    assert legs == {"robot[0]": 2, "robot[1]": 2}
    assert dynamic.goal_met


def test_delivery_robots_only_deliver_and_join_teams():
    program, team = compiled(TEAM_BLUEPRINT, TEAM_RECIPE, TEAM4)
    result = dispatch(program, team=team)
    assert result.ok, result.failure.render()
    check_run(result)
    delivery = {r.name for r in team.robots if r.role == "delivery"}
    for e in result.timeline.executions:
        if not e.team and set(e.robots) & delivery:
            assert e.action == "pick_up_leg", e
        if e.action == "attach_leg_to_top":
            assert not set(e.robots) & delivery
        if e.action == "hand_off":  # a team of a delivery and an assembly robot
            assert e.team and len(set(e.robots) & delivery) == 1


def test_attachment_goes_to_the_robot_that_holds_the_leg():
    # the recipe names robot[1] for every attachment; the precondition robot.arm.holding == leg is
    # re-checked for each candidate, so whoever picked the leg up attaches it
    program, _ = compiled(BLUEPRINT, BLUEPRINT.parent / "recipe.abpl")  # Listing 3
    result = dispatch(program)
    assert result.ok, result.failure.render()
    by_leg = {}
    for e in result.timeline.ordered():
        leg = dict(e.binding).get("leg")
        if e.action == "pick_up_leg":
            by_leg[leg] = e.robots
        if e.action == "attach_leg_to_top":
            assert e.robots == by_leg[leg]


def test_team_actions_first_and_claimed_robots_wait():
    program, team = compiled(TEAM_BLUEPRINT, TEAM_RECIPE, TEAM2)
    alloc = Allocator(program, team=team)
    ledger = Ledger.create(program, program.steps, alloc)
    first = propose(ledger)
    assert [c.step for c in first] == [0]  # only the first pick-up: one delivery robot
    assert ledger.accept(first[0], 0.0) is None
    assert ledger.start(first[0].id, 0.0) == 1
    ledger.finish(first[0].id, 20.0, True)
    second = propose(ledger)
    # the hand-off (a team action) is offered before the next pick-up and takes the delivery robot
    assert second and second[0].step == 1 and alloc.is_team(program.action("hand_off"))
    assert all(c.step != 3 for c in second)


def test_claims_are_rechecked_against_the_state():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    alloc = Allocator(program)
    ledger = Ledger.create(program, program.steps, alloc)
    r0, r1 = alloc.robots
    claims = propose(ledger)
    pick = next(c for c in claims if c.step == 0)
    assert ledger.accept(pick, 0.0) is None
    # a second claim for the same step, or for a claimed robot, is rejected
    again = Claim("x:1", 0, pick.binding, pick.robots, 1)
    assert ledger.accept(again, 0.0) == "the step is not pending"
    attach = next(k for k, s in enumerate(program.steps) if s.action == "attach_leg_to_top")
    binding = dict(ledger.steps[attach].binding)
    wrong = Claim("x:2", attach, tuple(sorted(binding.items())), (r0,), 1)
    assert ledger.accept(wrong, 0.0) is not None  # robot[0] does not hold the leg yet
    # a claim whose preconditions stopped holding before it starts is released, not run
    ledger.state = tuple(program.objects_of_type("Leg")[0] if v.name == "robot[0].arm.holding" else x
                         for v, x in zip(program.variables, ledger.state))
    assert ledger.start(pick.id, 0.0) is None
    assert ledger.status[0] == "pending"
    assert any(e["event"] == "released" for e in ledger.events)


def test_a_step_without_a_robot_is_an_error_not_run_by_nobody():
    src = BLUEPRINT.read_text() + """
action inspect(leg(Leg)) {
  pre { }
  post { }
}
step inspect(leg[0]);
"""
    result = compile_text(src, path=str(BLUEPRINT))
    assert result.ok
    res = dispatch(result.program)
    assert not res.ok
    assert res.failure.first.reason == "no-robot"
    assert "no robot parameter" in res.failure.first.message
    assert not res.timeline.executions


def test_longest_remaining_path_first_keeps_flips_off_the_delivery_chain(tmp_path):
    from .helpers import kit, team_of
    bp, rp = kit(3, tmp_path)
    team = team_of(2, 2)
    program, problems = compile_program(str(bp), str(rp), team)
    assert program is not None, problems
    critical = dispatch(program, team=team)
    paper = dispatch(program, team=team, priority="paper")
    assert critical.ok and paper.ok and critical.goal_met
    check_run(critical)
    # 454 s is optimal (benchmarks/dispatch_optimum.py; equal to the staggered lower bound there);
    # with team actions always first a flip takes robots from the chain of hand-offs
    assert critical.makespan == 454.0
    assert paper.makespan > critical.makespan
    # the first tables are flipped by the two delivery robots while the assembly robots attach the last legs
    flips = sorted((e for e in critical.timeline.executions if e.action == "flip_table"), key=lambda e: e.start)
    assert set(flips[0].robots) == {"deliverer", "deliverer_2"}
    last_attach = max(e.end for e in critical.timeline.executions if e.action == "attach_leg_to_top")
    assert flips[0].start < last_attach
