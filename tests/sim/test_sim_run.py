"""Whole runs of `ikeabot simulate`: sim.json, verification that fails, the full Lack assembly."""
from __future__ import annotations

import json

import pytest

from ikeabot.cli import main
from ikeabot.sim.execute import Options, simulate

from .helpers import DATA, ROOT, kit_of, program_of

SPEC = ROOT / "examples" / "lack_table" / "parts.yaml"
ASSEMBLY = DATA / "lack_table" / "assembly.json"
NOOP_ACTION = """
action inspect_leg(robot(AssemblyRobot), leg(Leg)) {
  pre {
    leg.installed == False;
  }
  post {
    leg.installed = False;
  }
}
"""
NOOP_STEPS = "step inspect_leg(assembly_robot[0], leg[0]);\nstep inspect_leg(assembly_robot[0], leg[1]);\n"


def test_a_recipe_that_leaves_the_goal_unmet_fails(tmp_path, capsys):
    """Every step succeeds (they move nothing), the symbolic run ends, physics has no table: exit 1."""
    bp = tmp_path / "bp.abpl"
    bp.write_text((DATA / "lack_table" / "blueprint.abpl").read_text() + NOOP_ACTION)
    rc = tmp_path / "rc.abpl"
    rc.write_text(NOOP_STEPS)
    out = tmp_path / "out"
    assert main(["simulate", str(bp), str(rc), "--assembly", str(ASSEMBLY), "--spec", str(SPEC), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "goal not met" in err
    data = json.loads((out / "sim.json").read_text())
    assert data["success"] is False and data["goal_met"] is False
    assert data["teleports"] == 0
    assert [s["step"] for s in data["steps"]] == [1, 2] and all(s["ok"] for s in data["steps"])
    assert set(data) >= {"success", "goal_met", "parts", "steps", "sim_time_s", "wall_time_s", "teleports",
                         "collisions"}
    assert set(data["parts"]) == {"table_top", "leg_0", "leg_1", "leg_2", "leg_3"}
    assert data["parts"]["leg_0"]["pos_error_m"] > 0.3  # still on the floor
    for s in data["steps"]:
        assert set(s) >= {"step", "action", "robots", "start_s", "end_s", "ok", "cause"}


def test_a_part_too_heavy_for_the_robot_fails_with_that_cause():
    program = program_of(DATA / "lack_table" / "blueprint.abpl", text=(DATA / "lack_table" / "blueprint.abpl")
                         .read_text() + "step pick_up_leg(delivery_robot[0], leg[0]);\n")
    kit = kit_of("lack_table")
    heavy = {**kit.types, "leg": type(kit.types["leg"])(
        "leg", kit.types["leg"].geoms, kit.types["leg"].holes, 2.0, kit.types["leg"].center)}
    kit = type(kit)(heavy, kit.instances, kit.order, kit.base, kit.poses, kit.matings, kit.rest_up)
    report = simulate(program, kit, None, Options())
    assert not report.success
    (step,) = report.steps
    assert not step["ok"] and step["cause"] == "too heavy"
    assert "leg_0 weighs 2.00 kg" in step["detail"]
    assert report.teleports == 0


@pytest.mark.slow
def test_the_whole_lack_table_is_assembled_by_robots(tmp_path):
    """preplan's Lack blueprint, the planner's recipe, two youBots: assembled, verified, zero teleports."""
    out = tmp_path / "out"
    code = main(["simulate", str(DATA / "lack_table" / "blueprint.abpl"), str(DATA / "lack_table" / "recipe.abpl"),
                 "--assembly", str(ASSEMBLY), "--spec", str(SPEC), "-o", str(out)])
    data = json.loads((out / "sim.json").read_text())
    assert code == 0, data["causes"]
    assert data["success"] and data["goal_met"] and data["teleports"] == 0
    assert len(data["steps"]) == 14 and all(s["ok"] for s in data["steps"])
    assert all(p["pos_error_m"] < 0.01 for p in data["parts"].values())
    # concurrency: the delivery robot fetches the next leg while the assembler screws
    starts = {s["step"]: s for s in data["steps"]}
    assert starts[5]["start_s"] < starts[4]["end_s"]
    assert data["sim_time_s"] == pytest.approx(max(s["end_s"] for s in data["steps"]), abs=1.5)


def test_robots_pick_up_a_leg_with_zero_teleports():
    """Two real steps at once in one world: the assembly robot takes its Torq tool while the delivery
    robot fetches a leg; both succeed, the leg is held (its grasp weld is on), nothing was teleported, and
    the run fails (the table is not built) with the goal unmet."""
    program = program_of(DATA / "lack_table" / "blueprint.abpl", text=(DATA / "lack_table" / "blueprint.abpl")
                         .read_text() + "step undock_tool(assembly_robot[0]);\nstep pick_up_leg(delivery_robot[0], leg[0]);\n")
    report = simulate(program, kit_of("lack_table"), None, Options())
    undock, pick = report.steps
    assert undock["ok"] and pick["ok"], report.causes
    assert undock["start_s"] == 0.0 and pick["start_s"] == 0.0  # concurrently, from the start
    assert 5.0 < pick["end_s"] < 60.0
    assert report.teleports == 0 and report.guard == []
    assert not report.success and not report.goal_met
    checks = {c.name: c for c in report.checks}
    assert "delivery_robot[0] still holds leg_0" in checks["nothing dropped"].detail
    assert report.parts["leg_0"]["pos_error_m"] > 0.3
