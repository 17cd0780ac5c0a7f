"""OUT/schedule.json against the recipe, and the Gantt chart."""
from __future__ import annotations

import json

from ikeabot.cli import main

from .helpers import HOLES_RECIPE, TEAM4, TEAM_BLUEPRINT, compiled


def test_schedule_json_against_the_recipe(tmp_path, capsys):
    code = main(["dispatch", str(TEAM_BLUEPRINT), str(HOLES_RECIPE), "--team", str(TEAM4), "-o", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "makespan:" in out  # the terminal summary as before
    data = json.loads((tmp_path / "schedule.json").read_text())
    assert {"makespan_s", "critical_path_s", "steps", "utilization", "events"} <= set(data)
    program, team = compiled(TEAM_BLUEPRINT, HOLES_RECIPE, TEAM4)
    recipe = program.steps
    # every recipe step exactly once, 1-based, with the recipe's action
    assert sorted(s["step"] for s in data["steps"]) == list(range(1, len(recipe) + 1))
    for s in data["steps"]:
        assert set(s) >= {"step", "action", "robots", "start_s", "end_s"}
        assert s["action"] == recipe[s["step"] - 1].action
        assert 0 <= s["start_s"] < s["end_s"] <= data["makespan_s"]
        assert set(s["robots"]) <= set(team.names)
    assert data["makespan_s"] == max(s["end_s"] for s in data["steps"])
    assert 0 < data["critical_path_s"] <= data["makespan_s"]
    assert set(data["utilization"]) == set(team.names)
    for robot, frac in data["utilization"].items():
        busy = sum(s["end_s"] - s["start_s"] for s in data["steps"] if robot in s["robots"])
        assert abs(frac - busy / data["makespan_s"]) < 1e-9
    starts = [e for e in data["events"] if e["event"] == "start"]
    assert sorted(e["step"] for e in starts) == list(range(1, len(recipe) + 1))
    png = (tmp_path / "schedule.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000


def test_bad_options(tmp_path, capsys):
    base = ["dispatch", str(TEAM_BLUEPRINT), str(HOLES_RECIPE)]
    assert main(base + ["--kill", "nobody"]) == 1
    assert "ROBOT@SECONDS" in capsys.readouterr().err
    assert main(base + ["--kill", "ghost@3"]) == 1
    assert "not a robot on the team" in capsys.readouterr().err
    assert main(base + ["--max-attempts", "0"]) == 1
    assert main(base + ["--faults", "lots"]) == 1
    assert "expected paper or none" in capsys.readouterr().err
