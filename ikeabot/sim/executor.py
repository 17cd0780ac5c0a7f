"""The physics executor: the dispatcher's steps carried out by robots in one MuJoCo world.

Implements ikeabot.dispatch.executor.Executor:

    ex = PhysicsExecutor(program, kit, team, Noise.paper(), seed=3)
    ex.start(job, state)          # builds the job's action state machine (from the job's effects)
    outcomes = ex.advance(until)  # physics runs, every running action ticked each control step,
                                  # until one ends (or `until`); Outcomes carry simulated times
    ex.stop_robot("robot[1]")     # a fault: its job fails with 'robot stopped'

Every robot of the team is a youBot in the same world; the actions of different jobs run at the
same time (concurrency in schedule time: `now` is the simulated time, so the last outcome's time
is the makespan). A job's action is chosen from its effects (ikeabot.sim.tasks) and made by
ikeabot.sim.actions from the robots' skills. Before a pick-up or hand-off the part's mass (with
whatever is joined to it) is compared with what the carrying robot can lift: a part too heavy for
the team fails with cause `too heavy`. An action that outlasts `Limits.action_s` fails with cause
`timeout`. When the physics becomes unstable (the guard's first MuJoCo warning of an unstable kind:
NaN or huge accelerations, a full contact buffer, ikeabot.sim.guard) every running step fails with
cause `unstable`, naming the physics step and the simulated time; from then on physics is not
stepped again and every step started fails the same way (`unstable` is set).

Each job leaves a `StepRecord` (action, robots, simulated start and end, ok, cause) in `records`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from abpl.ir.model import Program
from ikeabot.dispatch.executor import Job, Outcome

from .crew import payload_kg
from .kit import SimKit
from .mapping import build_mapping
from .noise import Noise
from .scene import Layout, build_scene
from .tasks import Task, task_of
from .world import World


@dataclass(frozen=True)
class Limits:
    action_s: float = 600.0  # simulated seconds an action may take before it fails with 'timeout'


@dataclass
class StepRecord:
    job: int
    step: int  # 0-based, as in Job.step
    action: str
    grounded: str
    task: str
    robots: tuple[str, ...]
    start_s: float
    end_s: float | None = None
    ok: bool | None = None
    cause: str | None = None
    detail: str = ""
    attempt: int = 1

    def to_json(self) -> dict:
        return {"step": self.step + 1, "action": self.action, "grounded": self.grounded, "task": self.task,
                "robots": list(self.robots), "start_s": round(self.start_s, 3),
                "end_s": None if self.end_s is None else round(self.end_s, 3),
                "duration_s": None if self.end_s is None else round(self.end_s - self.start_s, 3),
                "ok": bool(self.ok), "cause": self.cause, "detail": self.detail, "attempt": self.attempt}


@dataclass
class _Running:
    job: Job
    task: Task
    action: object
    record: StepRecord


def robot_entries(program: Program, team=None) -> list[tuple[str, tuple | None]]:
    """(name, start pose or None) per robot: the team file's entries, else the blueprint's robot objects."""
    if team is not None:
        return [(r.name, tuple(r.start)) for r in team.robots]
    if not program.has_type("Robot"):
        return []
    return [(program.objects[o].path, None) for o in program.objects_of_type("Robot")]


class PhysicsExecutor:
    def __init__(self, program: Program, kit: SimKit, team=None, noise: Noise = Noise(), seed: int = 0,
                 layout: Layout = Layout(), limits: Limits = Limits(), make_action=None, on_step=None,
                 prepare=None, pipelined: bool = False):
        """`prepare(world)`: set-up before the world is sealed (tests start from a partial assembly);
        `pipelined`: the physics of a tick on a second thread while the controllers compute the next
        command from the state at the tick boundary (ikeabot.sim.world; one tick of sensing latency).
        Off by default here (the trials run many executors side by side, in processes that already
        use the cores); `ikeabot simulate` (ikeabot.sim.execute.Options) turns it on."""
        from .crew import Crew

        if make_action is None:
            from .actions import make_action
        self.program, self.kit, self.noise, self.seed, self.limits = program, kit, noise, seed, limits
        self.mapping = build_mapping(program, kit)
        self.team = team
        self.scene = build_scene(kit, robot_entries(program, team), noise, seed, layout)
        self.world = World(self.scene, pipelined)
        self.crew = Crew(self.world, self.scene, team)
        self.rng = np.random.default_rng([seed, 1])
        self._make = make_action
        self._on_step = on_step
        if prepare is not None:
            prepare(self.world)
        self.world.seal()
        self.running: dict[int, _Running] = {}
        self.stopped: set[str] = set()
        self.records: list[StepRecord] = []
        self._pending: list[Outcome] = []  # jobs that failed at start, reported by the next advance
        self._pre: dict[int, tuple] = {}  # job id -> the symbolic state it started from
        self.on_end = None  # called with each StepRecord as it ends (key frames)

    # ------------------------------------------------------------ Executor
    @property
    def now(self) -> float:
        """Simulated seconds; frozen at the physics call that became unstable (nothing runs after it)."""
        u = self.world.unstable
        return self.world.time if u is None else u.time

    def start(self, job: Job, state: tuple) -> None:
        task = task_of(self.program, self.mapping, job, state)
        record = StepRecord(job.id, job.step, job.action, job.grounded, task.text(), tuple(job.robots), self.now,
                            attempt=job.attempt)
        self.records.append(record)
        busy = {r for run in self.running.values() for r in run.task.robots}
        problem = None
        if self.unstable is not None:
            problem = ("unstable", f"not started: {self.unstable.what}")
        elif any(r in self.stopped for r in task.robots):
            problem = ("robot stopped", f"{', '.join(r for r in task.robots if r in self.stopped)} has stopped")
        elif busy & set(task.robots):
            problem = ("robot busy", f"{', '.join(sorted(busy & set(task.robots)))} is doing another step")
        elif task.kind in ("pick_up", "hand_off"):
            problem = self._too_heavy(task)
        if problem is None and task.kind != "none":
            action = self._make(task, self)
        else:
            action = None
        run = _Running(job, task, action, record)
        self._pre[job.id] = state
        if problem is not None:
            self._end(run, False, *problem)
            self._pending.append(self._outcome(run))
            return
        self.running[job.id] = run

    def advance(self, until: float | None = None) -> list[Outcome]:
        out = list(self._pending)
        self._pending.clear()
        if out:
            return out
        while True:
            if not self.running:
                while until is not None and self.now < until - 1e-9 and self.unstable is None:
                    self._step()
                return []
            if self.unstable is not None:  # the last physics step diverged: nothing runs on
                for run in list(self.running.values()):
                    self._end(run, False, "unstable", self.unstable.what)
                    out.append(self._outcome(run))
                return out
            t = self.now
            for run in list(self.running.values()):
                if run.action is None:
                    self._end(run, True, None, "")
                    out.append(self._outcome(run))
                    continue
                status = run.action.tick(t)
                if not status.running:
                    self._end(run, status.done, status.cause, status.detail)
                    out.append(self._outcome(run))
                elif t - run.record.start_s > self.limits.action_s:
                    self._end(run, False, "timeout", f"{run.task.text()} still running after {self.limits.action_s:g} s")
                    out.append(self._outcome(run))
            if out:
                return out
            if until is not None and t >= until - 1e-9:
                return []
            self._step()

    def stop_robot(self, robot: str) -> list[Outcome]:
        self.stopped.add(robot)
        out = []
        for run in list(self.running.values()):
            if robot in run.task.robots:
                if run.action is not None and hasattr(run.action, "abort"):
                    run.action.abort()
                self._end(run, False, "robot stopped", f"{robot} stopped at {self.now:.1f} s")
                out.append(self._outcome(run))
        self.crew.halt(robot)
        return out

    # ------------------------------------------------------------ internals
    def _step(self) -> None:
        self.crew.hold_idle({r for run in self.running.values() for r in run.task.robots})
        self.world.step()
        self.crew.count_collisions()
        if self._on_step is not None:
            self._on_step(self)

    def _end(self, run: _Running, ok: bool, cause, detail: str) -> None:
        run.record.end_s, run.record.ok, run.record.cause, run.record.detail = self.now, bool(ok), cause, detail or ""
        self.running.pop(run.job.id, None)
        if self.on_end is not None:
            self.on_end(run.record)

    def _outcome(self, run: _Running) -> Outcome:
        r = run.record
        if r.ok or run.action is None:
            kept = True  # done, or refused before anything moved
        else:
            kept = bool(getattr(run.action, "state_kept", False))  # the skill knows; else assume not
        state = None
        if not kept:
            state = self.state_from_physics(self._pre.get(run.job.id, self.program.initial_state()))
        return Outcome(run.job.id, bool(r.ok), r.end_s, r.cause, r.detail, bool(kept), state)

    def state_from_physics(self, fallback: tuple) -> tuple:
        """The symbolic state as the world has it now (ikeabot.sim.verify.physical_state); `fallback`
        once the physics is unstable (a diverged state says nothing)."""
        from .verify import Tolerances, physical_state

        if self.unstable is not None:
            return fallback
        return physical_state(self.program, self.mapping, self.kit, self.world, self.crew, fallback, Tolerances())[0]

    def _too_heavy(self, task: Task):
        carrier = task.robots[-1]
        parts = self.world.cluster(task.part)
        mass = sum(self.world.mass(p) for p in parts)
        limit = payload_kg() * self.crew.strength(carrier)
        if mass > limit + 1e-9:
            what = task.part if len(parts) == 1 else f"{task.part} with {', '.join(sorted(parts - {task.part}))}"
            return ("too heavy", f"{what} weighs {mass:.2f} kg; {carrier} can carry {limit:.2f} kg")
        return None

    # ------------------------------------------------------------ for verification and reports
    @property
    def teleports(self) -> int:
        return self.world.teleports

    @property
    def unstable(self):
        """The first instability of the physics (ikeabot.sim.guard.Event), or None."""
        return self.world.unstable

    def settle(self, seconds: float) -> None:
        """Physics on with every robot holding still (for the final stability check); none once unstable."""
        n = max(1, int(round(seconds / self.world.control_dt)))
        for _ in range(n):
            if self.unstable is not None:
                return
            self._step()

