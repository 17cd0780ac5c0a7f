"""Golden dumps (`abplc --emit ast` and `--emit ir`) of the examples and of tests/frontend/programs/.

`pytest --update-goldens` rewrites them; review the change with `git diff`."""

from __future__ import annotations

import pytest

from abpl.cli import main

from .helpers import EXAMPLES, GOLDENS, PROGRAMS, ROOT, rel

PROGRAM_SETS = {
    "lack_table": [EXAMPLES / "blueprint.abpl", EXAMPLES / "recipe.abpl"],
    "lack_blueprint": [EXAMPLES / "blueprint.abpl"],
    "stdlib_assembly": [ROOT / "stdlib" / "assembly.abpl"],
    **{p.stem: [p] for p in sorted(PROGRAMS.glob("*.abpl"))},
}


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.mark.parametrize("name", sorted(PROGRAM_SETS))
@pytest.mark.parametrize("emit", ["ast", "ir"])
def test_dump(name, emit, golden, capsys):
    files = [rel(p) for p in PROGRAM_SETS[name]]
    assert main([*files, "--emit", emit]) == 0
    # an imported standard module is named by its absolute path: make it checkout-independent
    out = capsys.readouterr().out.replace(str(ROOT) + "/", "")
    golden(GOLDENS / emit / f"{name}.json", out)
