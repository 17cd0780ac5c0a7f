"""The conditions and effects an attach or fasten adds to keep the hole hierarchy (ikeabot.preplan.blocks).

A mating kind of the blueprint joins a hole of part `a` (installed) with a hole of part `b` (held,
for an attach: nothing of it is attached yet; installed, for a fasten). What it *links* depends on
whether one of them is a connector:

- neither: it links a's block with b's block;
- b (or a) a connector whose other end is free: nothing is linked yet; the connector records the
  block its hole joined (``dowel.on_side = side.block[0]``) and must not have joined a part of that
  type already (``dowel.on_side == None``);
- a connector whose other end is on a part ``y`` (a parameter of the action, bound by the
  connector's record ``dowel.on_shelf == shelf.block[0]``): it links the other part's block with
  y's block.

A link between blocks P (of part p) and Q (of part q) is either the blocks' first, which needs
``P.partner == None`` and ``Q.partner == None``, every other block of p not reaching q and every
other block of q not reaching p (nothing reaches a held part: not checked), and sets the two
partners; or a later one, which needs
``P.partner == q`` and ``Q.partner == p``. A side whose class is flat (no blocks) has no partner to
check. An attach's held part has nothing attached, so its side of a link is always a first with
nothing to check, and an attach has the one variant; a fasten that links blocks has the two, the
first named ``<kind>_first``.
"""
from __future__ import annotations

from dataclasses import dataclass

from .blocks import Blocks, Hierarchy


@dataclass(frozen=True)
class End:
    """One side of a mating kind: the part type, its hole group's name, the action's variable for it."""

    type: str
    group: str
    var: str
    fresh: bool = False        # held by the robot (an attach's joining part): nothing attached yet


@dataclass(frozen=True)
class Variant:
    suffix: str                # appended to the action's name
    params: tuple[str, ...]    # extra parameters, e.g. ("shelf(Shelf)",)
    args: tuple[str, ...]      # the part types those parameters bind, in order
    pre: tuple[str, ...]
    post: tuple[str, ...]


def spot(h: Hierarchy, end: End, group_ref: str) -> str:
    """The action's path of the end's hole: ``side.block[0].hole[0]``, or the flat ``side.hole[0]``."""
    b = h.of(end.type, end.group)
    return f"{end.var}.{b.hole_ref(0, 0)}" if b else f"{end.var}.{group_ref}"


def connector_prop(partner_type: str) -> str:
    return f"on_{partner_type}"


def variants(h: Hierarchy, a: End, b: End, camel, ident) -> list[Variant]:
    """The action variants of one mating kind (a single plain one when the hierarchy is empty)."""
    if a.type in h.connectors or b.type in h.connectors:
        conn, part = (a, b) if a.type in h.connectors else (b, a)
        return _through_connector(h, conn, part, camel, ident)
    return _linked(h, a, b, (), (), (), ())


def _block(h: Hierarchy, end: End) -> Blocks | None:
    return h.of(end.type, end.group)


def _record(h: Hierarchy, end: End) -> str:
    """What a connector records of the end it joins: the end's block, or the part when it is flat."""
    b = _block(h, end)
    return f"{end.var}.{b.block_ref(0)}" if b else end.var


def _through_connector(h, conn: End, part: End, camel, ident) -> list[Variant]:
    mine = f"{conn.var}.{connector_prop(part.type)}"
    if conn.fresh:  # its other end is free: record the block, nothing is linked
        return [Variant("", (), (), (), (f"{mine} = {_record(h, part)};",))]
    (other_type, other_group), = [(t, g) for t, g in h.connectors[conn.type] if t != part.type]
    other = End(other_type, other_group, ident(other_type))
    theirs = f"{conn.var}.{connector_prop(other_type)}"
    pre = (f"{mine} == None;", f"{theirs} == {_record(h, other)};")
    post = (f"{mine} = {_record(h, part)};",)
    return _linked(h, part, other, (f"{other.var}({camel(other_type)})",), (other_type,), pre, post)


def _linked(h, p: End, q: End, params, args, pre, post) -> list[Variant]:
    """The first and the later link of p's block with q's block (one variant when neither has blocks)."""
    first_pre, first_post, later_pre = [], [], []
    for x, y in ((p, q), (q, p)):
        b = _block(h, x)
        if b is None:
            continue
        mine = f"{x.var}.{b.block_ref(0)}.partner"
        first_post.append(f"{mine} = {y.var};")
        if x.fresh:
            continue
        first_pre.append(f"{mine} == None;")
        if not y.fresh:   # nothing reaches a part with nothing attached
            first_pre += [f"{x.var}.{b.block_ref(j)}.partner != {y.var};" for j in range(1, b.count)]
        later_pre.append(f"{mine} == {y.var};")
    if not first_post:
        return [Variant("", params, args, pre, post)]
    first = (tuple(first_pre), tuple(first_post))
    if p.fresh or q.fresh:
        return [Variant("", params, args, pre + first[0], post + first[1])]
    return [Variant("", params, args, pre + tuple(later_pre), post),
            Variant("_first", params, args, pre + first[0], post + first[1])]


class Replay:
    """Follows a sequence of matings (the witness recipe's) as the actions' bookkeeping does: which
    variant each one is and which part it names for a connector's other end."""

    def __init__(self, h: Hierarchy):
        self.h = h
        self.on: dict = {}         # (connector instance, partner type) -> (instance, group, hole)
        self.partner: dict = {}    # (instance, group, block) -> the instance it reaches

    def mating(self, a: tuple, b: tuple, b_fresh: bool) -> tuple[bool, str | None]:
        """a, b: (type, group, instance, hole number). (whether it is a block's first link, the
        instance of the extra parameter or None)."""
        if a[0] in self.h.connectors or b[0] in self.h.connectors:
            conn, part = (a, b) if a[0] in self.h.connectors else (b, a)
            self.on[(conn[2], part[0])] = part[1:]
            if conn is b and b_fresh:
                return True, None
            (other_type, _), = [(t, g) for t, g in self.h.connectors[conn[0]] if t != part[0]]
            other = (other_type,) + self.on[(conn[2], other_type)]
            return self._link(part, other), other[2]
        return self._link(a, b), None

    def _link(self, x: tuple, y: tuple) -> bool:
        first = True
        for p, q in ((x, y), (y, x)):
            b = self.h.of(p[0], p[1])
            if b is None:
                continue
            key = (p[2], p[1], b.literal(p[3])[0])
            first = first and key not in self.partner
            self.partner[key] = q[2]
        return first
