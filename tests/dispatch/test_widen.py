"""The recipe widened for the team (dispatch.widen): a second assembly robot gets its own tool.

The preplanner's Lack recipe couples one Torq tool (`undock_tool`) and hands every leg to that robot.
With examples/lack_table/team4.yaml (two delivery, two assembly robots) the dispatcher gives the second
assembly robot a copy of the set-up step and half of the legs, so both attach at once (timed executor)."""
from __future__ import annotations

from pathlib import Path

import pytest

from ikeabot.dispatch import dispatch
from ikeabot.dispatch.command import compile_program
from ikeabot.dispatch.team import load_team

ROOT = Path(__file__).resolve().parents[2]
BP = str(ROOT / "tests/sim/data/lack_table/blueprint.abpl")
RP = str(ROOT / "tests/sim/data/lack_table/recipe.abpl")


def run(team_file: str | None, **kw):
    team = load_team(str(ROOT / team_file)) if team_file else None
    program, problems = compile_program(BP, RP, team)
    assert program is not None, problems
    return dispatch(program, team=team, **kw)


def attaches_by(result) -> dict[str, int]:
    out: dict[str, int] = {}
    for e in result.timeline.ordered():
        if e.action.startswith("attach"):
            out[e.robots[0]] = out.get(e.robots[0], 0) + 1
    return out


def test_both_assembly_robots_get_a_tool_and_attach_in_parallel():
    res = run("examples/lack_table/team4.yaml")
    assert res.ok and res.goal_met
    undocks = sorted(e.robots[0] for e in res.timeline.ordered() if e.action == "undock_tool")
    assert undocks == ["assembler", "assembler_2"]
    assert attaches_by(res) == {"assembler": 2, "assembler_2": 2}
    spans = [(e.start, e.end) for e in res.timeline.ordered() if e.action.startswith("attach")]
    assert any(a0 < b1 and b0 < a1 for i, (a0, a1) in enumerate(spans) for (b0, b1) in spans[i + 1:])  # overlap
    (note,) = [e for e in res.events if e["event"] == "team"]
    assert "assembler_2 gets its own `undock_tool` (step 2)" in note["cause"]
    assert len(res.steps) == 15 and res.steps[1].action == "undock_tool"
    assert all(e["step"] <= len(res.steps) for e in res.events if "step" in e)


def test_the_second_tool_shortens_the_makespan(tmp_path):
    three = tmp_path / "team3.yaml"  # team4 without assembler_2: one tool, every leg through one robot
    text = (ROOT / "examples/lack_table/team4.yaml").read_text()
    three.write_text(text[:text.index("  - name: assembler_2")])
    one = run(str(three))
    two = run("examples/lack_table/team4.yaml")
    assert one.ok and two.ok and len(one.steps) == 14
    assert two.makespan < one.makespan - 58  # at least one attachment's worth earlier


def test_no_widening_when_the_recipe_already_fits_the_team():
    res = run(None)  # the blueprint's robots: one delivery and one assembly robot
    assert res.ok and res.goal_met
    assert not [e for e in res.events if e["event"] == "team"]
    assert len(res.steps) == 14


def test_keep_robots_keeps_the_recipe():
    team = load_team(str(ROOT / "examples/lack_table/team4.yaml"))
    program, _ = compile_program(BP, RP, team)
    from ikeabot.dispatch.core import Ledger
    from ikeabot.dispatch.allocate import Allocator, Roles
    widened = Ledger.create(program, program.steps, Allocator(program, Roles(), team, False))
    kept = Ledger.create(program, program.steps, Allocator(program, Roles(), team, True))
    assert len(widened.steps) == 15 and len(kept.steps) == 14
    # the copies' and renumbered steps' `after` point at steps of the widened recipe, in range
    assert all(0 <= a < len(widened.steps) for s in widened.steps for a in s.after)
    waits = [s for s in widened.steps if 1 in s.after]  # for the copy (step 2): what needs its tool
    assert [s.action for s in waits] == ["attach_leg_to_table_top"] * 2
    names = {program.objects[o].path for s in waits for _, o in s.binding}
    assert "assembler_2" in names


@pytest.mark.parametrize("team_file", ["examples/lack_table/team4.yaml"])
def test_widened_schedule_json_is_consistent(team_file, tmp_path):
    res = run(team_file)
    data = res.schedule_json()
    steps = {s["step"] for s in data["steps"]}
    assert steps == set(range(1, 16))
    assert data["utilization"]["assembler_2"] > 0.3
