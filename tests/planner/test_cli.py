"""`abplc plan`, `--emit pddl|recipe` and `--plan-file`: outputs and user errors (never a traceback)."""

from __future__ import annotations

import json

import pytest

from abpl.cli import main

from planner_cases import ROOT, SOLVABLE, UNSOLVABLE

LACK = str(ROOT / "examples" / "lack_table" / "blueprint.abpl")


def test_plan_json(capsys):
    assert main(["plan", LACK, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["planner"] == "native" and out["solved"] and out["length"] == len(out["steps"]) == 9
    assert out["steps"][0].startswith("pick_up_leg(robot[")
    assert {"expanded", "time_s", "generated", "status"} <= set(out)


@pytest.mark.parametrize("search", ["auto", "quotient", "ground", "lazy"])
def test_plan_search_space(capsys, search):
    assert main(["plan", LACK, "--json", "--search", search]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["solved"] and out["length"] == 9
    assert out["mode"] == ("quotient" if search == "auto" else search)


def test_plan_optimal_prints_a_recipe(capsys):
    assert main(["plan", LACK, "--optimal"]) == 0
    out = capsys.readouterr().out
    assert out.count("step s") == 9 and "flip_table(" in out


def test_plan_emit_pddl_plan_to_file(tmp_path, capsys):
    out = tmp_path / "plan.txt"
    assert main(["plan", LACK, "--emit", "pddl-plan", "-o", str(out)]) == 0
    text = out.read_text()
    assert text.splitlines()[0].startswith("(pick_up_leg ")
    assert main([LACK, "--plan-file", str(out)]) == 0
    assert capsys.readouterr().out.count("step s") == 9


def test_plan_unsolvable_says_why(capsys):
    assert main(["plan", str(UNSOLVABLE["no_flip"])]) == 1
    err = capsys.readouterr().err
    assert "t.upside_down == False" in err and "Traceback" not in err


def test_plan_json_unsolvable(capsys):
    assert main(["plan", str(UNSOLVABLE["exclusive"]), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["solved"] is False and out["status"] == "unsolvable"


def test_plan_with_fast_downward(capsys):
    assert main(["plan", str(SOLVABLE["gripper"]), "--planner", "fd", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["solved"] and out["planner"] == "fd:lama-first"


def test_plan_with_pyperplan(capsys):
    assert main(["plan", str(SOLVABLE["gripper"]), "--planner", "pyperplan", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["solved"] and out["planner"].startswith("pyperplan")


def test_emit_pddl_directory(tmp_path):
    assert main([LACK, "--emit", "pddl", "-o", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "domain.pddl").read_text().startswith("(define (domain blueprint)")
    assert "(:goal" in (tmp_path / "out" / "problem.pddl").read_text()


def test_emit_recipe_stdout(capsys):
    assert main([LACK, "--emit", "recipe"]) == 0
    assert capsys.readouterr().out.startswith("step s1: ")


@pytest.mark.parametrize("content, message", [
    ("(teleport robot_0)\n", "unknown action"),
    ("(attach_leg_to_top leg_0 table_top_hole_0 robot_0_arm leg_0_hole abpl_none)\n",
     "cannot be executed"),
    ("(pick_up_leg leg_0 robot_0_arm)\n", "does not hold"),
    ("(pick_up_leg leg_0 robot_0_arm)\n(flip_table)\n", "does not apply in the state the plan reaches"),
])
def test_plan_file_errors(tmp_path, capsys, content, message):
    path = tmp_path / "plan"
    path.write_text(content)
    assert main([LACK, "--plan-file", str(path)]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_missing_plan_file(tmp_path, capsys):
    assert main([LACK, "--plan-file", str(tmp_path / "nope")]) == 1
    assert "cannot read the plan file" in capsys.readouterr().err


def test_plan_on_broken_input(tmp_path, capsys):
    bad = tmp_path / "bad.abpl"
    bad.write_text("type A { property(bool) x = True }\n")
    assert main(["plan", str(bad)]) == 1
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.parametrize("profile", ["adl", "strips"])
def test_plan_file_of_either_profile_reads_back(tmp_path, capsys, profile):
    """Issue #14 class 5: a strips plan carries value arguments (`abpl_none`) that the adl
    layout has not; --plan-file reads a plan of either profile, whichever is given."""
    from planner_cases import DATA

    path = str(DATA / "value_arguments.abpl")
    (tmp_path / "strips.plan").write_text("(finish a a)\n")
    (tmp_path / "adl.plan").write_text("(finish a)\n")
    for plan in ("strips.plan", "adl.plan"):
        assert main([path, "--plan-file", str(tmp_path / plan), "--pddl-profile", profile]) == 0
        assert "step s1: finish(a);" in capsys.readouterr().out
    (tmp_path / "bad.plan").write_text("(finish a a a)\n")
    assert main([path, "--plan-file", str(tmp_path / "bad.plan"), "--pddl-profile", profile]) == 1
    err = capsys.readouterr().err
    assert "takes 1 or 2 arguments" in err and "Traceback" not in err
