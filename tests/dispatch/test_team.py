"""Team files: the loader's messages, robots added to the blueprint, the examples."""
from __future__ import annotations

import pytest

from ikeabot.cli import main
from ikeabot.dispatch import dispatch
from ikeabot.dispatch.team import Team, TeamError, load_team

from .helpers import BLUEPRINT, HOLES_RECIPE, PLAN_RECIPE, TEAM2, TEAM4, TEAM_BLUEPRINT, TEAM_RECIPE, check_run, compiled


def test_the_paper_team_file():
    team = load_team(TEAM2)
    assert [(r.name, r.role, r.type) for r in team.robots] == [
        ("deliverer", "delivery", "DeliveryRobot"), ("assembler", "assembly", "AssemblyRobot")]
    assert team.robot("assembler").tools == ("torq",)
    assert team.robot("deliverer").start == (-0.8, -1.0, 90.0)


@pytest.mark.parametrize("text, field, problem", [
    ("robots: []", "robots", "non-empty list"),
    ("robots:\n  - {name: a, role: builder, type: Robot}", "robots[0].role", "not a role"),
    ("robots:\n  - {name: a, type: Robot}", "robots[0].role", "missing"),
    ("robots:\n  - {name: a, role: assembly, type: Robot, speed: 0}", "robots[0].speed", "must be > 0"),
    ("robots:\n  - {name: a, role: assembly, type: Robot, speed: fast}", "robots[0].speed", "expected a number"),
    ("robots:\n  - {name: a, role: assembly, type: Robot, start: [1]}", "robots[0].start", "expected [x, y]"),
    ("robots:\n  - {name: a, role: assembly, type: Robot, colour: red}", "robots[0].colour", "unknown field"),
    ("robots:\n  - {name: a, role: assembly, type: Robot}\n  - {name: a, role: assembly, type: Robot}",
     "robots[1].name", "already robots[0]"),
    ("robots:\n  - {name: a, role: assembly, type: Robot}\ndurations: {pick_up*: -1}", "durations.pick_up*", ">= 0"),
    ("robot: []", "robot", "unknown field"),
    ("robots: [", "line", "not valid YAML"),
])
def test_bad_team_files_name_the_field(tmp_path, text, field, problem):
    path = tmp_path / "team.yaml"
    path.write_text(text)
    with pytest.raises(TeamError) as info:
        load_team(path)
    message = str(info.value)
    assert message.startswith(f"{path}: {field}"), message
    assert problem in message


def test_team_that_does_not_fit_the_blueprint(tmp_path, capsys):
    path = tmp_path / "team.yaml"
    path.write_text("robots:\n  - {name: table_top, role: assembly, type: Robot}\n")
    code = main(["dispatch", str(BLUEPRINT), str(PLAN_RECIPE), "--team", str(path)])
    assert code == 1
    err = capsys.readouterr().err
    assert "robots[0].name" in err and "not a robot" in err and "Traceback" not in err
    path.write_text("robots:\n  - {name: r2, role: assembly, type: AssemblyRobot}\n")
    assert main(["dispatch", str(BLUEPRINT), str(PLAN_RECIPE), "--team", str(path)]) == 1
    assert "no type 'AssemblyRobot'" in capsys.readouterr().err
    assert main(["dispatch", str(BLUEPRINT), str(PLAN_RECIPE), "--team", str(tmp_path / "missing.yaml")]) == 1
    assert "cannot read" in capsys.readouterr().err


def test_without_a_team_file_the_blueprint_robots_are_the_team():
    program, _ = compiled(TEAM_BLUEPRINT, TEAM_RECIPE)
    team = Team.from_program(program)
    assert [(r.name, r.role) for r in team.robots] == [("deliverer", "delivery"), ("assembler", "assembly")]


def test_four_robot_team_adds_robots_and_shares_the_recipe():
    program, team = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM4)
    assert program.object_by_path("assembler_2") is not None
    four = dispatch(program, team=team)
    assert four.ok, four.failure.render()
    check_run(four)
    assert four.goal_met
    assert {r for e in four.timeline.executions for r in e.robots} == set(team.names)  # everyone works
    program2, team2 = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM2)
    two = dispatch(program2, team=team2)
    assert two.ok and four.makespan < two.makespan


def test_speed_factors_and_team_durations(tmp_path):
    path = tmp_path / "team.yaml"
    path.write_text("robots:\n  - {name: deliverer, role: delivery, type: DeliveryRobot, speed: 2}\n"
                    "  - {name: assembler, role: assembly, type: AssemblyRobot}\ndurations: {hand_off: 10}\n")
    program, team = compiled(TEAM_BLUEPRINT, TEAM_RECIPE, path)
    result = dispatch(program, team=team)
    assert result.ok
    first = result.timeline.ordered()[0]
    assert first.action == "pick_up_leg" and first.end - first.start == 10.0  # 20 s at twice the speed
    hand = next(e for e in result.timeline.executions if e.action == "hand_off")
    assert hand.end - hand.start == 10.0  # the team file's duration
