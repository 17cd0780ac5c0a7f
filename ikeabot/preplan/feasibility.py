"""Feasibility: what makes every assembly of a kit implausible (found without search), and the
report when the search finds no plausible assembly."""
from __future__ import annotations

from collections import Counter

import numpy as np

from .assembly import SearchResult
from .mating import KitModel
from .spec import Kit


def without_holes(kit: Kit) -> list[str]:
    """Parts with no holes in a kit of several parts: they can never be attached, however
    the search is relaxed."""
    if sum(p.count for p in kit.parts) < 2:
        return []
    return [f"{kit.path}: part {p.name!r}, field 'holes': no holes: a part is attached through its holes, "
            "so one without any can never be assembled; expected a list of {diameter, position, direction}"
            for p in kit.parts if not p.holes]


def precheck(kit: Kit, model: KitModel | None = None) -> list[str]:
    """Problems that make every assembly implausible, found without search."""
    model = model or KitModel(kit)
    problems = []
    for part in kit.parts:
        for h in part.holes:
            if not h.optional and not model.has_partner(part.name, h.index) and not (
                    h.through is not None and model.has_partner(part.name, h.through)):
                what = f"fastener {h.fastener}" if h.fastener else f"diameter {h.diameter:g}"
                problems.append(f"{kit.path}: part {part.name!r}, hole {h.index} ({h.label}): no hole on "
                                f"another part can mate with it ({what}); it would stay unfilled")
    need = Counter()
    for part in kit.parts:
        for h in part.holes:
            if h.fastener and (h.through is None or h.through > h.index):
                need[h.fastener] += part.count
    for f, n in sorted(need.items()):
        have = kit.fasteners.get(f, (0, None))[0]
        if have * 2 < n:
            problems.append(f"{kit.path}: attach_parts.{f}: {have} fasteners cannot fill {n} holes "
                            f"(each joins two holes; expected at least {(n + 1) // 2})")
    return problems


def unfillable_lower_bound(kit: Kit, model: KitModel) -> int:
    """Holes that must stay unfilled however the parts go together: for each
    group of mutually compatible hole kinds, the surplus on one side."""
    count = Counter()
    for part in kit.parts:
        for h in part.holes:
            if h.kind is not None and h.mates_with:
                count[(h.kind, tuple(sorted(h.mates_with)))] += part.count
    surplus = 0
    for (kind, mates), n in count.items():
        partners = sum(m for (k2, m2), m in count.items() if k2 in mates and kind in m2)
        surplus += max(0, n - partners)
    return surplus


def infeasibility_report(kit: Kit, result: SearchResult) -> list[str]:
    part = result.partial
    lines = [f"{kit.path}: no plausible assembly found "
             f"({'searched exhaustively' if result.complete else 'search budget exhausted'}, "
             f"{result.nodes} nodes)"]
    lines.append(f"{kit.path}: best partial assembly attaches {len(part.placed)} of "
                 f"{len(part.placed) + len(result.unplaced)} parts: "
                 + ", ".join(p.instance for p in part.placed))
    if result.unplaced:
        lines.append(f"{kit.path}: unattached parts: {', '.join(result.unplaced)}")
    for inst, i in part.free:
        t = part.type_of(inst)
        h = kit.part(t).holes[i]
        why = result.dead_ends.get((inst, i))
        reason = ("; ".join(f"{r} ({n}x)" for r, n in sorted(why.items(), key=lambda x: (-x[1], x[0]))[:3])
                  if why else "no candidate reached")
        lines.append(f"{kit.path}: unfilled hole: part {t!r} ({inst}), hole {i} ({h.label}) at "
                     f"{np.round(h.position, 4).tolist()}: {reason}")
    return lines
