"""import-ikea-env on a few models of the IKEA furniture benchmark."""
import numpy as np
import pytest
import yaml

from ikeabot.preplan.ikea_env import convert_model, import_model
from ikeabot.preplan.search import plan_assembly
from ikeabot.preplan.score import params_for
from ikeabot.preplan.spec import load_kit

from preplan_helpers import IKEA, needs_ikea

pytestmark = needs_ikea


def test_lack_model_parts_holes_and_centres():
    imp = import_model(IKEA / "table_lack_0825.xml")
    spec = imp.spec
    assert spec["parts"] == {"leg": 4, "table": 1}          # four leg bodies (four mesh files): one type
    leg, table = spec["leg"], spec["table"]
    # colliders in the body's own frame (the layout's pos/quat are not used)
    assert leg["shapes"] == [{"type": "box", "size": pytest.approx([0.03, 0.03, 0.2625]),
                              "pos": [0.0, 0.0, 0.0], "quat": [1.0, 0.0, 0.0, 0.0]}]
    assert len(leg["holes"]) == 1 and len(table["holes"]) == 4
    h = leg["holes"][0]
    assert h["kind"] == "leg-table" and h["mates_with"] == ["table-leg"]
    assert h["angles"] == [0.0, 90.0, 180.0, 270.0]
    # inward: the leg's site is at its top, so inward is down; the table's at its bottom, so up
    assert h["direction"] == [0.0, 0.0, -1.0]
    assert all(t["direction"] == [0.0, 0.0, 1.0] for t in table["holes"])
    assert np.allclose(table["center"], [0, 0, 0]) and np.allclose(leg["center"], [0, 0, 0])
    assert sorted(imp.instances.values()) == ["0_part0", "1_part1", "2_part2", "3_part3", "4_part4"]


def test_centre_of_mass_comes_from_mujoco():
    imp = import_model(IKEA / "chair_agne_0007.xml")
    # leg1's three cylinders are not centred on its frame origin
    b = imp.bodies["0_part0"]
    inst = next(i for i, body in imp.instances.items() if body == "0_part0")
    assert np.allclose(imp.spec[imp.types[inst]]["center"], b.center)
    assert abs(b.center[2]) > 1e-3
    kinds = {s["type"] for part in imp.spec["parts"] for s in imp.spec[part]["shapes"]}
    assert kinds == {"cylinder"}


def test_identical_parts_in_different_body_frames_are_one_type():
    imp = import_model(IKEA / "table_klubbo_0740.xml")
    counts = imp.spec["parts"]
    assert sum(counts.values()) == 5 and max(counts.values()) >= 2
    moved = [n for n, M in imp.frames.items() if not np.allclose(M, np.eye(4))]
    assert moved        # some leg bodies are the type's geometry moved


def test_converted_lack_preplans_to_four_legs(tmp_path):
    convert_model(IKEA / "table_lack_0825.xml", tmp_path / "lack.yaml")
    written = yaml.safe_load((tmp_path / "lack.yaml").read_text())
    assert written["scoring"]["position_tolerance"] == 0.02
    kit = load_kit(tmp_path / "lack.yaml")
    r = plan_assembly(kit, params_for(kit))
    assert len(r.best.placed) == 5 and len(r.best.matings) == 4
    table_T = r.best.pose("table")
    heights = sorted(round(float(r.best.pose(i)[2, 3] - table_T[2, 3]), 3)
                     for i in ("leg_0", "leg_1", "leg_2", "leg_3"))
    assert heights[0] == heights[-1] < 0                      # all four legs hang below the table


def test_mesh_colliders_are_written_beside_the_spec(tmp_path):
    convert_model(IKEA / "shelf_liden_0922.xml", tmp_path / "liden.yaml")
    spec = yaml.safe_load((tmp_path / "liden.yaml").read_text())
    files = {s["file"] for p in spec["parts"] for s in spec[p]["shapes"] if s["type"] == "mesh"}
    assert files and all((tmp_path / f).is_file() for f in files)
    load_kit(tmp_path / "liden.yaml")


def test_sites_outside_their_body_are_left_out_with_a_note(tmp_path):
    # besta_0165's shelf-back,conn_site4 lies 0.3 m outside its 0.14 m shelf
    imp = convert_model(IKEA / "bookcase_besta_0165.xml", tmp_path / "besta.yaml")
    assert any("shelf-back,0,180,conn_site4" in n and "outside the body's colliders" in n for n in imp.notes)
    text = (tmp_path / "besta.yaml").read_text()
    assert "# note: site 'shelf-back,0,180,conn_site4" in text
    load_kit(tmp_path / "besta.yaml")          # the spec's own position check passes


def test_a_site_somewhat_outside_its_body_is_kept(tmp_path):
    # billy_0190's kick board mates 31 mm beyond its 6.5 mm thick collider
    # (within a tenth of its 0.4 m size); dropping the site left the board
    # with no way to attach, so no assembly existed
    imp = convert_model(IKEA / "bookcase_billy_0190.xml", tmp_path / "billy.yaml")
    assert not any("outside" in n for n in imp.notes)
    assert [h["kind"] for h in imp.spec["botsupport"]["holes"]] == ["botsupport-horpanel"]
    kit = load_kit(tmp_path / "billy.yaml")    # the spec's own position check passes
    assert len(kit.part("botsupport").holes) == 1
