"""Where each mating's fastener goes in, and in which phase of the build the face it enters by is free.

A mating joins two holes along their common axis, by the fastener the kit names for them
(`attach_parts`; a mating without one, a dowel pressed into its holes, has nothing driven in).
The first mating of a part (its ``attach``, in
the order the search found the matings) brings the part to its place with its fastener: a leg
turned in with its own screw, a panel set onto the double screw in the hole. That fastener enters
by no face of the assembly, unless one of the two holes passes through its part (``pass_through``):
then a bolt is pushed in at that hole's other end. Every further mating (a ``fasten``, between two
parts already in place) is a fastener driven in from outside: at the far end of a pass-through
hole, or else along the joint's axis through the thinner of the two parts, at most `MAX_THROUGH`
of it, in from that part's far face (the simulator drives it so: ikeabot.sim.actions.screw_entry).

A way in is *on the floor* in an orientation of the build when its entry lies within `ENTRY_FLOOR`
of the floor the assembly stands on and the fastener goes upward (within 60 degrees of straight
up): the face it enters by is the one the assembly rests on, and no tool reaches it. A mating can
be made in a phase of the build (1: as built, 2: after the re-orientation, ikeabot.preplan.build)
when it has no way in (its fastener comes with the part) or one of its ways is not on the floor in
that phase's orientation.

Everything here is computed from the kit's geometry (hole positions and axes, the parts' hulls)
and the assembly's poses; nothing depends on what the parts are called.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.transforms import apply_dirs, apply_points

MAX_THROUGH = 0.06
"""m of a part a fastener is driven through to reach its joint (ikeabot.sim.actions.MAX_SCREW_THROUGH):
a way through more than this is none."""
ENTRY_FLOOR = 0.005
"""m: an entry this close to the floor, the fastener going up, is on the face the assembly rests on."""
UPWARD = 0.5
"""cos 60 degrees: a fastener going up at least this steeply enters from below."""


@dataclass(frozen=True, eq=False)
class Way:
    """One way a fastener goes in, in the assembly's frame."""

    part: str               # the instance it enters first
    hole: int               # that part's hole of the joint
    through_m: float        # how much of that part it passes through before the joint
    entry: np.ndarray       # where it enters (a point on that part's surface)
    direction: np.ndarray   # unit: the way it goes (from the entry to the joint and on)


@dataclass(frozen=True)
class Screw:
    """A mating's fastener: ``ways`` is empty when it comes in with the part (an attach by blind
    holes); ``long`` lists the parts it could only be driven through farther than MAX_THROUGH."""

    mating: int             # index into the assembly's matings
    verb: str               # "attach" or "fasten"
    ways: tuple[Way, ...]
    long: tuple[tuple[str, float], ...] = ()

    @property
    def driven(self) -> bool:
        """Driven in from outside (through a face), not brought in with the part."""
        return bool(self.ways) or bool(self.long)


def mating_verbs(asm) -> list[str]:
    """Per mating, in order: ``attach`` for the first mating by which a part joins, else ``fasten``."""
    joined, out = set(), []
    for m in asm.matings:
        out.append("fasten" if m.b[0] in joined else "attach")
        joined.add(m.b[0])
    return out


def _hull(part) -> np.ndarray:
    mesh = part.geometry.mesh
    return np.asarray(mesh.convex_hull.vertices if len(mesh.vertices) > 64 else mesh.vertices, float)


def _way(pose: np.ndarray, inst: str, part, index: int) -> tuple[Way, bool]:
    """The way in through `inst`'s hole `index`; and whether it is a pass-through hole's."""
    hole = part.holes[index]
    if hole.through is not None:   # a bolt in at the other end of the hole, along it to the joint
        other = part.holes[hole.through]
        entry, d = np.asarray(other.position, float), np.asarray(other.direction, float)
        through = float(np.linalg.norm(np.asarray(hole.position, float) - entry))
        return Way(inst, index, through, apply_points(pose, entry[None])[0], apply_dirs(pose, d[None])[0]), True
    p, inward = np.asarray(hole.position, float), np.asarray(hole.direction, float)
    # the fastener goes the other way from the hole's inward axis: from the far side to the joint
    through = max(float(np.max((_hull(part) - p) @ inward)), 0.0)
    entry = p + through * inward
    return Way(inst, index, through, apply_points(pose, entry[None])[0], apply_dirs(pose, -inward[None])[0]), False


def screws(kit, asm) -> tuple[Screw, ...]:
    """Every mating's fastener and its ways in (see the module docstring)."""
    poses = {p.instance: (p.pose, kit.part(p.type)) for p in asm.placed}
    out = []
    for k, (m, verb) in enumerate(zip(asm.matings, mating_verbs(asm))):
        ways, long = [], []
        if m.fastener is None:   # pressed together (a dowel): nothing is driven in
            out.append(Screw(k, verb, ()))
            continue
        for inst, index in (m.a, m.b):
            pose, part = poses[inst]
            way, passes = _way(pose, inst, part, index)
            if passes:
                ways.append(way)
            elif verb == "fasten":
                if way.through_m <= MAX_THROUGH:
                    ways.append(way)
                else:
                    long.append((inst, way.through_m))
        ways.sort(key=lambda w: w.through_m)
        out.append(Screw(k, verb, tuple(ways), tuple(long)))
    return tuple(out)


def on_floor(way: Way, up, floor: float) -> bool:
    """Whether `way` enters from the face the assembly rests on, with world up `up` (assembly frame)
    and its lowest point at height `floor` along it."""
    up = np.asarray(up, float)
    return float(way.entry @ up) <= floor + ENTRY_FLOOR and float(way.direction @ up) > UPWARD


def free_ways(screw: Screw, up, floor: float) -> tuple[Way, ...]:
    return tuple(w for w in screw.ways if not on_floor(w, up, floor))


def can_drive(screw: Screw, up, floor: float) -> bool:
    """The fastener can go in with the assembly resting so: it comes with its part, or some way in is free."""
    if not screw.ways:
        return not screw.long   # only ways longer than any fastener: none at all
    return bool(free_ways(screw, up, floor))


def describe(asm, screw: Screw) -> str:
    """'the screw joining top hole 1 and trestle_0 hole 1' (the kit's own hole numbers)."""
    m = asm.matings[screw.mating]
    name = m.fastener or "fastener"
    return f"the {name} joining {m.a[0]} hole {m.a[1]} and {m.b[0]} hole {m.b[1]}"


def why_not(screw: Screw, up, floor: float) -> str:
    """Why `screw` cannot be driven with the assembly resting so (can_drive is False)."""
    parts = [f"in through {w.part} ({w.through_m * 1000:.0f} mm) it would enter from the face on the floor"
             for w in screw.ways if on_floor(w, up, floor)]
    parts += [f"through {inst} it would pass {t * 1000:.0f} mm, more than a fastener's "
              f"{MAX_THROUGH * 1000:.0f} mm" for inst, t in screw.long]
    return "; ".join(parts)
