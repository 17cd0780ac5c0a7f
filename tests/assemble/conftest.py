"""Fixtures of the `ikeabot assemble` tests: one full run on the Lack table, copied by the tests that change it."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from .helpers import LACK, Run, assemble


@pytest.fixture(scope="session")
def lack_run(tmp_path_factory) -> tuple[Path, Run]:
    out = tmp_path_factory.mktemp("lack") / "out"
    return out, assemble(LACK, "-o", out)


@pytest.fixture
def lack_copy(lack_run, tmp_path) -> Path:
    """A private copy of the full Lack run's OUT (every stage up to the simulation succeeded)."""
    src, run = lack_run
    assert (src / "schedule.json").is_file() and (src / "sim.json").is_file(), run.err
    dst = tmp_path / "out"
    shutil.copytree(src, dst)
    return dst
