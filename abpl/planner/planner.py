"""The native planner's entry point: ground if the task is small enough, else search lazily."""

from __future__ import annotations

from dataclasses import replace

from ..analysis.structure import Structure
from ..analysis.symmetry import Canonicalizer
from ..ir.model import Program
from .ground import GroundingTooLarge, ground
from .lazy import LazySpace
from .quotient import QuotientSpace
from .search import SearchConfig, SearchResult, search
from .space import GroundSpace
from .unreachable import unreachable_goal_conditions


def plan(program: Program, config: SearchConfig = SearchConfig(), max_operators: int = 2_000,
         mode: str = "auto") -> SearchResult:
    """Plan for every goal of the program. mode: "auto", "ground" or "lazy"."""
    structure = Structure.of(program)
    space = None
    if mode in ("auto", "ground"):
        try:
            task = ground(program, max_operators if mode == "auto" else None, structure, symmetric=config.symmetry)
            space = GroundSpace(task, optimal=config.optimal)
        except GroundingTooLarge:
            space = None
    canon = Canonicalizer(program, structure) if config.symmetry else None
    result = None
    if space is None and canon is not None and not config.optimal and mode in ("auto", "quotient"):
        quotient = QuotientSpace.build(program, structure, canon)
        if quotient is not None:  # fast, not complete: an exhausted open list falls back to the full search
            result = search(quotient, None, config)
            if result.status == "unsolvable":
                spent = result.time_s
                config = replace(config, time_limit=None if config.time_limit is None
                                 else max(0.0, config.time_limit - spent))
                result = None
    if result is None:
        if space is None:
            space = LazySpace(program, structure, optimal=config.optimal, canonicalizer=canon)
        result = search(space, canon, config)
    if result.status == "unsolvable":
        missing = unreachable_goal_conditions(program, structure)
        if missing:
            result = replace(result, unreachable=missing,
                             message=result.message + "; unreachable: " + "; ".join(missing))
    return result
