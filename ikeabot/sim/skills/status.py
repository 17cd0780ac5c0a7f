"""The result of one tick of a skill or action: running, done, or failed with a short stable cause.

Every skill and action has `tick(t: float) -> Status`: it reads the simulated state, writes only
actuator controls (and switches welds, see robot/handle.py), and returns a Status. Once a skill
is done or failed, later ticks return the same Status and write nothing.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

CAUSES = ("missed hole", "dropped part", "joint limit", "singular", "unreachable", "blocked", "timeout", "unstable")
# ('unstable' is the executor's: the physics diverged or dropped contacts, ikeabot.sim.guard)


@dataclass(frozen=True)
class Status:
    state: str  # 'running' | 'done' | 'failed'
    cause: str | None = None  # one of CAUSES when failed
    detail: str = ""  # one sentence for a person

    @property
    def running(self) -> bool:
        return self.state == "running"

    @property
    def done(self) -> bool:
        return self.state == "done"

    @property
    def failed(self) -> bool:
        return self.state == "failed"


RUNNING = Status("running")
DONE = Status("done")


def failed(cause: str, detail: str = "") -> Status:
    if cause not in CAUSES:
        raise ValueError(f"unknown failure cause {cause!r} (expected one of {', '.join(CAUSES)})")
    return Status("failed", cause, detail)


class Skill(ABC):
    """Base: latches the first non-running Status; subclasses implement `step(t, dt)`."""

    def __init__(self):
        self._status = RUNNING
        self._t0: float | None = None
        self._last: float | None = None

    @property
    def status(self) -> Status:
        return self._status

    def elapsed(self, t: float) -> float:
        return 0.0 if self._t0 is None else t - self._t0

    def tick(self, t: float) -> Status:
        if not self._status.running:
            return self._status
        if self._t0 is None:
            self._t0 = t
        dt = 0.0 if self._last is None else max(0.0, t - self._last)
        self._last = t
        self._status = self.step(t, dt)
        return self._status

    @abstractmethod
    def step(self, t: float, dt: float) -> Status:
        """One control tick: read the state, write ctrl, say how the skill stands."""


class Sequence(Skill):
    """Runs skills one after another; each entry is a Skill or a callable returning one (built when reached)."""

    def __init__(self, *parts):
        super().__init__()
        self.parts = list(parts)
        self.index = 0
        self.current: Skill | None = None

    def step(self, t, dt):
        while self.index < len(self.parts):
            if self.current is None:
                part = self.parts[self.index]
                self.current = part if isinstance(part, Skill) else part()
            st = self.current.tick(t)
            if st.running:
                return st
            if st.failed:
                return st
            self.index += 1
            self.current = None
        return DONE


class Parallel(Skill):
    """Runs skills together; done when all are, failed as soon as one fails."""

    def __init__(self, *parts: Skill):
        super().__init__()
        self.parts = list(parts)

    def step(self, t, dt):
        states = [p.tick(t) for p in self.parts]
        for st in states:
            if st.failed:
                return st
        return DONE if all(st.done for st in states) else RUNNING


class Call(Skill):
    """Does one thing once (switch a weld, open a gripper command) and is done."""

    def __init__(self, fn):
        super().__init__()
        self.fn = fn

    def step(self, t, dt):
        out = self.fn()
        return out if isinstance(out, Status) else DONE


class Wait(Skill):
    def __init__(self, seconds: float):
        super().__init__()
        self.seconds = seconds

    def step(self, t, dt):
        return DONE if self.elapsed(t) >= self.seconds else RUNNING
