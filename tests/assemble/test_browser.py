"""report.html in a real browser: headless Chromium loads it without errors and it draws something.

Chromium is Debian's `chromium` package (.ci/run installs it); where it cannot be had the
test is skipped with that reason.
"""
from __future__ import annotations

import shutil
import subprocess

import pytest

CHROMIUM = next((p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None)
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed "
                                                          "(Debian: apt-get install -y chromium)")


def chromium(tmp_path, *args):
    return subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           "--enable-logging=stderr", "--v=0", f"--user-data-dir={tmp_path / 'profile'}",
                           "--virtual-time-budget=10000", *args], capture_output=True, text=True, timeout=180)


def console_messages(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if ":CONSOLE" in line]


def load(tmp_path, page):
    """(body attributes the page's own check wrote, console messages)."""
    run = chromium(tmp_path, "--dump-dom", page.as_uri())
    assert run.returncode == 0, run.stderr[-2000:]
    body = run.stdout[run.stdout.find("<body"):].split(">", 1)[0]
    return body, console_messages(run.stderr)


def test_report_loads_without_errors(lack_run, tmp_path):
    out, run = lack_run
    assert (out / "report.html").is_file(), run.err
    body, console = load(tmp_path, out / "report.html")
    assert 'data-report-ok="yes"' in body, body
    assert 'data-errors=""' in body and ", 0 broken" in body, body
    assert console == []


def test_the_check_sees_a_broken_page(tmp_path):
    """The same check on a page with an undecodable image and a script error says so."""
    from ikeabot.assemble.template import PAGE

    page = tmp_path / "broken.html"
    page.write_text(PAGE.substitute(title="t", subtitle="s", headline="h", badge_class="ok",
                                    body="<img src='data:image/png;base64,AAAA'><script>missingFunction();</script>"))
    body, console = load(tmp_path, page)
    assert 'data-report-ok="no"' in body and "1 broken" in body and "missingFunction" in body, body
    assert any("missingFunction" in line for line in console)


def test_report_screenshot_is_not_blank(lack_run, tmp_path):
    from PIL import Image

    out, _ = lack_run
    shot = tmp_path / "report.png"
    run = chromium(tmp_path, "--window-size=1280,1800", f"--screenshot={shot}", (out / "report.html").as_uri())
    assert run.returncode == 0 and shot.is_file(), run.stderr[-2000:]
    assert console_messages(run.stderr) == []
    image = Image.open(shot).convert("RGB")
    assert image.size == (1280, 1800)
    colours = image.getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 200  # text, pictures and diagrams, not an empty page
    assert image.getpixel((5, 5)) == (0x20, 0x28, 0x3A)  # the header's colour: the style sheet applied
    # the assembly picture (embedded PNG) is drawn: the area below the summary is not one flat colour
    assert len(image.crop((60, 420, 640, 900)).getcolors(maxcolors=1 << 20)) > 50


def test_key_frames_and_video_are_embedded_and_play(lack_copy, tmp_path):
    """What `--video` adds (frames/*.png, run.mp4) is embedded, and the browser decodes both."""
    import imageio_ffmpeg
    import numpy as np
    from PIL import Image

    from ikeabot.assemble.pipeline import RunRecord, load_record
    from ikeabot.assemble.report import write_report

    import json
    import shutil

    frames = lack_copy / "frames"
    shutil.rmtree(frames, ignore_errors=True)  # the run's own key frames (every run renders them) make way
    frames.mkdir()                              # for three known ones, listed in sim.json as the simulator lists its own
    names = ("frame_start", "step_01_pick_up_leg", "frame_end")
    sim = json.loads((lack_copy / "sim.json").read_text())
    sim["render"] = {**(sim.get("render") or {}), "key_frames": [f"frames/{n}.png" for n in names]}
    (lack_copy / "sim.json").write_text(json.dumps(sim))
    for k, name in enumerate(names):
        image = np.full((120, 160, 3), 60 * k, np.uint8)
        image[20:60, 30:90] = (200, 80, 40)
        Image.fromarray(image).save(frames / f"{name}.png")
    writer = imageio_ffmpeg.write_frames(str(lack_copy / "run.mp4"), (160, 120), fps=5, codec="libx264",
                                         macro_block_size=8, ffmpeg_log_level="error")
    writer.send(None)
    for k in range(10):
        writer.send(np.full((120, 160, 3), 20 * k, np.uint8))
    writer.close()
    rec = load_record(lack_copy)
    stages = tuple((s, {**r, "files": [f for f in r["files"] if f != "frames"] + ["frames", "run.mp4"]})
                   if s == "simulate" else (s, r)
                   for s, r in rec.stages)
    page = write_report(lack_copy, RunRecord(rec.spec, rec.team, stages), "simulate")
    text = page.read_text()
    assert text.count("src='data:video/mp4;base64,") == 1 and text.count("<figure>") == 3
    body, console = load(tmp_path, page)
    assert 'data-report-ok="yes"' in body and 'data-videos="1 videos, 0 broken"' in body, body
    assert console == []


def test_the_default_run_shows_its_key_frames(lack_run):
    """Without --video the simulation still renders key frames (issue #11), and the report embeds them."""
    import json

    out, _ = lack_run
    text = (out / "report.html").read_text()
    render = json.loads((out / "sim.json").read_text())["render"]
    assert not (out / "run.mp4").exists() and "<video" not in text
    if "no GL context" in render["message"]:
        assert "No key frames: rendered nothing: no GL context" in text
        return
    keys = render["key_frames"]
    assert keys[0] == "frames/frame_start.png" and keys[-1] == "frames/frame_end.png" and len(keys) >= 3
    assert all((out / k).is_file() for k in keys)
    assert text.count("<figure><img alt=") == len(keys) and "No key frames" not in text
