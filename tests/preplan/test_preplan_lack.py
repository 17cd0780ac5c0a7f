"""The Lack table of Listing 1, checked pose by pose."""
import json

import numpy as np

from ikeabot.geometry.transforms import apply_dirs, apply_points
from ikeabot.preplan.output import assembly_dict
from ikeabot.preplan.stable import resting_pose

TOP_HOLES = [(0.026, 0.026), (0.525, 0.026), (0.026, 0.525), (0.525, 0.525)]


def test_lack_kit_reads_listing_1(lack_kit):
    assert [(p.name, p.count, len(p.holes)) for p in lack_kit.parts] == [("table_top", 1, 4), ("leg", 4, 1)]
    assert lack_kit.fasteners == {"double_screw": (4, 0.006)}
    top = lack_kit.part("table_top")
    assert np.allclose(top.geometry.bounds, [[0, 0, 0], [0.551, 0.551, 0.05]])
    assert np.allclose(lack_kit.part("leg").geometry.bounds, [[0, 0, 0], [0.4, 0.05, 0.05]])
    assert all(h.fastener == "double_screw" for h in top.holes)


def test_lack_four_legs_at_the_four_corners_on_one_face(lack_result):
    asm = lack_result.best
    assert asm.placed[0].instance == "table_top"
    assert np.allclose(asm.pose("table_top"), np.eye(4))
    legs = [p for p in asm.placed if p.type == "leg"]
    assert sorted(p.instance for p in legs) == ["leg_0", "leg_1", "leg_2", "leg_3"]
    corners = []
    for p in legs:
        T = p.pose
        hole = apply_points(T, [[0.0, 0.025, 0.025]])[0]
        axis = apply_dirs(T, [[1.0, 0, 0]])[0]
        # screwed into a top hole on the holes' face (z = 0.05), standing straight up
        assert np.isclose(hole[2], 0.05)
        assert np.allclose(axis, [0, 0, 1])
        corners.append((round(hole[0], 4), round(hole[1], 4)))
        # the leg's box: centred on the hole, from z = 0.05 to 0.45, inside the top's outline
        pts = apply_points(T, [[x, y, z] for x in (0, 0.4) for y in (0, 0.05) for z in (0, 0.05)])
        lo, hi = pts.min(0), pts.max(0)
        assert np.allclose([lo[2], hi[2]], [0.05, 0.45])
        assert np.allclose((lo[:2] + hi[:2]) / 2, hole[:2])
        assert np.allclose(hi[:2] - lo[:2], [0.05, 0.05])
        assert lo[0] >= -1e-9 and lo[1] >= -1e-9 and hi[0] <= 0.551 + 1e-9 and hi[1] <= 0.551 + 1e-9
    assert sorted(corners) == sorted(TOP_HOLES)


def test_lack_matings_use_the_double_screws(lack_result):
    m = lack_result.best.matings
    assert len(m) == 4
    assert sorted(x.a for x in m) == [("table_top", i) for i in range(4)]
    assert sorted(x.b for x in m) == [(f"leg_{i}", 0) for i in range(4)]
    assert all(x.fastener == "double_screw" for x in m)
    assert not lack_result.best.free


def test_lack_rests_on_its_legs_so_the_top_must_be_flipped(lack_kit, lack_result):
    rest = resting_pose(lack_kit, lack_result.best)
    assert rest.reorientation == "flip"
    assert np.allclose(rest.up, [0, 0, -1])


def test_lack_assembly_json_shape_and_determinism(lack_kit, lack_result):
    from ikeabot.preplan.search import plan_assembly
    d1 = assembly_dict(lack_kit, lack_result.best, -lack_result.best.cost, 0.0)
    d2 = assembly_dict(lack_kit, plan_assembly(lack_kit).best, -lack_result.best.cost, 0.0)
    assert json.dumps(d1, sort_keys=True) == json.dumps(d2, sort_keys=True)
    assert set(d1["parts"]) == {"table_top", "leg_0", "leg_1", "leg_2", "leg_3"}
    leg = d1["parts"]["leg_0"]
    assert leg["type"] == "leg" and len(leg["pose"]) == 4 and all(len(r) == 4 for r in leg["pose"])
    # centre of mass of the leg, in the assembly frame: half way up the leg
    assert np.isclose(leg["center"][2], 0.25)
    assert d1["matings"][0] == {"a": ["table_top", 0], "b": ["leg_0", 0], "fastener": "double_screw"}
