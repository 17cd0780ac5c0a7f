"""Views of facts for the binder: which values each state variable may have.

Exactly one in a concrete state (`StateView`), a set in relaxed reachability
(`RelaxedView`); both answer `values(var)` and `holders(prop, value)` (a reverse
index), and may restrict the objects roots bind to (`allowed`, see quotient.py).
"""

from __future__ import annotations

from collections.abc import Iterable

from ..ir.model import Program


class StateView:
    """A concrete state: one value per variable, with a lazily built reverse index."""

    __slots__ = ("state", "_program", "_rev", "up_cache", "allowed", "allowed_cache")

    def __init__(self, program: Program, state: tuple, allowed=None):
        self.state = state
        self._program = program
        self._rev = None
        self.up_cache: dict = {}
        self.allowed = allowed  # when a set: roots bind only these objects (see quotient.py)
        self.allowed_cache: dict = {}

    def values(self, var: int):
        return (self.state[var],)

    def holders(self, prop: str, value) -> Iterable[int]:
        if self._rev is None:
            rev: dict = {}
            state, allowed = self.state, self.allowed
            for v in self._program.variables:
                if allowed is None or v.object in allowed:  # a restricted view binds only its objects
                    rev.setdefault((v.prop, state[v.id]), []).append(v.object)
            self._rev = rev
        return self._rev.get((prop, value), ())


class RelaxedView:
    """Relaxed reachability: every variable may hold any value reached so far."""

    allowed = None  # roots bind any object (see quotient.py for a restricted view)

    def __init__(self, program: Program, state: tuple):
        self._program = program
        self.sets: list[set] = [{v} for v in state]
        self.rev: dict = {}
        self.up_cache: dict = {}  # (prop, value, path) -> (size of the holder set, owners); sets only grow
        for v in program.variables:
            self.rev.setdefault((v.prop, state[v.id]), set()).add(v.object)

    def values(self, var: int):
        return self.sets[var]

    def holders(self, prop: str, value) -> Iterable[int]:
        return self.rev.get((prop, value), ())

    def add(self, var: int, value) -> bool:
        s = self.sets[var]
        if value in s:
            return False
        s.add(value)
        v = self._program.variables[var]
        self.rev.setdefault((v.prop, value), set()).add(v.object)
        return True
