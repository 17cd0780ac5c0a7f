"""Blueprint objects <-> kit instances, holes and robots.

Part names come from the preplanner itself: `ikeabot.preplan.blueprint.concrete_names` is the
function that names each kit instance in the blueprint it writes (`leg_2` -> `leg[2]`, a single
part by its type's name, a base part with identical siblings `<type>_base`, keyword clashes with a
suffix), given the specification's instance order and the base instance; the same function is
used here, so nothing is guessed. A part's attachment spots (sub-objects with an `attached_to`
property) map to its holes through the preplanner's hole groups (`hole_groups`): the blueprint's
spot `hole[k]` of a group is the group's k-th hole. Hand-written blueprints whose part types do
not name the kit's (Listing 2's `TableTop` for `table_top`) map the same way: spots in declaration
order are holes 0, 1, ...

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


def _spot_holes(kit: SimKit, inst: str, program: Program, obj) -> list[tuple[int, int]]:
    """(spot object, hole) for every attachment spot of a part object."""
    spots = []
    for m in program.objects[obj].members:
        for s in m.objects:
            if program.var_of(s, "attached_to") is not None:
                spots.append((m.name, m.is_group, m.objects.index(s), s))
    groups = _hole_groups(kit, inst)
    out = []
    if groups is not None and all(name in groups for name, *_ in spots):
        for name, _, k, s in spots:
            holes = groups[name]
            if k < len(holes):
                out.append((s, holes[k]))
        return out
    return [(s, k) for k, (_, _, _, s) in enumerate(spots)]


def _hole_groups(kit: SimKit, inst: str):
    """The preplanner's hole groups of the instance's type ({group name: hole indices}), or None
    when the kit has no target assembly to derive them from."""
    if not kit.matings:
        return None
    from ikeabot.preplan.blueprint import hole_groups

    t = kit.instances[inst]
    spec = SimpleNamespace(parts=[SimpleNamespace(name=ty, holes=[SimpleNamespace(index=i, through=h.through)
                                                                  for i, h in enumerate(kit.types[ty].holes)])
                                  for ty in dict.fromkeys(ty for _, ty in kit.order)])
    asm = SimpleNamespace(matings=[SimpleNamespace(a=a, b=b) for a, b in kit.matings],
                          type_of=lambda i: kit.instances[i])
    groups = hole_groups(spec, asm)[t]
    return {g.name: list(g.holes) for g in groups}


def build_mapping(program: Program, kit: SimKit, robot_type: str = "Robot") -> Mapping:
    robots = {o: program.objects[o].path for o in program.objects_of_type(robot_type)} \
        if program.has_type(robot_type) else {}
    names = blueprint_names(kit)
    by_path = {path: inst for inst, path in names.items()}
    parts = [o for o in program.objects[1:] if o.parent in (None, Program.WORLD) and o.id not in robots]
    part_of, object_of, spot_of, spot_at, problems = {}, {}, {}, {}, []
    for o in parts:
        inst = by_path.get(o.path)
        if inst is None:
            problems.append(f"blueprint part {o.path} has no part in the kit (the preplanner's names for the kit: "
                            f"{', '.join(sorted(by_path))})")
            continue
        part_of[o.id], object_of[inst] = inst, o.id
        for s, hole in _spot_holes(kit, inst, program, o.id):
            if hole >= len(kit.part(inst).holes):
                problems.append(f"{program.objects[s].path} has no hole in kit part {inst!r} "
                                f"({len(kit.part(inst).holes)} holes)")
                continue
            spot_of[s] = (inst, hole)
            spot_at[(inst, hole)] = s
    missing = sorted(set(kit.instances) - set(object_of))
    if missing:
        problems.append(f"kit parts {', '.join(missing)} have no object in the blueprint (expected "
                        f"{', '.join(names[i] for i in missing)})")
    if problems:
        raise KitError(problems)
    return Mapping(part_of, object_of, spot_of, spot_at, robots)
