"""Compliant search for a hole the screw missed: probe a spiral of small lateral offsets about the
hole where the robot believes it is, each tried by advancing onto the hole and feeling for capture.

    Search.spiral(pitch=0.004, radius=0.014)   # the probes, nearest first
    Screw(..., search=Search.spiral())         # skills.screw uses it on a miss

Why a spiral: the hole's true position differs from the part file's (a drilled hole 1-2 mm off,
`Noise.hole_pos_m`) and the part's sensed pose has localisation error, so aligning on the believed
hole may leave the screw off the true hole's axis by more than it can be captured (4 mm). A robot
does what a person does with a screw that will not bite: it feels around the spot. The probes
form a square grid of `pitch` (with capture radius c and alignment error e, a pitch up to
sqrt(2)·(c − e) leaves no gap; 4 mm for c = 4 mm, e = 1 mm), every node within `radius` of the
believed hole, tried nearest first — the order of the error's (zero-mean normal) likelihood. With
the paper's noise (σ ≈ 2.9 mm per lateral axis, both holes and the localisation together) 14 mm is
4.8 σ: the search covers the error with probability above 0.9999 and is bounded at 37 probes.

What the search reads: only whether each probe is captured — the yes/no of the screw tip entering
the hole as the part is advanced (skills.screw.Screw.captured, the simulator's contact model of
the thread: the scene's parts do not collide with one another, so capture is decided there from the
two holes' true frames, as it always has been for the first try). The search never reads where the
true hole is: the offsets it tries are fixed before it starts, and it stops at the first capture.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .status import Skill, Status


@dataclass
class Search:
    offsets: tuple[tuple[float, float], ...]  # lateral offsets (m) in the target hole's plane, in try order
    tried: int = 0  # probes done (the believed hole itself is probe 0 and not in `offsets`)
    captured_at: tuple[float, float] | None = None
    radius: float = 0.0  # m: how far from the believed hole the search goes

    @staticmethod
    def spiral(pitch: float = 0.004, radius: float = 0.014) -> "Search":
        """Every node of a square grid of `pitch` within `radius` (m) of the centre, the centre itself
        excluded (the aligned try that missed), nearest first, counter-clockwise within a ring."""
        if pitch <= 0 or radius < pitch:
            raise ValueError(f"search: pitch {pitch} m and radius {radius} m (need 0 < pitch <= radius)")
        n = int(radius / pitch)
        nodes = [(i * pitch, j * pitch) for i in range(-n, n + 1) for j in range(-n, n + 1)
                 if (i, j) != (0, 0) and math.hypot(i, j) * pitch <= radius + 1e-12]
        nodes.sort(key=lambda p: (round(math.hypot(*p), 9), math.atan2(p[1], p[0]) % (2 * math.pi)))
        return Search(tuple(nodes), radius=radius)

    @property
    def probes(self) -> int:
        return len(self.offsets)

    def next(self) -> tuple[float, float] | None:
        """The next offset to try, or None when the search is spent."""
        if self.tried >= len(self.offsets):
            return None
        self.tried += 1
        return self.offsets[self.tried - 1]

    def found(self) -> None:
        """The probe just tried was captured."""
        self.captured_at = self.offsets[self.tried - 1] if self.tried else (0.0, 0.0)

    def summary(self) -> str:
        if self.captured_at is not None:
            u, v = self.captured_at
            return (f"compliant search: captured at probe {self.tried} of {self.probes} "
                    f"({u * 1000:+.0f}, {v * 1000:+.0f}) mm from the believed hole")
        radius = self.radius or max((math.hypot(*p) for p in self.offsets), default=0.0)
        return (f"compliant search: no capture at any of {self.tried} probes within {radius * 1000:.0f} mm "
                f"of the believed hole")


class Reported(Skill):
    """An action whose done Status says what its search did (the job's detail, logged by the dispatcher)."""

    def __init__(self, action: Skill, search: Search):
        super().__init__()
        self.action, self.search = action, search

    def step(self, t, dt):
        st = self.action.tick(t)
        if st.done and self.search.tried:
            return Status("done", None, self.search.summary())
        return st
