"""`ikeabot simulate`: bad input is a clear error (exit 1), never a traceback."""
from __future__ import annotations

import json

from ikeabot.cli import main

from .helpers import DATA, ROOT

BP, RC = DATA / "lack_table" / "blueprint.abpl", DATA / "lack_table" / "recipe.abpl"
SPEC = ROOT / "examples" / "lack_table" / "parts.yaml"


def sim(*args):
    return main(["simulate", *map(str, args)])


def test_bad_assembly_json_is_exit_1(tmp_path, capsys):
    bad = tmp_path / "a.json"
    bad.write_text(json.dumps({"parts": {"leg_0": {"type": "leg", "pose": "up"}}}))
    assert sim(BP, RC, "--assembly", bad, "--spec", SPEC, "-o", tmp_path / "out") == 1
    err = capsys.readouterr().err
    assert 'parts.leg_0, field "pose": expected a 4x4 rigid transform' in err
    assert "Traceback" not in err and not (tmp_path / "out" / "sim.json").exists()


def test_assembly_of_another_kit_is_exit_1(tmp_path, capsys):
    assert sim(BP, RC, "--assembly", DATA / "bench" / "assembly.json", "--spec", SPEC, "-o", tmp_path) == 1
    err = capsys.readouterr().err
    assert "no pose for leg_0, leg_1, leg_2, leg_3, table_top" in err
    assert "parts.top: the part specification has no instance 'top'" in err


def test_kit_lacking_a_blueprint_part_is_exit_1(tmp_path, capsys):
    bp = tmp_path / "bp.abpl"
    bp.write_text(BP.read_text().replace("group leg(Leg) [4] {}", "group leg(Leg) [5] {}"))
    rc = tmp_path / "rc.abpl"
    rc.write_text("step undock_tool(assembly_robot[0]);\n")
    assert sim(bp, rc, "--assembly", DATA / "lack_table" / "assembly.json", "--spec", SPEC, "-o", tmp_path) == 1
    assert "blueprint part leg[4] has no part in the kit" in capsys.readouterr().err


def test_compile_errors_and_bad_options_are_exit_1(tmp_path, capsys):
    rc = tmp_path / "rc.abpl"
    rc.write_text("step pick_up_leg(delivery_robot[0], leg[9]);\n")
    assert sim(BP, rc, "--assembly", DATA / "lack_table" / "assembly.json", "--spec", SPEC, "-o", tmp_path) == 1
    assert "index 9 is out of bounds for group `leg`" in capsys.readouterr().err
    assert sim(BP, RC, "--assembly", DATA / "lack_table" / "assembly.json", "--spec", SPEC, "-o", tmp_path,
               "--noise", tmp_path / "missing.yaml") == 1
    assert "--noise" in capsys.readouterr().err
    noise = tmp_path / "n.yaml"
    noise.write_text("part_pos_m: -1\n")
    assert sim(BP, RC, "--assembly", DATA / "lack_table" / "assembly.json", "--spec", SPEC, "-o", tmp_path,
               "--noise", noise) == 1
    assert "part_pos_m" in capsys.readouterr().err
