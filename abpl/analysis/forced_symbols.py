"""Symbolic indices whose binding is forced up to order, and fixed where the schema allows.

`flip_table` reads `table_top.hole[0..3]`: four pairwise distinct symbols over a group of
exactly four members. Every binding gives them all four holes, in some order: the choice
is only the order (*forced*). When, in addition, every adjacent transposition of the
family, combined with at most two transpositions of other roots (`leg[2] <-> leg[3]`
for `hole[0] <-> hole[1]`), maps the schema onto itself (schema_symmetry.Swaps), any
binding can be renamed into one where the symbols take the members in a canonical
order, giving the same ground action (*fixable*): a backend may then bind symbol k of
the family to member k of its owner's group, and no longer enumerates the orders.

`canonical_binding` performs that renaming on a binding (bubble sort with the
compensating swaps), for writing a plan in the fixed form. The compensations never move
a symbol of a forced family, so sorting one family never unsorts another.
IR only: pure functions from the program to frozen results.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from ..ir.evaluate import eval_obj
from ..ir.model import ObjTerm, Program, Root, Schema
from .schema_symmetry import Swaps


@dataclass(frozen=True)
class ForcedFamily:
    symbols: tuple[Root, ...]  # ordered by the index written (`hole[0]` before `hole[1]`)
    owner: ObjTerm
    group: str
    # per adjacent pair (symbols[i], symbols[i+1]): a renaming (pairs of roots, the pair itself
    # included) that maps the schema onto itself; None when the family is forced but not fixable
    compensations: tuple[tuple[tuple[Root, Root], ...], ...] | None

    @property
    def fixable(self) -> bool:
        return self.compensations is not None

    def position(self, root: Root) -> int:
        """The member (index into the owner's group) the symbol takes in the fixed form."""
        return self.symbols.index(root)


def _family_key(schema: Schema, s) -> tuple:
    return (repr((s.owner.root, s.owner.path)), s.group)


def _owners(program: Program, owner: ObjTerm) -> tuple[int, ...]:
    if owner.root.kind == "world":
        o = eval_obj(program, owner, {})
        return () if o is None else (o,)
    return program.objects_of_type(owner.type)


def forced_families(program: Program, schema: Schema) -> tuple[ForcedFamily, ...]:
    """The forced symbol families of a schema, each with its compensations if fixable."""
    groups: dict = {}
    for s in schema.symbols:
        groups.setdefault(_family_key(schema, s), []).append(s)
    distinct = {frozenset(p) for p in schema.distinct}
    forced = []
    for syms in groups.values():
        s0 = syms[0]
        roots = [Root.symbol(s.id) for s in sorted(syms, key=lambda s: (s.index, s.id))]
        if not all(frozenset((a, b)) in distinct for a, b in itertools.combinations(roots, 2)):
            continue
        owners = _owners(program, s0.owner)
        if not owners:
            continue
        ok = True
        for o in owners:
            m = program.objects[o].member(s0.group)
            if m is None or not m.is_group or len(m.objects) != len(roots) or not all(
                    program.is_subtype(program.objects[x].type, s.type) for x in m.objects for s in syms):
                ok = False
                break
        if ok:
            forced.append((tuple(roots), s0.owner, s0.group))
    in_forced = {r for roots, _, _ in forced for r in roots}
    movable = _movable_families(schema, in_forced)
    swaps = Swaps(schema)
    out = []
    for roots, owner, group in forced:
        comps = []
        for a, b in zip(roots, roots[1:]):
            c = _compensation(swaps, a, b, movable)
            if c is None:
                comps = None
                break
            comps.append(c)
        out.append(ForcedFamily(roots, owner, group, None if comps is None else tuple(comps)))
    return tuple(out)


def _movable_families(schema: Schema, exclude: set) -> list[list[Root]]:
    fams: list[list[Root]] = []
    for pi, p in enumerate(schema.params):
        if p.size is not None:
            fams.append([Root.param(pi, k) for k in range(p.size)])
    by: dict = {}
    for s in schema.symbols:
        r = Root.symbol(s.id)
        if r not in exclude:
            by.setdefault(_family_key(schema, s), []).append(r)
    fams.extend(by.values())
    return [f for f in fams if len(f) > 1]


def _compensation(swaps: Swaps, a: Root, b: Root, families: list[list[Root]]):
    base = {a: b, b: a}
    if swaps.fixes(base):
        return ((a, b),)
    trans = [(fi, x, y) for fi, f in enumerate(families) for x, y in itertools.combinations(f, 2)]
    for _, x, y in trans:
        if swaps.fixes({**base, x: y, y: x}):
            return ((a, b), (x, y))
    for (f1, x1, y1), (f2, x2, y2) in itertools.combinations(trans, 2):
        if {x1, y1} & {x2, y2}:
            continue
        if swaps.fixes({**base, x1: y1, y1: x1, x2: y2, y2: x2}):
            return ((a, b), (x1, y1), (x2, y2))
    return None


def canonical_binding(program: Program, families: tuple[ForcedFamily, ...], binding: dict) -> dict:
    """A binding giving the same ground action in which every fixable family's symbol k holds
    member k of its owner's group (the binding must be complete for the family's roots)."""
    b = dict(binding)
    for fam in families:
        if not fam.fixable:
            continue
        owner = program.objects[eval_obj(program, fam.owner, b)]
        rank = {o: i for i, o in enumerate(owner.member(fam.group).objects)}
        changed = True
        while changed:
            changed = False
            for i, m in enumerate(fam.compensations):
                a, c = fam.symbols[i], fam.symbols[i + 1]
                if rank[b[a]] > rank[b[c]]:
                    old = dict(b)
                    for x, y in m:
                        b[x], b[y] = old[y], old[x]
                    changed = True
    return b


def fixed_members(program: Program, fam: ForcedFamily, binding: dict) -> dict[Root, int]:
    """The members the fixed form gives the family's symbols, once their owner is bound."""
    owner = program.objects[eval_obj(program, fam.owner, binding)]
    return dict(zip(fam.symbols, owner.member(fam.group).objects))
