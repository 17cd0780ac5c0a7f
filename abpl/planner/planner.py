"""The native planner's entry point: the quotient search, then the complete search (ground or lazy)."""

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
    """Plan for every goal of the program. mode: "auto", "quotient", "ground" or "lazy".

    auto: a satisficing search runs on the symmetry quotient first (quotient.py),
    where the goals allow it; it is fast but not complete, so if its open list
    runs empty the complete search decides: over the grounded task when that has
    at most `max_operators` operators, else lazily from the lifted actions, both
    on canonical states. --optimal (A*) always runs the complete search."""
    structure = Structure.of(program)
    canon = Canonicalizer(program, structure) if config.symmetry else None
    if canon is not None and not config.optimal and mode in ("auto", "quotient"):
        quotient = QuotientSpace.build(program, structure, canon)
        if quotient is not None:
            result = search(quotient, None, config)
            if result.status != "unsolvable":
                return result
            if config.time_limit is not None:
                config = replace(config, time_limit=max(0.0, config.time_limit - result.time_s))
    space = None
    if mode in ("auto", "ground"):
        try:
            task = ground(program, max_operators if mode == "auto" else None, structure, symmetric=config.symmetry)
            space = GroundSpace(task, optimal=config.optimal)
        except GroundingTooLarge:
            space = None
    if space is None:
        space = LazySpace(program, structure, optimal=config.optimal, canonicalizer=canon)
    result = search(space, canon, config)
    if result.status == "unsolvable":
        missing = unreachable_goal_conditions(program, structure)
        if missing:
            result = replace(result, unreachable=missing,
                             message=result.message + "; unreachable: " + "; ".join(missing))
    return result
