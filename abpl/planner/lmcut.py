"""The LM-cut heuristic (Helmert & Domshlak 2009) on a ground task, as a callable.

Admissible, and at least h_max: each round computes h_max under the current
operator costs, and with it each operator's precondition choice (its precondition
of largest h_max, ties to the larger fact id; an operator without preconditions
chooses an artificial fact true in every state). In the justification graph (an
edge from an operator's chosen precondition to each of its effects), the goal zone
is what reaches the goal fact through zero-cost edges; the cut is the operators
whose chosen precondition is reachable from the state without entering the goal
zone and that add a fact of it. Every plan uses an operator of every cut (a
landmark), the cut's cheapest cost is added to h and subtracted from the cut's
costs, until h_max of the goal is 0. Costs are the RelaxedTask's: 1 per real
operator, 0 for the goal's pseudo-operators.

`LMCut` is the optimised version (h_max by a Dijkstra over integer keys, graph
searches over per-round adjacency lists); `reference_lmcut` the textbook rounds
with h_max as a fixpoint, for the differential tests (same cuts, same values).
"""

from __future__ import annotations

import heapq
import math

from .heuristics import RelaxedTask
from .task import Task

INF = math.inf


class LMCut:
    """LM-cut over a RelaxedTask; `__call__(state)` returns h (inf for dead ends)."""

    def __init__(self, task: Task, relaxed: RelaxedTask | None = None):
        self.rt = relaxed or RelaxedTask(task)
        rt = self.rt
        self.init_fact = rt.n_facts  # the artificial fact of every state
        self.n = rt.n_facts + 1
        self.pres = [pre if pre else (self.init_fact,) for pre in rt.pres]
        self.effs = rt.effs
        self.pre_of = [list(x) for x in rt.pre_of] + [[]]
        for o, pre in enumerate(rt.pres):
            if not pre:
                self.pre_of[self.init_fact].append(o)
        self.npre = [len(p) for p in self.pres]
        self.costs = rt.costs

    def _hmax(self, state_facts: list[int], cost: list) -> tuple[list, list]:
        """h_max of every fact under `cost`, and every reached operator's chosen precondition."""
        n = self.n
        h = [INF] * n
        pcf = [-1] * len(self.pres)
        unsat = self.npre[:]
        heap = []
        for f in state_facts:
            h[f] = 0
            heap.append(f)
        heapq.heapify(heap)
        pre_of, effs = self.pre_of, self.effs
        pop, push = heapq.heappop, heapq.heappush
        while heap:
            key = pop(heap)
            c, f = divmod(key, n)
            if c > h[f]:
                continue
            for o in pre_of[f]:
                u = unsat[o] - 1
                unsat[o] = u
                if u == 0:
                    pcf[o] = f  # popped last: the precondition of largest (h_max, id)
                    new = c + cost[o]
                    for e in effs[o]:
                        if new < h[e]:
                            h[e] = new
                            push(heap, new * n + e)
        return h, pcf

    def __call__(self, state: tuple) -> float:
        rt = self.rt
        facts = rt.state_facts(state) + [self.init_fact]
        cost = list(self.costs)
        goal = rt.goal_fact
        total = 0
        first = True
        while True:
            h, pcf = self._hmax(facts, cost)
            if h[goal] == INF:
                return INF if first else total  # (later rounds keep the goal reachable)
            first = False
            if h[goal] == 0:
                return total
            cut = self._cut(pcf, cost, facts)
            m = min(cost[o] for o in cut)
            total += m
            for o in cut:
                cost[o] -= m

    def _cut(self, pcf: list, cost: list, facts: list[int]) -> list[int]:
        effs = self.effs
        into: dict[int, list[int]] = {}  # fact -> reached operators adding it (goal zone search)
        out: dict[int, list[int]] = {}  # chosen precondition -> its operators
        for o, p in enumerate(pcf):
            if p < 0:
                continue
            out.setdefault(p, []).append(o)
            for e in effs[o]:
                into.setdefault(e, []).append(o)
        zone = {self.rt.goal_fact}
        stack = [self.rt.goal_fact]
        while stack:
            f = stack.pop()
            for o in into.get(f, ()):
                if cost[o] == 0:
                    p = pcf[o]
                    if p not in zone:
                        zone.add(p)
                        stack.append(p)
        seen = set(facts)
        stack = list(facts)
        cut = set()
        while stack:
            f = stack.pop()
            for o in out.get(f, ()):
                for e in effs[o]:
                    if e in zone:
                        cut.add(o)
                    elif e not in seen:
                        seen.add(e)
                        stack.append(e)
        return sorted(cut)


def reference_lmcut(task: Task, state: tuple, relaxed: RelaxedTask | None = None) -> float:
    """Reference for LMCut: the same rounds with h_max as a fixpoint over every operator."""
    rt = relaxed or RelaxedTask(task)
    init_fact = rt.n_facts
    pres = [pre if pre else (init_fact,) for pre in rt.pres]
    cost = list(rt.costs)
    facts = set(rt.state_facts(state)) | {init_fact}
    total = 0
    first = True
    while True:
        h = {f: 0 for f in facts}
        changed = True
        while changed:
            changed = False
            for o, pre in enumerate(pres):
                if all(p in h for p in pre):
                    c = max(h[p] for p in pre) + cost[o]
                    for e in rt.effs[o]:
                        if c < h.get(e, INF):
                            h[e] = c
                            changed = True
        hg = h.get(rt.goal_fact, INF)
        if hg == INF:
            return INF if first else total
        first = False
        if hg == 0:
            return total
        pcf = {o: max(pre, key=lambda p: (h[p], p)) for o, pre in enumerate(pres) if all(p in h for p in pre)}
        zone = {rt.goal_fact}
        changed = True
        while changed:
            changed = False
            for o, p in pcf.items():
                if cost[o] == 0 and p not in zone and any(e in zone for e in rt.effs[o]):
                    zone.add(p)
                    changed = True
        reach = set(facts)
        changed = True
        while changed:
            changed = False
            for o, p in pcf.items():
                if p in reach:
                    for e in rt.effs[o]:
                        if e not in zone and e not in reach:
                            reach.add(e)
                            changed = True
        cut = [o for o, p in pcf.items() if p in reach and any(e in zone for e in rt.effs[o])]
        m = min(cost[o] for o in cut)
        total += m
        for o in cut:
            cost[o] -= m
