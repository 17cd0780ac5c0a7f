"""Binding a schema's roots against a view of facts, driven by its preconditions.

A *view* says which values each state variable may have (views.py). Instead of
enumerating the cross product of the roots (ir.evaluate.bindings), the search
picks at each step the unbound root with the fewest candidates; a precondition
`leg[2].hole.attached_to == table_top.hole[1]` whose right side is already bound
narrows leg[2] to the objects whose `hole.attached_to` holds that value (a
reverse index of the view), so joins cost what the facts allow.

Schema symmetry: elements of a group parameter (and symbols of one group)
that the schema treats alike give the same ground action in every order; the
search can keep one order only (`order` constraints, see analysis/schema_symmetry.py).
What is enumerated is a `Query` (default: every binding, in one order).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass

from ..analysis.structure import Structure
from ..ir.model import Program, Root
from .compiled import (WORLD_ROOT, CompiledSchema, Condition, ObjectAt, PropertyOf, Term, Value,  # noqa: F401
                       compile_schema)
from .views import RelaxedView, StateView  # noqa: F401  (re-exported: the binder's views)


@dataclass(frozen=True)
class Query:
    """Which bindings `Binder.bindings` enumerates.

    `partial`: roots bound beforehand (the bindings extending it); `every_order`: all
    orders of the roots that schema symmetry makes interchangeable (default: one order;
    a non-empty `partial` always gives every order). `defer_free`: bind the roots that no
    condition mentions (and that own no symbol) after the others — the same bindings, in
    another order, with less backtracking. With `first` (root indices), those roots are
    bound first; once they all are, `prune(bound)` may reject the partial binding, and
    only one completion of it is yielded (the relaxed heuristics need one achiever per
    new effect, not all)."""

    partial: Mapping[Root, int] | None = None
    every_order: bool = False
    first: frozenset[int] | None = None
    prune: Callable[[list], bool] | None = None
    defer_free: bool = False

    @staticmethod
    def extending(partial: Mapping[Root, int]) -> "Query":
        """Every binding that extends `partial`, in every order."""
        return Query(partial=partial, every_order=True)


EVERY = Query()


def _setup(cs: CompiledSchema, ordered: bool) -> tuple:
    """Per schema (cached on it): each root's conditions, distinctness and order constraints,
    the transitive closure of the order, and which roots are free (no condition, no symbol)."""
    cache = cs.__dict__.setdefault("_setup", {})
    hit = cache.get(ordered)
    if hit is not None:
        return hit
    n = len(cs.roots)
    order = cs.order if ordered else ()
    by_root_conds = [[c for c in cs.conds if i in c.roots] for i in range(n)]
    by_root_distinct = [[(a, b) for a, b in cs.distinct if i in (a, b)] for i in range(n)]
    by_root_order = [[(a, b) for a, b in order if i in (a, b)] for i in range(n)]
    # the order constraints are transitive: a root is above every root below it in a chain
    below = [set() for _ in range(n)]
    changed = bool(order)
    for a, b in order:
        below[b].add(a)
    while changed:
        changed = False
        for i in range(n):
            extra = set().union(*(below[j] for j in below[i])) - below[i] if below[i] else set()
            if extra:
                below[i] |= extra
                changed = True
    order_closure = [[(a, i) for a in sorted(below[i])] + [(i, b) for b in range(n) if i in below[b]]
                     for i in range(n)]
    owners = {so.owner.root for so in cs.sym_owner if so is not None and not isinstance(so.owner, Value)}
    free_root = [not by_root_conds[i] and i not in owners for i in range(n)]
    hit = cache[ordered] = (by_root_conds, by_root_distinct, by_root_order, order_closure, free_root)
    return hit


class Binder:
    """Finds the bindings of compiled schemas in a view (pure given its inputs)."""

    def __init__(self, program: Program, structure: Structure):
        self.program = program
        self.structure = structure
        self._var = program._var_index  # (object, prop) -> var
        self._members: dict = {}  # (owner, group, type) -> members of that type (static)

    # -- terms
    def obj_of(self, t: ObjectAt | PropertyOf, bound) -> int | None:
        root = t.root
        obj = 0 if root == WORLD_ROOT else bound[root]
        if obj is None:
            return None
        fixed = self.structure.fixed
        for name in t.path:
            obj = fixed[obj].get(name)
            if obj is None:
                return None
        return obj

    def var_of(self, t: PropertyOf, bound) -> int | None:
        obj = self.obj_of(t, bound)
        return None if obj is None else self._var.get((obj, t.prop))

    def values_of(self, t: Term, bound, view):
        if type(t) is Value:
            return (t.value,)
        if type(t) is ObjectAt:
            return (self.obj_of(t, bound),)
        var = self.var_of(t, bound)
        return () if var is None else view.values(var)

    def check(self, cond: Condition, bound, view) -> bool:
        lv = self.values_of(cond.left, bound, view)
        rv = self.values_of(cond.right, bound, view)
        if cond.op == "==":
            if len(lv) <= len(rv):
                return any(x in rv for x in lv)
            return any(x in lv for x in rv)
        return any(x != y for x in lv for y in rv)

    # -- candidates
    def candidates(self, cs: CompiledSchema, i: int, bound, view) -> tuple[int, ...] | None:
        """Candidates for root i given the bound roots, or None if not yet bindable."""
        base = cs.base[i]
        if base is None:
            so = cs.sym_owner[i]
            owner_t, group, type_name = so.owner, so.group, so.type
            if owner_t.root != WORLD_ROOT and bound[owner_t.root] is None:
                return None
            owner = self.obj_of(owner_t, bound)
            key = (owner, group, type_name)
            base = self._members.get(key)
            if base is None:
                members = () if owner is None else self.structure.groups[owner].get(group, ())
                objects = self.program.objects
                base = tuple(o for o in members if self.program.is_subtype(objects[o].type, type_name))
                self._members[key] = base
        if view.allowed is not None:  # a restricted view: only its objects may be bound
            fb = view.allowed_cache.get(id(base))
            if fb is None:
                keep = view.allowed
                fb = view.allowed_cache[id(base)] = tuple(o for o in base if o in keep)
            base = fb
        allowed = None
        for ci, mine, other in cs.props[i]:
            if any(bound[j] is None for j in cs.conds[ci].roots if j != i):
                continue
            ovals = self.values_of(other, bound, view)
            found = set()
            if type(mine) is ObjectAt:
                for v in ovals:
                    if isinstance(v, int) and not isinstance(v, bool):
                        x = self.structure.up(v, mine.path)
                        if x is not None:
                            found.add(x)
            else:
                cache = getattr(view, "up_cache", None)
                for v in ovals:
                    hs = view.holders(mine.prop, v)
                    if cache is not None:
                        key = (mine.prop, v, mine.path)
                        hit = cache.get(key)
                        if hit is None or hit[0] != len(hs):  # holder sets only grow: same size, same set
                            up = self.structure.up
                            hit = (len(hs), frozenset(x for x in (up(o, mine.path) for o in hs) if x is not None))
                            cache[key] = hit
                        found |= hit[1]
                        continue
                    for o in hs:
                        x = self.structure.up(o, mine.path)
                        if x is not None:
                            found.add(x)
            allowed = found if allowed is None else (allowed & found)
            if not allowed:
                return ()
        if allowed is None:
            return base
        if len(allowed) < len(base):
            bset = set(base)
            return tuple(sorted(x for x in allowed if x in bset))
        return tuple(x for x in base if x in allowed)

    def bindings(self, cs: CompiledSchema, view, query: Query = EVERY) -> Iterator[tuple]:
        """The bindings (tuples aligned with cs.roots) satisfying the preconditions in view
        that `query` asks for (default: all of them, one order of symmetric roots)."""
        partial, first, prune, defer_free = query.partial, query.first, query.prune, query.defer_free
        n = len(cs.roots)
        bound: list = [None] * n
        if partial:
            for r, o in partial.items():
                if r in cs.index:
                    bound[cs.index[r]] = o
        # conditions fully bound by the partial binding are checked up front
        pre_bound = {i for i in range(n) if bound[i] is not None}
        for cond in cs.conds:
            if cond.roots <= pre_bound and not self.check(cond, bound, view):
                return
        for a, b in cs.distinct:
            if a in pre_bound and b in pre_bound and bound[a] == bound[b]:
                return
        order = cs.order if not query.every_order and not partial else ()
        by_root_conds, by_root_distinct, by_root_order, order_closure, free_root = _setup(cs, bool(order))
        # static candidate set for symbols whose owner is the world is computed lazily by candidates()

        def ok(i: int) -> bool:
            o = bound[i]
            for a, b in by_root_distinct[i]:
                other = bound[b if a == i else a]
                if other is not None and other == o:
                    return False
            for a, b in by_root_order[i]:
                if bound[a] is not None and bound[b] is not None and not bound[a] < bound[b]:
                    return False
            for cond in by_root_conds[i]:
                if all(bound[j] is not None for j in cond.roots) and not self.check(cond, bound, view):
                    return False
            return True

        def filtered(i: int, c: tuple) -> tuple:
            lo, hi, used = None, None, None
            for a, b in order_closure[i]:
                if a == i and bound[b] is not None:
                    hi = bound[b] if hi is None else min(hi, bound[b])
                elif b == i and bound[a] is not None:
                    lo = bound[a] if lo is None else max(lo, bound[a])
            for a, b in by_root_distinct[i]:
                other = bound[b if a == i else a]
                if other is not None:
                    used = {other} if used is None else used | {other}
            if lo is None and hi is None and used is None:
                return c
            return tuple(o for o in c if (lo is None or o > lo) and (hi is None or o < hi)
                         and (used is None or o not in used))

        def rec(left: int, completing: bool = False) -> Iterator[tuple]:
            if first is not None and not completing and all(bound[i] is not None for i in first):
                if prune is not None and prune(bound):
                    return
                completion = rec(left, True)
                try:
                    for b in completion:
                        yield b
                        return
                finally:
                    completion.close()  # unbinds the roots the abandoned completion bound
                return
            if left == 0:
                yield tuple(bound)
                return
            best, best_c = -1, None
            cands: dict = {}
            scope = range(n)
            if first is not None and not completing:
                pending = [i for i in first if bound[i] is None]
                if any(self.candidates(cs, i, bound, view) is not None for i in pending):
                    scope = pending
            for i in scope:
                if bound[i] is not None:
                    continue
                c = self.candidates(cs, i, bound, view)
                if c is None:
                    continue
                c = filtered(i, c)
                cands[i] = c
                if not c:
                    return
                if defer_free and free_root[i] and best_c is not None and not free_root[best]:
                    continue
                if best_c is None or len(c) < len(best_c) or (defer_free and free_root[best] and not free_root[i]):
                    best, best_c = i, c
            if best_c is None:
                return
            for f in cs.families:  # pigeonhole: the unbound members of a family need as many objects
                open_ = [i for i in f if bound[i] is None]
                if len(open_) > 1 and all(i in cands for i in open_):
                    union: set = set()
                    for i in open_:
                        union.update(cands[i])
                    if len(union) < len(open_):
                        return
            try:
                for o in best_c:
                    bound[best] = o
                    if ok(best):
                        yield from rec(left - 1, completing)
            finally:  # also when a caller abandons the enumeration (one completion per `first` binding)
                bound[best] = None

        yield from rec(n - len(pre_bound))
