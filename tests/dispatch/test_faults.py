"""Faults and recovery: robots stopped mid-run, failed steps retried, re-planning, infeasible teams."""
from __future__ import annotations

from ikeabot.cli import main
from ikeabot.dispatch import dispatch
from ikeabot.dispatch.replan import Replan
from ikeabot.dispatch.timed import FaultModel

from .helpers import BLUEPRINT, HOLES_RECIPE, PLAN_RECIPE, TEAM4, TEAM_BLUEPRINT, check_run, compiled


def events(result, kind):
    return [e for e in result.events if e["event"] == kind]


def test_killed_robot_its_step_goes_to_another():
    program, team = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM4)
    whole = dispatch(program, team=team)
    # assembler_2 is attaching leg[1] from t = 46 s; it stops at t = 60 s with the leg in its gripper
    # -- so stop it at t = 30 s instead, while it waits for its first hand-off, and at t = 0
    result = dispatch(program, team=team, kills=[("assembler_2", 0.0)])
    assert result.ok, result.failure.render()
    check_run(result)
    assert result.goal_met
    assert "assembler_2" not in {r for e in result.timeline.executions for r in e.robots}
    assert result.makespan > whole.makespan
    stopped = events(result, "robot_stopped")
    assert stopped and stopped[0]["robots"] == ["assembler_2"]


def test_robot_killed_mid_step_its_step_is_reoffered():
    program, team = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM4)
    whole = dispatch(program, team=team)
    victim = next(e for e in whole.timeline.ordered() if e.action == "pick_up_leg" and e.robots == ("deliverer_2",))
    t = (victim.start + victim.end) / 2
    result = dispatch(program, team=team, kills=[("deliverer_2", t)])
    assert result.ok, result.failure.render()
    check_run(result)
    failed = events(result, "failed")
    assert failed and failed[0]["cause"] == "robot stopped" and failed[0]["step"] == victim.step + 1
    redo = next(e for e in result.timeline.executions if e.step == victim.step)
    assert redo.robots == ("deliverer",) and redo.start >= t


def test_infeasible_team_after_a_kill_reports_what_cannot_run(capsys):
    code = main(["dispatch", str(BLUEPRINT), str(PLAN_RECIPE), "--kill", "robot[1]@10"])
    assert code == 1
    err = capsys.readouterr().err
    assert "can never become executable" in err
    assert "flip_table" in err and "needs 2 robots" in err and "robot[1] stopped at 10 s" in err


def test_infeasible_team_file(tmp_path, capsys):
    team = tmp_path / "one.yaml"
    team.write_text("robots:\n  - {name: assembler, role: assembly, type: AssemblyRobot}\n")
    code = main(["dispatch", str(TEAM_BLUEPRINT), str(HOLES_RECIPE), "--team", str(team), "-o", str(tmp_path / "o")])
    assert code == 1
    err = capsys.readouterr().err
    assert "step 1 `pick_up_leg(deliverer, leg[0])`" not in err or "can never" in err
    assert "hand_off" in err and "needs 2 robots" in err
    assert (tmp_path / "o" / "schedule.json").exists()  # the partial schedule is written too


def test_failed_step_is_retried():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    faults = FaultModel(script=(("attach_leg_to_top(*, leg[1], *", 1, "missed hole"),))
    result = dispatch(program, faults=faults)
    assert result.ok, result.failure.render()
    assert result.goal_met
    failed = events(result, "failed")
    assert [e["cause"] for e in failed] == ["missed hole"]
    assert events(result, "retry")[0]["attempt"] == 2
    attach = [e for e in result.timeline.executions if e.action == "attach_leg_to_top" and dict(e.binding)["leg"] == "leg[1]"]
    assert len(attach) == 1 and attach[0].start >= failed[0]["t"]
    assert result.makespan > 206.0


def test_step_out_of_attempts_is_replanned():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    faults = FaultModel(script=tuple(("attach_leg_to_top(*, leg[1], *", n, "missed hole") for n in (1, 2)))
    result = dispatch(program, faults=faults, max_attempts=2)
    assert result.ok, result.failure.render()
    assert result.goal_met
    replans = events(result, "replan")
    assert len(replans) == 1 and events(result, "exhausted")
    assert len(result.steps) > len(program.steps)  # the new recipe's steps are appended
    new = set(range(len(program.steps), len(result.steps)))
    assert any(e.step in new and e.action == "attach_leg_to_top" for e in result.timeline.executions)
    check_run(result)


def test_dropped_part_changes_the_state_and_is_replanned():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    faults = FaultModel(script=(("attach_leg_to_top(*, leg[0], *", 1, "dropped part"),))
    result = dispatch(program, faults=faults)
    assert result.ok, result.failure.render()
    assert result.goal_met
    assert events(result, "state") and events(result, "replan")
    # after the drop the leg is picked up again, by a step of the new recipe
    picks = [e for e in result.timeline.executions if e.action == "pick_up_leg" and dict(e.binding)["leg"] == "leg[0]"]
    assert len(picks) == 2


def test_no_plan_from_the_state_is_reported():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    faults = FaultModel(script=(("attach_leg_to_top(*, leg[0], *", 1, "dropped part"),))
    result = dispatch(program, faults=faults, replanner=lambda p, s: Replan(None, "no plan (test)"))
    assert not result.ok
    assert events(result, "replan_failed")[0]["cause"] == "no plan (test)"
    assert any(f.reason == "precondition" for f in result.failure.failures)


def test_without_recovery_a_failed_step_is_lost():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    faults = FaultModel(script=(("attach_leg_to_top(*, leg[1], *", 1, "missed hole"),))
    result = dispatch(program, faults=faults, max_attempts=1, max_replans=0)
    assert not result.ok
    failure = next(f for f in result.failure.failures if f.reason == "failed")
    assert "missed hole" in failure.message
    assert result.failure.blocked  # the flip waits for it


def test_seeded_faults_are_reproducible():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    runs = [dispatch(program, faults=FaultModel.paper(seed=7, scale=6.0)) for _ in range(2)]
    assert [e["event"] for e in runs[0].events] == [e["event"] for e in runs[1].events]
    other = dispatch(program, faults=FaultModel.paper(seed=8, scale=6.0))
    assert runs[0].ok and other.ok


def test_a_step_the_relaxed_order_frees_still_waits_for_its_recipe_predecessor():
    """The bench's recipe (tests/sim/data/bench) with its stretcher's pick failing: the second
    `undock_tool(assembly_robot[0])` (step 12) needs the tool the flip (step 11) takes off; the ledger's
    relaxed order lets another robot undock early, but only the delivery robot's tool is off and it may
    not. So step 12 waits for step 11 (which waits for the failed pick), and is not reported as a step
    that can never become executable."""
    from .helpers import ROOT
    data = ROOT / "tests" / "sim" / "data" / "bench"
    program, _ = compiled(data / "blueprint.abpl", data / "recipe.abpl")
    faults = FaultModel(script=(("pick_up_stretcher(*", 1, "too heavy"),))
    result = dispatch(program, faults=faults, max_attempts=1, max_replans=0)
    assert not result.ok
    failed = {f.step + 1: f for f in result.failure.failures}
    assert list(failed) == [7] and "too heavy" in failed[7].message, result.failure.render()
    assert [w + 1 for w in result.failure.blocked[11]] == [11], result.failure.blocked
    assert "step 12 waits for 11" in result.failure.render()
