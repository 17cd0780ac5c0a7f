"""A bad input at every stage: exit 1, one message naming the stage and the file, no traceback, no half-written file."""
from __future__ import annotations

import json
import re

import pytest

from .helpers import LACK, ROOT, assemble, leftovers


def edit(path, old, new):
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, 1))


def bad_spec(out):
    spec = out.parent / "broken.yaml"
    spec.write_text("parts: [1\n")
    return spec, "preplan", [], spec


def bad_assembly(out):
    edit(out / "assembly.json", "[0.0, 1.0, 0.0, 0.001]", "[0.0, 1.0, 0.0]")
    return LACK, "blueprint", ["--from", "blueprint"], out / "assembly.json"


def misspelt_member(out):
    edit(out / "blueprint.abpl", "robot.arm.holding == None;", "robot.arm.holdng == None;")
    return LACK, "compile", ["--from", "compile"], out / "blueprint.abpl"


def unreachable_goal(out):
    edit(out / "blueprint.abpl", "leg[0].hole.attached_to == table_top.hole[0];", "leg[0].hole.attached_to == leg[1].hole;")
    return LACK, "plan", ["--from", "plan"], out / "blueprint.abpl"


def recipe_picks_the_wrong_leg(out):
    text = (out / "recipe.abpl").read_text()
    first = re.search(r"^step s\d+: pick_up_\w+\([^,]+, (\w+\[\d+\])\)", text, re.M)
    assert first, text
    edit(out / "recipe.abpl", first.group(0), first.group(0).replace(first.group(1), "leg[3]"))
    return LACK, "dispatch", ["--from", "dispatch"], out / "recipe.abpl"


def spec_of_another_kit(out):
    return ROOT / "examples" / "lack_stool" / "parts.yaml", "simulate", ["--from", "simulate"], out / "assembly.json"


def bad_team_file(out):
    team = out.parent / "team.yaml"
    team.write_text("robots:\n  - {name: deliverer, role: driver, type: DeliveryRobot}\n")
    return LACK, "dispatch", ["--from", "dispatch", "--team", team], team


CASES = [bad_spec, bad_assembly, misspelt_member, unreachable_goal, recipe_picks_the_wrong_leg, bad_team_file,
         spec_of_another_kit]


@pytest.mark.parametrize("case", CASES, ids=[c.__name__ for c in CASES])
def test_bad_input_names_stage_and_file(case, lack_copy):
    spec, stage, options, culprit = case(lack_copy)
    run = assemble(spec, "-o", lack_copy, "-q", *options)
    assert run.code == 1, run.err
    assert "Traceback" not in run.err and "internal error" not in run.err
    errors = [line for line in run.err.splitlines() if line.startswith("error:")]
    assert len(errors) == 1, run.err
    assert errors[0].startswith(f"error: stage {stage}: ") and culprit.name in errors[0], errors[0]
    record = json.loads((lack_copy / "run.json").read_text())["stages"]
    assert record[stage]["status"] != "ok" and list(record)[-1] == stage
    assert f"FAILED at stage {stage}" in run.out or "NOT ASSEMBLED" in run.out
    assert leftovers(lack_copy) == []
    report = (lack_copy / "report.html").read_text()
    assert f"stage {stage}:" in report
