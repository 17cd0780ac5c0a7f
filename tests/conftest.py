"""Shared test configuration: `pytest --update-goldens` rewrites golden files for review in `git diff`."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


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
        if update_goldens or not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(actual, encoding="utf-8")
            if not update_goldens:
                pytest.fail(f"golden file {path} did not exist; written now — review it and rerun")
            return
        expected = path.read_text(encoding="utf-8")
        assert actual == expected, f"output differs from {path} (run pytest --update-goldens and review git diff)"

    return check
