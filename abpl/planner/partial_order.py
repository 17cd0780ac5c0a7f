"""Deordering a sequential plan into a DAG of causal links (networkx).

Each step reads the variables of its preconditions (and of values it copies)
and writes the variables of its effects, all under its concrete binding. Edges
keep exactly what the sequence relies on: a reader after the latest writer of
what it reads (causal link, labelled with the fact), a writer after the
readers of the previous value (threat), and writers of one variable in order.
Any topological order of the DAG is then a valid plan with the same end state.
The returned graph is transitively reduced; node i is plan step i.
"""

from __future__ import annotations

import networkx as nx

from ..ir.evaluate import eval_obj, eval_term
from ..ir.model import ObjTerm, Program, PropTerm
from .task import PlanStep


def reads_writes(program: Program, step: PlanStep, state: tuple) -> tuple[dict[int, object], set[int]]:
    action = program.action(step.action)
    b = step.as_dict()
    reads: dict[int, object] = {}

    def read(term) -> None:
        if isinstance(term, PropTerm):
            var = program.var_of(eval_obj(program, term.obj, b), term.prop)
            reads[var] = state[var]

    for c in action.pre:
        read(c.left)
        read(c.right)
    writes = set()
    for e in action.post:
        read(e.value)
        writes.add(program.var_of(eval_obj(program, e.target.obj, b), e.target.prop))
    return reads, writes


def deorder(program: Program, plan: tuple[PlanStep, ...]) -> nx.DiGraph:
    from ..ir.evaluate import apply_effects

    graph = nx.DiGraph()
    graph.add_nodes_from(range(len(plan)))
    last_writer: dict[int, int] = {}
    readers: dict[int, list[int]] = {}
    state = program.initial_state()
    for i, step in enumerate(plan):
        reads, writes = reads_writes(program, step, state)
        for var in sorted(reads):
            if var in last_writer:
                graph.add_edge(last_writer[var], i, fact=program.variables[var].name)
        for var in sorted(writes):
            for r in readers.get(var, ()):
                if r != i:
                    graph.add_edge(r, i)
            if var in last_writer and last_writer[var] != i:
                graph.add_edge(last_writer[var], i)
        for var in reads:
            readers.setdefault(var, []).append(i)
        for var in writes:
            last_writer[var] = i
            readers[var] = []
        state = apply_effects(program, program.action(step.action), step.as_dict(), state)
    reduced = nx.transitive_reduction(graph)
    reduced.add_nodes_from(graph.nodes)
    for u, v in reduced.edges:
        reduced.edges[u, v].update(graph.edges[u, v])
    return reduced


def predecessors(order: nx.DiGraph, i: int) -> tuple[int, ...]:
    return tuple(sorted(order.predecessors(i)))
