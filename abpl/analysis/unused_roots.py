"""Parameters that occur in no condition, effect or symbol owner, but must exist.

`flip_table(robot(Robot) [2], …)` names two robots that nothing else mentions: a binding
needs two distinct robots, whichever they are, and every choice gives the same ground
action. Such a parameter is a *requirement on the object count* (at least `size` objects
of its type; objects are fixed, so this is static) and not a choice: a backend may leave
it out of the action and complete it with any distinct objects when a plan is read back.

A parameter qualifies only when all of its elements are unmentioned and its distinctness
pairs stay within it (the IR only makes elements of one group parameter distinct).
IR only: pure functions from the program to frozen results.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..ir.model import Program, Root, Schema
from .roots_used import mentioned_roots


@dataclass(frozen=True)
class UnusedParam:
    param: int  # index into schema.params
    roots: tuple[Root, ...]  # its roots (the elements of a group parameter)
    type: str
    size: int  # how many distinct objects of `type` a binding needs

    def satisfiable(self, program: Program) -> bool:
        return len(program.objects_of_type(self.type)) >= self.size


@dataclass(frozen=True)
class UnusedRoots:
    params: tuple[UnusedParam, ...]

    @property
    def roots(self) -> frozenset[Root]:
        return frozenset(r for p in self.params for r in p.roots)

    def satisfiable(self, program: Program) -> bool:
        """Whether the program has enough objects for every unused parameter."""
        return all(p.satisfiable(program) for p in self.params)


def unused_roots(schema: Schema) -> UnusedRoots:
    used = mentioned_roots(schema)
    out = []
    for pi, p in enumerate(schema.params):
        roots = (Root.param(pi),) if p.size is None else tuple(Root.param(pi, k) for k in range(p.size))
        if any(r in used for r in roots):
            continue
        inside = set(roots)
        if any((a in inside) != (b in inside) for a, b in schema.distinct):
            continue  # tied to another root by distinctness: a real choice
        out.append(UnusedParam(pi, roots, p.type, len(roots)))
    return UnusedRoots(tuple(out))
