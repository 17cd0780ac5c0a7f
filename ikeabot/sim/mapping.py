"""Blueprint objects <-> kit instances, holes and robots.

Part names come from the preplanner itself: `ikeabot.preplan.blueprint.concrete_names` is the
function that names each kit instance in the blueprint it writes (`leg_2` -> `leg[2]`, a single
part by its type's name, a base part with identical siblings `<type>_base`, keyword clashes with a
suffix), given the specification's instance order and the base instance; the same function is
used here, so nothing is guessed. A part's attachment spots (sub-objects with an `attached_to`
property) map to its holes through the preplanner's hole groups (`hole_groups`): the blueprint's
spot `hole[k]` of a group stands for a hole of the group, literally the group's k-th. Hand-written
blueprints whose part types do not name the kit's (Listing 2's `TableTop` for `table_top`) map the
same way: spots in declaration order are holes 0, 1, ..., a group's spots the group's holes.

That literal correspondence is only one of many: ABPL's group members are interchangeable (inside
actions and goals indices are symbolic; a recipe's `with { top.hole[0] = top.hole[1]; }` names the
member the planner chose), so `top.hole[1]` may be any hole of the top's group, and `trestle[1]`
any kit instance of its type among the group `trestle`'s. `build_mapping` chooses it once, before the
run, so that the recipe builds the target assembly: it runs the recipe symbolically (abpl's
`execute_recipe`, what `abplc` validates with; `final_pairs`), takes the spots it leaves attached to
each other, and searches (ikeabot.sim.correspondence: backtracking, literal first, so a literal
mapping that fits is kept) for a permutation of each object's spot groups and of the objects of
each group of one type under which every attached pair is a mating of assembly.json. Nested groups (a large kit's
blocks of holes, ikeabot.preplan.blocks: `side.block[1].hole[0]`) are permuted level by level: a block
as a whole among its part's blocks (literally the preplanner's k-th block; in declaration order when
the kit has no assembly to derive blocks from), a hole within its block. When no mapping
exists the recipe does not build the target assembly: `KitError` naming the pair that cannot be a
mating (and the pairs matched before it), before any physics. A program without steps constrains
nothing and maps literally. The dispatcher's re-planning (`--recover`) is not seen: a plan made
during the run may attach other members than the recipe, under the mapping chosen for the recipe.

Robots are the objects of type `Robot` (or a subtype); parts are the other top-level objects.
Every blueprint part must have a kit instance, and every kit instance a blueprint object
(`KitError` otherwise, naming both sides).
"""
from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

from abpl.ir.model import Program

from .kit import KitError, SimKit


@dataclass(frozen=True)
class Mapping:
    part_of: dict  # object id -> instance
    object_of: dict  # instance -> object id
    spot_of: dict  # spot object id -> (instance, hole)
    spot_at: dict  # (instance, hole) -> spot object id
    robots: dict  # robot object id -> path
    flip_props: tuple[str, ...] = ("upside_down", "on_its_side")

    def robot_of(self, program: Program, obj) -> int | None:
        """The robot an object belongs to (its arm, its gripper), or None."""
        while obj:
            if obj in self.robots:
                return obj
            obj = program.objects[obj].parent
        return None


def blueprint_names(kit: SimKit) -> dict[str, str]:
    """instance -> the ABPL path the preplanner gives it in the blueprints it writes."""
    from ikeabot.preplan.blueprint import concrete_names

    counts: dict[str, int] = {}
    for _, t in kit.order:
        counts[t] = counts.get(t, 0) + 1
    types = list(dict.fromkeys(t for _, t in kit.order))
    spec = SimpleNamespace(parts=[SimpleNamespace(name=t, count=counts[t]) for t in types],
                           instances=list(kit.order))
    asm = SimpleNamespace(placed=[SimpleNamespace(instance=kit.base, type=kit.instances[kit.base])])
    return concrete_names(spec, asm)


@dataclass(frozen=True)
class _Spot:
    """An attachment spot of a part object: its literal hole and the holes it may stand for; in a
    nested group (a block of holes), its block object, the block's literal number among its part's
    blocks and, for each hole it may stand for, the number of the block that hole lies in."""

    spot: int
    hole: int
    holes: tuple
    block: int | None = None
    block_index: int = 0
    block_of: tuple = ()  # ((hole, block number), ...)


def _spot_holes(kit: SimKit, inst: str, program: Program, obj) -> list[_Spot]:
    """The attachment spots of a part object: a member of a spot group may stand for any hole of its
    group, a single spot for its own; a spot of a block (nested groups) for any hole of its part's group
    of blocks, its block as a whole for any of the part's blocks."""
    spots = []  # (member name, is group, index in member, spot, block object or None, block index)
    for m in program.objects[obj].members:
        for k, s in enumerate(m.objects):
            if program.var_of(s, "attached_to") is not None:
                spots.append((m.name, m.is_group, k, s, None, 0))
                continue
            for n in program.objects[s].members:  # a block: its own spots
                for j, leaf in enumerate(n.objects):
                    if program.var_of(leaf, "attached_to") is not None:
                        spots.append((m.name, m.is_group or n.is_group, j, leaf, s, k))
    groups, blocks = _hole_groups(kit, inst)
    out = []
    if groups is not None and all(name in groups or name in blocks for name, *_ in spots):
        for name, is_group, k, s, block, b in spots:
            if block is not None and name in blocks:
                members = blocks[name]
                if b < len(members) and k < len(members[b]):
                    of = tuple((h, c) for c, hs in enumerate(members) for h in hs)
                    out.append(_Spot(s, members[b][k], tuple(h for h, _ in of), block, b, of))
            elif block is None and name in groups:
                holes = groups[name]
                if k < len(holes):
                    out.append(_Spot(s, holes[k], tuple(holes) if is_group else (holes[k],)))
        return out
    # no target assembly, or a hand-written blueprint: spots in declaration order are holes 0, 1, ...
    pools: dict[str, list[int]] = {}
    for n, (name, *_rest) in enumerate(spots):
        pools.setdefault(name, []).append(n)
    out = []
    for n, (name, is_group, _, s, block, b) in enumerate(spots):
        if block is None:
            out.append(_Spot(s, n, tuple(pools[name]) if is_group else (n,)))
        else:
            of = tuple((h, spots[h][5]) for h in pools[name])
            out.append(_Spot(s, n, tuple(pools[name]), block, b, of))
    return out


def _hole_groups(kit: SimKit, inst: str):
    """The preplanner's hole groups of the instance's type ({group name: hole indices}) and its blocks
    ({block group name: the holes of each block}, ikeabot.preplan.blocks), or (None, None) when the kit
    has no target assembly to derive them from."""
    if not kit.matings:
        return None, None
    from ikeabot.preplan.blocks import hole_hierarchy
    from ikeabot.preplan.blueprint import hole_groups, written_as

    t = kit.instances[inst]
    spec = SimpleNamespace(parts=[SimpleNamespace(name=ty, holes=[SimpleNamespace(index=i, through=h.through)
                                                                  for i, h in enumerate(kit.types[ty].holes)])
                                  for ty in dict.fromkeys(ty for _, ty in kit.order)])
    asm = SimpleNamespace(matings=[SimpleNamespace(a=a, b=b) for a, b in kit.matings],
                          type_of=lambda i: kit.instances[i])
    every = hole_groups(spec, asm)
    hierarchy = hole_hierarchy(spec, asm, every,
                               lambda ty, i: written_as(every[ty], i, kit.types[ty].holes[i].through))
    groups = {g.name: list(g.holes) for g in every[t]}
    blocks = {b.name: [list(hs) for hs in b.holes] for (ty, _), b in hierarchy.blocks.items() if ty == t}
    return groups, blocks


def final_pairs(program: Program) -> tuple[tuple[int, int], ...]:
    """The spots the program's recipe leaves attached to each other ((spot, spot), each pair once), run
    symbolically from the initial state by abpl's recipe executor (the one `abplc` validates with); a
    recipe that stops at a step leaves the pairs of the state it reached."""
    from abpl.planner.validate import execute_recipe

    state = execute_recipe(program).final_state if program.steps else program.initial_state()
    pairs = {}
    for v in program.variables:
        other = state[v.id]
        if v.prop == "attached_to" and other is not None and program.var_of(other, "attached_to") is not None:
            pairs.setdefault(frozenset((v.object, other)), (min(v.object, other), max(v.object, other)))
    return tuple(sorted(pairs.values()))


def build_mapping(program: Program, kit: SimKit, robot_type: str = "Robot", pairs=None) -> Mapping:
    """The mapping under which the attached `pairs` (spot, spot) are matings of the kit's assembly
    (by default the recipe's final ones, `final_pairs`); KitError naming what does not map."""
    robots = {o: program.objects[o].path for o in program.objects_of_type(robot_type)} \
        if program.has_type(robot_type) else {}
    names = blueprint_names(kit)
    by_path = {path: inst for inst, path in names.items()}
    parts = [o for o in program.objects[1:] if o.parent in (None, Program.WORLD) and o.id not in robots]
    literal, spots, problems = {}, {}, []  # object -> instance; spot -> (object, hole, holes)
    for o in parts:
        inst = by_path.get(o.path)
        if inst is None:
            problems.append(f"blueprint part {o.path} has no part in the kit (the preplanner's names for the kit: "
                            f"{', '.join(sorted(by_path))})")
            continue
        literal[o.id] = inst
        for sp in _spot_holes(kit, inst, program, o.id):
            if sp.hole >= len(kit.part(inst).holes):
                problems.append(f"{program.objects[sp.spot].path} has no hole in kit part {inst!r} "
                                f"({len(kit.part(inst).holes)} holes)")
                continue
            spots[sp.spot] = (o.id, sp)
    missing = sorted(set(kit.instances) - set(literal.values()))
    if missing:
        problems.append(f"kit parts {', '.join(missing)} have no object in the blueprint (expected "
                        f"{', '.join(names[i] for i in missing)})")
    if problems:
        raise KitError(problems)
    part_of, hole_of = _correspond(program, kit, literal, spots, final_pairs(program) if pairs is None else pairs)
    object_of = {inst: o for o, inst in part_of.items()}
    spot_of = {s: (part_of[spots[s][0]], hole_of[s]) for s in spots}
    spot_at = {v: s for s, v in spot_of.items()}
    return Mapping(part_of, object_of, spot_of, spot_at, robots)


def _correspond(program: Program, kit: SimKit, literal: dict, spots: dict, pairs) -> tuple[dict, dict]:
    """(object -> instance, spot -> hole) under which every pair is a mating (ikeabot.sim.correspondence)."""
    from .correspondence import NoCorrespondence, Variable, choose

    def pool_of(o):  # objects of one blueprint group and one kit type are interchangeable
        g = program.objects[o].group
        return ("group", g[0], g[1], kit.instances[literal[o]]) if g is not None else ("object", o)

    members: dict = {}
    for o in literal:
        members.setdefault(pool_of(o), []).append(literal[o])
    variables = {("o", o): Variable(pool_of(o), (inst,) + tuple(i for i in members[pool_of(o)] if i != inst))
                 for o, inst in literal.items()}
    for s, (o, sp) in spots.items():  # the spots of one group of one object: distinct holes of it
        parent = None
        if sp.block is not None:  # its block: one of the part's blocks, distinct from the others of the group
            parent = ("b", sp.block)
            numbers = tuple(dict.fromkeys(c for _, c in sp.block_of))
            variables.setdefault(parent, Variable(("blocks", o, sp.holes),
                                                  (sp.block_index,) + tuple(c for c in numbers if c != sp.block_index)))
        variables[("s", s)] = Variable(("holes", o, sp.holes), (sp.hole,) + tuple(h for h in sp.holes if h != sp.hole),
                                       parent, sp.block_of if parent else ())
    mates: dict = {}
    for a, b in kit.matings:
        mates.setdefault(tuple(a), set()).add(tuple(b))
        mates.setdefault(tuple(b), set()).add(tuple(a))
    mates = {k: sorted(v) for k, v in mates.items()}
    sides = [((("o", spots[a][0]), ("s", a)), (("o", spots[b][0]), ("s", b))) for a, b in pairs
             if a in spots and b in spots]
    try:
        value = choose(variables, sides, mates)
    except NoCorrespondence as exc:
        raise KitError([_no_correspondence(program, exc)]) from None
    return ({o: value[("o", o)] for o in literal}, {s: value[("s", s)] for s in spots})


def _no_correspondence(program: Program, exc) -> str:
    def text(side_pair):
        (_, (_, a)), (_, (_, b)) = side_pair
        return f"{program.objects[a].path} attached to {program.objects[b].path}"

    pair = text(exc.pair)
    if exc.gave_up:
        return (f"the recipe's final state: no mapping of the blueprint's group members to the kit's parts and "
                f"holes was found in the search's budget (stopped at {pair}); the target assembly was not checked")
    if exc.alone:
        return (f"the recipe's final state has {pair}, and assembly.json mates no hole the one can stand for "
                f"with a hole the other can stand for (a group member stands for any hole of its group, any "
                f"part of its group): the recipe does not build the target assembly")
    before = "; ".join(text(p) for p in exc.before)
    return (f"the recipe's final state has {pair}, which no mating of assembly.json can be once the pairs "
            f"before it are ({before}): no mapping of the blueprint's group members to the kit's parts and "
            f"holes makes every attached pair a mating, so the recipe does not build the target assembly")
