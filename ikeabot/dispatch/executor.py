"""The contract between the dispatcher and whatever carries its steps out.

The dispatcher decides *who* does *what* and *when it may start*; an executor
carries a started step out and says when it ended and whether it worked. Two
executors implement this protocol:

- the timed executor (`ikeabot.dispatch`): a step lasts its duration from the
  duration table (the paper's figures by default) and always succeeds, unless
  a fault model says otherwise;
- the physics executor (`ikeabot.sim`): a step lasts as long as its
  controllers take in one MuJoCo world shared by every robot, and fails with
  the cause the physics gives (`missed hole`, `dropped part`, `joint limit`, ...).

The dispatcher's loop, whichever executor runs:

    executor.start(job)               # for each step it allocates now
    outcomes = executor.advance(until)  # runs until a job ends (or `until`)
    # apply the effects of the jobs that succeeded, retry/re-plan failed ones

Times are schedule seconds from the start of the run (for physics: simulated
seconds). A failed job has no symbolic effects; the executor leaves the world
in a state consistent with the step's preconditions still holding or with
them no longer holding, and says which in `Outcome.state_kept` (a dropped part
is no longer held: the dispatcher must not assume it is).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from abpl.ir.model import Root


@dataclass(frozen=True)
class Job:
    """One attempt at one step, with every argument bound."""

    id: int  # unique per attempt within a run
    step: int  # 0-based position of the step in the dispatched steps
    action: str  # the ABPL action's name
    binding: tuple[tuple[Root, int], ...]  # complete binding: every root of the action → object id
    robots: tuple[str, ...]  # the robots doing it (object paths), in parameter order
    grounded: str  # human-readable, e.g. `pick_up_leg(robot[0], leg[1])`
    attempt: int = 1  # 1 for the first try, 2.. for retries of the same step


@dataclass(frozen=True)
class Outcome:
    """How a job ended."""

    job: int  # Job.id
    ok: bool
    time: float  # schedule seconds at which it ended
    cause: str | None = None  # short and stable for failures: 'missed hole', 'dropped part', 'joint limit', 'robot stopped', ...
    detail: str = ""  # one sentence for a person
    state_kept: bool = True  # False when the physical state no longer matches the step's pre-state (see module doc)
    state: tuple | None = None  # with state_kept False: the symbolic state read back from the world, if the executor can


class Executor(Protocol):
    """What the dispatcher needs from an executor."""

    @property
    def now(self) -> float:  # schedule seconds
        ...

    def start(self, job: Job, state: tuple) -> None:
        """Begin `job` at `now`. `state` is the symbolic state the dispatcher holds when it starts
        (the program's state variables, abpl.ir semantics)."""

    def advance(self, until: float | None = None) -> list[Outcome]:
        """Run until at least one running job ends, or until `until` (then possibly []), and return
        the jobs that ended at the new `now`. With no job running: move `now` to `until` (if given)
        and return []."""

    def stop_robot(self, robot: str) -> list[Outcome]:
        """A robot stops for good (a fault) at `now`: its running job ends failed with cause
        'robot stopped', and it takes no further job."""

