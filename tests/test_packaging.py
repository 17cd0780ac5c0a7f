"""The wheel ships every package, the grammar and the standard library."""

from __future__ import annotations

import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _declared_packages() -> set[str]:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    return set(config["tool"]["setuptools"]["packages"])


def test_every_package_is_declared():
    found = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for top in ("abpl", "ikeabot")
        for p in (ROOT / top).rglob("__init__.py")
    }
    missing = found - _declared_packages()
    assert not missing, f"add to [tool.setuptools] packages in pyproject.toml: {sorted(missing)}"


SOURCES = ("pyproject.toml", "README.md", "abpl", "ikeabot", "grammars", "stdlib")
"""What the wheel is built from (copied: a build in the checkout would leave build/ and
*.egg-info there)."""


def test_wheel_contains_grammar_and_stdlib(tmp_path):
    source = tmp_path / "src"
    source.mkdir()
    for name in SOURCES:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, source / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        else:
            shutil.copy2(ROOT / name, source / name)
    before = sorted(p.name for p in ROOT.iterdir())
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(tmp_path),
         str(source)],
        capture_output=True, text=True, cwd=tmp_path,
    )
    if build.returncode != 0:
        pytest.fail(f"wheel build failed:\n{build.stderr[-2000:]}")
    assert sorted(p.name for p in ROOT.iterdir()) == before  # nothing left in the checkout
    wheel = next(tmp_path.glob("abpl-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "abpl/grammars/abpl.lark" in names
    assert "abpl/stdlib/assembly.abpl" in names
    assert "abpl/lsp/features/completion.py" in names
    assert "abpl/commands/check.py" in names
