"""`--time-limit` / `--memory-limit` cover the whole command (compiling and grounding too) and
are validated at the command line; outputs that cannot be written are exit 1 with the reason."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

import pytest

from abpl.cli import main
from clis import ABPLC, run

ROOT = Path(__file__).resolve().parents[2]
BLUEPRINT = ROOT / "examples" / "lack_table" / "blueprint.abpl"

BIG = """type Spot { property(Object) at = None; }
type Top { group hole(Spot) [200] {} }
group top(Top) [2000] {}
action a(t(Top), s(Spot)) { pre { s.at == None; } post { s.at = t; } }
goal g(t(Top)) { t.hole[0].at == t; }
"""


@pytest.mark.parametrize("command", [["plan", str(BLUEPRINT)], [str(BLUEPRINT), "--emit", "recipe"]])
@pytest.mark.parametrize("option", ["--time-limit", "--memory-limit"])
@pytest.mark.parametrize("value", ["-1", "0", "abc", "nan", "inf", "-0"])
def test_bad_limits_are_rejected_at_the_command_line(capsys, command, option, value):
    assert main([*command, f"{option}={value}"]) == 2
    err = capsys.readouterr().err
    assert option in err and "Traceback" not in err


def test_the_time_limit_covers_compiling(capsys, monkeypatch):
    from abpl.commands import common

    real = common.compile_paths

    def slow(*args, **kwargs):
        time.sleep(60)  # a front end that takes far too long
        return real(*args, **kwargs)

    monkeypatch.setattr(common, "compile_paths", slow)
    assert main(["plan", str(BLUEPRINT), "--time-limit", "0.3"]) == 1
    assert "error: time limit of 0.3 s exceeded" in capsys.readouterr().err


def test_the_time_limit_covers_emit_recipe(capsys, monkeypatch):
    from abpl.commands import common

    monkeypatch.setattr(common, "compile_paths", lambda *a, **k: time.sleep(60))
    assert main([str(BLUEPRINT), "--emit", "recipe", "--time-limit", "0.3"]) == 1
    assert "time limit of 0.3 s exceeded" in capsys.readouterr().err


def test_the_memory_limit_covers_compiling_and_grounding(tmp_path):
    path = tmp_path / "big.abpl"
    path.write_text(BIG)
    p = run(ABPLC, "plan", path, "--memory-limit", "100", timeout=600)
    assert p.returncode == 1, p.stderr
    assert "memory limit of 100 MB exceeded" in p.stderr
    assert "internal compiler error" not in p.stderr


def test_limits_do_not_change_a_plan(capsys):
    assert main(["plan", str(BLUEPRINT), "--time-limit", "600", "--memory-limit", "100000"]) == 0
    assert "plan: 9 steps" in capsys.readouterr().err


def test_plan_output_creates_missing_folders(tmp_path, capsys):
    out = tmp_path / "a" / "b" / "plan.abpl"
    assert main(["plan", str(BLUEPRINT), "-o", str(out)]) == 0
    assert out.read_text().startswith("step") or "step" in out.read_text()


def test_one_step_is_singular(tmp_path, capsys):
    path = tmp_path / "one.abpl"
    path.write_text("type A { property(bool) x = False; }\nobject a(A) {}\n"
                    "action set(p(A)) { pre { p.x == False; } post { p.x = True; } }\n"
                    "goal g(p(A)) { p.x == True; }\n")
    assert main(["plan", str(path)]) == 0
    assert "plan: 1 step (" in capsys.readouterr().err


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["plan", str(BLUEPRINT)], [str(BLUEPRINT), "--emit", "ir"],
                                  ["check", str(BLUEPRINT), "--format", "json"]])
def test_a_full_disk_on_stdout_is_exit_1(args):
    with open("/dev/full", "w") as full:
        p = subprocess.run([*ABPLC, *args], stdout=full, stderr=subprocess.PIPE, text=True, timeout=300)
    assert p.returncode == 1, p.stderr
    assert "No space left on device" in p.stderr
    assert "internal compiler error" not in p.stderr and "Traceback" not in p.stderr


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_a_full_disk_on_an_output_file_is_exit_1(capsys):
    assert main(["plan", str(BLUEPRINT), "-o", "/dev/full"]) == 1
    assert "cannot write /dev/full: No space left on device" in capsys.readouterr().err


@pytest.mark.parametrize("args", [["plan", str(BLUEPRINT)], [str(BLUEPRINT), "--emit", "ir"]])
def test_a_closed_stdout_is_exit_1_with_the_reason(args):
    read, write = os.pipe()
    os.close(read)  # the reader has gone before anything is written: every write fails (EPIPE)
    try:
        p = subprocess.run([*ABPLC, *args], stdout=write, stderr=subprocess.PIPE, text=True, timeout=300)
    finally:
        os.close(write)
    assert p.returncode == 1, p.stderr
    assert "Broken pipe" in p.stderr
    assert "internal compiler error" not in p.stderr and "Traceback" not in p.stderr
    assert "Exception ignored" not in p.stderr
