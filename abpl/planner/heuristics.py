"""Relaxation heuristics over a ground task, as callables (pyperplan style).

`HMax`, `HAdd` and `HFF` share one relaxed exploration (a generalised
Dijkstra over facts, Keyder & Geffner). Disjunctive goals become zero-cost
pseudo-operators: one per ground alternative of a goal, each achieving that
goal's marker fact, and one final pseudo-operator needing every marker. h_FF
extracts a relaxed plan from h_add best supporters (FD's `ff`); its helpful
actions are the relaxed plan's operators applicable in the state (FF's method,
FD's preferred operators). Every heuristic returns `inf` for dead ends.

`naive_hmax` / `naive_hadd` are the textbook fixpoint definitions beside the
optimised code, for differential tests.
"""

from __future__ import annotations

import heapq
import math

from .task import Task

INF = math.inf


class RelaxedTask:
    """The task flattened to integer facts (built once, shared by the heuristics)."""

    def __init__(self, task: Task):
        self.task = task
        fid: dict = {}

        def f(fact):
            if fact not in fid:
                fid[fact] = len(fid)
            return fid[fact]

        pres, effs, costs = [], [], []
        for op in task.operators:
            pres.append(tuple(sorted({f(p) for p in op.pre})))
            effs.append(tuple(f(e) for e in op.eff))
            costs.append(1)
        self.n_real = len(pres)
        markers = []
        for gi, goal in enumerate(task.goals):
            m = f(("goal", gi))
            markers.append(m)
            for alt in goal:
                pres.append(tuple(sorted({f(p) for p in alt})))
                effs.append((m,))
                costs.append(0)
        self.goal_fact = f(("goal", "all"))
        pres.append(tuple(markers))
        effs.append((self.goal_fact,))
        costs.append(0)
        self.fid = fid
        self.pres, self.effs, self.costs = pres, effs, costs
        self.n_facts = len(fid)
        pre_of = [[] for _ in range(self.n_facts)]
        for o, pre in enumerate(pres):
            for p in pre:
                pre_of[p].append(o)
        self.pre_of = pre_of
        self.no_pre = [o for o, pre in enumerate(pres) if not pre]
        self.npre = [len(p) for p in pres]

    def state_facts(self, state: tuple) -> list[int]:
        fid = self.fid
        out = []
        for var, val in enumerate(state):
            i = fid.get((var, val))
            if i is not None:
                out.append(i)
        return out

    def explore(self, state: tuple, use_max: bool, stop_at_goal: bool = True):
        """Fact costs and best supporters (h_max or h_add), by generalised Dijkstra."""
        cost = [INF] * self.n_facts
        sup = [-1] * self.n_facts
        unsat = list(self.npre)
        acc = [0] * len(self.pres)
        heap: list = []
        for i in self.state_facts(state):
            cost[i] = 0
            heap.append((0, i))
        heapq.heapify(heap)
        for o in self.no_pre:
            self._fire(o, 0, cost, sup, heap)
        pre_of, costs, goal = self.pre_of, self.costs, self.goal_fact
        while heap:
            c, i = heapq.heappop(heap)
            if c > cost[i]:
                continue
            if stop_at_goal and i == goal:
                break
            for o in pre_of[i]:
                unsat[o] -= 1
                if use_max:
                    if c > acc[o]:
                        acc[o] = c
                else:
                    acc[o] += c
                if unsat[o] == 0:
                    self._fire(o, acc[o], cost, sup, heap)
        return cost, sup

    def _fire(self, o, base, cost, sup, heap):
        new = base + self.costs[o]
        for e in self.effs[o]:
            if new < cost[e]:
                cost[e] = new
                sup[e] = o
                heapq.heappush(heap, (new, e))


class HMax:
    """h_max: admissible (used by A* in optimal mode)."""

    def __init__(self, task: Task, relaxed: RelaxedTask | None = None):
        self.rt = relaxed or RelaxedTask(task)

    def __call__(self, state: tuple) -> float:
        cost, _ = self.rt.explore(state, use_max=True)
        return cost[self.rt.goal_fact]


class HAdd:
    def __init__(self, task: Task, relaxed: RelaxedTask | None = None):
        self.rt = relaxed or RelaxedTask(task)

    def __call__(self, state: tuple) -> float:
        cost, _ = self.rt.explore(state, use_max=False)
        return cost[self.rt.goal_fact]


class HFF:
    """h_FF over h_add supporters; `evaluate` also returns the helpful actions."""

    def __init__(self, task: Task, relaxed: RelaxedTask | None = None):
        self.rt = relaxed or RelaxedTask(task)

    def __call__(self, state: tuple) -> float:
        return self.evaluate(state)[0]

    def evaluate(self, state: tuple) -> tuple[float, tuple[int, ...]]:
        rt = self.rt
        cost, sup = rt.explore(state, use_max=False)
        if cost[rt.goal_fact] == INF:
            return INF, ()
        in_state = set(rt.state_facts(state))
        plan: set[int] = set()
        stack = [rt.goal_fact]
        seen = set()
        while stack:
            f = stack.pop()
            if f in seen or f in in_state:
                continue
            seen.add(f)
            o = sup[f]
            if o < 0:
                continue
            if o < rt.n_real:
                plan.add(o)
            stack.extend(rt.pres[o])
        helpful = tuple(sorted(o for o in plan if all(p in in_state for p in rt.pres[o])))
        return float(len(plan)), helpful


def _naive(task: Task, state: tuple, combine) -> float:
    cost = {(v, x): 0 for v, x in enumerate(state)}
    changed = True
    while changed:
        changed = False
        for op in task.operators:
            if all(p in cost for p in op.pre):
                c = combine([cost[p] for p in op.pre]) + 1
                for e in op.eff:
                    if c < cost.get(e, INF):
                        cost[e] = c
                        changed = True
    total = []
    for goal in task.goals:
        best = min((combine([cost.get(p, INF) for p in alt]) for alt in goal), default=INF)
        total.append(best)
    return combine(total)


def naive_hmax(task: Task, state: tuple) -> float:
    return _naive(task, state, lambda xs: max(xs, default=0))


def naive_hadd(task: Task, state: tuple) -> float:
    return _naive(task, state, lambda xs: sum(xs))
