"""The native planner's entry point: the quotient search, then the complete search (ground or lazy)."""

from __future__ import annotations

import gc
from dataclasses import replace

from ..analysis.structure import Structure
from ..analysis.symmetry import Canonicalizer
from ..ir.model import Program
from .anytime import AnytimeConfig, improve
from .ground import GroundingTooLarge, ground
from .lazy import LazySpace
from .optimal_space import OptimalGroundSpace, OptimalLazySpace
from .postprocess import eliminate
from .quotient import QuotientSpace
from .search import SearchConfig, SearchResult, search
from .space import GroundSpace
from .unreachable import unreachable_goal_conditions


def plan(program: Program, config: SearchConfig = SearchConfig(), max_operators: int = 2_000,
         mode: str = "auto") -> SearchResult:
    """`_plan` with Python's cyclic garbage collector run less often (restored afterwards): a
    search keeps tens of thousands of long-lived states, which every full collection walks
    (Lack with 512 tables: 23 s of CPU with the default thresholds, 17 s with these, 14 s
    without collection). Results do not depend on it."""
    old = gc.get_threshold()
    gc.set_threshold(max(old[0], GC_THRESHOLD[0]), max(old[1], GC_THRESHOLD[1]), max(old[2], GC_THRESHOLD[2]))
    try:
        return _plan(program, config, max_operators, mode)
    finally:
        gc.set_threshold(*old)


GC_THRESHOLD = (100_000, 50, 100)  # generation 0 every 100,000 allocations (Python's default: 700, 10, 10)


def _plan(program: Program, config: SearchConfig, max_operators: int, mode: str) -> SearchResult:
    """Plan for every goal of the program. mode: "auto", "quotient", "ground" or "lazy".

    auto: a satisficing search runs on the symmetry quotient first (quotient.py),
    where the goals allow it; it is fast but not complete, so if its open list
    runs empty the complete search decides: over the grounded task when that has
    at most `max_operators` operators, else lazily from the lifted actions, both
    on canonical states. --optimal (A*) always runs the complete search.
    A plan of the quotient search is then improved (anytime.py: A* restarts below
    its length, within `config.improve` times the first search's expansions and
    `config.improve_work` times its relaxed explorations), and a satisficing plan of
    the complete search is post-processed (postprocess.py: greedy action
    elimination); neither ever makes it longer."""
    structure = Structure.of(program)
    canon = Canonicalizer(program, structure) if config.symmetry else None
    if canon is not None and not config.optimal and mode in ("auto", "quotient"):
        quotient = QuotientSpace.build(program, structure, canon)
        if quotient is not None:
            result = search(quotient, None, config)
            if result.status != "unsolvable":
                return _improved(quotient, result, config, quotient.explorations)
            if config.time_limit is not None:
                config = replace(config, time_limit=max(0.0, config.time_limit - result.time_s))
    space = None
    if mode in ("auto", "ground"):
        try:
            task = ground(program, max_operators if mode == "auto" else None, structure, symmetric=config.symmetry)
            space = OptimalGroundSpace(task) if config.optimal else GroundSpace(task)
        except GroundingTooLarge:
            space = None
    if space is None:
        space = (OptimalLazySpace(program, structure, canonicalizer=canon) if config.optimal
                 else LazySpace(program, structure, canonicalizer=canon))
    result = search(space, canon, config)
    if result.solved and not config.optimal:  # (no anytime phase here: see _improved)
        if config.eliminate:
            result = replace(result, plan=eliminate(program, result.plan, structure))
    if result.status == "unsolvable":
        missing = unreachable_goal_conditions(program, structure)
        if missing:
            result = replace(result, unreachable=missing,
                             message=result.message + "; unreachable: " + "; ".join(missing))
    return result


def _improved(space, result: SearchResult, config: SearchConfig, explorations: int | None = None) -> SearchResult:
    """The anytime phase on a solved result of the quotient search, within its budgets.
    Only there: the quotient's certificates merge symmetric states and its memo makes most
    evaluations cheap; on the complete search's spaces every A* pop would cost a full
    (lifted) h_FF evaluation, unbounded by the work budget."""
    if not result.solved or config.improve <= 0:
        return result
    limit = config.improve_time * result.time_s if config.improve_time > 0 else None
    if config.time_limit is not None:
        left = max(0.0, config.time_limit - result.time_s)
        limit = left if limit is None else min(limit, left)
    work = None
    if explorations is not None and config.improve_work > 0:
        work = max(1, int(config.improve_work * explorations))
    return improve(space, result, AnytimeConfig(budget=int(config.improve * result.expanded), work_budget=work,
                                                time_limit=limit))
