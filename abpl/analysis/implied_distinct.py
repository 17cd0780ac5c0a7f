"""Distinctness that functional properties imply: pairs a backend need not test.

A property has one value per object. If `leg[2].hole.attached_to == table_top.hole[1]` and
`leg[3].hole.attached_to == table_top.hole[0]` with the two holes distinct, then
`leg[2].hole != leg[3].hole`, hence `leg[2] != leg[3]` (one object has one sub-object
`hole`). In general a distinct pair (a, b) is implied when, for one path and one property,
the schema requires `a.path.p` and `b.path.p` to differ: `== X` and `== Y` with X and Y
known to differ (an object and None, two different constants, or the same path from two
roots known to differ), or `== X` and `!= X` with X one term. Known-to-differ pairs grow
to a fixpoint (holes distinct, so legs distinct, so anything those legs pin distinct).
`extra` adds pairs known to differ by other means (symbols fixed to different members).
IR only: pure functions from the schema to frozen results.
"""

from __future__ import annotations

from ..ir.model import Const, ObjTerm, PropTerm, Root, Schema


def _require(schema: Schema):
    """(root, path, prop, op, value term) for each condition `root.path.prop op value`."""
    for c in schema.pre:
        for a, v in ((c.left, c.right), (c.right, c.left)):
            if isinstance(a, PropTerm) and not isinstance(v, PropTerm):
                yield a.obj.root, a.obj.path, a.prop, c.op, v


def _differ(x, y, known: set) -> bool:
    if isinstance(x, Const) and isinstance(y, Const):
        return x.value != y.value
    if isinstance(x, Const) or isinstance(y, Const):
        other = y if isinstance(x, Const) else x
        return isinstance(other, ObjTerm)  # an object is never None, True or False
    return x.path == y.path and frozenset((x.root, y.root)) in known


def _same(x, y) -> bool:
    if isinstance(x, Const) and isinstance(y, Const):
        return x.value == y.value
    return isinstance(x, ObjTerm) and isinstance(y, ObjTerm) and (x.root, x.path) == (y.root, y.path)


def _closure(by_key: dict, base: set) -> set:
    known = set(base)
    changed = True
    while changed:
        changed = False
        for entries in by_key.values():
            for i, (ra, oa, va) in enumerate(entries):
                for rb, ob, vb in entries[i + 1:]:
                    pair = frozenset((ra, rb))
                    if ra == rb or pair in known:
                        continue
                    if (oa == ob == "==" and _differ(va, vb, known)) or \
                            ({oa, ob} == {"==", "!="} and _same(va, vb)):
                        known.add(pair)
                        changed = True
    return known


def implied_distinct(schema: Schema, extra: frozenset = frozenset()) -> frozenset[frozenset[Root]]:
    """Pairs of `schema.distinct` that need no test: each follows from `extra` and the pairs
    still tested. Decided greedily in the schema's order, every pair against the others
    still kept, so no two pairs are dropped on each other's account."""
    by_key: dict = {}
    for root, path, prop, op, v in _require(schema):
        by_key.setdefault((path, prop), []).append((root, op, v))
    kept = [frozenset(p) for p in schema.distinct if frozenset(p) not in extra]
    dropped: set = set()
    for pair in list(kept):
        rest = set(extra) | {p for p in kept if p != pair and p not in dropped}
        if pair in _closure(by_key, rest):
            dropped.add(pair)
    return frozenset(dropped)
