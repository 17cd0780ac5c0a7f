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


def order_constraints(schema: Schema) -> tuple[tuple[Root, Root], ...]:
    base = signature(schema, {})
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
            if signature(schema, swap) == base:
                out.append((a, b))
                continue
            for s, t in sym_pairs:
                swap2 = {a: b, b: a, s: t, t: s}
                if signature(schema, swap2) == base:
                    out.append((a, b))
                    moved_groups.add(group_of[s])
                    break
    for key, g in by_group.items():
        if key in moved_groups:
            continue
        for a, b in zip(g, g[1:]):
            if signature(schema, {a: b, b: a}) == base:
                out.append((a, b))
    return tuple(out)
