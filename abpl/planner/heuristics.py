"""Relaxation heuristics over a ground task, as callables (pyperplan style).

`HMax`, `HAdd` and `HFF` share one relaxed exploration (a generalised
Dijkstra over facts, Keyder & Geffner). Disjunctive goals become zero-cost
pseudo-operators: one per ground alternative of a goal, each achieving that
goal's marker fact, and one final pseudo-operator needing every marker. h_FF
extracts a relaxed plan from h_add best supporters (FD's `ff`); its helpful
actions are the relaxed plan's operators applicable in the state (FF's method,
FD's preferred operators). Every heuristic returns `inf` for dead ends.

`reference_hmax` / `reference_hadd` are the textbook fixpoint definitions beside the
optimised code, and `RelaxedTask.reference_explore` / `reference_hff` the
plain (cost, fact)-pair Dijkstra the optimised exploration must match
exactly (same costs, same supporters), for differential tests.
"""

from __future__ import annotations

import heapq
import math

from .task import Task

INF = math.inf


class RelaxedTask:
    """The task flattened to integer facts (built once, shared by the heuristics).

    Fact ids are given in order of first appearance (operator preconditions,
    then effects, then the goals' alternatives and markers); the exploration
    breaks cost ties by fact id, so this numbering is part of the heuristics'
    definition (same h, same helpful actions, same plans)."""

    def __init__(self, task: Task):
        self.task = task
        fid: dict = {}

        def f(fact):
            i = fid.get(fact)
            if i is None:
                i = fid[fact] = len(fid)
            return i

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
        # per state variable: value -> fact id (the facts a state can contain)
        n_vars = len(task.init)
        by_var: list[dict] = [{} for _ in range(n_vars)]
        for fact, i in fid.items():
            var = fact[0]
            if isinstance(var, int) and not isinstance(var, bool) and 0 <= var < n_vars:
                by_var[var][fact[1]] = i
        self._by_var = by_var
        # per operator: (effect fact ids, cost) flattened for the exploration's inner loop
        self._out = list(zip(effs, costs))

    def state_facts(self, state: tuple) -> list[int]:
        out = []
        for d, val in zip(self._by_var, state):
            i = d.get(val)
            if i is not None:
                out.append(i)
        return out

    def explore(self, state: tuple, use_max: bool, stop_at_goal: bool = True):
        """Fact costs and best supporters (h_max or h_add), by generalised Dijkstra.

        The same exploration as `reference_explore`, with the heap keyed by one integer
        `cost * n_facts + fact` (the same order as the pair (cost, fact))."""
        n = self.n_facts
        cost = [INF] * n
        sup = [-1] * n
        unsat = self.npre[:]
        acc = [0] * len(unsat)
        heap = self.state_facts(state)  # cost 0: the key is the fact id
        for i in heap:
            cost[i] = 0
        heapq.heapify(heap)
        fire = self._out
        push, pop = heapq.heappush, heapq.heappop
        for o in self.no_pre:
            effs, oc = fire[o]
            for e in effs:
                if oc < cost[e]:
                    cost[e] = oc
                    sup[e] = o
                    push(heap, oc * n + e)
        pre_of, goal = self.pre_of, self.goal_fact
        if not stop_at_goal:
            goal = -1
        while heap:
            c, i = divmod(pop(heap), n)
            if c > cost[i]:
                continue
            if i == goal:
                break
            for o in pre_of[i]:
                u = unsat[o] - 1
                unsat[o] = u
                if use_max:
                    if c > acc[o]:
                        acc[o] = c
                else:
                    acc[o] += c
                if u == 0:
                    effs, oc = fire[o]
                    new = acc[o] + oc
                    for e in effs:
                        if new < cost[e]:
                            cost[e] = new
                            sup[e] = o
                            push(heap, new * n + e)
        return cost, sup

    def reference_explore(self, state: tuple, use_max: bool, stop_at_goal: bool = True):
        """Reference for `explore` (the textbook generalised Dijkstra over (cost, fact) pairs)."""
        cost = [INF] * self.n_facts
        sup = [-1] * self.n_facts
        unsat = list(self.npre)
        acc = [0] * len(self.pres)
        heap: list = []
        for var, val in enumerate(state):
            i = self.fid.get((var, val))
            if i is not None:
                cost[i] = 0
                heap.append((0, i))
        heapq.heapify(heap)

        def fire(o, base):
            new = base + self.costs[o]
            for e in self.effs[o]:
                if new < cost[e]:
                    cost[e] = new
                    sup[e] = o
                    heapq.heappush(heap, (new, e))

        for o in self.no_pre:
            fire(o, 0)
        while heap:
            c, i = heapq.heappop(heap)
            if c > cost[i]:
                continue
            if stop_at_goal and i == self.goal_fact:
                break
            for o in self.pre_of[i]:
                unsat[o] -= 1
                if use_max:
                    if c > acc[o]:
                        acc[o] = c
                else:
                    acc[o] += c
                if unsat[o] == 0:
                    fire(o, acc[o])
        return cost, sup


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
        return _relaxed_plan(rt, state, cost, sup)


def _relaxed_plan(rt: RelaxedTask, state: tuple, cost: list, sup: list) -> tuple[float, tuple[int, ...]]:
    """h_FF and the helpful actions from the supporters of an exploration."""
    if cost[rt.goal_fact] == INF:
        return INF, ()
    in_state = set(rt.state_facts(state))
    plan: set[int] = set()
    stack = [rt.goal_fact]
    seen = set()
    pres, n_real = rt.pres, rt.n_real
    while stack:
        f = stack.pop()
        if f in seen or f in in_state:
            continue
        seen.add(f)
        o = sup[f]
        if o < 0:
            continue
        if o < n_real:
            plan.add(o)
        stack.extend(pres[o])
    helpful = tuple(sorted(o for o in plan if in_state.issuperset(pres[o])))
    return float(len(plan)), helpful


def reference_hff(task: Task, state: tuple, relaxed: RelaxedTask | None = None) -> tuple[float, tuple[int, ...]]:
    """Reference for HFF.evaluate: the same relaxed plan over `reference_explore`."""
    rt = relaxed or RelaxedTask(task)
    cost, sup = rt.reference_explore(state, use_max=False)
    return _relaxed_plan(rt, state, cost, sup)


def _reference(task: Task, state: tuple, combine) -> float:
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


def reference_hmax(task: Task, state: tuple) -> float:
    return _reference(task, state, lambda xs: max(xs, default=0))


def reference_hadd(task: Task, state: tuple) -> float:
    return _reference(task, state, lambda xs: sum(xs))
