"""Key frames: every run renders them headless (small, no video needed); without GL it says so and goes on."""
from __future__ import annotations

import json

import numpy as np
import pytest

from ikeabot.cli import main
from ikeabot.sim import render

from .helpers import DATA, ROOT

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


def run_noop(tmp_path, *extra) -> tuple[int, dict, object]:
    """Two steps that move nothing (the run fails: no table), through `ikeabot simulate`."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    bp = tmp_path / "bp.abpl"
    bp.write_text((DATA / "lack_table" / "blueprint.abpl").read_text() + NOOP_ACTION)
    rc = tmp_path / "rc.abpl"
    rc.write_text("step inspect_leg(assembly_robot[0], leg[0]);\nstep inspect_leg(assembly_robot[0], leg[1]);\n")
    out = tmp_path / "out"
    code = main(["simulate", str(bp), str(rc), "--assembly", str(ASSEMBLY), "--spec", str(SPEC), "-o", str(out),
                 *extra])
    return code, json.loads((out / "sim.json").read_text()), out


def test_a_run_without_video_renders_its_key_frames(tmp_path):
    from PIL import Image

    code, data, out = run_noop(tmp_path)
    assert code == 1  # the goal is not met; the pictures do not change that
    r = data["render"]
    assert r["video"] is None and r["frames"] == 0 and not (out / "run.mp4").exists()
    if "no GL context" in r["message"]:  # a machine without EGL and OSMesa: said, and nothing written
        assert r["key_frames"] == [] and not list(out.glob("frames/*.png"))
        return
    names = [p.rsplit("/", 1)[-1] for p in r["key_frames"]]
    assert names == ["frame_start.png", "step_01_inspect_leg.png", "step_02_inspect_leg.png", "frame_end.png"]
    assert f"rendered {len(names)} key frames" in r["message"] and r["render_s"] > 0
    for name in names:
        image = Image.open(out / "frames" / name).convert("RGB")
        assert image.size == render.KEY_SIZE
        assert len(image.getcolors(maxcolors=1 << 20)) > 100  # a scene, not a flat (black) buffer
    # the table top (parts are cream / brown) is in the picture, not only floor
    pixels = np.asarray(Image.open(out / "frames" / "frame_start.png").convert("RGB")).reshape(-1, 3).astype(int)
    warm = (pixels[:, 0] > pixels[:, 2] + 40).mean()
    assert warm > 0.01


def test_no_frames_and_no_gl_leave_the_run_as_it_is(tmp_path, monkeypatch, capsys):
    code, data, out = run_noop(tmp_path / "a", "--no-frames")
    assert code == 1 and data["render"] is None and not (out / "frames").exists()
    monkeypatch.setattr(render, "_gl_context", lambda w, h: (None, "egl: test: no display"))
    code, data, out = run_noop(tmp_path / "b")
    assert code == 1 and data["teleports"] == 0 and [s["ok"] for s in data["steps"]] == [True, True]
    assert data["render"]["message"] == "rendered nothing: no GL context (egl: test: no display)"
    assert data["render"]["key_frames"] == [] and not list(out.glob("frames/*.png"))
    assert "rendered nothing: no GL context" in capsys.readouterr().err


def test_a_failing_renderer_stops_the_pictures_not_the_run(tmp_path, monkeypatch):
    calls = []

    def broken(self, *a, **k):
        calls.append(1)
        raise RuntimeError("GL went away")

    monkeypatch.setattr(render.Renderer, "frame", broken)
    code, data, out = run_noop(tmp_path)
    if "no GL context" in data["render"]["message"]:
        pytest.skip("no GL context on this machine: the renderer is never called")
    assert code == 1 and [s["ok"] for s in data["steps"]] == [True, True]
    assert len(calls) == 1  # the first failure stopped the pictures
    assert data["render"]["message"].startswith("rendering stopped at t = 0.0 s: RuntimeError: GL went away")


@pytest.mark.parametrize("azimuth,elevation,aspect", [(90.0, -34.0, 16 / 9), (-125.0, -20.0, 1.0), (10.0, -60.0, 2.0)])
def test_the_camera_frames_every_point(azimuth, elevation, aspect):
    rng = np.random.default_rng(1)
    points = rng.uniform([-2, -1, 0], [1, 3, 0.8], (200, 3))
    fovy = 45.0
    lookat, distance = render.frame_points(points, azimuth, elevation, fovy, aspect, margin=1.0)
    a, e = np.radians(azimuth), np.radians(elevation)
    fwd = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    right = np.cross(fwd, [0, 0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    rel = points - (lookat - distance * fwd)  # from the camera
    depth = rel @ fwd
    assert (depth > 0).all()
    x, y = (rel @ right) / depth, (rel @ up) / depth
    ty = np.tan(np.radians(fovy) / 2)
    assert np.abs(y).max() <= ty * (1 + 1e-9) and np.abs(x).max() <= ty * aspect * (1 + 1e-9)
    # and tightly: some point touches an edge of the picture
    assert max(np.abs(y).max() / ty, np.abs(x).max() / (ty * aspect)) > 0.999
