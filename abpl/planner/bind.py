"""Binding a schema's roots against a view of facts, driven by its preconditions.

A *view* says which values each state variable may have: exactly one in a
concrete state (`StateView`), a set in relaxed reachability (`RelaxedView`).
Instead of enumerating the cross product of the roots (ir.evaluate.bindings),
the search picks at each step the unbound root with the fewest candidates; a
precondition `leg[2].hole.attached_to == table_top.hole[1]` whose right side is
already bound narrows leg[2] to the objects whose `hole.attached_to` holds that
value (a reverse index of the view), so joins cost what the facts allow.

Schema symmetry: elements of a group parameter (and symbols of one group)
that the schema treats alike give the same ground action in every order; the
search can keep one order only (`order` constraints, see analysis/schema_symmetry.py).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from ..analysis.structure import Structure
from ..ir.model import Const, ObjTerm, Program, PropTerm, Root, Schema
from ..analysis.schema_symmetry import order_constraints

WORLD_ROOT = -1


class StateView:
    """A concrete state: one value per variable, with a lazily built reverse index."""

    __slots__ = ("state", "_program", "_rev", "up_cache", "allowed", "allowed_cache")

    def __init__(self, program: Program, state: tuple, allowed=None):
        self.state = state
        self._program = program
        self._rev = None
        self.up_cache: dict = {}
        self.allowed = allowed  # when a set: roots bind only these objects (see quotient.py)
        self.allowed_cache: dict = {}

    def values(self, var: int):
        return (self.state[var],)

    def holders(self, prop: str, value) -> Iterable[int]:
        if self._rev is None:
            rev: dict = {}
            state, allowed = self.state, self.allowed
            for v in self._program.variables:
                if allowed is None or v.object in allowed:  # a restricted view binds only its objects
                    rev.setdefault((v.prop, state[v.id]), []).append(v.object)
            self._rev = rev
        return self._rev.get((prop, value), ())


class RelaxedView:
    """Relaxed reachability: every variable may hold any value reached so far."""

    allowed = None  # roots bind any object (see quotient.py for a restricted view)

    def __init__(self, program: Program, state: tuple):
        self._program = program
        self.sets: list[set] = [{v} for v in state]
        self.rev: dict = {}
        self.up_cache: dict = {}  # (prop, value, path) -> (size of the holder set, owners); sets only grow
        for v in program.variables:
            self.rev.setdefault((v.prop, state[v.id]), set()).add(v.object)

    def values(self, var: int):
        return self.sets[var]

    def holders(self, prop: str, value) -> Iterable[int]:
        return self.rev.get((prop, value), ())

    def add(self, var: int, value) -> bool:
        s = self.sets[var]
        if value in s:
            return False
        s.add(value)
        v = self._program.variables[var]
        self.rev.setdefault((v.prop, value), set()).add(v.object)
        return True


# compiled terms: ("c", value) | ("o", root, path) | ("p", root, path, prop)
def _compile_term(term, index: dict[Root, int]):
    if isinstance(term, Const):
        return ("c", term.value)
    if isinstance(term, ObjTerm):
        r = WORLD_ROOT if term.root.kind == "world" else index[term.root]
        return ("o", r, term.path)
    r = WORLD_ROOT if term.obj.root.kind == "world" else index[term.obj.root]
    return ("p", r, term.obj.path, term.prop)


def _term_roots(t) -> frozenset:
    if t[0] == "c" or t[1] == WORLD_ROOT:
        return frozenset()
    return frozenset((t[1],))


@dataclass(frozen=True)
class CompiledSchema:
    schema: Schema
    roots: tuple[Root, ...]
    index: dict
    conds: tuple  # (op, left, right, roots frozenset)
    base: tuple  # per root: tuple of candidate objects (params), or None (symbols)
    sym_owner: tuple  # per root: (owner term, group, type) for symbols, else None
    distinct: tuple  # (i, j)
    order: tuple  # (i, j): binding[i] < binding[j] (schema symmetry)
    props: tuple  # per root: ((cond, term of this root, other term), …) for '==' narrowing
    families: tuple  # tuples of root indices that must all be distinct (a group parameter, a symbol group)


def compile_schema(program: Program, schema: Schema) -> CompiledSchema:
    roots = schema.roots()
    index = {r: i for i, r in enumerate(roots)}
    conds = []
    for c in schema.pre:
        left, right = _compile_term(c.left, index), _compile_term(c.right, index)
        conds.append((c.op, left, right, _term_roots(left) | _term_roots(right)))
    base, sym_owner = [], []
    for r in roots:
        if r.kind == "param":
            base.append(program.objects_of_type(schema.params[r.index].type))
            sym_owner.append(None)
        else:
            s = schema.symbols[r.index]
            base.append(None)
            sym_owner.append((_compile_term(s.owner, index), s.group, s.type))
    props = [[] for _ in roots]
    for ci, (op, left, right, _) in enumerate(conds):
        if op != "==":
            continue
        for mine, other in ((left, right), (right, left)):
            # narrowing reads the other side's value before this root is bound, so that side
            # must not depend on it (`p.at == p` is checked once p is bound, not narrowed)
            if mine[0] != "c" and mine[1] != WORLD_ROOT and mine[1] not in _term_roots(other):
                props[mine[1]].append((ci, mine, other))
    distinct = tuple((index[a], index[b]) for a, b in schema.distinct if a in index and b in index)
    order = tuple((index[a], index[b]) for a, b in order_constraints(schema))
    fam: dict = {}
    for i, r in enumerate(roots):
        if r.kind == "param" and r.element is not None:
            fam.setdefault(("p", r.index), []).append(i)
        elif r.kind == "symbol":
            fam.setdefault(("s", repr(sym_owner[i])), []).append(i)
    dset = set(distinct) | {(b, a) for a, b in distinct}
    families = tuple(tuple(f) for f in fam.values()
                     if len(f) > 1 and all((a, b) in dset for a in f for b in f if a != b))
    return CompiledSchema(schema, roots, index, tuple(conds), tuple(base), tuple(sym_owner), distinct,
                          order, tuple(tuple(p) for p in props), families)


def _setup(cs: CompiledSchema, ordered: bool) -> tuple:
    """Per schema (cached on it): each root's conditions, distinctness and order constraints,
    the transitive closure of the order, and which roots are free (no condition, no symbol)."""
    cache = cs.__dict__.setdefault("_setup", {})
    hit = cache.get(ordered)
    if hit is not None:
        return hit
    n = len(cs.roots)
    order = cs.order if ordered else ()
    by_root_conds = [[c for c in cs.conds if i in c[3]] for i in range(n)]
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
    owners = {so[0][1] for so in cs.sym_owner if so is not None and so[0][0] != "c"}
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
    def obj_of(self, t, bound) -> int | None:
        obj = 0 if t[1] == WORLD_ROOT else bound[t[1]]
        if obj is None:
            return None
        fixed = self.structure.fixed
        for name in t[2]:
            obj = fixed[obj].get(name)
            if obj is None:
                return None
        return obj

    def var_of(self, t, bound) -> int | None:
        obj = self.obj_of(t, bound)
        return None if obj is None else self._var.get((obj, t[3]))

    def values_of(self, t, bound, view):
        if t[0] == "c":
            return (t[1],)
        if t[0] == "o":
            return (self.obj_of(t, bound),)
        var = self.var_of(t, bound)
        return () if var is None else view.values(var)

    def check(self, cond, bound, view) -> bool:
        op, left, right, _ = cond
        lv = self.values_of(left, bound, view)
        rv = self.values_of(right, bound, view)
        if op == "==":
            if len(lv) <= len(rv):
                return any(x in rv for x in lv)
            return any(x in lv for x in rv)
        return any(x != y for x in lv for y in rv)

    # -- candidates
    def candidates(self, cs: CompiledSchema, i: int, bound, view) -> tuple[int, ...] | None:
        """Candidates for root i given the bound roots, or None if not yet bindable."""
        base = cs.base[i]
        if base is None:
            owner_t, group, type_name = cs.sym_owner[i]
            if owner_t[1] != WORLD_ROOT and bound[owner_t[1]] is None:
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
            if any(bound[j] is None for j in cs.conds[ci][3] if j != i):
                continue
            ovals = self.values_of(other, bound, view)
            found = set()
            if mine[0] == "o":
                for v in ovals:
                    if isinstance(v, int) and not isinstance(v, bool):
                        x = self.structure.up(v, mine[2])
                        if x is not None:
                            found.add(x)
            else:
                cache = getattr(view, "up_cache", None)
                for v in ovals:
                    hs = view.holders(mine[3], v)
                    if cache is not None:
                        key = (mine[3], v, mine[2])
                        hit = cache.get(key)
                        if hit is None or hit[0] != len(hs):  # holder sets only grow: same size, same set
                            up = self.structure.up
                            hit = (len(hs), frozenset(x for x in (up(o, mine[2]) for o in hs) if x is not None))
                            cache[key] = hit
                        found |= hit[1]
                        continue
                    for o in hs:
                        x = self.structure.up(o, mine[2])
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

    def bindings(self, cs: CompiledSchema, view, partial: dict[Root, int] | None = None,
                 use_order: bool = True, first: frozenset | None = None, prune=None,
                 defer_free: bool = False) -> Iterator[tuple]:
        """Every binding (a tuple aligned with cs.roots) satisfying the preconditions in view.

        `defer_free`: bind the roots that no condition mentions (and that own no symbol)
        after the others; the same bindings, in another order, with less backtracking.

        With `first` (root indices), those roots are bound first; once they all are,
        `prune(bound)` may reject the partial binding, and only one completion of it
        is yielded (the relaxed heuristics need one achiever per new effect, not all)."""
        n = len(cs.roots)
        bound: list = [None] * n
        if partial:
            for r, o in partial.items():
                if r in cs.index:
                    bound[cs.index[r]] = o
        # conditions fully bound by the partial binding are checked up front
        pre_bound = {i for i in range(n) if bound[i] is not None}
        for cond in cs.conds:
            if cond[3] <= pre_bound and not self.check(cond, bound, view):
                return
        for a, b in cs.distinct:
            if a in pre_bound and b in pre_bound and bound[a] == bound[b]:
                return
        order = cs.order if use_order and not partial else ()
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
                if all(bound[j] is not None for j in cond[3]) and not self.check(cond, bound, view):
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
