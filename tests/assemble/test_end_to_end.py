"""`ikeabot assemble` end to end with the real stages: the Lack table and a second kit."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from ikeabot.assemble.stages import STAGES

from .helpers import ROOT, assemble, leftovers

ARTEFACTS = ("assembly.json", "assembly.png", "blueprint.abpl", "domain.pddl", "problem.pddl", "recipe.abpl",
             "plan.json", "schedule.json", "sim.json", "run.json", "report.html")


def check_pipeline(out, run):
    """Every stage ran on the real code, the files agree with each other and the verdict with the exit code."""
    for name in ARTEFACTS:
        assert (out / name).is_file(), name
    record = json.loads((out / "run.json").read_text())
    assert list(record["stages"]) == list(STAGES)
    status = {s: r["status"] for s, r in record["stages"].items()}
    assert status == {**{s: "ok" for s in STAGES[:-1]}, "simulate": status["simulate"]}, run.err
    sim = json.loads((out / "sim.json").read_text())
    assert (run.code == 0) == sim["success"] == (status["simulate"] == "ok"), run.err
    assert ("ASSEMBLED: the furniture stands" in run.out) == sim["success"]
    assert leftovers(out) == []
    # the summary's figures are the files' figures
    plan = json.loads((out / "plan.json").read_text())
    schedule = json.loads((out / "schedule.json").read_text())
    assert f"{len(plan['steps'])} steps" in run.out
    assert f"{schedule['makespan_s']:g} s on" in run.out
    assert f"report: {out / 'report.html'}" in run.out
    # the recipe is a recipe for the blueprint, with the plan's steps, and the dispatcher ran all of them
    from abpl.driver import compile_paths

    compiled = compile_paths([str(out / "blueprint.abpl"), str(out / "recipe.abpl")])
    assert compiled.ok and len(compiled.program.steps) == len(plan["steps"])
    assert {s["step"] for s in schedule["steps"]} == set(range(1, len(plan["steps"]) + 1))
    # the simulation ran the dispatched steps in physics
    assert sim["steps"] and {s["step"] for s in sim["steps"]} <= set(range(1, len(plan["steps"]) + 1))
    if not sim["success"]:
        assert sim["causes"] and f"error: stage simulate: {out / 'sim.json'}: the furniture is not assembled" in run.err
    return record, sim


def test_lack_table_end_to_end(lack_run):
    out, run = lack_run
    record, _ = check_pipeline(out, run)
    assert record["stages"]["preplan"]["metrics"]["parts"] == 5
    # not a terminal: plain progress lines, one start and one end per stage
    for k, stage in enumerate(STAGES, 1):
        assert f"[{k}/6] {stage} ..." in run.err
    for k, stage in enumerate(STAGES[:-1], 1):
        assert f"[{k}/6] {stage}: ok in " in run.err


def test_lack_table_stands_assembled(lack_run):
    """The issue's bar: the physics simulation assembles the Lack table and it stands (exit 0)."""
    out, run = lack_run
    _, sim = check_pipeline(out, run)
    assert sim["success"] and sim["goal_met"] and sim["teleports"] == 0, "\n".join(sim["causes"])
    assert run.code == 0 and "[6/6] simulate: ok in " in run.err


STOOL_LIMIT = ("pick_up_seat", "too heavy")
"""The stool's one failure (issue #9 item 6, docs/sim.md, Every kit): its seat weighs 1.09 kg, more than
a youBot's 0.5 kg and than two youBots' 1 kg (no action carries a part with two). Everything before it
(the legs screwed into the shelf, the flip onto its legs, the first post) succeeds in physics."""


@pytest.mark.parametrize("kit", ["lack_stool"])
def test_second_kit_end_to_end(kit, tmp_path):
    """Every stage of the pipeline runs for real on a second kit (preplan to simulate, the artefacts
    consistent, the exit code and summary agreeing with the physics). In physics the four legs go into the
    shelf lying on the floor, the two robots flip it onto its legs (re-grasping partway through the first
    90°) and the first post goes in; the run fails with exactly one failed step, the seat `too heavy`
    (the honest limit of the youBot's payload), and nothing else; the shelf stands on its four legs."""
    out = tmp_path / kit
    run = assemble(ROOT / "examples" / kit / "parts.yaml", "-o", out, "-q")
    _, sim = check_pipeline(out, run)
    assert run.code == 1 and not sim["success"] and not sim["goal_met"]
    failed = [(s["action"], s["cause"]) for s in sim["steps"] if not s["ok"]]
    assert failed == [STOOL_LIMIT], "\n".join(sim["causes"])
    assert sim["causes"][0].startswith("step ") and "pick_up_seat" in sim["causes"][0] and "too heavy" in sim["causes"][0]
    ran = {s["action"] for s in sim["steps"] if s["ok"]}
    assert {"attach_leg_to_shelf", "flip_shelf", "attach_post_to_shelf"} <= ran
    assert sum(s["action"] == "attach_leg_to_shelf" and s["ok"] for s in sim["steps"]) == 4
    checks = {c["name"]: c for c in sim["checks"]}
    assert checks["upright"]["ok"] and checks["on its feet"]["ok"], checks  # the shelf on its four legs
    for part, err in sim["parts"].items():  # the legs in place (what the seat's failure left out is not)
        if part.startswith("leg_") or part == "shelf":
            assert err["pos_error_m"] < 0.005, (part, err)
    assert any(err["pos_error_m"] < 0.005 for part, err in sim["parts"].items() if part.startswith("post_"))
    assert sim["teleports"] == 0


def test_chair_end_to_end(tmp_path):
    """The chair through every stage, assembled in physics (issue #9 item 6, docs/sim.md, Every kit): the four
    legs go into the seat lying upside down, the two robots flip it onto its legs, the delivery robot picks the
    back and sets it down on the kit's re-grip support (layout.support), both robots take it by its upright
    edges and place it on its first dowel together (the blueprint's two-robot attach, both robots in sim.json),
    and the assembly robot drives its second screw up through the seat. Exit 0, every step ok, every part
    within 5 mm, the chair on its four feet, zero teleports."""
    out = tmp_path / "chair"
    run = assemble(ROOT / "examples" / "chair" / "parts.yaml", "-o", out, "-q")
    _, sim = check_pipeline(out, run)
    assert "attach_back_to_seat(robot(Robot) [2]" in (out / "blueprint.abpl").read_text()
    assert run.code == 0 and sim["success"] and sim["goal_met"], "\n".join(sim["causes"])
    assert all(s["ok"] for s in sim["steps"]) and len(sim["steps"]) == 18
    (team,) = [s for s in sim["steps"] if s["action"] == "attach_back_to_seat"]
    assert sorted(team["robots"]) == ["assembly_robot[0]", "delivery_robot[0]"]
    ran = [s["action"] for s in sim["steps"]]
    assert ran.count("attach_leg_to_seat") == 4 and {"flip_seat", "pick_up_back", "fasten_back_to_seat"} <= set(ran)
    checks = {c["name"]: c for c in sim["checks"]}
    assert checks["upright"]["ok"] and checks["on its feet"]["ok"], checks
    for part, err in sim["parts"].items():
        assert err["pos_error_m"] < 0.005, (part, err)
    assert sim["teleports"] == 0


def test_until_stops_early_and_says_so(tmp_path):
    from .helpers import LACK

    run = assemble(LACK, "-o", tmp_path, "--until", "plan", "-q")
    assert run.code == 0, run.err
    assert (tmp_path / "recipe.abpl").is_file() and not (tmp_path / "schedule.json").exists()
    assert "stopped after stage plan (not simulated)" in run.out
    assert list(json.loads((tmp_path / "run.json").read_text())["stages"]) == ["preplan", "blueprint", "compile", "plan"]
    assert (tmp_path / "report.html").is_file()


def test_command_line(tmp_path):
    """The installed entry point: help lists the stages, contradictory options are a usage error (exit 2)."""
    help_text = subprocess.run([sys.executable, "-m", "ikeabot", "assemble", "--help"], capture_output=True,
                               text=True, cwd=ROOT)
    assert help_text.returncode == 0
    for stage in STAGES:
        assert stage in help_text.stdout
    bad = subprocess.run([sys.executable, "-m", "ikeabot", "assemble", "examples/lack_table/parts.yaml", "-o",
                          str(tmp_path), "--from", "simulate", "--until", "plan"], capture_output=True, text=True,
                         cwd=ROOT)
    assert bad.returncode == 2
    assert "--from simulate comes after --until plan" in bad.stderr
    assert not any(tmp_path.iterdir())


def test_team_file_is_the_dispatchers_team(lack_copy):
    """--team: the dispatcher schedules the team file's robots (added to the blueprint's)."""
    team = ROOT / "examples" / "lack_table" / "team.yaml"
    run = assemble(ROOT / "examples" / "lack_table" / "parts.yaml", "-o", lack_copy, "--team", team,
                   "--from", "dispatch", "--until", "dispatch", "-q")
    assert run.code == 0, run.err
    schedule = json.loads((lack_copy / "schedule.json").read_text())
    assert set(schedule["utilization"]) == {"deliverer", "assembler"}
    assert {r for s in schedule["steps"] for r in s["robots"]} == {"deliverer", "assembler"}
    assert json.loads((lack_copy / "run.json").read_text())["team"] == str(team)
