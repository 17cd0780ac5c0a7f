"""Distributed mode: robots agree through messages only; no step twice or lost, whatever the delays."""
from __future__ import annotations

import json

import pytest

from ikeabot.cli import main
from ikeabot.dispatch import dispatch
from ikeabot.dispatch.distributed.memory import run_in_memory
from ikeabot.dispatch.replan import replan
from ikeabot.dispatch.team import Team
from ikeabot.dispatch.timed import FaultModel

from .helpers import BLUEPRINT, HOLES_RECIPE, PLAN_RECIPE, TEAM4, TEAM_BLUEPRINT, check_run, compiled


def check_agreement(run, program):
    """Every robot applied the same ordered messages (a prefix of the longest); each step done once."""
    logs = [[(m["from"], m["seq"]) for m in log] for log in run.logs.values()]
    longest = max(logs, key=len)
    for log in logs:
        assert log == longest[:len(log)]
    done = [e["step"] for e in run.result.events if e["event"] == "done"]
    assert len(done) == len(set(done)), done
    check_run(run.result)


@pytest.mark.parametrize("seed", range(6))
def test_random_delays_two_robots(seed):
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    run = run_in_memory(program, Team.from_program(program), seed=seed, max_delay=8.0)
    assert run.result.ok, run.result.failure.render()
    check_agreement(run, program)
    assert len(run.result.timeline.executions) == len(program.steps)
    assert run.result.goal_met
    assert run.result.makespan >= 206.0


@pytest.mark.parametrize("seed", range(4))
def test_random_delays_four_robots_with_long_delays(seed):
    program, team = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM4)
    run = run_in_memory(program, team, seed=100 + seed, max_delay=30.0)
    assert run.result.ok, run.result.failure.render()
    check_agreement(run, program)
    assert len(run.result.timeline.executions) == len(program.steps)
    # conflicting claims were made and rejected, yet nothing ran twice
    assert run.result.goal_met


@pytest.mark.parametrize("seed", range(3))
def test_lost_messages_are_sent_again(seed):
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    run = run_in_memory(program, Team.from_program(program), seed=seed, max_delay=4.0, loss=0.25,
                        timeout=1e9)  # nobody is declared stopped for silence: only losses here
    assert run.result.ok, run.result.failure.render()
    check_agreement(run, program)
    assert len(run.result.timeline.executions) == len(program.steps)


def test_zero_delay_matches_in_process():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    run = run_in_memory(program, Team.from_program(program), seed=0, max_delay=0.0)
    local = dispatch(program)
    assert run.result.makespan == local.makespan == 206.0
    assert sorted((e.step, e.robots) for e in run.result.timeline.executions) == \
        sorted((e.step, e.robots) for e in local.timeline.executions)


@pytest.mark.parametrize("seed", range(3))
def test_robot_killed_mid_run_distributed(seed):
    program, team = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM4)
    # at t = 5 s deliverer_2 holds nothing yet (a pick-up takes 20 s): whatever it was doing is offered again
    run = run_in_memory(program, team, seed=seed, max_delay=3.0, kills=[("deliverer_2", 5.0)])
    assert run.result.ok, run.result.failure.render()
    check_agreement(run, program)
    assert any(e["event"] == "robot_stopped" and e["robots"] == ["deliverer_2"] for e in run.result.events)
    assert all("deliverer_2" not in e.robots for e in run.result.timeline.executions)


def test_robot_killed_with_a_part_in_its_gripper_distributed():
    # deliverer_2 dies holding leg[1]: no other robot can get it, the report says so
    program, team = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM4)
    run = run_in_memory(program, team, seed=0, max_delay=3.0, kills=[("deliverer_2", 30.0)])
    check_agreement(run, program)
    assert not run.result.ok  # the in-memory run is deterministic for its seed
    text = run.result.failure.render()
    assert "deliverer_2 has leg[" in text and "can never become executable" in text


def test_retry_and_replan_distributed():
    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    faults = FaultModel(script=(("attach_leg_to_top(*, leg[0], *", 1, "dropped part"),
                                ("attach_leg_to_top(*, leg[1], *", 1, "missed hole")))
    run = run_in_memory(program, Team.from_program(program), faults=faults, seed=1, max_delay=4.0, replanner=replan)
    assert run.result.ok, run.result.failure.render()
    assert run.result.goal_met
    kinds = [e["event"] for e in run.result.events]
    assert "retry" in kinds and "replan" in kinds
    check_agreement(run, program)


def test_zenoh_processes(tmp_path, capsys):
    code = main(["dispatch", str(BLUEPRINT), str(PLAN_RECIPE), "--distributed", "-o", str(tmp_path), "--json"])
    assert code == 0, capsys.readouterr().err
    data = json.loads((tmp_path / "schedule.json").read_text())
    assert data["mode"] == "distributed (zenoh)"
    assert sorted(s["step"] for s in data["steps"]) == list(range(1, 10))
    assert data["goal_met"] is True


def test_zenoh_process_killed(tmp_path, capsys):
    team_path = tmp_path / "team.yaml"
    team_path.write_text(TEAM4.read_text())
    code = main(["dispatch", str(TEAM_BLUEPRINT), str(HOLES_RECIPE), "--team", str(team_path), "--distributed",
                 "--kill", "assembler_2@20", "-o", str(tmp_path)])
    assert code == 0, capsys.readouterr().err
    data = json.loads((tmp_path / "schedule.json").read_text())
    assert any(e["event"] == "robot_stopped" and e["robots"] == ["assembler_2"] for e in data["events"])
    assert sorted(s["step"] for s in data["steps"]) == list(range(1, 14))


@pytest.mark.parametrize("seed", range(2))
def test_a_slow_robot_is_waited_for_not_declared_stopped(seed):
    # assembler_2 is silent for 120 s of schedule time (it reads and sends nothing) from t = 30 s;
    # only a dead process is declared stopped, so the team waits and every step runs once
    program, team = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM4)
    run = run_in_memory(program, team, seed=seed, max_delay=3.0, stalls=[("assembler_2", 30.0, 120.0)])
    assert run.result.ok, run.result.failure.render()
    check_agreement(run, program)
    assert not any(e["event"] == "robot_stopped" for e in run.result.events)
    assert len(run.result.timeline.executions) == len(program.steps)
    # with a silence timeout (the old rule) the same robot would have been declared stopped
    old = run_in_memory(program, team, seed=seed, max_delay=3.0, stalls=[("assembler_2", 30.0, 120.0)],
                        timeout=22.0)
    assert any(e["event"] == "robot_stopped" and e["robots"] == ["assembler_2"] for e in old.result.events)


def test_zenoh_slow_process_is_not_declared_stopped(tmp_path):
    # a robot process that stops answering for 3 s of wall time (more than the 2 s after which a silent
    # peer was declared stopped before) while its Zenoh session stays up: the run waits for it
    from ikeabot.dispatch.distributed.launch import dispatch_distributed
    from ikeabot.dispatch.durations import DurationTable

    program, _ = compiled(BLUEPRINT, PLAN_RECIPE)
    team = Team.from_program(program)
    res = dispatch_distributed(BLUEPRINT, PLAN_RECIPE, None, program, team, DurationTable(), [], None, False, 3, 2,
                               0.01, stalls=[("robot[1]", 30.0, 3.0)])
    assert res.ok, res.failure.render()
    assert not any(e["event"] == "robot_stopped" for e in res.events)
    assert sorted(e.step for e in res.timeline.executions) == list(range(len(program.steps)))
    assert res.makespan >= 206.0 + 250.0  # 3 s of wall time at 0.01 s per schedule second, at least most of it
