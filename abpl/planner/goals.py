"""Grounding the goals: each goal's ground alternatives (precondition facts) in a relaxed view.

The general route binds a goal like an action (bind.Binder); a fast route covers the
common goal shape (a group parameter under schema symmetry, conditions on one root
each) without the general binder, when the answer's order cannot matter.
"""

from __future__ import annotations

import itertools

from ..ir.model import Program
from .bind import Binder
from .instantiate import CompiledAction, GroundingTooLarge, compile_action, instantiate


def _chain(component: list[int], order: tuple) -> list[int] | None:
    """The roots of a component in the order of a chain a < b < c … covering it, if its
    order constraints are one."""
    succ, pred = {}, {}
    cset = set(component)
    for a, b in order:
        if a in cset:
            if a in succ or b in pred:
                return None
            succ[a], pred[b] = b, a
    if len(succ) != len(component) - 1:
        return None
    heads = [r for r in component if r not in pred]
    if len(heads) != 1:
        return None
    out = [heads[0]]
    while out[-1] in succ:
        out.append(succ[out[-1]])
    return out if len(out) == len(component) else None


def _increasing(domains: list[tuple], budget: int) -> list[tuple] | None:
    """Every x0 < x1 < … with x_j in domains[j] (sorted), or None above budget. Each value tried
    is at most the latest one that still leaves room for the rest, so no branch fails."""
    m = len(domains)
    latest = [None] * m
    nxt = None
    for j in range(m - 1, -1, -1):
        cands = [v for v in domains[j] if nxt is None or v < nxt]
        if not cands:
            return []
        latest[j] = nxt = cands[-1]
    out: list[tuple] = []
    seq: list = []

    def rec(j: int, lo) -> bool:
        if j == m:
            out.append(tuple(seq))
            return len(out) <= budget
        for v in domains[j]:
            if lo is not None and v <= lo:
                continue
            if v > latest[j]:
                break
            seq.append(v)
            ok = rec(j + 1, v)
            seq.pop()
            if not ok:
                return False
        return True

    if m > 500:
        return None
    return out if rec(0, None) else None


def _simple_goal_alternatives(binder: Binder, ca: CompiledAction, view, limit: int | None,
                              budget: int = 4096) -> tuple | None:
    """The ground alternatives of a goal without the general binder, when that is easy and the
    answer's order cannot matter; None: use the binder.

    Easy: every root is a parameter, every condition mentions at most one root, and the
    roots tied by `distinct` / order constraints form chains r0 < r1 < … (a group parameter
    under schema symmetry), so the bindings are increasing sequences over per-root candidate
    sets. The binder enumerates the same bindings (the differential tests check it) in
    another order, so the answer is used only when it has at most one alternative."""
    cs = ca.cs
    n = len(cs.roots)
    if any(b is None for b in cs.base) or any(a == b for a, b in cs.distinct):
        return None
    bound: list = [None] * n
    unary: list[list] = [[] for _ in range(n)]
    for cond in cs.conds:
        roots = cond.roots
        if len(roots) > 1:
            return None
        if not roots:
            if not binder.check(cond, bound, view):
                return ()
            continue
        (r,) = roots
        unary[r].append(cond)
    domains = []
    for i in range(n):
        d = []
        for o in cs.base[i]:
            bound[i] = o
            if all(binder.check(c, bound, view) for c in unary[i]):
                d.append(o)
        bound[i] = None
        domains.append(tuple(sorted(d)))
    # components of the constraint graph (distinct and order pairs)
    parent = list(range(n))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in tuple(cs.distinct) + tuple(cs.order):
        parent[find(a)] = find(b)
    comps: dict = {}
    for i in range(n):
        comps.setdefault(find(i), []).append(i)
    per_comp = []  # (roots in chain order, their value tuples)
    for comp in comps.values():
        if len(comp) == 1:
            (r,) = comp
            if any(a == b for a, b in cs.order):  # r < r
                return None
            per_comp.append(([r], [(o,) for o in domains[r]]))
            continue
        chain = _chain(comp, cs.order)
        if chain is None:
            return None
        cset = set(comp)
        dset = {frozenset(p) for p in cs.distinct if p[0] in cset}
        if any(len(p) < 2 for p in dset):
            return ()  # a root distinct from itself
        seqs = _increasing([domains[r] for r in chain], budget)
        if seqs is None:
            return None
        per_comp.append((chain, seqs))
    total = 1
    for _, seqs in per_comp:
        total *= len(seqs)
    if total > budget:
        return None
    alts: dict[tuple, None] = {}
    b = [None] * n
    for combo in itertools.product(*(seqs for _, seqs in per_comp)):
        for (chain, _), values in zip(per_comp, combo):
            for r, v in zip(chain, values):
                b[r] = v
        for pre, _ in instantiate(binder, ca, tuple(b), view, limit):
            alts[pre] = None
            if len(alts) > 1:
                return None
    if limit is not None and len(alts) > limit:
        raise GroundingTooLarge(f"goal {cs.schema.name} has more than {limit} ground forms")
    return tuple(alts)


def ground_goals(program: Program, binder: Binder, view, max_alternatives: int | None = None):
    out = []
    for goal in program.goals:
        ca = compile_action(program, goal)
        fast = _simple_goal_alternatives(binder, ca, view, max_alternatives)
        if fast is not None:
            out.append(fast)
            continue
        out.append(_goal_alternatives(binder, ca, view, max_alternatives))
    return tuple(out)


def _goal_alternatives(binder: Binder, ca: CompiledAction, view, max_alternatives: int | None) -> tuple:
    """The ground alternatives of a goal in the binder's order (the reference for the fast path)."""
    alts: dict[tuple, None] = {}
    for b in binder.bindings(ca.cs, view):
        for pre, _ in instantiate(binder, ca, b, view, max_alternatives):
            alts[pre] = None
            if max_alternatives is not None and len(alts) > max_alternatives:
                raise GroundingTooLarge(f"goal {ca.cs.schema.name} has more than {max_alternatives} ground forms")
    return tuple(alts)


def reference_ground_goals(program: Program, binder: Binder, view, max_alternatives: int | None = None):
    """Reference for ground_goals: every goal through the binder."""
    return tuple(_goal_alternatives(binder, compile_action(program, g), view, max_alternatives)
                 for g in program.goals)
