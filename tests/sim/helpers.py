"""Shared fixtures of the simulator's tests: the example kits as `ikeabot preplan` left them."""
from __future__ import annotations

from pathlib import Path

from abpl.driver import compile_paths
from ikeabot.sim.kit import kit_from_spec, load_assembly

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
KITS = ("lack_table", "lack_stool", "chair", "bookshelf", "bench")


def kit_of(name: str):
    """The kit with its target assembly (tests/sim/data/NAME/assembly.json, from `ikeabot preplan`)."""
    return load_assembly(DATA / name / "assembly.json", kit_from_spec(ROOT / "examples" / name / "parts.yaml"))


def program_of(*paths, text: str | None = None):
    if text is not None:
        from abpl.driver import compile_text

        result = compile_text(text, path=str(paths[0]))
    else:
        result = compile_paths([str(p) for p in paths])
    assert result.ok, [d.message for d in result.errors]
    return result.program


def kit_program(name: str, recipe: bool = True):
    files = [DATA / name / "blueprint.abpl"] + ([DATA / name / "recipe.abpl"] if recipe else [])
    return program_of(*files)
