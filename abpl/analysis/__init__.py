"""Analyses of the IR (no planner imports): group symmetry and the object structure."""

from .symmetry import Canonicalizer, GroupSymmetry, SymmetryInfo, analyse

__all__ = ["Canonicalizer", "GroupSymmetry", "SymmetryInfo", "analyse"]
