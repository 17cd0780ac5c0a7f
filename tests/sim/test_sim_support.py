"""A kit's re-grip support (`layout.support`, docs/sim.md The scene): a fixed box of the work cell the scene builds
before sealing, parts resting on it as on the floor; a bad field is a clear error naming it (exit 1)."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ikeabot.cli import main
from ikeabot.sim.kit import KitError, kit_from_spec
from ikeabot.sim.scene import SUPPORT_BODY, Support, build_scene

from .helpers import DATA, ROOT, kit_of

CHAIR = ROOT / "examples" / "chair"


def _chair_spec(tmp_path, support_line: str):
    """The chair's parts.yaml with its `support:` line replaced (its geometry files copied)."""
    for name in ("seat.xml", "leg.obj"):
        (tmp_path / name).write_text((CHAIR / name).read_text())
    lines = [("  " + support_line if line.startswith("  support:") else line)
             for line in (CHAIR / "parts.yaml").read_text().splitlines()]
    (tmp_path / "parts.yaml").write_text("\n".join(lines) + "\n")
    return tmp_path / "parts.yaml"


def test_the_chairs_support_is_a_fixed_box_of_the_cell():
    kit = kit_of("chair")
    sup = dict(kit.layout)["support"]
    assert sup == Support((0.911, -1.45), 0.0, (0.35, 0.10, 0.16), ("back",))
    scene = build_scene(kit, [], add_robot=lambda *a: None)
    assert scene.support == sup
    m = scene.spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, SUPPORT_BODY)
    assert b > 0 and m.body_jntnum[b] == 0  # fixed: no joint, nothing can move it
    (g,) = [g for g in range(m.ngeom) if m.geom_bodyid[g] == b]
    assert np.allclose(d.geom_xpos[g], [0.911, -1.45, 0.08]) and np.allclose(m.geom_size[g], [0.175, 0.05, 0.08])
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    assert (m.geom_contype[g], m.geom_conaffinity[g]) == (m.geom_contype[floor], m.geom_conaffinity[floor])
    assert np.allclose(sup.pose()[:3, 3], [0.911, -1.45, 0.16])


def test_a_kit_without_a_support_has_none():
    scene = build_scene(kit_of("lack_table"), [], add_robot=lambda *a: None)
    assert scene.support is None
    assert mujoco.mj_name2id(scene.spec.compile(), mujoco.mjtObj.mjOBJ_BODY, SUPPORT_BODY) == -1


@pytest.mark.parametrize("line, words", [
    ("support: 0.16", "field 'layout.support': expected a mapping"),
    ("support: {at: [0.9], size: [0.35, 0.1, 0.16], for: [back]}", "field 'layout.support.at': expected 2 numbers"),
    ("support: {at: [0.9, -1.4], size: [0.35, 0.1, -0.16], for: [back]}",
     "field 'layout.support.size': expected 3 numbers in metres, 0 < x <= 2"),
    ("support: {at: [0.9, -1.4], size: [0.35, 0.1, 0.16], for: [backrest]}",
     "field 'layout.support.for': expected a list of the kit's part types (back, leg, seat)"),
    ("support: {at: [0.9, -1.4], size: [0.35, 0.1, 0.16], for: [back], yaw: up}",
     "field 'layout.support.yaw': expected an angle in degrees"),
    ("support: {at: [0.9, -1.4], size: [0.35, 0.1, 0.16], for: [back], hight: 1}",
     "field 'layout.support.hight': unknown"),
])
def test_a_bad_support_is_a_clear_error_naming_its_field(tmp_path, line, words):
    spec = _chair_spec(tmp_path, line)
    with pytest.raises(KitError) as err:
        kit_from_spec(spec)
    assert words in str(err.value) and str(spec) in str(err.value)


def test_a_bad_support_fails_the_simulate_command_with_exit_1(tmp_path, capsys):
    spec = _chair_spec(tmp_path, "support: {at: [0.9, -1.4], size: [0.35, 0.1], for: [back]}")
    d = DATA / "chair"
    code = main(["simulate", str(d / "blueprint.abpl"), str(d / "recipe.abpl"), "--assembly", str(d / "assembly.json"),
                 "--spec", str(spec), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 1 and "field 'layout.support.size': expected 3 numbers" in err and "Traceback" not in err
