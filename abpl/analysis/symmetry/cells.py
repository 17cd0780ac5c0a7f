"""The colouring of colour refinement as cells with spaced integer labels.

A cell (colour class) can split without renumbering the others: labels are spaced
`WIDTH` apart at the start and each cell owns an interval of labels for its parts.
Labels are always in the order of the reference colours (Canonicalizer's docstring).
"""

from __future__ import annotations

WIDTH = 1 << 40  # spacing of the initial cell labels
HALF = WIDTH >> 1


class Cells:
    """A colouring as cells: `colour[o]` is the label of o's cell, `members[label]` its
    objects, `bounds[label]` the interval [lo, hi) the cell may use for its parts. Labels
    (and intervals) are in the order of the reference colours."""

    __slots__ = ("colour", "members", "bounds", "stable")

    def __init__(self, colour: list[int], members: dict | None = None, bounds: dict | None = None):
        self.colour = colour
        self.stable = True
        if members is not None:  # (the lists are never changed in place)
            self.members, self.bounds = members, bounds
            return
        members = {}
        for o, label in enumerate(colour):
            m = members.get(label)
            if m is None:
                members[label] = [o]
            else:
                m.append(o)
        self.members = members
        self.bounds = {label: (label - HALF, label + HALF) for label in members}
        self.stable = True

    def split(self, splits) -> list[int]:
        """Replace cells by their parts: splits = [(label, [part, ...] in order)]. The
        largest part keeps the label; the objects that got a new label are returned."""
        plans = []
        for label, parts in splits:
            plan = self._plan(label, parts)
            if plan is None:
                self._respace()
                return self.split([(self.colour[parts[0][0]], parts) for _, parts in splits])
            plans.append(plan)
        colour, members, bounds = self.colour, self.members, self.bounds
        changed: list[int] = []
        for label, parts, keep, intervals in plans:
            for i, part in enumerate(parts):
                lo, hi = intervals[i]
                if i == keep:
                    members[label] = part
                    bounds[label] = (lo, hi)
                    continue
                new = (lo + hi) >> 1
                members[new] = part
                bounds[new] = (lo, hi)
                for o in part:
                    colour[o] = new
                changed.extend(part)
        return changed

    def _plan(self, label: int, parts):
        lo, hi = self.bounds[label]
        k = len(parts)
        if k == 2:
            if len(parts[0]) >= len(parts[1]):  # keep the first: (label, hi) for the second
                if hi - label < 2:
                    return None
                mid = (label + 1 + hi) >> 1
                return label, parts, 0, ((lo, mid), (mid, hi))
            if label - lo < 1:
                return None
            mid = (lo + label + 1) >> 1
            if mid > label:
                mid = label
            return label, parts, 1, ((lo, mid), (mid, hi))
        keep, best = 0, -1
        for i, part in enumerate(parts):
            if len(part) > best:
                keep, best = i, len(part)
        below, above = keep, k - 1 - keep
        # [lo, label) in below+1 pieces (the last one is the kept part's), likewise (label, hi)
        wb = (label - lo) // (below + 1) if below else 0
        wa = (hi - label - 1) // (above + 1) if above else 0
        if (below and wb < 1) or (above and wa < 1):
            return None
        intervals = []
        for i in range(below):
            intervals.append((lo + i * wb, lo + (i + 1) * wb))
        k_lo = lo + below * wb
        k_hi = label + 1 + wa if above else hi
        intervals.append((k_lo, k_hi))
        for i in range(above):
            a = k_hi + i * wa
            intervals.append((a, a + wa if i < above - 1 else hi))
        return label, parts, keep, intervals

    def _respace(self) -> None:
        """Fresh, evenly spaced labels in the same order."""
        colour = self.colour
        members: dict = {}
        bounds: dict = {}
        width = max(WIDTH, 4 * (len(colour) + 1))  # room for any split of one cell
        half = width >> 1
        for i, label in enumerate(sorted(self.members)):
            new = i * width + half
            objs = self.members[label]
            members[new] = objs
            bounds[new] = (new - half, new + half)
            for o in objs:
                colour[o] = new
        self.members.clear()  # in place: callers hold these dicts
        self.members.update(members)
        self.bounds.clear()
        self.bounds.update(bounds)


def rerank(values: list[int]) -> list[int]:
    rank = {v: i for i, v in enumerate(sorted(set(values)))}
    return [rank[v] for v in values]
