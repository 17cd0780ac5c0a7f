"""Shared helpers for the preplanner tests (imported by name: tests/preplan has no __init__.py)."""
from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
BIN = Path(sys.executable).parent
IKEA = Path("/work/shared/benchmarks/ikea-furniture/objects")


def abpl_available() -> bool:
    try:
        return importlib.util.find_spec("abpl.driver") is not None
    except (ImportError, ValueError):
        return False


needs_abplc = pytest.mark.skipif(not abpl_available(), reason="abpl.driver (the ABPL compiler) is not importable yet")
needs_ikea = pytest.mark.skipif(not IKEA.is_dir(), reason="IKEA furniture benchmark not present")


def abplc_check(*files) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "abplc"), "check", *map(str, files)], capture_output=True, text=True)


