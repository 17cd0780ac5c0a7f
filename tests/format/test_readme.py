"""The README's command examples succeed as written (run in a copy of the examples)."""

from __future__ import annotations

import re
import shlex
import shutil
from pathlib import Path

import pytest

from clis import ABPLC, IKEABOT, run

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")
USING = README[README.index("## Using it"):]
COMMANDS = [line for line in re.search(r"```\n(.*?)```", USING, re.S).group(1).splitlines() if line.strip()]
CLIS = {"abplc": ABPLC, "ikeabot": IKEABOT}


def test_the_readme_lists_commands():
    assert len(COMMANDS) >= 5 and all(shlex.split(c)[0] in CLIS for c in COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_readme_command_succeeds_as_written(command, tmp_path):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    name, *args = shlex.split(command)
    p = run(CLIS[name], *args, cwd=tmp_path, timeout=600)
    assert p.returncode == 0, f"{command}\n{p.stderr}"
