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


# two 100 mm blocks joined by two screws: the second would pass 100 mm of either part, in any
# orientation of the build (more than a fastener's 60 mm)
THICK = """
parts: {base: 1, block: 1}
base_part: base
attach_parts: {screw: 2}
hole_diameters: [0.006]
attach_diameters: {screw: 0.006}
base: {box: [0.4, 0.4, 0.1], center: [0.2, 0.2, 0.05], holes: [
  {diameter: screw, position: [0.15, 0.2, 0.1], direction: [0, 0, -1]},
  {diameter: screw, position: [0.25, 0.2, 0.1], direction: [0, 0, -1]}]}
block: {box: [0.2, 0.1, 0.1], center: [0.1, 0.05, 0.05], holes: [
  {diameter: screw, position: [0.05, 0.05, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.15, 0.05, 0.0], direction: [0, 0, 1]}]}
"""
