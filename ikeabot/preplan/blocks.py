"""The hole hierarchy of each part type, derived from the assembly: which holes are one *block*.

A large kit's blueprint cannot name every mating hole to hole (its goal's binding would be a real
choice, which the planner's symmetry quotient cannot take: docs/planner.md), so its goal says that
every mated hole is attached. Alone, that admits structures that are not the assembly (the
bookshelf's planner put a dowel between its two sides). What the assembly says, and a part type's
flat group of holes cannot, is which holes go to the same partner:

- a **connector** is a part type whose every instance has exactly two holes, both mated, to two
  parts of two different types, neither of them a connector nor of the connector's own type (the
  bookshelf's dowel joins a side and a shelf); each of its instances joins one part of each type;
- a hole of another part *reaches* the part it is mated with, or, when that is a connector, the
  part at the connector's other end;
- within one class of holes of a part type (``blueprint.hole_groups``: holes mating with the same
  kinds of part), the holes of an instance that reach the same part are one **block**: the
  bookshelf's side has three blocks of two holes (one per shelf), its shelf two blocks of two (one
  per side). A class is written as blocks when every instance splits it into the same blocks (the
  same hole numbers), all of one size and all reaching parts of one type, and it has more than one
  hole; otherwise it stays flat (nothing below is said about it).

The blueprint (``blueprint.generate_blueprint``, large kits only) writes a blocked class as a nested
group, ``group block(SideBlock) [3] {}`` with ``type SideBlock { group hole(AttachmentSpot) [2] {}
property(Shelf) partner = None; }``, and gives every connector one reference per partner type
(``dowel.on_side``, the block its hole joined). Its attach and fasten actions keep:

1. a connector joins one part of each of its two types (``dowel.on_side == None`` before its
   hole joins a side);
2. a block's ``partner`` is set when a link (a direct mating, or a connector whose other end is
   joined) first joins it to a part, and every later link of the block must reach that part;
3. the blocks of one part (one class) reach different parts.

With every mated hole attached, these make every reachable goal state the assembly up to the
groups' symmetry: on the bookshelf each dowel joins a side hole and a shelf hole (1 and the goal's
24 panel holes), each side block's two dowels go to one shelf and each shelf block's to one side
(2), and a side's three blocks go to three shelves and a shelf's two to the two sides (3), so each
side block is paired with exactly one shelf block: the assembly, up to which block and hole stands
for which (ikeabot.sim.mapping chooses that).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Blocks:
    """One class of holes of a part type, written as a group of blocks."""

    group: str                             # the class's hole group (``hole``, ``dowel_hole``)
    holes: tuple[tuple[int, ...], ...]     # the blocks, each its holes (the class's hole numbers), in order
    partner: str                           # the part type every block reaches

    @property
    def count(self) -> int:
        return len(self.holes)

    @property
    def size(self) -> int:
        return len(self.holes[0])

    @property
    def name(self) -> str:
        """The block group's name in the part type: ``block`` for ``hole``, ``dowel_block`` for ``dowel_hole``."""
        return "block" if self.group == "hole" else self.group[:-len("_hole")] + "_block"

    def block_ref(self, b: int | None) -> str:
        return self.name if self.count == 1 else f"{self.name}[{b}]"

    def hole_ref(self, b: int | None, h: int | None) -> str:
        return f"{self.block_ref(b)}.{'hole' if self.size == 1 else f'hole[{h}]'}"

    def literal(self, hole: int) -> tuple[int, int]:
        """(block, member) of one of the class's holes."""
        for b, members in enumerate(self.holes):
            if hole in members:
                return b, members.index(hole)
        raise KeyError(hole)


@dataclass(frozen=True)
class Hierarchy:
    connectors: dict        # connector part type -> ((partner type, its hole group), (the other, its group)), sorted
    blocks: dict            # (part type, hole group name) -> Blocks

    def of(self, part_type: str, group: str) -> Blocks | None:
        return self.blocks.get((part_type, group))


NONE = Hierarchy({}, {})


def hole_hierarchy(kit, asm, groups: dict, rep) -> Hierarchy:
    """The connectors and blocks of the kit's assembly. `groups` are ``blueprint.hole_groups`` (part
    type -> its HoleGroups); `rep(type, hole)` is the (group, hole) a hole number is written as (a
    pass-through hole's exit is its entry)."""
    ends: dict[tuple[str, int], tuple[str, int]] = {}
    for m in asm.matings:
        ends[tuple(m.a)] = tuple(m.b)
        ends[tuple(m.b)] = tuple(m.a)
    instances: dict[str, list[str]] = {}
    for inst in dict.fromkeys(i for m in asm.matings for i in (m.a[0], m.b[0])):
        instances.setdefault(asm.type_of(inst), []).append(inst)
    connectors = _connectors(kit, asm, ends, instances, rep)

    def reach(inst, hole):
        other, other_hole = ends[(inst, hole)]
        if asm.type_of(other) in connectors:
            return next(q for (i, _), (q, _) in ends.items() if i == other and q != inst)
        return other

    blocks = {}
    for part in kit.parts:
        if part.name in connectors or part.name not in instances:
            continue
        for g in groups[part.name]:
            b = _blocks(part.name, g, instances[part.name], ends, reach, rep, asm.type_of)
            if b is not None:
                blocks[(part.name, g.name)] = b
    return Hierarchy(connectors, blocks)


def _connectors(kit, asm, ends, instances, rep) -> dict:
    found = {}
    for part in kit.parts:
        insts = instances.get(part.name, [])
        if len(part.holes) != 2 or not insts or any(h.through is not None for h in part.holes):
            continue
        pairs = set()
        for inst in insts:
            mated = [ends.get((inst, h.index)) for h in part.holes]
            if None in mated or mated[0][0] == mated[1][0]:
                break
            types = tuple(sorted(asm.type_of(q) for q, _ in mated))
            if types[0] == types[1] or part.name in types:
                break
            pairs.add(types)
        else:
            if len(pairs) == 1:
                found[part.name] = pairs.pop()
    # a connector's partners are not connectors, and each partner's holes that mate with it are one class
    out = {}
    for c, (x, y) in found.items():
        if x in found or y in found:
            continue
        classes = {t: {rep(t, h)[0] for (i, h), (q, _) in ends.items()
                       if asm.type_of(i) == t and asm.type_of(q) == c} for t in (x, y)}
        if all(len(v) == 1 for v in classes.values()):
            out[c] = tuple((t, next(iter(classes[t]))) for t in (x, y))
    return out


def _blocks(part_type, group, insts, ends, reach, rep, type_of) -> Blocks | None:
    if len(group.holes) < 2:
        return None
    split = None
    partners = set()
    for inst in insts:
        by_partner: dict[str, list[int]] = {}
        for (i, h) in ends:
            if i != inst:
                continue
            g, k = rep(part_type, h)
            if g != group.name:
                continue
            q = reach(inst, h)
            by_partner.setdefault(q, []).append(k)
            partners.add(type_of(q))
        here = tuple(sorted(tuple(sorted(v)) for v in by_partner.values()))
        if sorted(k for b in here for k in b) != sorted(group.holes):
            return None          # a hole of the class mated twice or not at all
        if split is None:
            split = here
        elif here != split:
            return None          # the instances split the class differently
    if split is None or len(partners) != 1 or len({len(b) for b in split}) != 1:
        return None
    return Blocks(group.name, split, partners.pop())
