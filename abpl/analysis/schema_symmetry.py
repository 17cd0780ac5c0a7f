"""Symmetries of one schema: root permutations that map its conditions and effects onto themselves.

If swapping elements i and i+1 of a group parameter (possibly together with two
symbols of one group) leaves the schema unchanged, every binding has a twin
with those two objects swapped that yields the same ground action, so the
binder may require `binding[p[i]] < binding[p[i+1]]`. The transpositions found
for one group parameter generate a symmetric group on its elements, for which
these ordering constraints are the classic lex-leader constraints; symbols are
ordered only in groups that no parameter swap moves.
"""

from __future__ import annotations

from ..ir.model import Action, Const, ObjTerm, PropTerm, Root, Schema


def _term(t, m: dict):
    if isinstance(t, Const):
        return ("c", t.value)
    if isinstance(t, ObjTerm):
        return ("o", m.get(t.root, t.root), t.path)
    assert isinstance(t, PropTerm)
    return ("p", m.get(t.obj.root, t.obj.root), t.obj.path, t.prop)


def signature(schema: Schema, m: dict) -> frozenset:
    """The schema as a set of facts about its roots, renamed by m."""
    out = set()
    for c in schema.pre:
        sides = sorted((_term(c.left, m), _term(c.right, m)), key=repr)
        out.add(("pre", c.op, tuple(sides)))
    for e in getattr(schema, "post", ()):
        out.add(("post", _term(e.target, m), _term(e.value, m)))
    for s in schema.symbols:
        r = Root.symbol(s.id)
        out.add(("sym", m.get(r, r), _term(s.owner, m), s.group, s.type))
    for a, b in schema.distinct:
        out.add(("distinct", frozenset((m.get(a, a), m.get(b, b)))))
    return frozenset(out)


class Swaps:
    """Whether a renaming of roots maps the schema onto itself, touching only what it moves:
    a fact about a moved root stays about a moved root, so the signature is unchanged
    exactly when the facts about the moved roots are (same answer as comparing
    `signature(schema, m)` with `signature(schema, {})`, in time linear in those facts)."""

    def __init__(self, schema: Schema):
        self.items: list = []  # (kind, object)
        by_root: dict = {}
        for c in schema.pre:
            self._add(("pre", c), (c.left, c.right), by_root)
        for e in getattr(schema, "post", ()):
            self._add(("post", e), (e.target, e.value), by_root)
        for sy in schema.symbols:
            i = self._add(("sym", sy), (sy.owner,), by_root)
            by_root.setdefault(Root.symbol(sy.id), set()).add(i)
        # root -> the roots it must differ from (distinctness, as neighbours), as numbers
        self.number: dict = {}
        number = self.number.setdefault
        self.differ: dict = {}
        for a, b in schema.distinct:
            i, j = number(a, len(self.number)), number(b, len(self.number))
            self.differ.setdefault(i, set()).add(j)
            self.differ.setdefault(j, set()).add(i)
        self.by_root = by_root
        self.base = [self._entry(i, {}) for i in range(len(self.items))]

    def _add(self, item, terms, by_root) -> int:
        i = len(self.items)
        self.items.append(item)
        for t in terms:
            root = _root(t)
            if root is not None:
                by_root.setdefault(root, set()).add(i)
        return i

    def _entry(self, i: int, m: dict):
        kind, x = self.items[i]
        if kind == "pre":
            return ("pre", x.op, tuple(sorted((_term(x.left, m), _term(x.right, m)), key=repr)))
        if kind == "post":
            return ("post", _term(x.target, m), _term(x.value, m))
        r = Root.symbol(x.id)
        return ("sym", m.get(r, r), _term(x.owner, m), x.group, x.type)

    def fixes(self, m: dict) -> bool:
        # distinctness pairs map onto themselves iff each moved root's neighbours map onto
        # its image's neighbours (pairs without a moved root stay as they are); m permutes
        # its keys M, so that holds iff the neighbours outside M agree (their symmetric
        # difference lies in M) and m maps the neighbours inside M onto the image's: set
        # operations, not a renamed copy of every neighbour set (a group parameter of 1,000
        # elements has 999 neighbours per element)
        empty: set = set()
        number = self.number
        # m on numbers (a root in no distinct pair is in no neighbour set: any unused number)
        mn = {number.get(r, -1 - 2 * k): number.get(img, -2 - 2 * k) for k, (r, img) in enumerate(m.items())}
        moved = set(mn)
        for r, img in m.items():
            dr, di = self.differ.get(number.get(r), empty), self.differ.get(number.get(img), empty)
            if len(dr) != len(di) or not (dr ^ di) <= moved or {mn[y] for y in dr & moved} != di & moved:
                return False
        touched = set()
        for r in m:
            touched |= self.by_root.get(r, set())
        return ({self._entry(i, m) for i in touched} == {self.base[i] for i in touched})


def _root(t):
    if isinstance(t, Const):
        return None
    if isinstance(t, ObjTerm):
        return t.root
    return t.obj.root


def order_constraints(schema: Schema) -> tuple[tuple[Root, Root], ...]:
    return _order_constraints(schema, Swaps(schema).fixes)


def reference_order_constraints(schema: Schema) -> tuple[tuple[Root, Root], ...]:
    """The same, comparing whole signatures (the plain definition, for differential tests)."""
    base = signature(schema, {})
    return _order_constraints(schema, lambda m: signature(schema, m) == base)


def _order_constraints(schema: Schema, fixes) -> tuple[tuple[Root, Root], ...]:
    out: list[tuple[Root, Root]] = []
    moved_groups: set = set()
    by_group: dict = {}
    for s in schema.symbols:
        by_group.setdefault((repr(_term(s.owner, {})), s.group, s.type), []).append(Root.symbol(s.id))
    sym_pairs = [(a, b) for g in by_group.values() for i, a in enumerate(g) for b in g[i + 1:]]
    group_of = {r: k for k, g in by_group.items() for r in g}
    for pi, p in enumerate(schema.params):
        if p.size is None:
            continue
        for i in range(p.size - 1):
            a, b = Root.param(pi, i), Root.param(pi, i + 1)
            swap = {a: b, b: a}
            if fixes(swap):
                out.append((a, b))
                continue
            for s, t in sym_pairs:
                swap2 = {a: b, b: a, s: t, t: s}
                if fixes(swap2):
                    out.append((a, b))
                    moved_groups.add(group_of[s])
                    break
    for key, g in by_group.items():
        if key in moved_groups:
            continue
        for a, b in zip(g, g[1:]):
            if fixes({a: b, b: a}):
                out.append((a, b))
    return tuple(out)
