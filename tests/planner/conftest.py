"""Fixtures of the planner tests: compiled example programs."""

from __future__ import annotations

from pathlib import Path

import pytest

from abpl.driver import compile_paths

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
GOLDENS = Path(__file__).resolve().parent / "goldens"

SOLVABLE = {
    "lack": ROOT / "examples" / "lack_table" / "blueprint.abpl",
    "gripper": DATA / "gripper.abpl",
    "shelf": DATA / "shelf.abpl",
    "lack_broken": DATA / "lack_broken.abpl",
}
UNSOLVABLE = {"no_flip": DATA / "no_flip.abpl", "exclusive": DATA / "exclusive.abpl"}


def compile_program(path):
    result = compile_paths([str(path)])
    assert result.ok, [d.message for d in result.errors]
    return result.program


@pytest.fixture(scope="session")
def programs():
    return {name: compile_program(path) for name, path in {**SOLVABLE, **UNSOLVABLE}.items()}


def pytest_addoption(parser) -> None:
    try:
        parser.addoption("--update-goldens", action="store_true", default=False,
                         help="rewrite golden files from the current output instead of comparing")
    except ValueError:
        pass  # already registered by tests/conftest.py
