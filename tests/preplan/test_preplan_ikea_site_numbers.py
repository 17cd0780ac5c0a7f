"""import-ikea-env details that decide between assemblies the colliders
cannot tell apart: the sites' ``conn_siteN`` numbers (preferred partners,
hole ``tag``) and the models' angle unit (radians, as the IKEA environment
compiles them). Synthetic MuJoCo models; no benchmark data needed."""
import numpy as np
import pytest

from ikeabot.preplan.ikea_env import convert_model, import_model
from ikeabot.preplan.score import params_for
from ikeabot.preplan.search import plan_assembly
from ikeabot.preplan.spec import load_kit

CABINET = """<mujoco model="cabinet">
  <worldbody>
    <body name="0_top" pos="0 0 0.3">
      <geom name="noviz_collision_top" type="box" size="0.2 0.1 0.01" pos="0 0 0" />
      <site name="top-side,0,180,conn_site{right}" pos="0.19 0 -0.01" quat="1 0 0 0" />
      <site name="top-side,0,180,conn_site{left}" pos="-0.19 0 -0.01" quat="1 0 0 0" />
    </body>
    <body name="1_thick" pos="0.19 0 0.14">
      <geom name="noviz_collision_thick" type="box" size="0.01 0.1 0.15" pos="0 0 0" />
      <site name="side-top,0,180,conn_site1" pos="0 0 0.15" quat="1 0 0 0" />
    </body>
    <body name="2_thin" pos="-0.19 0 0.14">
      <geom name="noviz_collision_thin" type="box" size="0.003 0.1 0.15" pos="0 0 0" />
      <site name="side-top,0,180,conn_site2" pos="0 0 0.15" quat="1 0 0 0" />
    </body>
  </worldbody>
</mujoco>
"""


def _side_x(tmp_path, right, left):
    """x of the thick and the thin side's centre in the recovered assembly
    (the top's frame) when the top's conn_site{right} is at +x."""
    xml = tmp_path / f"cabinet_{right}{left}.xml"
    xml.write_text(CABINET.format(right=right, left=left))
    imp = convert_model(xml, tmp_path / f"cabinet_{right}{left}.yaml")
    kit = load_kit(tmp_path / f"cabinet_{right}{left}.yaml")
    best = plan_assembly(kit, params_for(kit)).best
    assert len(best.placed) == 3 and len(best.matings) == 2
    x = {}
    for p in best.placed:
        body = imp.instances[p.instance]
        x[body] = (p.pose @ np.append(kit.part(p.type).center, 1.0))[0]
    return x


def test_site_numbers_become_hole_tags(tmp_path):
    imp = import_model(_write(tmp_path, CABINET.format(right=1, left=2)))
    tags = {h["name"]: h.get("tag") for part in imp.spec["parts"] for h in imp.spec[part]["holes"]}
    assert tags == {"top-side_0_180_conn_site1": "1", "top-side_0_180_conn_site2": "2",
                    "side-top_0_180_conn_site1": "1", "side-top_0_180_conn_site2": "2"}
    assert imp.spec["scoring"]["w_tag_mismatch"] > 0


@pytest.mark.parametrize("right,left", [(1, 2), (2, 1)])
def test_the_numbering_decides_which_side_goes_where(tmp_path, right, left):
    # both sides fit either end of the top equally well; only the numbers
    # say that conn_site1 of the top takes the (thick) side numbered 1
    x = _side_x(tmp_path, right, left)
    thick_right = right == 1
    assert (x["1_thick"] > 0) == thick_right and (x["2_thin"] > 0) != thick_right
    assert abs(abs(x["1_thick"]) - 0.19) < 0.01 and abs(abs(x["2_thin"]) - 0.19) < 0.01


def test_numbers_on_identical_parts_are_not_tags(tmp_path):
    # two identical sides: one part type, so its holes cannot carry each
    # body's own number
    xml = CABINET.format(right=1, left=2).replace('size="0.003 0.1 0.15"', 'size="0.01 0.1 0.15"')
    imp = import_model(_write(tmp_path, xml))
    assert imp.spec["parts"]["side"] == 2
    assert all("tag" not in h for part in imp.spec["parts"] for h in imp.spec[part]["holes"])


def test_numbers_that_do_not_pair_one_to_one_are_not_tags(tmp_path):
    xml = CABINET.format(right=1, left=3)      # the top's conn_site3 has no side-top partner numbered 3
    imp = import_model(_write(tmp_path, xml))
    assert all("tag" not in h for part in imp.spec["parts"] for h in imp.spec[part]["holes"])


def test_euler_angles_are_radians_as_in_the_ikea_environment(tmp_path):
    xml = """<mujoco><worldbody><body name="0_bar" pos="0 0 0">
      <geom name="noviz_collision_bar" type="cylinder" size="0.01 0.2" euler="0 1.5708 0" />
      <site name="bar-x,0,conn_site1" pos="0 0 0" quat="1 0 0 0" />
    </body></worldbody></mujoco>"""
    imp = import_model(_write(tmp_path, xml))
    part = next(iter(imp.spec["parts"]))
    q = imp.spec[part]["shapes"][0]["quat"]
    # a quarter turn about y: the cylinder lies along x (in degrees it would stand upright)
    assert np.allclose(np.abs(q), [np.cos(np.pi / 4), 0, np.sin(np.pi / 4), 0], atol=1e-4)


def _write(tmp_path, text):
    p = tmp_path / "model.xml"
    p.write_text(text)
    return p


def test_bodies_whose_sites_point_opposite_ways_are_not_identical(tmp_path):
    # same collider and site positions, but the second body's side site
    # points the other way along x: as one part type that body's site
    # would face the wrong way
    body = """<body name="{n}" pos="{x} 0 0">
      <geom name="noviz_collision_{n}" type="box" size="0.05 0.05 0.2" />
      <site name="leg-top,0,conn_site{k}" pos="0 0 0.2" quat="1 0 0 0" />
      <site name="leg-xbar,0,conn_site{k}" pos="0.05 0 0" quat="{q}" />
    </body>"""
    rest = """<body name="8_rail" pos="0.25 0 0">
      <geom name="noviz_collision_rail" type="box" size="0.2 0.02 0.02" />
      <site name="xbar-leg,0,conn_site1" pos="-0.2 0 0" quat="0.7071068 0 0.7071068 0" />
      <site name="xbar-leg,0,conn_site2" pos="0.2 0 0" quat="0.7071068 0 0.7071068 0" />
    </body>
    <body name="9_top" pos="0 0 0.5">
      <geom name="noviz_collision_top" type="box" size="0.3 0.3 0.02" />
      <site name="top-leg,0,conn_site1" pos="0.2 0 -0.02" quat="1 0 0 0" />
      <site name="top-leg,0,conn_site2" pos="-0.2 0 -0.02" quat="1 0 0 0" />
    </body>"""
    along_x = "0.7071068 0 0.7071068 0"       # site z along +x
    against_x = "0.7071068 0 -0.7071068 0"    # site z along -x
    model = "<mujoco><worldbody>{}{}" + rest + "</worldbody></mujoco>"
    same = model.format(body.format(n="0_a", x=0, q=along_x, k=1), body.format(n="1_b", x=0.5, q=along_x, k=2))
    flipped = model.format(body.format(n="0_a", x=0, q=along_x, k=1), body.format(n="1_b", x=0.5, q=against_x, k=2))
    assert import_model(_write(tmp_path, same)).spec["parts"]["leg"] == 2
    parts = import_model(_write(tmp_path, flipped)).spec["parts"]
    assert sum(v for k, v in parts.items() if k.startswith("leg")) == 2 and max(parts.values()) == 1
