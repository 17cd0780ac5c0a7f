"""The timed executor: a step lasts its duration and succeeds, unless a fault model says otherwise.

A job's duration is the duration table's figure for its action (the paper's
by default, the team file's overrides first) divided by the slowest speed
factor among its robots. `FaultModel` makes jobs fail, reproducibly: a
per-action probability (drawn from a generator seeded with the model's seed
and the job's step, attempt and action, so the same run fails the same way
whatever else happens), or scripted failures (`FaultModel.script`: the n-th
job matching a pattern fails). A failure
ends the job at the same time a success would, with its cause; a failure
whose cause drops the part (`dropped part`) leaves the state off the step's
pre-state: the robots' arms hold nothing (Outcome.state).
"""
from __future__ import annotations

import fnmatch
import hashlib
import random
from dataclasses import dataclass, field

from abpl.ir.model import Program

from .durations import DurationTable
from .executor import Job, Outcome
from .team import Team

DROPS = ("dropped part",)


@dataclass(frozen=True)
class Fault:
    action: str  # action-name pattern
    outcomes: tuple[tuple[float, str], ...]  # (probability, cause): one draw per job, exclusive


@dataclass(frozen=True)
class FaultModel:
    """Which jobs fail. `faults`: per action-name pattern, the first that matches; `script`: (pattern
    on Job.grounded — `*` any text, brackets literal —, n, cause): the n-th job that matches fails
    for sure, whichever step it belongs to (a retry, or a step of a new recipe, counts on)."""

    faults: tuple[Fault, ...] = ()
    seed: int = 0
    script: tuple[tuple[str, int, str], ...] = ()  # (pattern on Job.grounded, attempt, cause)

    def outcome(self, job: Job, seen=None) -> str | None:
        """The cause of the job's failure, or None when it succeeds. `seen`: a dict the caller keeps,
        counting the jobs each script pattern matched so far."""
        seen = {} if seen is None else seen
        scripted = None
        for pattern in dict.fromkeys(p for p, _, _ in self.script):
            if fnmatch.fnmatchcase(job.grounded, pattern.replace("[", "[[]")):
                seen[pattern] = seen.get(pattern, 0) + 1
        for pattern, nth, cause in self.script:
            if scripted is None and seen.get(pattern) == nth and \
                    fnmatch.fnmatchcase(job.grounded, pattern.replace("[", "[[]")):
                scripted = cause
        if scripted is not None:
            return scripted
        for f in self.faults:
            if fnmatch.fnmatchcase(job.action, f.action):
                key = f"{self.seed}:{job.step}:{job.attempt}:{job.grounded}".encode()
                draw = random.Random(int.from_bytes(hashlib.sha256(key).digest()[:8], "big")).random()
                for p, cause in f.outcomes:
                    if draw < p:
                        return cause
                    draw -= p
                return None
        return None

    @staticmethod
    def paper(seed: int = 0, scale: float = 1.0) -> "FaultModel":
        """The paper's twelve trials as rates (Section IX): 0/48 pickups, 4/48 placements (a screw missed
        the hole), 1/48 attachments (the screwing device failed) failed; `scale` multiplies them."""
        miss, screw = min(0.5, scale * 4 / 48), min(0.5, scale * 1 / 48)
        return FaultModel((Fault("pick_up*", ((0.0, "dropped part"),)),
                           Fault("attach*", ((miss, "missed hole"), (screw, "screwing failed"))),
                           Fault("place*", ((miss, "missed hole"),)),
                           Fault("screw*", ((screw, "screwing failed"),))), seed)


@dataclass
class _Running:
    job: Job
    end: float
    cause: str | None
    state: tuple


@dataclass
class TimedExecutor:
    program: Program
    durations: DurationTable = field(default_factory=DurationTable)
    speeds: dict[str, float] = field(default_factory=dict)  # robot name → speed factor
    faults: FaultModel | None = None
    _now: float = 0.0
    _running: dict[int, _Running] = field(default_factory=dict)
    _stopped: set[str] = field(default_factory=set)
    _seen: dict = field(default_factory=dict)

    @staticmethod
    def for_team(program: Program, team: Team | None, durations: DurationTable | None = None,
                 faults: FaultModel | None = None) -> "TimedExecutor":
        table = durations or DurationTable()
        speeds = {}
        if team is not None:
            table = table.with_overrides(team.durations)
            speeds = {r.name: r.speed for r in team.robots}
        return TimedExecutor(program, table, speeds, faults)

    @property
    def now(self) -> float:
        return self._now

    def duration(self, job: Job) -> float:
        base = self.durations.duration(job.action)
        speed = min((self.speeds.get(r, 1.0) for r in job.robots), default=1.0)
        return base / speed

    def start(self, job: Job, state: tuple) -> None:
        if any(r in self._stopped for r in job.robots):
            raise ValueError(f"job {job.id}: a stopped robot cannot start {job.grounded}")
        cause = self.faults.outcome(job, self._seen) if self.faults is not None else None
        self._running[job.id] = _Running(job, self._now + self.duration(job), cause, state)

    def _outcome(self, r: _Running) -> Outcome:
        if r.cause is None:
            return Outcome(r.job.id, True, r.end)
        if r.cause in DROPS:
            return Outcome(r.job.id, False, r.end, r.cause, f"{r.job.grounded}: {r.cause}", False,
                           state=self._dropped(r))
        return Outcome(r.job.id, False, r.end, r.cause, f"{r.job.grounded}: {r.cause}")

    def _dropped(self, r: _Running) -> tuple:
        """The pre-state with every object-valued variable of the job's robots set to None."""
        robots = {self.program.object_by_path(n) for n in r.job.robots}
        state = list(r.state)
        for var in self.program.variables:
            obj = var.object
            while obj is not None and obj not in robots:
                obj = self.program.objects[obj].parent
            if obj is not None and not var.type.is_bool:
                state[var.id] = None
        return tuple(state)

    def advance(self, until: float | None = None) -> list[Outcome]:
        if not self._running:
            if until is not None:
                self._now = max(self._now, until)
            return []
        end = min(r.end for r in self._running.values())
        if until is not None and until < end:
            self._now = max(self._now, until)
            return []
        self._now = end
        done = sorted((r for r in self._running.values() if r.end == end), key=lambda r: r.job.id)
        for r in done:
            del self._running[r.job.id]
        return [self._outcome(r) for r in done]

    def stop_robot(self, robot: str) -> list[Outcome]:
        self._stopped.add(robot)
        out = []
        for jid, r in sorted(self._running.items()):
            if robot in r.job.robots:
                del self._running[jid]
                out.append(Outcome(jid, False, self._now, "robot stopped", f"{robot} stopped during {r.job.grounded}"))
        return out
