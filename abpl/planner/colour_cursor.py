"""The colour refinement of the quotient search's states, moved along the search tree.

One mutable position (the values, the references into each object, each object's
refinement tree and the count of every tree; analysis.symmetry.incremental) is kept
for one DiffState at a time. Moving to another state undoes the differences up to
the common ancestor and applies those down to the target; a state entered for the
first time recomputes only the components its action touched and keeps the
difference of its trees (`DiffState.cdiff`), so entering it again costs nothing
more than applying it. In a best-first search the next state to colour is mostly a
child or a close relative of the last, so a colouring costs in proportion to what
the actions change, not to the task (plus the ranks of the trees present, see
`TreeColours.dense`).
"""

from __future__ import annotations

from bisect import bisect_left, insort

from ..analysis.symmetry.incremental import TreeColours
from .qstate import DiffState


class Colours:
    """One state's colours (`colour[o]`, as a list would give them) from a snapshot of the
    trees and their ranks."""

    __slots__ = ("ids", "rank")

    def __init__(self, ids: list, rank: dict):
        self.ids, self.rank = ids, rank

    def __getitem__(self, o: int) -> int:
        return self.rank[self.ids[o]]

    def __len__(self) -> int:
        return len(self.ids)

    def __iter__(self):
        return map(self.rank.__getitem__, self.ids)

    def __eq__(self, other) -> bool:
        return list(self) == list(other)


def _move(index: dict, o: int, old, new) -> None:
    """Move o from the sorted list index[old] to index[new]."""
    lst = index[old]
    del lst[bisect_left(lst, o)]
    if not lst:
        del index[old]
    lst = index.get(new)
    if lst is None:
        index[new] = [o]
    else:
        insort(lst, o)


class ColourCursor:
    def __init__(self, trees: TreeColours):
        self.trees = trees
        self.node: DiffState | None = None
        self.values: list = []
        self.inc: dict = {}
        self.ids: list = []
        self.count: dict = {}
        self.moves = 0  # edges walked (for profiles)
        self.tracker = None  # kept up to date with the position if set (goal_tracker.GoalTracker)

    def colours(self, node: DiffState) -> "Colours":
        """The state's colours, equal to `Canonicalizer.reference_colours(node.values())`."""
        self.move(node)
        return Colours(list(self.ids), self.trees.ranks(self.count))

    def move(self, target: DiffState) -> None:
        if self.node is target:
            return
        a, b = self.node, target
        up, down = [], []
        while a is not None and b is not None and a is not b:
            if a.depth >= b.depth:
                up.append(a)
                a = a.parent
            else:
                down.append(b)
                b = b.parent
        if a is None or b is None:  # another root: start from it
            root = target
            down = []
            while root.parent is not None:
                down.append(root)
                root = root.parent
            self._reset(root)
        else:
            for node in up:
                self._undo(node)
        for node in reversed(down):
            self._redo(node)
        self.node = target

    def _reset(self, root: DiffState) -> None:
        self.values = list(root.values())
        self.ids, self.count, inc = self.trees.initial(self.values)
        self.inc = {o: set(vs) for o, vs in inc.items()}
        self.node = root
        # members per tree and per (parent, tree), in index order
        members: dict = {}
        by_parent: dict = {}
        parent = self.trees.parent
        for o, i in enumerate(self.ids):
            members.setdefault(i, []).append(o)
            p = parent[o]
            if p >= 0:
                by_parent.setdefault(p, {}).setdefault(i, []).append(o)
        self.members, self.by_parent = members, by_parent
        if self.tracker is not None:
            self.tracker.reset(self.values, self.ids)

    def _set(self, diff, olds, forward: bool) -> None:
        values, inc, is_ref = self.values, self.inc, self.trees.is_ref
        for (var, new), old in zip(diff, olds):
            if not forward:
                new, old = old, new
            values[var] = new
            if is_ref[var]:
                if old is not None:
                    s = inc[old]
                    s.discard(var)
                    if not s:
                        del inc[old]
                if new is not None:
                    s = inc.get(new)
                    if s is None:
                        inc[new] = {var}
                    else:
                        s.add(var)
        if self.tracker is not None:
            self.tracker.changed([var for var, _ in diff], values, self.ids)

    def _recount(self, cdiff, forward: bool) -> None:
        ids, count, members, by_parent, parent = self.ids, self.count, self.members, self.by_parent, self.trees.parent
        for o, old, new in cdiff:
            if not forward:
                old, new = new, old
            ids[o] = new
            c = count[old] - 1
            if c:
                count[old] = c
            else:
                del count[old]
            count[new] = count.get(new, 0) + 1
            _move(members, o, old, new)
            p = parent[o]
            if p >= 0:
                _move(by_parent[p], o, old, new)
            if self.tracker is not None:
                self.tracker.reclass(o, old, new)

    def _redo(self, node: DiffState) -> None:
        self.moves += 1
        self._set(node.diff, node.olds, True)
        if node.cdiff is None:
            trees, var_obj, is_ref = self.trees, self.trees.var_obj, self.trees.is_ref
            seeds = set()
            for (var, new), old in zip(node.diff, node.olds):
                seeds.add(var_obj[var])
                if is_ref[var]:
                    if new is not None:
                        seeds.add(new)
                    if old is not None:
                        seeds.add(old)
            objs = trees.component(seeds, self.values, self.inc)
            ids = self.ids
            node.cdiff = tuple((o, ids[o], i) for o, i in trees.trees(objs, self.values, self.inc).items()
                               if ids[o] != i)
        self._recount(node.cdiff, True)

    def _undo(self, node: DiffState) -> None:
        self.moves += 1
        self._recount(node.cdiff, False)
        self._set(node.diff, node.olds, False)
