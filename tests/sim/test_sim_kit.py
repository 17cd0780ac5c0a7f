"""Kits for the simulator: masses, the assembly.json contract, blueprint names from the preplanner."""
from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from ikeabot.sim.kit import KitError, assembly_from_data, kit_from_spec, lack_kit, load_assembly, mate_pose
from ikeabot.sim.mapping import blueprint_names, build_mapping

from .helpers import DATA, KITS, ROOT, kit_of, kit_program, program_of


def test_lack_masses_are_the_real_ones():
    kit = kit_of("lack_table")
    total = sum(kit.part(i).mass for i in kit.instances)
    assert 2.2 < total < 2.4  # honeycomb board: the Lack table weighs about 2.3 kg
    assert abs(kit.part("leg_0").mass - 0.3) < 0.01
    built = lack_kit()
    assert abs(sum(built.part(i).mass for i in built.instances) - total) < 1e-6


def test_spec_overrides_mass_and_density(tmp_path):
    spec = (ROOT / "examples" / "lack_table" / "parts.yaml").read_text()
    spec = spec.replace("table_top: {\n  file: table_top.xml,", "table_top: {\n  file: table_top.xml,\n  mass: 5.0,")
    spec = spec.replace("leg: {\n  file: leg.xml,", "leg: {\n  file: leg.xml,\n  density: 600,")
    for name in ("table_top.xml", "leg.xml"):
        (tmp_path / name).write_text((ROOT / "examples" / "lack_table" / name).read_text())
    (tmp_path / "parts.yaml").write_text(spec)
    kit = kit_from_spec(tmp_path / "parts.yaml")
    assert kit.types["table_top"].mass == 5.0
    assert abs(kit.types["leg"].mass - 0.6) < 1e-6
    (tmp_path / "parts.yaml").write_text(spec.replace("mass: 5.0", "mass: -1"))
    with pytest.raises(KitError) as err:
        kit_from_spec(tmp_path / "parts.yaml")
    assert "part 'table_top', field 'mass'" in str(err.value)


def test_a_kit_sets_its_layout(tmp_path):
    """The kit's `layout:` section (how far apart its parts wait) reaches the scene; a bad one is
    a clear error naming the field."""
    from ikeabot.sim.scene import Layout, build_scene

    spec = (ROOT / "examples" / "lack_table" / "parts.yaml").read_text()
    for name in ("table_top.xml", "leg.xml"):
        (tmp_path / name).write_text((ROOT / "examples" / "lack_table" / name).read_text())
    (tmp_path / "parts.yaml").write_text(spec + "\nlayout: {gap: 0.55}\n")
    plain = load_assembly(DATA / "lack_table" / "assembly.json", kit_from_spec(ROOT / "examples" / "lack_table" / "parts.yaml"))
    wide = load_assembly(DATA / "lack_table" / "assembly.json", kit_from_spec(tmp_path / "parts.yaml"))
    assert dict(wide.layout) == {"gap": 0.55} and plain.layout == ()

    def gaps(kit):
        scene = build_scene(kit, [], layout=Layout(), add_robot=lambda *a: None)
        xs = sorted(scene.start_poses[f"leg_{i}"][0, 3] for i in range(4))
        return np.diff(xs)
    assert np.allclose(gaps(wide) - gaps(plain), 0.10)       # 0.55 m instead of 0.45 between the legs
    for bad, words in (("layout: {gap: -1}", "field 'layout.gap'"), ("layout: {gapp: 1}", "field 'layout.gapp': unknown"),
                       ("layout: 3", "field 'layout'")):
        (tmp_path / "parts.yaml").write_text(spec + "\n" + bad + "\n")
        with pytest.raises(KitError) as err:
            kit_from_spec(tmp_path / "parts.yaml")
        assert words in str(err.value)


def test_assembly_matches_the_built_in_lack_kit():
    kit, built = kit_of("lack_table"), lack_kit()
    for inst in built.instances:
        assert np.allclose(kit.poses[inst], built.poses[inst], atol=1e-3), inst
    top, leg = kit.types["table_top"], kit.types["leg"]
    T = mate_pose(top, 0, leg, 0)
    assert np.allclose(T[:3, :3] @ leg.holes[0].position + T[:3, 3], top.holes[0].position)


GOOD = json.loads((DATA / "lack_table" / "assembly.json").read_text())


@pytest.mark.parametrize("edit, words", [
    (lambda d: [1, 2], "expected a JSON object"),
    (lambda d: {"matings": []}, 'field "parts"'),
    (lambda d: d["parts"].__setitem__("leg_0", "x") or d, "parts.leg_0: expected an object"),
    (lambda d: d["parts"]["leg_0"].__setitem__("pose", [[1, 0], [0, 1]]) or d, 'parts.leg_0, field "pose"'),
    (lambda d: d["parts"]["leg_0"].__setitem__("pose", (2 * np.eye(4)).tolist()) or d, "rigid transform"),
    (lambda d: d["parts"]["leg_0"].__setitem__("type", "table_top") or d, 'parts.leg_0, field "type"'),
    (lambda d: d["parts"].__setitem__("leg_9", d["parts"]["leg_0"]) or d, "no instance 'leg_9'"),
    (lambda d: d["parts"].pop("leg_3") and d, "no pose for leg_3"),
    (lambda d: d.__setitem__("matings", {"a": 1}) or d, 'field "matings"'),
    (lambda d: d["matings"][0].__setitem__("a", ["table_top"]) or d, "matings[0].a"),
    (lambda d: d["matings"][1].__setitem__("b", ["leg_1", 4]) or d, "has no hole 4"),
    (lambda d: d.__setitem__("rest_up", [0, 0]) or d, 'field "rest_up"'),
])
def test_bad_assembly_json_is_a_clear_error(edit, words):
    data = edit(copy.deepcopy(GOOD))
    with pytest.raises(KitError) as err:
        assembly_from_data(data, kit_from_spec(ROOT / "examples" / "lack_table" / "parts.yaml"), "a.json")
    assert words in str(err.value)
    assert all(line.startswith("a.json") for line in err.value.problems)


def test_unreadable_assembly(tmp_path):
    bad = tmp_path / "a.json"
    bad.write_text("{not json")
    with pytest.raises(KitError, match="not JSON"):
        load_assembly(bad, lack_kit())
    with pytest.raises(KitError, match="cannot read"):
        load_assembly(tmp_path / "missing.json", lack_kit())


@pytest.mark.parametrize("name", KITS)
def test_every_kit_maps_through_the_preplanners_names(name):
    kit = kit_of(name)
    program = kit_program(name, recipe=False)  # the names; the recipes' pairs: tests/sim/test_sim_mapping.py
    m = build_mapping(program, kit)
    assert set(m.object_of) == set(kit.instances)
    # every mating of the target assembly is between two spots of the blueprint
    for a, b in kit.matings:
        assert a in m.spot_at and b in m.spot_at, (a, b)
    # the preplanner's own naming function: a base part with identical siblings is `<type>_base`
    names = blueprint_names(kit)
    for inst, obj in m.object_of.items():
        assert program.objects[obj].path == names[inst]


def test_bookshelf_base_side_is_side_base():
    kit = kit_of("bookshelf")
    names = blueprint_names(kit)
    assert names[kit.base] == "side_base" and names["side_1"] == "side[0]"


def test_a_kit_lacking_a_part_of_the_blueprint_fails():
    kit = kit_of("lack_table")
    program = program_of(DATA / "lack_table" / "blueprint.abpl",
                         text=(DATA / "lack_table" / "blueprint.abpl").read_text().replace(
                             "group leg(Leg) [4] {}", "group leg(Leg) [5] {}").replace(
                             "goal assembled(table_top(TableTop), leg(Leg) [4])", "goal assembled(table_top(TableTop), leg(Leg) [5])"))
    with pytest.raises(KitError) as err:
        build_mapping(program, kit)
    assert "blueprint part leg[4] has no part in the kit" in str(err.value)


def test_a_blueprint_lacking_a_kit_part_fails():
    kit = kit_of("lack_table")
    text = (DATA / "lack_table" / "blueprint.abpl").read_text().replace("group leg(Leg) [4] {}", "group leg(Leg) [3] {}")
    text = text.replace("leg(Leg) [4]) {", "leg(Leg) [3]) {").replace("  leg[3].hole.attached_to == table_top.hole[3];\n", "")
    program = program_of(DATA / "lack_table" / "blueprint.abpl", text=text)
    with pytest.raises(KitError) as err:
        build_mapping(program, kit)
    assert "kit parts leg_3 have no object in the blueprint (expected leg[3])" in str(err.value)


def test_listing2_blueprint_maps_to_the_lack_kit():
    program = program_of(ROOT / "examples" / "lack_table" / "blueprint.abpl")
    m = build_mapping(program, kit_of("lack_table"))
    assert program.objects[m.object_of["leg_2"]].path == "leg[2]"
    assert program.objects[m.spot_at[("table_top", 3)]].path == "table_top.hole[3]"


# how each kit's parts can be gripped as they lie at the start (ikeabot.sim.grasps): "top" from above,
# "side" level onto an upright edge, None: no face pair fits (the panels lying flat)
GRASPS = {
    "lack_table": {"leg": "top"},
    "lack_stool": {"seat": None, "leg": "top", "post": "top"},
    "chair": {"leg": "top", "back": "side"},
    "bookshelf": {"side": "side", "shelf": None, "dowel": "top"},
    "bench": {"trestle": "side", "stretcher": "top"},
}


@pytest.mark.parametrize("name", KITS)
def test_every_kit_part_has_a_grasp_or_says_why_not(name):
    from ikeabot.sim.grasps import Gripper, NoGrasp, choose
    from ikeabot.sim.scene import Layout, start_layout

    kit = kit_of(name)
    poses = start_layout(kit, Layout(), -1)
    found = {}
    for inst, t in kit.order:
        if inst == kit.base or t in found:
            continue
        part = kit.part(inst)
        g = choose(part, poses[inst], Gripper.youbot(), part.holes[0] if part.holes else None)
        found[t] = None if isinstance(g, NoGrasp) else g.kind
        if isinstance(g, NoGrasp):
            assert "through the floor" in g.reason, g.reason
        else:
            assert 0.014 <= g.width <= 0.066
    assert found == GRASPS[name]
