"""The MuJoCo backend: the Lack table assembled in physics, and what the checks catch."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from abpl.driver import compile_paths, compile_text
from ikeabot.sim.command import register, run
from ikeabot.sim.execute import Tolerances, simulate
from ikeabot.sim.kit import KitError, lack_kit, load_assembly, mate_pose
from ikeabot.sim.scene import build_scene

ROOT = Path(__file__).resolve().parents[2]
DDATA = ROOT / "tests" / "dispatch" / "data"
BLUEPRINT = ROOT / "examples" / "lack_table" / "blueprint.abpl"
LISTING3 = ROOT / "examples" / "lack_table" / "recipe.abpl"
OK_RECIPE = DDATA / "lack_recipe_ok.abpl"
TEAM_BLUEPRINT = DDATA / "lack_team_blueprint.abpl"
TEAM_RECIPE = DDATA / "lack_team_recipe.abpl"
ASSEMBLY = Path(__file__).resolve().parent / "data" / "lack_assembly.json"  # written by `ikeabot preplan`


def program_of(*paths):
    result = compile_paths([str(p) for p in paths])
    assert result.ok, [d.message for d in result.errors]
    return result.program


def checks(result):
    return {c.name: c for c in result.checks}


def test_mate_pose_puts_the_leg_hole_on_the_top_hole():
    kit = lack_kit()
    top, leg = kit.types["table_top"], kit.types["leg"]
    for k in range(4):
        T = mate_pose(top, k, leg, 0)
        hole = T[:3, :3] @ leg.holes[0].position + T[:3, 3]
        assert np.allclose(hole, top.holes[k].position)
        assert np.allclose(T[:3, :3] @ leg.holes[0].direction, -top.holes[k].direction)
        # the leg stands on the top's hole face, pointing away from it
        assert (T[:3, :3] @ leg.corners().T + T[:3, 3][:, None])[2].min() >= 0.05 - 1e-9


def test_built_in_kit_agrees_with_the_preplanner():
    kit = load_assembly(ASSEMBLY, lack_kit())
    built = lack_kit()
    for inst in kit.instances:
        assert np.allclose(kit.poses[inst], built.poses[inst], atol=1e-6), inst


def test_scene_compiles_headless():
    kit = lack_kit()
    scene = build_scene(kit, ["robot[0]", "robot[1]"], kit.base())
    model = mujoco.MjModel.from_xml_string(scene.xml)
    assert model.nbody == 1 + 5 + 2
    assert model.neq == 10 + 2 * 5
    data = mujoco.MjData(model)
    for _ in range(200):
        mujoco.mj_step(model, data)
    # scattered parts rest on the floor and do not move
    assert np.all(data.xpos[1:6, 2] > -0.01)
    assert np.abs(data.qvel).max() < 0.05


def test_correct_recipe_assembles_a_standing_table():
    program = program_of(BLUEPRINT, OK_RECIPE)
    result = simulate(program, lack_kit())
    assert result.ok, result.render()
    c = checks(result)
    assert set(c) == {"mated poses", "upright", "on its legs", "stable"}
    assert all(x.ok for x in c.values())
    assert len(result.steps) == 9
    world = result.world
    top = world.pose("table_top")
    # upside down at the start (holes up); upright now: the part frame's z axis points down
    assert top[2, 2] < -0.99
    for i in range(4):
        assert world.corners([f"leg_{i}"])[:, 2].min() < 0.005
    assert world.corners(["table_top"])[:, 2].min() > 0.39


def test_hand_off_recipe_with_the_preplanners_assembly():
    program = program_of(TEAM_BLUEPRINT, TEAM_RECIPE)
    result = simulate(program, load_assembly(ASSEMBLY, lack_kit()))
    assert result.ok, result.render()
    ops = [op for s in result.steps for op in s["physics"]]
    assert sum("handed from deliverer to assembler" in op for op in ops) == 4
    assert sum("turned 90°" in op for op in ops) == 2


def test_listing3_fails_before_any_physics_is_checked():
    program = program_of(BLUEPRINT, LISTING3)
    result = simulate(program, lack_kit())
    assert not result.ok
    assert result.checks == []
    assert "step 2 `attach_leg_to_top(robot[1], leg[1], table_top)`" in result.problems[0]
    assert "robot.arm.holding == leg" in result.problems[0]


def test_without_the_flip_the_table_is_not_upright():
    text = OK_RECIPE.read_text().replace("step flip_table(robot, leg, table_top);", "")
    src = BLUEPRINT.read_text() + "\n" + text
    res = compile_text(src, path=str(BLUEPRINT))
    assert res.ok
    result = simulate(res.program, lack_kit())
    c = checks(result)
    assert not result.ok
    assert c["mated poses"].ok
    assert not c["upright"].ok
    assert not c["on its legs"].ok


def test_three_legs_do_not_make_a_table():
    src = BLUEPRINT.read_text() + """
step pick_up_leg(robot[0], leg[0]);
step attach_leg_to_top(robot[0], leg[0], table_top);
step pick_up_leg(robot[1], leg[1]);
step attach_leg_to_top(robot[1], leg[1], table_top);
step pick_up_leg(robot[0], leg[2]);
step attach_leg_to_top(robot[0], leg[2], table_top);
"""
    res = compile_text(src, path=str(BLUEPRINT))
    result = simulate(res.program, lack_kit())
    assert not result.ok
    assert checks(result)["mated poses"].detail.startswith("3 joints")


def test_a_skewed_assembly_fails_the_mated_pose_check():
    program = program_of(BLUEPRINT, OK_RECIPE)
    result = simulate(program, lack_kit(), tolerances=Tolerances(stable_s=0.2))
    world = result.world
    from ikeabot.sim.execute import Mapping, check_assembly
    from ikeabot.dispatch.allocate import Allocator
    # move a leg off its hole by 2 cm and re-weld it there: the check must see it
    e = world.eq[world.scene.mate_weld[frozenset(("leg_2", "table_top"))]]
    world.model.eq_data[e, 3:6] += np.array([0.02, 0.0, 0.0])
    world.settle(0.5)
    again = check_assembly(program, Mapping(program, world.kit, Allocator(program).robots), world,
                           result.dispatch.final_state, "table_top", Tolerances(stable_s=0.2))
    assert not {c.name: c for c in again}["mated poses"].ok


def test_assembly_errors_are_reported(tmp_path):
    bad = tmp_path / "a.json"
    bad.write_text(json.dumps({"parts": {"shelf": {"type": "shelf", "pose": np.eye(4).tolist()}}, "matings": []}))
    with pytest.raises(KitError) as err:
        load_assembly(bad, lack_kit())
    assert "shelf" in str(err.value)


def _args(argv):
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers(dest="command"))
    return parser.parse_args(argv)


def test_command_json_and_xml(tmp_path, capsys):
    xml = tmp_path / "scene.xml"
    code = run(_args(["simulate", str(TEAM_BLUEPRINT), str(TEAM_RECIPE), "--assembly", str(ASSEMBLY),
                      "--json", "--save-xml", str(xml)]))
    out = capsys.readouterr().out
    assert code == 0
    data = json.loads(out)
    assert data["ok"] is True
    assert {c["name"] for c in data["checks"]} == {"mated poses", "upright", "on its legs", "stable"}
    model = mujoco.MjModel.from_xml_path(str(xml))
    assert model.nbody == 8


def test_command_listing3_fails(capsys):
    assert run(_args(["simulate", str(BLUEPRINT), str(LISTING3)])) == 1
    err = capsys.readouterr().err
    assert "robot.arm.holding == leg" in err and "step 2" in err


def test_end_to_end_from_the_preplanner(tmp_path, capsys):
    """preplan → generated blueprint + assembly.json → dispatch and simulate with the spec's shapes."""
    from ikeabot.cli import main

    spec = ROOT / "examples" / "lack_table" / "parts.yaml"
    assert main(["preplan", str(spec), "-o", str(tmp_path), "--no-render", "-q"]) == 0
    recipe = Path(__file__).resolve().parent / "data" / "generated_lack_recipe.abpl"
    code = run(_args(["simulate", str(tmp_path / "blueprint.abpl"), str(recipe),
                      "--assembly", str(tmp_path / "assembly.json"), "--spec", str(spec), "--json"]))
    data = json.loads(capsys.readouterr().out)
    assert code == 0, data
    assert all(c["ok"] for c in data["checks"])
