"""Fixtures of the planner tests: compiled example programs."""

from __future__ import annotations

import pytest

from planner_cases import SOLVABLE, UNSOLVABLE, compile_program


@pytest.fixture(scope="session")
def programs():
    return {name: compile_program(path) for name, path in {**SOLVABLE, **UNSOLVABLE}.items()}


def pytest_addoption(parser) -> None:
    try:
        parser.addoption("--update-goldens", action="store_true", default=False,
                         help="rewrite golden files from the current output instead of comparing")
    except ValueError:
        pass  # already registered by tests/conftest.py
