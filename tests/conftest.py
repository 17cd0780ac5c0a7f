"""Shared test configuration: `pytest --update-goldens` rewrites golden files for review in `git diff`;
under CI (environment CI=true, as CI services set it) hypothesis runs derandomised, so a run
is repeatable; the command lines are run through tests/clis.py (`python -m abpl`, `python -m ikeabot`)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]

# Derandomised: the same examples on every run (derived from each test), no example database,
# no deadline (shared CI machines are slow and uneven).
settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True)
if os.environ.get("CI", "").lower() in ("true", "1", "yes"):
    settings.load_profile("ci")


def pytest_addoption(parser) -> None:
    parser.addoption("--update-goldens", action="store_true", default=False,
                     help="rewrite golden files from the current output instead of comparing")


@pytest.fixture
def update_goldens(request) -> bool:
    return bool(request.config.getoption("--update-goldens"))


@pytest.fixture
def golden(update_goldens):
    """golden(path, actual): compare `actual` with the file, or rewrite it under --update-goldens."""

    def check(path: Path, actual: str) -> None:
        path = Path(path)
        if update_goldens:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(actual, encoding="utf-8")
            return
        if not path.exists():  # never written behind the tester's back: a missing golden is a failure
            pytest.fail(f"golden file {path} does not exist; run pytest --update-goldens and review it")
        expected = path.read_text(encoding="utf-8")
        assert actual == expected, f"output differs from {path} (run pytest --update-goldens and review git diff)"

    return check
