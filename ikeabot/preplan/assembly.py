"""The values of the preplanner's search: placed parts, matings, (partial) assemblies, results."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry.transforms import apply_dirs, apply_points
from .mating import KitModel


@dataclass(frozen=True)
class Mating:
    a: tuple[str, int]          # (instance, hole index) already in the assembly
    b: tuple[str, int]          # (instance, hole index) of the part that joined
    fastener: str | None
    position_error: float
    direction_error: float


@dataclass(frozen=True, eq=False)
class Placed:
    instance: str
    type: str
    pose: np.ndarray
    signature: bytes


@dataclass(frozen=True, eq=False)
class Assembly:
    placed: tuple[Placed, ...]
    matings: tuple[Mating, ...]
    free: tuple[tuple[str, int], ...]     # unfilled, available hole ends in order
    fasteners_used: tuple[tuple[str, int], ...]
    cost: float
    bounds: tuple = (np.zeros(3), np.zeros(3))   # world AABB of the placed parts
    unfilled: int = 0                            # holes given up (relaxed search)

    def pose(self, instance):
        return next(p.pose for p in self.placed if p.instance == instance)

    def type_of(self, instance):
        return next(p.type for p in self.placed if p.instance == instance)

    def key(self, model: KitModel) -> tuple:
        """Placements and free holes up to a permutation of identical parts."""
        P, _, _ = world_holes(model, self, self.free)
        q = np.round(P / 0.003 + 0.1234).astype(np.int64)
        free = sorted((self.type_of(i), h) + tuple(x) for (i, h), x in zip(self.free, q.tolist()))
        return tuple(sorted(p.signature for p in self.placed)) + tuple(map(tuple, free)) + (self.unfilled,)


@dataclass(frozen=True, eq=False)
class SearchResult:
    best: Assembly | None
    partial: Assembly
    plausible: int
    nodes: int
    complete: bool
    time_s: float
    unplaced: tuple[str, ...]
    dead_ends: dict = field(default_factory=dict)   # (instance, hole) -> Counter of reasons
    all_attached: "Assembly | None" = None   # best state with every part attached but holes unfilled


def world_holes(model: KitModel, asm: Assembly, holes):
    """Positions, directions and angle references of holes `(instance, index)` in the world."""
    P, D, X = [], [], []
    poses = {p.instance: (p.pose, p.type) for p in asm.placed}
    for inst, i in holes:
        T, t = poses[inst]
        pm = model.parts[t]
        P.append(apply_points(T, pm.Q[i:i + 1])[0])
        D.append(apply_dirs(T, pm.E[i:i + 1])[0])
        X.append(apply_dirs(T, pm.X[i:i + 1])[0])
    return np.array(P).reshape(-1, 3), np.array(D).reshape(-1, 3), np.array(X).reshape(-1, 3)
