"""The partial order that decides when a step becomes eligible (paper, Section VI).

If the recipe says `after`, that is the order: a step waits for the steps it
names, and steps without `after` wait for nothing. A recipe without any
`after` is a totally ordered list; we deorder it from the causal links and
threats between its steps: step j waits for an earlier step i when i writes a
state variable j may read (a causal link), j writes one i may read (j would
clobber i's precondition) or both write the same variable. "May" is taken
over every binding the step can get, so every linearisation of the order
presents each step with the same values as the recipe's own order.

`abpl.planner.partial_order(program, steps)` is used instead when the planner
provides it.
"""
from __future__ import annotations

import networkx as nx

from abpl.ir.model import Program

from .bind import possible_accesses


def has_after(steps) -> bool:
    return any(s.after for s in steps)


def partial_order(program: Program, steps) -> nx.DiGraph:
    """A DAG on step positions 0..n-1 (edge i → j: j waits for i), transitively reduced."""
    steps = list(steps)
    graph = nx.DiGraph()
    graph.add_nodes_from(range(len(steps)))
    if has_after(steps):
        position = {s.index: k for k, s in enumerate(steps)}
        for k, s in enumerate(steps):
            for dep in s.after:
                if dep in position:
                    graph.add_edge(position[dep], k, reason="after")
        return graph
    planner = _planner_order()
    if planner is not None:
        try:
            given = planner(program, steps)
            g = nx.DiGraph()
            g.add_nodes_from(range(len(steps)))
            g.add_edges_from((int(a), int(b)) for a, b in (given.edges() if hasattr(given, "edges") else given))
            if nx.is_directed_acyclic_graph(g):
                return g
        except Exception:  # noqa: BLE001 - fall back to our own deordering
            pass
    access = [possible_accesses(program, program.action(s.action), s) for s in steps]
    for j in range(len(steps)):
        rj, wj = access[j]
        for i in range(j):
            ri, wi = access[i]
            if wi & rj:
                graph.add_edge(i, j, reason="causal")
            elif (wj & ri) or (wi & wj):
                graph.add_edge(i, j, reason="threat")
    reduced = nx.transitive_reduction(graph)
    reduced.add_edges_from((a, b, graph.edges[a, b]) for a, b in reduced.edges)
    return reduced


def _planner_order():
    try:
        from abpl.planner import partial_order as fn  # type: ignore[attr-defined]
    except ImportError:
        return None
    return fn if callable(fn) else getattr(fn, "partial_order", None)
