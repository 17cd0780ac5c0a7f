"""Pass-through holes, mesh formats and the internal-error exit code."""
import numpy as np
import pytest
import trimesh

from ikeabot import cli
from ikeabot.preplan.errors import InfeasibleError
from ikeabot.preplan.search import plan_assembly
from ikeabot.preplan.spec import load_kit

THROUGH = """
parts: {{board: 1, peg: {pegs}}}
board: {{box: [0.2, 0.2, 0.02], center: [0.1, 0.1, 0.01],
        holes: [ {{diameter: 0.008, position: [0.1, 0.1, 0.02], direction: [0, 0, -1], pass_through: 0.02}} ]}}
peg: {{box: [0.03, 0.03, 0.1], center: [0.015, 0.015, 0.05],
      holes: [ {{diameter: 0.008, position: [0.015, 0.015, 0.0], direction: [0, 0, 1]}} ]}}
"""


def test_pass_through_hole_has_two_ends_and_one_use(tmp_path):
    p = tmp_path / "parts.yaml"
    p.write_text(THROUGH.format(pegs=1))
    kit = load_kit(p)
    board = kit.part("board")
    assert len(board.holes) == 2
    entry, exit_ = board.holes
    assert entry.through == 1 and exit_.through == 0
    assert np.allclose(exit_.position, [0.1, 0.1, 0.0]) and np.allclose(exit_.direction, [0, 0, 1])
    asm = plan_assembly(kit).best
    assert len(asm.matings) == 1 and not asm.free          # the other end is retired, not unfilled


def test_pass_through_hole_cannot_take_two_parts(tmp_path):
    p = tmp_path / "parts.yaml"
    p.write_text(THROUGH.format(pegs=2))
    with pytest.raises(InfeasibleError) as exc:
        plan_assembly(load_kit(p))
    text = "\n".join(exc.value.problems)
    assert "unattached parts: peg_1" in text


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply", ".glb"])
def test_mesh_formats_through_trimesh(tmp_path, suffix):
    m = trimesh.creation.box(extents=[0.4, 0.05, 0.05])
    m.apply_translation([0.2, 0.025, 0.025])
    m.export(tmp_path / f"leg{suffix}")
    (tmp_path / "parts.yaml").write_text(f"""
parts: {{leg: 1}}
leg: {{file: leg{suffix}, center: [0.2, 0.025, 0.025], holes: []}}
""")
    kit = load_kit(tmp_path / "parts.yaml")
    assert np.allclose(kit.part("leg").geometry.bounds, [[0, 0, 0], [0.4, 0.05, 0.05]], atol=1e-6)


def test_internal_errors_exit_3_without_traceback(monkeypatch, capsys, tmp_path):
    def boom(args):
        raise RuntimeError("simulated bug")
    monkeypatch.setattr(cli, "cmd_preplan", boom)
    monkeypatch.delenv("IKEABOT_DEBUG", raising=False)
    rc = cli.main(["preplan", "x.yaml", "-o", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 3 and "internal error" in err and "simulated bug" in err and "Traceback" not in err


def test_progress_lines_during_search(capsys, tmp_path):
    from preplan_helpers import EXAMPLES
    rc = cli.main(["preplan", str(EXAMPLES / "chair" / "parts.yaml"), "-o", str(tmp_path), "--no-render",
                   "--param", "progress_interval_s=0"])
    err = capsys.readouterr().err
    assert rc == 0
    assert any(l.startswith("preplan: ") and " nodes, " in l and "plausible" in l for l in err.splitlines())
