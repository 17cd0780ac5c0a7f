"""Shared helpers for the preplanner tests (imported by name: tests/preplan has no __init__.py)."""
from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from clis import ABPLC

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
# The benchmark lies in ../shared beside the checkout (CI lays a copy there too).
IKEA = ROOT.parent / "shared" / "benchmarks" / "ikea-furniture" / "objects"
needs_ikea = pytest.mark.skipif(not IKEA.is_dir(), reason="IKEA furniture benchmark not present")


def abplc_check(*files) -> subprocess.CompletedProcess:
    return subprocess.run([*ABPLC, "check", *map(str, files)], capture_output=True, text=True)


