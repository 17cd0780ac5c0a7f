"""Search states stored as differences from their parent, with an incremental (Zobrist) hash.

A state of a large task is a tuple of every variable (9,000 for Lack with 1,024
tables, 74 KB); the searches keep every generated state, which would take
gigabytes. A `DiffState` holds its parent, the variables its action changed, its
depth and a 64-bit Zobrist hash (the XOR of one random key per (variable, value),
updated from the changed variables only). Every `CHECKPOINT`-th level keeps the whole
tuple; `values()` rebuilds a state from its nearest such ancestor (at most
CHECKPOINT - 1 differences). Equality is exact: equal hashes, then equal values.

The keys are a fixed function of (variable, value) (splitmix64), so hashes, and with
them everything downstream, are the same in every run.
"""

from __future__ import annotations

CHECKPOINT = 32
_MASK = (1 << 64) - 1


def zobrist_key(var: int, value) -> int:
    """A fixed 64-bit key of one fact (splitmix64 of the variable and the value's code)."""
    code = -1 if value is None else -3 if value is True else -2 if value is False else value
    x = (var * 0x9E3779B97F4A7C15 + (code + 7) * 0xBF58476D1CE4E5B9) & _MASK
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK
    return x ^ (x >> 31)


def zobrist(values: tuple) -> int:
    h = 0
    for var, value in enumerate(values):
        h ^= zobrist_key(var, value)
    return h


class DiffState:
    """One state: `parent` (None for a root), `diff` ((variable, new value), ...) sorted by
    variable, `olds` (the parent's values of those variables), `depth`, `hash` and, at
    checkpoints, `full` (the whole tuple). `cdiff` is free for a colouring's difference
    from the parent's (colour_cursor.py), `unsat` for a count of unsatisfied goal
    conditions (quotient.py), both kept with the state."""

    __slots__ = ("parent", "diff", "olds", "depth", "hash", "full", "cdiff", "unsat", "__weakref__")

    def __init__(self, parent: "DiffState | None", diff: tuple, h: int, full: tuple | None = None,
                 olds: tuple = ()):
        self.parent = parent
        self.diff = diff
        self.olds = olds
        self.cdiff = None
        self.unsat = None
        self.depth = 0 if parent is None else parent.depth + 1
        self.hash = h
        self.full = None
        if full is None and self.depth % CHECKPOINT == 0:
            full = _rebuild(self)
        self.full = full

    @classmethod
    def root(cls, values: tuple) -> "DiffState":
        return cls(None, (), zobrist(values), tuple(values))

    def child(self, values: tuple, changes: dict) -> "DiffState":
        """The state after setting `changes` {variable: value} in this one, whose values are
        `values`; only real changes are kept (the caller drops an empty result)."""
        h = self.hash
        diff = []
        olds = []
        for var in sorted(changes):
            new = changes[var]
            old = values[var]
            if new != old or type(new) is not type(old):
                diff.append((var, new))
                olds.append(old)
                h ^= zobrist_key(var, old) ^ zobrist_key(var, new)
        return DiffState(self, tuple(diff), h, olds=tuple(olds))

    def values(self) -> tuple:
        return self.full if self.full is not None else _rebuild(self)

    def __hash__(self) -> int:
        return self.hash

    def __eq__(self, other) -> bool:
        if self is other:
            return True
        if type(other) is not DiffState:
            return NotImplemented
        if self.hash != other.hash:
            return False
        if self.parent is other.parent and self.parent is not None:
            return self.diff == other.diff
        return self.values() == other.values()

    def __repr__(self) -> str:
        return f"DiffState(depth={self.depth}, hash={self.hash:#x}, diff={self.diff!r})"


def _rebuild(state: DiffState) -> tuple:
    chain = []
    s = state
    while s.full is None:
        chain.append(s.diff)
        s = s.parent
    new = list(s.full)
    for diff in reversed(chain):
        for var, value in diff:
            new[var] = value
    return tuple(new)
