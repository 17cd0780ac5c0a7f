"""Which roots of a schema its conditions, effects and symbol owners mention (a helper of the
parameter analyses: unused_roots, determined_roots)."""

from __future__ import annotations

from ..ir.model import Const, ObjTerm, PropTerm, Root, Schema


def term_root(t) -> Root | None:
    if isinstance(t, Const):
        return None
    if isinstance(t, ObjTerm):
        return t.root
    assert isinstance(t, PropTerm)
    return t.obj.root


def object_terms(schema: Schema):
    """Every object term the schema mentions (in conditions, effects and symbol owners), with
    whether it is only the owner of a property read or written (`leg.hole` in `leg.hole.x`)."""
    for c in schema.pre:
        for t in (c.left, c.right):
            if isinstance(t, PropTerm):
                yield t.obj, True
            elif isinstance(t, ObjTerm):
                yield t, False
    for e in getattr(schema, "post", ()):
        yield e.target.obj, True
        if isinstance(e.value, PropTerm):
            yield e.value.obj, True
        elif isinstance(e.value, ObjTerm):
            yield e.value, False
    for s in schema.symbols:
        yield s.owner, False


def mentioned_roots(schema: Schema) -> frozenset[Root]:
    return frozenset(t.root for t, _ in object_terms(schema))
