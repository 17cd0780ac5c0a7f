"""Choosing which physical part and hole each blueprint object and spot stands for.

ABPL's group members are interchangeable (docs/language.md, group semantics): the planner's
`top.hole[1]` is any member of the top's group of holes, and `trestle[1]` any trestle of the
group. So the correspondence with the kit is free up to those permutations, and has to be chosen
so that the recipe's final state is the target assembly: every pair of spots the recipe leaves
attached must be a mating of assembly.json.

`choose(variables, pairs, mates)` is a small backtracking search over plain values:

- a variable (any hashable key) has a pool and candidate values, the first its literal one;
  variables of one pool take distinct values (objects of one blueprint group and one kit type
  take distinct instances, the spots of one group of one object distinct holes);
- a pair is ((object variable, spot variable), (object variable, spot variable)): its two sides
  stand for (instance, hole) = (value of the object variable, value of the spot variable), and the
  two must be a mating, `mates[(instance, hole)]` holding the other;
- nested groups (a part's group of blocks, each a group of holes: ikeabot.preplan.blocks): a spot
  variable may have a `parent`, its block's variable, whose value (which of the part's blocks it
  stands for) each of the spot's candidate holes `implies`; a block is permuted as a whole within
  its part (the blocks of one group take distinct values), its holes within it (a spot takes only
  holes of its block's value, and choosing a spot's hole chooses its block);

Pairs are taken in a connected order (each next pair touching an object already chosen, when one
does), candidates literal first, and after each choice every pair left must still have an
option (forward checking), so a mapping that is the literal one is found without backtracking.
Variables no pair constrains take their literal value (the first free candidate). No mapping:
`NoCorrespondence` with the pair that could not be matched and the pairs matched before it.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Variable:
    pool: object
    candidates: tuple  # the literal value first
    parent: object = None  # nested groups: the variable of the block this spot belongs to
    implies: tuple = ()  # with a parent: (candidate, the parent's value it needs), for every candidate

    def needs(self, value):
        return dict(self.implies)[value]


class NoCorrespondence(Exception):
    def __init__(self, pair, alone: bool, before: tuple = (), gave_up: bool = False):
        super().__init__(f"no correspondence for {pair}")
        self.pair, self.alone, self.before, self.gave_up = pair, alone, before, gave_up


class _Search:
    def __init__(self, variables: dict, mates: dict, budget: int):
        self.vars, self.mates, self.budget = variables, mates, budget
        self.value: dict = {}
        self.used: dict = {}
        self.nodes = 0

    def free(self, var) -> list:
        if var in self.value:
            return [self.value[var]]
        v = self.vars[var]
        used = self.used.get(v.pool, ())
        out = [c for c in v.candidates if c not in used]
        if v.parent is not None:  # a spot of a block: a hole of the block's value, or of a block still free
            if v.parent in self.value:
                out = [c for c in out if v.needs(c) == self.value[v.parent]]
            else:
                taken = self.used.get(self.vars[v.parent].pool, ())
                out = [c for c in out if v.needs(c) not in taken]
        return out

    def options(self, pair):
        """The (a, b) physical ends the pair can still stand for."""
        (oa, sa), (ob, sb) = pair
        ends_b = {(i, h) for i in self.free(ob) for h in self.free(sb)}
        for i in self.free(oa):
            for h in self.free(sa):
                for pb in self.mates.get((i, h), ()):
                    if pb in ends_b and self._compatible(pair, (i, h), pb):
                        yield (i, h), pb

    def _compatible(self, pair, pa, pb) -> bool:
        """The two sides' choices agree with each other (one variable, one value; one pool, two values)."""
        (oa, sa), (ob, sb) = pair
        checks = [((oa, pa[0]), (ob, pb[0])), ((sa, pa[1]), (sb, pb[1]))]
        ka, kb = self.vars[sa].parent, self.vars[sb].parent
        if ka is not None and kb is not None:  # the two spots' blocks, as their holes need them
            checks.append(((ka, self.vars[sa].needs(pa[1])), (kb, self.vars[sb].needs(pb[1]))))
        for (x, vx), (y, vy) in checks:
            if x == y and vx != vy:
                return False
            if (x != y and x not in self.value and y not in self.value
                    and self.vars[x].pool == self.vars[y].pool and vx == vy):
                return False
        return True

    def assign(self, pair, pa, pb) -> list:
        (oa, sa), (ob, sb) = pair
        done = []
        for var, val in ((oa, pa[0]), (sa, pa[1]), (ob, pb[0]), (sb, pb[1])):
            if var not in self.value:
                self.set(var, val, done)
                parent = self.vars[var].parent
                if parent is not None and parent not in self.value:
                    self.set(parent, self.vars[var].needs(val), done)
        return done

    def set(self, var, val, done: list) -> None:
        self.value[var] = val
        self.used.setdefault(self.vars[var].pool, set()).add(val)
        done.append(var)

    def undo(self, done: list) -> None:
        for var in done:
            self.used[self.vars[var].pool].discard(self.value.pop(var))

    def solve(self, order: list, i: int, deepest: list) -> bool:
        """Match order[i:]; `deepest` keeps [pairs matched, the pair left without an option, those matched]
        for the furthest the search came."""
        if i == len(order):
            return True
        self.nodes += 1
        if self.nodes > self.budget:
            raise NoCorrespondence(order[i], False, tuple(order[:i]), gave_up=True)
        for pa, pb in list(self.options(order[i])):
            done = self.assign(order[i], pa, pb)
            blocked = next((p for p in order[i + 1:] if next(self.options(p), None) is None), None)
            if blocked is None and self.solve(order, i + 1, deepest):
                return True
            if blocked is not None and i + 1 > deepest[0]:
                deepest[:] = [i + 1, blocked, tuple(order[:i + 1])]
            self.undo(done)
        return False


def connected_order(pairs) -> list:
    """The pairs, each next one touching an object variable of those before it when one does."""
    left, order, touched = list(pairs), [], set()
    while left:
        k = next((k for k, ((oa, _), (ob, _)) in enumerate(left) if oa in touched or ob in touched), 0)
        pair = left.pop(k)
        order.append(pair)
        touched.update((pair[0][0], pair[1][0]))
    return order


def choose(variables: dict, pairs, mates: dict, budget: int = 200_000) -> dict:
    """variable -> value for every variable, every pair a mating; NoCorrespondence otherwise."""
    search = _Search(variables, mates, budget)
    order = connected_order(pairs)
    for pair in order:
        if next(search.options(pair), None) is None:
            raise NoCorrespondence(pair, True)
    deepest = [-1, None, ()]
    if not search.solve(order, 0, deepest):
        _, pair, before = deepest
        raise NoCorrespondence(pair, False, before)
    for var in sorted(variables, key=lambda x: variables[x].parent is not None):
        if var not in search.value:  # unconstrained: the first free candidate, literal first (blocks before
            search.set(var, search.free(var)[0], [])  # their holes, each hole in its block's value)
    return dict(search.value)
