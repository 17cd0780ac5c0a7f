"""The README's stage commands succeed as written (run in a copy of the examples).

The commands that read `out/demo/` need `ikeabot assemble` to have run first (minutes,
with the simulation); they are left to the pipeline's own tests."""

from __future__ import annotations

import shlex
import shutil
from pathlib import Path

import pytest

from clis import ABPLC, IKEABOT, run

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
STAGES = README[README.index("Each stage is also a command of its own"):]
BLOCK = STAGES[STAGES.index("```\n") + 4:STAGES.index("\n```", STAGES.index("```\n") + 4)]
COMMANDS = [line.strip() for line in BLOCK.replace("\\\n", " ").splitlines() if line.strip()]
CLIS = {"abplc": ABPLC, "ikeabot": IKEABOT}
STANDALONE = [c for c in COMMANDS if "out/demo" not in c]


def test_the_readme_lists_the_stage_commands():
    assert len(STANDALONE) >= 5 and all(shlex.split(c)[0] in CLIS for c in COMMANDS)
    assert any(" fmt " in c for c in STANDALONE)


@pytest.mark.parametrize("command", STANDALONE)
def test_readme_command_succeeds_as_written(command, tmp_path):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    name, *args = shlex.split(command)
    p = run(CLIS[name], *args, cwd=tmp_path, timeout=600)
    assert p.returncode == 0, f"{command}\n{p.stderr}"
