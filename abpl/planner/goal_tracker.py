"""The unsatisfied goal parts of the colour cursor's state, by class (for the quotient's context).

`QuotientSpace.reference_context` loops over every goal part of every state: which
are unsatisfied, their objects per colour class in order of appearance, the
subjects whose holders are admitted, the parts on representatives. This keeps the
same facts up to date as the cursor (colour_cursor.py) moves, from the variables
and classes that change, so a context costs in proportion to its representatives:

- `unsat`: the unsatisfied parts; `parts_of[o]`: the unsatisfied parts that mention
  object o, sorted; o's *key* is (its first such part, its position there), the order
  in which the reference meets it;
- `by_class[tree]`: sorted (key, object) of the goal objects of one class;
- `subjects[o]`: how many unsatisfied parts read a property of o;
- `anchored[o]`: the unsatisfied parts whose anchor is o (each part's object that
  the fewest parts mention; -1 for a part without objects), so that the parts on a set
  of objects are found from it.
"""

from __future__ import annotations

from bisect import bisect_left, insort


class GoalTracker:
    def __init__(self, parts, holds, parts_of_var: dict):
        self.parts = parts
        self.holds = holds
        self.parts_of_var = parts_of_var
        self.objects = [tuple(dict.fromkeys(p.objects)) for p in parts]  # distinct, in order
        mentions: dict = {}
        for objs in self.objects:
            for o in objs:
                mentions[o] = mentions.get(o, 0) + 1
        self.anchor = [min(objs, key=lambda o: (mentions[o], o)) if objs else -1 for objs in self.objects]
        self.subject_of = [tuple(t[1] for t in p.resolved[1:] if t[0] == "p") for p in parts]
        self.unsat: set = set()
        self.parts_of: dict = {}
        self.key: dict = {}
        self.by_class: dict = {}
        self.subjects: dict = {}
        self.anchored: dict = {}

    def reset(self, values, ids) -> None:
        self.unsat, self.parts_of, self.key, self.by_class = set(), {}, {}, {}
        self.subjects, self.anchored = {}, {}
        for i, p in enumerate(self.parts):
            if not self.holds(p, values):
                self._unsat(i, ids)

    def changed(self, variables, values, ids) -> None:
        """After the cursor set these variables (classes as `ids` says)."""
        touched = set()
        for var in variables:
            touched.update(self.parts_of_var.get(var, ()))
        for i in sorted(touched):
            now = not self.holds(self.parts[i], values)
            if now != (i in self.unsat):
                if now:
                    self._unsat(i, ids)
                else:
                    self._sat(i, ids)

    def reclass(self, o: int, old, new) -> None:
        """Object o moved from tree `old` to `new`."""
        k = self.key.get(o)
        if k is not None:
            self._drop(old, (k, o))
            self._file(new, (k, o))

    # -- updates
    def _unsat(self, i: int, ids) -> None:
        self.unsat.add(i)
        for o in self.objects[i]:
            lst = self.parts_of.get(o)
            if lst is None:
                self.parts_of[o] = [i]
            else:
                insort(lst, i)
            self._rekey(o, ids)
        for s in self.subject_of[i]:
            self.subjects[s] = self.subjects.get(s, 0) + 1
        insort(self.anchored.setdefault(self.anchor[i], []), i)

    def _sat(self, i: int, ids) -> None:
        self.unsat.discard(i)
        for o in self.objects[i]:
            lst = self.parts_of[o]
            del lst[bisect_left(lst, i)]
            if not lst:
                del self.parts_of[o]
            self._rekey(o, ids)
        for s in self.subject_of[i]:
            c = self.subjects[s] - 1
            if c:
                self.subjects[s] = c
            else:
                del self.subjects[s]
        a = self.anchor[i]
        lst = self.anchored[a]
        del lst[bisect_left(lst, i)]
        if not lst:
            del self.anchored[a]

    def _rekey(self, o: int, ids) -> None:
        lst = self.parts_of.get(o)
        new = None if not lst else (lst[0], self.objects[lst[0]].index(o))
        old = self.key.get(o)
        if new == old:
            return
        if old is not None:
            self._drop(ids[o], (old, o))
            del self.key[o]
        if new is not None:
            self.key[o] = new
            self._file(ids[o], (new, o))

    def _file(self, c, item) -> None:
        lst = self.by_class.get(c)
        if lst is None:
            self.by_class[c] = [item]
        else:
            insort(lst, item)

    def _drop(self, c, item) -> None:
        lst = self.by_class[c]
        del lst[bisect_left(lst, item)]
        if not lst:
            del self.by_class[c]
