"""The dispatcher on the Lack table: Listing 3 fails as ABPL.md says, correct recipes run."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from abpl.driver import compile_paths, compile_text
from abpl.ir.evaluate import holds
from ikeabot.dispatch import dispatch
from ikeabot.dispatch.command import register, run
from ikeabot.dispatch.durations import DurationTable
from ikeabot.dispatch.order import partial_order

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
BLUEPRINT = ROOT / "examples" / "lack_table" / "blueprint.abpl"
LISTING3 = ROOT / "examples" / "lack_table" / "recipe.abpl"
OK_RECIPE = DATA / "lack_recipe_ok.abpl"
TEAM_BLUEPRINT = DATA / "lack_team_blueprint.abpl"
TEAM_RECIPE = DATA / "lack_team_recipe.abpl"


def program_of(*paths):
    result = compile_paths([str(p) for p in paths])
    assert result.ok, [d.message for d in result.errors]
    return result.program


def goal_holds(program, state) -> bool:
    from abpl.ir.evaluate import bindings
    return all(any(all(holds(program, c, b, state) for c in goal.pre) for b in bindings(program, goal))
               for goal in program.goals)


def check_timeline(result):
    """No robot does two things at once; every step starts after its predecessors end."""
    ends = {e.step: e.end for e in result.timeline.executions}
    starts = {e.step: e.start for e in result.timeline.executions}
    for a, b in result.order.edges:
        assert starts[b] >= ends[a]
    for robot in result.timeline.robots:
        mine = result.timeline.for_robot(robot)
        for x, y in zip(mine, mine[1:]):
            assert y.start >= x.end, (robot, x, y)


def test_listing3_fails_at_step_2_naming_the_holding_condition():
    # with the recipe's robots kept (--keep-robots); with dynamic allocation the robot that holds
    # leg[1] attaches it (test_listing3_runs_with_dynamic_allocation)
    program = program_of(BLUEPRINT, LISTING3)
    result = dispatch(program, keep_robots=True)
    assert not result.ok
    first = result.failure.first
    assert first.step == 1  # the second line: attach_leg_to_top(robot[1], leg[1], table_top)
    assert first.text == "attach_leg_to_top(robot[1], leg[1], table_top)"
    assert first.reason == "precondition"
    assert [c.condition for c in first.conditions] == ["robot.arm.holding == leg"]
    cond = first.conditions[0]
    assert cond.grounded == "robot[1].arm.holding == leg[1]"
    assert (cond.left, cond.right) == ("None", "leg[1]")
    text = result.failure.render()
    assert "step 2 `attach_leg_to_top(robot[1], leg[1], table_top)`" in text
    assert "`robot.arm.holding == leg`" in text
    assert "robot[0] has leg[1] but robot[1] is to use it" in text
    assert "hands it off" in text
    assert "recipe.abpl:3:1" in text
    # only the first pick-up ran; the flip is reported as blocked, not run
    assert [e.step for e in result.timeline.executions] == [0]
    assert 8 in result.failure.blocked


def test_listing3_runs_with_dynamic_allocation():
    program = program_of(BLUEPRINT, LISTING3)
    result = dispatch(program)
    assert result.ok, result.failure.render()
    assert result.goal_met
    for e in result.timeline.executions:
        if e.action == "attach_leg_to_top":
            pick = next(p for p in result.timeline.executions
                        if p.action == "pick_up_leg" and dict(p.binding)["leg"] == dict(e.binding)["leg"])
            assert pick.robots == e.robots  # whoever picked the leg up attaches it


def test_correct_recipe_assembles_the_table_in_parallel():
    program = program_of(BLUEPRINT, OK_RECIPE)
    result = dispatch(program)
    assert result.ok, result.failure.render()
    assert len(result.timeline.executions) == len(program.steps)
    assert goal_holds(program, result.final_state)
    assert not goal_holds(program, program.initial_state())
    check_timeline(result)
    # both robots pick up their first leg at t = 0 (the recipe has no `after`; the order is computed)
    firsts = sorted((e.start, e.robots) for e in result.timeline.ordered())[:2]
    assert firsts[0][0] == firsts[1][0] == 0.0
    flip = next(e for e in result.timeline.executions if e.action == "flip_table")
    assert flip.team and set(flip.robots) == {"robot[0]", "robot[1]"}
    assert flip.end == result.makespan
    assert flip.end - flip.start == 50.0
    serial = sum(DurationTable().duration(s.action) for s in program.steps)
    assert result.makespan < serial


def test_each_leg_gets_its_own_hole():
    program = program_of(BLUEPRINT, OK_RECIPE)
    result = dispatch(program)
    holes = [dict(e.binding)["table_top.hole[0]"] for e in result.timeline.executions if e.action == "attach_leg_to_top"]
    assert sorted(holes) == [f"table_top.hole[{k}]" for k in range(4)]


def test_hand_off_recipe_with_delivery_robot():
    program = program_of(TEAM_BLUEPRINT, TEAM_RECIPE)
    result = dispatch(program)
    assert result.ok, result.failure.render()
    check_timeline(result)
    assert goal_holds(program, result.final_state)
    for e in result.timeline.executions:
        if e.robots == ("deliverer",):
            assert e.action == "pick_up_leg"
        if e.action == "hand_off":
            assert e.team
    # the delivery robot fetches the next leg while the assembler screws the previous one in
    pick2 = next(e for e in result.timeline.executions if e.step == 3)
    attach1 = next(e for e in result.timeline.executions if e.step == 2)
    assert pick2.start < attach1.end


def test_delivery_robot_gets_no_singleton_attachment():
    program = program_of(TEAM_BLUEPRINT, TEAM_RECIPE)
    text = TEAM_RECIPE.read_text()
    bad = "step pick_up_leg(deliverer, leg[1]);\nstep attach_leg_to_top(deliverer, leg[1], table_top);\n"
    overlay = {str(TEAM_BLUEPRINT): TEAM_BLUEPRINT.read_text()}
    result = compile_text(TEAM_BLUEPRINT.read_text() + "\n" + bad, path=str(TEAM_BLUEPRINT), overlay=overlay)
    assert result.ok, [d.message for d in result.errors]
    res = dispatch(result.program, keep_robots=True)
    assert not res.ok
    assert res.failure.first.step == 1
    assert res.failure.first.reason == "role"
    assert "delivery robot" in res.failure.first.message
    assert text  # the team recipe itself is untouched


def test_team_action_takes_priority_over_singleton():
    # at t = 20 both the singleton pick-up q (earlier in the recipe) and the team hand-off h
    # are executable for the assembler; the team action must win, or the assembler's arm
    # would be full and the hand-off could never happen
    src = TEAM_BLUEPRINT.read_text() + """
step p: pick_up_leg(deliverer, leg[0]);
step q: pick_up_leg(assembler, leg[1]) after p;
step h: hand_off(deliverer, assembler, leg[0]) after p;
step a: attach_leg_to_top(assembler, leg[0], table_top) after h;
"""
    result = compile_text(src, path=str(TEAM_BLUEPRINT))
    assert result.ok, [d.message for d in result.errors]
    res = dispatch(result.program)
    assert res.ok, res.failure.render()
    by_step = {e.step: e for e in res.timeline.executions}
    assert by_step[2].start == 20.0 and by_step[2].team
    assert by_step[1].start >= by_step[3].end  # the assembler picks up leg[1] once leg[0] is attached


def test_a_team_claims_its_robots_until_they_are_all_free():
    # when the flip becomes possible robot[1] is still busy; robot[0] must wait for it
    # instead of starting the singleton step j that became eligible at the same time
    src = BLUEPRINT.read_text() + """
action inspect(robot(Robot), leg(Leg)) {
  pre { }
  post { }
}
step p0: pick_up_leg(robot[0], leg[0]);
step a0: attach_leg_to_top(robot[0], leg[0], table_top) after p0;
step p1: pick_up_leg(robot[0], leg[1]) after a0;
step a1: attach_leg_to_top(robot[0], leg[1], table_top) after p1;
step p2: pick_up_leg(robot[0], leg[2]) after a1;
step a2: attach_leg_to_top(robot[0], leg[2], table_top) after p2;
step p3: pick_up_leg(robot[0], leg[3]) after a2;
step a3: attach_leg_to_top(robot[0], leg[3], table_top) after p3;
step i: inspect(robot[1], leg[0]) after p3;
step j: inspect(robot[0], leg[1]) after a3;
step f: flip_table(robot, leg, table_top) after a3;
"""
    result = compile_text(src, path=str(BLUEPRINT))
    assert result.ok, [d.message for d in result.errors]
    table = DurationTable().with_overrides([("inspect", 100.0)])
    res = dispatch(result.program, durations=table, keep_robots=True, priority="paper")
    assert res.ok, res.failure.render()
    by_step = {e.step: e for e in res.timeline.executions}
    assert by_step[7].end == 312.0  # the last attachment: the flip's preconditions hold from here
    assert by_step[8].end == 354.0  # robot[1] is busy until then
    assert by_step[10].start == 354.0
    assert by_step[9].start >= by_step[10].end
    # by the longest remaining path (the default), j (100 s) goes before the flip (50 s): the flip waits
    res = dispatch(result.program, durations=table, keep_robots=True)
    assert res.ok, res.failure.render()
    by_step = {e.step: e for e in res.timeline.executions}
    assert by_step[9].start == 312.0 and by_step[10].start == by_step[9].end == 412.0


def test_explicit_after_is_the_order():
    src = BLUEPRINT.read_text() + """
step a: pick_up_leg(robot[0], leg[0]);
step b: pick_up_leg(robot[1], leg[1]) after a;
"""
    result = compile_text(src, path=str(BLUEPRINT))
    assert result.ok
    res = dispatch(result.program)
    assert res.ok
    starts = {e.step: e.start for e in res.timeline.executions}
    assert starts == {0: 0.0, 1: 20.0}
    assert sorted(partial_order(result.program, result.program.steps).edges) == [(0, 1)]


def test_computed_order_has_causal_links():
    program = program_of(BLUEPRINT, OK_RECIPE)
    order = partial_order(program, program.steps)
    assert (0, 1) in order.edges  # pick up → attach the same leg
    assert (2, 3) in order.edges
    assert (0, 2) not in order.edges  # two robots, two legs: independent
    import networkx as nx
    assert nx.has_path(order, 7, 8) and nx.has_path(order, 1, 8)


def test_durations_are_configurable():
    table = DurationTable().with_overrides(DurationTable.parse(["pick_up*=5", "*=1"]))
    assert table.duration("pick_up_leg") == 5.0
    assert table.duration("attach_leg_to_top") == 58.0
    assert table.duration("something_else") == 1.0
    with pytest.raises(ValueError):
        DurationTable.parse(["nope"])
    program = program_of(BLUEPRINT, OK_RECIPE)
    fast = dispatch(program, durations=table)
    slow = dispatch(program)
    assert fast.makespan < slow.makespan


def _args(argv):
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    register(sub)
    return parser.parse_args(argv)


def test_command_success_json(capsys):
    args = _args(["dispatch", str(BLUEPRINT), str(OK_RECIPE), "--json"])
    assert run(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["ok"] is True
    assert data["makespan"] > 0
    assert set(data["timeline"]["robots"]) == {"robot[0]", "robot[1]"}
    assert all({"start", "end", "step"} <= set(e) for e in data["timeline"]["robots"]["robot[0]"])


def test_command_failure_text(capsys):
    args = _args(["dispatch", str(BLUEPRINT), str(LISTING3), "--keep-robots"])
    assert run(args) == 1
    err = capsys.readouterr().err
    assert "step 2" in err and "robot.arm.holding == leg" in err


def test_command_failure_json(capsys):
    args = _args(["dispatch", str(BLUEPRINT), str(LISTING3), "--json", "--keep-robots"])
    assert run(args) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["ok"] is False
    assert data["failure"]["failures"][0]["conditions"][0]["condition"] == "robot.arm.holding == leg"


def test_command_compile_error(tmp_path, capsys):
    bad = tmp_path / "bad.abpl"
    bad.write_text("step pick_up_leg(robot[0], leg[7]);\n")
    assert run(_args(["dispatch", str(BLUEPRINT), str(bad)])) == 1
    assert "out of bounds" in capsys.readouterr().err


def test_a_plan_with_complete_bindings_runs_like_its_recipe():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class PlanStep:  # the shape of abpl.planner.task.PlanStep
        action: str
        binding: tuple

    program = program_of(BLUEPRINT, OK_RECIPE)
    first = dispatch(program)
    plan = [PlanStep(program.steps[k].action, tuple(sorted(first.bindings[k].items())))
            for k in range(len(program.steps))]
    again = dispatch(program, steps=plan)
    assert again.ok, again.failure.render()
    assert again.final_state == first.final_state
    # with every hole chosen up front, the attachments of the two robots no longer overlap
    # in what they may touch, so they run in parallel: the plan is faster than the recipe
    assert again.makespan < first.makespan
    assert sorted(again.order.edges) != sorted(first.order.edges)
    # a plan that leaves a root open is refused
    from ikeabot.dispatch import steps_from_plan
    with pytest.raises(ValueError, match="unbound"):
        steps_from_plan(program, [PlanStep("pick_up_leg", tuple(sorted(first.bindings[0].items()))[:1])])


def test_holes_given_with_with_let_two_robots_attach_at_once():
    src = BLUEPRINT.read_text() + """
step pick_up_leg(robot[0], leg[0]);
step attach_leg_to_top(robot[0], leg[0], table_top) with { table_top.hole[0] = table_top.hole[0]; };
step pick_up_leg(robot[1], leg[1]);
step attach_leg_to_top(robot[1], leg[1], table_top) with { table_top.hole[0] = table_top.hole[1]; };
"""
    result = compile_text(src, path=str(BLUEPRINT))
    assert result.ok
    res = dispatch(result.program)
    assert res.ok
    assert res.makespan == 78.0
    attached = {e.robots[0]: dict(e.binding)["table_top.hole[0]"] for e in res.timeline.executions
                if e.action == "attach_leg_to_top"}
    assert attached == {"robot[0]": "table_top.hole[0]", "robot[1]": "table_top.hole[1]"}
