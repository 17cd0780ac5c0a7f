"""Anytime plan improvement: A* restarts below the length of the best plan so far (LAMA's method).

The greedy search (search.py) finds a plan fast, but greedy plans can be long: on
gripper h_FF ties a second pick with the move it saves, so the greedy plan often
carries one ball per trip. `improve` takes a solved result and runs weighted A*
(f = g + w·h with the space's own heuristic, ties to the lower h, then insertion
order) for each weight of `config.weights` in turn, pruning every node whose g
reaches the best length found so far; a goal found is a strictly shorter plan,
which tightens the bound, and the search goes on under it (the next weight
starts again from the initial state). The result is never longer than the plan it was given (the input
plan is kept unless a shorter one is found).

Duplicates are detected through `key(state)`: a state's symmetry certificate
when the space has one (`QuotientSpace.certificate`, an invariant of the
state's colour refinement: symmetric states share it), else the state. A
certificate may also merge two states that are not symmetric (colour
refinement is incomplete); the improvement phase then misses a path but
stays sound, since its plans are paths of concrete states (no mapping back),
validated like any other plan.

The phase is bounded by deterministic budgets, `config.budget` expansions
(in total over the weights) and, for a space that counts its costly
evaluations (`space.explorations`: the quotient's relaxed explorations, which
the memo of isomorphic quotients does not answer), `config.work_budget` of
them; and by the time limit. The same task gives the same plan whatever the
machine's load unless the time limit strikes.
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass, replace

from .search import SearchResult


@dataclass(frozen=True)
class AnytimeConfig:
    weights: tuple[float, ...] = (1.0,)  # one A* restart per weight (LAMA: 5, 3, 2, 1)
    budget: int = 0  # expansions over all restarts; 0: no improvement phase
    work_budget: int | None = None  # the space's costly evaluations (`space.explorations`), if it counts them
    time_limit: float | None = None  # seconds, for this phase


def improve(space, first: SearchResult, config: AnytimeConfig) -> SearchResult:
    """A result with a plan no longer than `first.plan`: shorter if a restart finds one."""
    if not first.solved or first.plan is None or config.budget <= 0 or len(first.plan) <= 1:
        return first
    t0 = time.perf_counter()
    key = getattr(space, "certificate", None) or (lambda s: s)
    work = None  # () -> True when the work budget is spent
    if config.work_budget is not None and hasattr(space, "explorations"):
        start = space.explorations
        work = lambda: space.explorations - start >= config.work_budget  # noqa: E731
    best = first.plan
    expanded = generated = evaluated = 0
    out_of_time = False
    for w in config.weights:
        if expanded >= config.budget or out_of_time or (work is not None and work()):
            break
        found, stats = _weighted_astar(space, key, w, len(best), config.budget - expanded,
                                       None if config.time_limit is None
                                       else config.time_limit - (time.perf_counter() - t0), work)
        expanded, generated, evaluated = expanded + stats[0], generated + stats[1], evaluated + stats[2]
        out_of_time = stats[3]
        if found is not None and len(found) < len(best):
            best = found
    return replace(first, plan=best, expanded=first.expanded + expanded, generated=first.generated + generated,
                   evaluated=first.evaluated + evaluated, time_s=first.time_s + time.perf_counter() - t0)


def _weighted_astar(space, key, w: float, bound: int, budget: int, time_left: float | None, spent=None):
    """The shortest plan shorter than `bound` that weighted A* finds within the budget
    (each goal found lowers the bound), or None; and (expanded, generated, evaluated,
    timed out).

    Evaluation and duplicate detection are deferred to a node's first pop (a key and a
    heuristic value cost a colour refinement): a child is queued with its parent's h; when
    popped, a node whose key was already reached as cheaply is dropped, and a node whose own
    h raises its f is queued again with it. The pop order is A*'s on the evaluated nodes."""
    t0 = time.perf_counter()
    states: list = []
    parent: list[int] = []
    label: list = []
    g: list[int] = []
    hval: dict[int, float] = {}
    best_g: dict = {}
    keys: dict[int, object] = {}
    seen: dict = {}  # concrete state -> cheapest g generated (cheap duplicates, before any key)
    expanded = generated = evaluated = 0
    found = None

    def add(state, par, lab, cost) -> int:
        states.append(state)
        parent.append(par)
        label.append(lab)
        g.append(cost)
        return len(states) - 1

    def plan_of(nid: int) -> tuple:
        steps = []
        while parent[nid] >= 0:
            steps.append(space.step(label[nid]))
            nid = parent[nid]
        return tuple(reversed(steps))

    init = space.init
    if space.is_goal(init):
        return (), (0, 0, 0, False)
    root = add(init, -1, None, 0)
    seen[init] = 0
    counter = 0
    heap = [(0.0, 0.0, counter, root)]
    while heap:
        if expanded >= budget or (spent is not None and spent()):
            return found, (expanded, generated, evaluated, False)
        if time_left is not None and time.perf_counter() - t0 > time_left:
            return found, (expanded, generated, evaluated, True)
        f, _, _, nid = heapq.heappop(heap)
        state, cost = states[nid], g[nid] + 1
        if cost >= bound:
            continue  # no child of it can be shorter than the bound
        h = hval.get(nid)
        if h is None:  # first pop: duplicate test and evaluation
            k = keys[nid] = key(state)
            if best_g.get(k, math.inf) <= g[nid]:
                continue
            best_g[k] = g[nid]
            h, _ = space.heuristic(state)
            evaluated += 1
            hval[nid] = h
            if h == math.inf:
                continue
            if g[nid] + w * h > f:
                counter += 1
                heapq.heappush(heap, (g[nid] + w * h, h, counter, nid))
                continue
        elif best_g[keys[nid]] < g[nid]:
            continue
        expanded += 1
        for lab, succ in space.successors(state):
            generated += 1
            if seen.get(succ, math.inf) <= cost:
                continue
            seen[succ] = cost
            child = add(succ, nid, lab, cost)
            if space.is_goal(succ):
                found, bound = plan_of(child), cost  # shorter than the bound: the new bound
                continue
            if cost + 1 >= bound:
                continue
            counter += 1
            heapq.heappush(heap, (cost + w * h, h, counter, child))
    return found, (expanded, generated, evaluated, False)
