"""The example programs of the planner tests (imported by conftest.py and the test modules)."""

from __future__ import annotations

import random
from pathlib import Path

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


def walk_states(program, successors, n=40, seed=0):
    """States along a seeded random walk (restarting at dead ends), for differential tests."""
    rng = random.Random(seed)
    state = program.initial_state()
    states = [state]
    for _ in range(n):
        succ = successors(state)
        if not succ:
            state = program.initial_state()
            continue
        state = rng.choice(succ)[1]
        states.append(state)
    return states
