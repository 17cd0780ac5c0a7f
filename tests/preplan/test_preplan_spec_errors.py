"""Malformed and infeasible specifications give clear reports."""
import shutil

import pytest

from ikeabot.preplan.errors import InfeasibleError, SpecError
from ikeabot.preplan.search import plan_assembly
from ikeabot.preplan.spec import load_kit

from preplan_helpers import EXAMPLES


def write(tmp_path, text, with_lack_files=True):
    if with_lack_files:
        for f in ("table_top.xml", "leg.xml"):
            shutil.copy(EXAMPLES / "lack_table" / f, tmp_path / f)
    p = tmp_path / "parts.yaml"
    p.write_text(text)
    return p


LACK = (EXAMPLES / "lack_table" / "parts.yaml").read_text()


def problems(path):
    with pytest.raises(SpecError) as exc:
        load_kit(path)
    return exc.value.problems


def test_bad_direction_names_file_part_hole_field(tmp_path):
    p = write(tmp_path, LACK.replace("direction: [1, 0, 0]", "direction: [1, 0]"))
    (line,) = problems(p)
    assert line.startswith(str(p))
    assert "part 'leg', hole 0, field 'direction'" in line and "expected" in line


def test_unknown_fastener_and_unknown_field_with_suggestion(tmp_path):
    text = LACK.replace("{ diameter: double_screw,\n            position: [0.525, 0.026",
                        "{ diameter: dubble_screw,\n            position: [0.525, 0.026")
    text = text.replace("center: [ 0.200", "centre: [ 0.200")
    p = write(tmp_path, text)
    lines = problems(p)
    assert any("part 'table_top', hole 1, field 'diameter'" in l and "'double_screw'" in l for l in lines)
    assert any("part 'leg', field 'centre'" in l and "did you mean 'center'" in l for l in lines)
    assert any("part 'leg', field 'center'" in l for l in lines)


def test_missing_geometry_file_and_section(tmp_path):
    text = LACK.replace("file: leg.xml", "file: missing_leg.xml").replace("parts: {table_top: 1, leg: 4}",
                                                                            "parts: {table_top: 1, leg: 4, shelf: 1}")
    lines = problems(write(tmp_path, text))
    assert any("part 'leg', field 'file'" in l and "missing_leg.xml" in l and "file not found" in l for l in lines)
    assert any("part 'shelf'" in l and "no section" in l for l in lines)


def test_bad_kinbody_and_yaml(tmp_path):
    p = write(tmp_path, LACK)
    (tmp_path / "leg.xml").write_text("<KinBody><Body><Geom type='box'><extents>1 2</extents></Geom></Body></KinBody>")
    (line,) = problems(p)
    assert "part 'leg', field 'file'" in line and "<extents> must hold 3 numbers" in line
    bad = write(tmp_path, "parts: {a: 1\n  b: [", with_lack_files=False)
    (line,) = problems(bad)
    assert "line" in line and "not valid YAML" in line


def test_hole_with_no_partner_is_reported(tmp_path):
    text = LACK.replace("parts: {table_top: 1, leg: 4}", "parts: {table_top: 1, leg: 4, knob: 1}") + """
knob: {
  box: [0.03, 0.03, 0.03],
  center: [0.015, 0.015, 0.015],
  holes: [ {diameter: 0.008, position: [0.015, 0.015, 0.0], direction: [0, 0, 1]} ]
}
"""
    text = text.replace("hole_diameters: [0.006]", "hole_diameters: [0.006, 0.008]")
    kit = load_kit(write(tmp_path, text))
    with pytest.raises(InfeasibleError) as exc:
        plan_assembly(kit)
    (line,) = exc.value.problems
    assert "part 'knob', hole 0" in line and "no hole on another part can mate with it" in line


def test_too_few_fasteners(tmp_path):
    kit = load_kit(write(tmp_path, LACK.replace("attach_parts: {double_screw: 4}", "attach_parts: {double_screw: 1}")))
    with pytest.raises(InfeasibleError) as exc:
        plan_assembly(kit)
    assert any("attach_parts.double_screw" in l and "expected at least 4" in l for l in exc.value.problems)


COLLIDING = """
# A block whose peg hole points out of it: screwed to the base, it would
# have to sit inside the base.
parts: {base: 1, block: 1}
base: {box: [0.2, 0.2, 0.05], center: [0.1, 0.1, 0.025],
       holes: [ {diameter: 0.006, position: [0.1, 0.1, 0.05], direction: [0, 0, -1]} ]}
block: {box: [0.1, 0.1, 0.1], center: [0.05, 0.05, 0.05],
        holes: [ {diameter: 0.006, position: [0.05, 0.05, 0.0], direction: [0, 0, -1]} ]}
"""


def test_parts_that_can_only_collide_report_unfilled_holes_and_partial(tmp_path):
    kit = load_kit(write(tmp_path, COLLIDING, with_lack_files=False))
    with pytest.raises(InfeasibleError) as exc:
        plan_assembly(kit)
    text = "\n".join(exc.value.problems)
    assert "no plausible assembly found" in text
    assert "best partial assembly attaches 1 of 2 parts: base" in text
    assert "unattached parts: block" in text
    assert "unfilled hole: part 'base' (base), hole 0" in text and "collides with base" in text
    assert exc.value.partial is not None


def test_one_missing_leg_leaves_a_named_hole_unfilled(tmp_path):
    kit = load_kit(write(tmp_path, LACK.replace("parts: {table_top: 1, leg: 4}", "parts: {table_top: 1, leg: 3}")))
    with pytest.raises(InfeasibleError) as exc:
        plan_assembly(kit)
    text = "\n".join(exc.value.problems)
    assert "best partial assembly attaches 4 of 4 parts" in text
    assert "unfilled hole: part 'table_top' (table_top), hole 3" in text
    assert "no unplaced part has a compatible hole" in text


def test_instance_names_must_not_clash(tmp_path):
    text = """
parts: {leg: 2, leg_1: 1}
leg: {box: [0.1, 0.1, 0.1], center: [0.05, 0.05, 0.05], holes: []}
leg_1: {box: [0.1, 0.1, 0.1], center: [0.05, 0.05, 0.05], holes: []}
"""
    lines = problems(write(tmp_path, text, with_lack_files=False))
    assert any("'leg_1' clashes" in l for l in lines)


def test_hole_far_outside_the_part(tmp_path):
    p = write(tmp_path, LACK.replace("position: [0.0, 0.025, 0.025]", "position: [-0.3, 0.025, 0.025]"))
    (line,) = problems(p)
    assert "part 'leg', hole 0 (hole0), field 'position'" in line and "outside the part" in line
