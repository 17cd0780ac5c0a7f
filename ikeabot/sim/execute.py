"""One simulated assembly: the dispatcher drives the physics executor, then physics is verified.

    report = simulate(program, kit, team, Options(seed=3, noise=Noise.paper(), frames_dir=out))
    report.success, report.to_json()      # the content of OUT/sim.json

The dispatcher (ikeabot.dispatch.dispatch) allocates the steps and drives a
`PhysicsExecutor` (ikeabot.sim.executor) through the executor contract; robots act concurrently
in one MuJoCo world and the simulated time of the last outcome is the makespan. Without
`Options.recover` a failed step is not retried and the run stops there (the dispatcher's retries
and re-planning are what `ikeabot trials` measures with recovery). Then ikeabot.sim.verify reads
the state back from physics and judges it. The run succeeds only if every step succeeded, the
goals hold in the physical state, every check passes, and nothing was teleported. A run whose
physics became unstable (ikeabot.sim.guard: NaN or huge accelerations, a full contact buffer)
fails with cause `unstable` naming the physics step and the simulated time; its diverged state is
not read back (the one check, `physics stable`, fails and says why). MuJoCo's warnings are counted
in `SimReport.warnings` (sim.json's `"warnings"`, by name).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from abpl.ir.model import Program

from .executor import Limits, PhysicsExecutor
from .kit import SimKit
from .noise import Noise
from .scene import Layout
from .verify import Tolerances, Verdict, verify


@dataclass(frozen=True)
class Options:
    seed: int = 0
    noise: Noise = Noise()
    layout: Layout = Layout()
    limits: Limits = Limits()
    tolerances: Tolerances = Tolerances()
    recover: bool = False  # let the dispatcher retry failed steps and re-plan
    frames_dir: str | None = None  # key-frame PNGs here (start, each step's end, end; small and fast)
    video_dir: str | None = None  # run.mp4 here (slow: seconds a frame in software GL)
    prepare: object = None  # prepare(world): set-up before the world is sealed (tests: PhysicsExecutor's)
    # physics on a second thread while the controllers compute the next command (ikeabot.sim.world: one
    # tick, 20 ms, of sensing latency): a single run on this 2-core machine uses both cores; False steps
    # the two one after the other (what a loaded machine runs faster)
    pipelined: bool = True


@dataclass
class SimReport:
    success: bool
    goal_met: bool
    parts: dict
    steps: list
    sim_time_s: float
    wall_time_s: float
    teleports: int
    collisions: int
    causes: list[str] = field(default_factory=list)
    checks: list = field(default_factory=list)
    guard: list = field(default_factory=list)
    dispatch: dict | None = None
    render: dict | None = None
    seed: int = 0
    noise: dict | None = None
    collision_log: list = field(default_factory=list)
    warnings: dict = field(default_factory=dict)  # MuJoCo's warnings of the run, by name (ikeabot.sim.guard)

    def to_json(self) -> dict:
        return {"success": self.success, "goal_met": self.goal_met, "parts": self.parts, "steps": self.steps,
                "sim_time_s": round(self.sim_time_s, 3), "wall_time_s": round(self.wall_time_s, 3),
                "teleports": self.teleports, "collisions": self.collisions, "causes": self.causes,
                "checks": [c.to_json() for c in self.checks], "warnings": self.warnings, "guard_events": self.guard,
                "collision_events": self.collision_log,
                "dispatch": self.dispatch, "render": self.render, "seed": self.seed, "noise": self.noise}

    def render_text(self) -> str:
        lines = []
        for s in self.steps:
            mark = "ok  " if s["ok"] else "FAIL"
            dur = s["end_s"] - s["start_s"] if s["end_s"] is not None else 0.0
            paper = f" (paper {s['paper_s']:g} s)" if s.get("paper_s") is not None else ""
            lines.append(f"  {mark} step {s['step']:>2} {s['start_s']:7.1f} - {s['end_s']:7.1f} s "
                         f"{dur:6.1f} s{paper}  {s['grounded']}" + (f"  [{s['cause']}: {s['detail']}]"
                                                                   if not s["ok"] else ""))
        for c in self.checks:
            lines.append(f"{'ok  ' if c.ok else 'FAIL'} {c.name}: {c.detail}")
        lines.append(f"goal {'met' if self.goal_met else 'NOT met'} in the state read back from physics")
        lines.append(f"simulated {self.sim_time_s:.1f} s in {self.wall_time_s:.1f} s wall "
                     f"({self.sim_time_s / max(self.wall_time_s, 1e-9):.1f}x), teleports {self.teleports}, "
                     f"collisions {self.collisions}")
        if self.render:
            lines.append(f"pictures: {self.render['message']}")
        lines.append("simulation: " + ("assembled" if self.success else "FAILED: " + "; ".join(self.causes)))
        return "\n".join(lines)


def paper_seconds(action: str) -> float | None:
    """The paper's figure for an action of this name (Section IX), if it has one."""
    from ikeabot.dispatch.durations import DEFAULT_RULES

    import fnmatch

    return next((s for p, s in DEFAULT_RULES if fnmatch.fnmatchcase(action, p)), None)


def simulate(program: Program, kit: SimKit, team=None, options: Options = Options()) -> SimReport:
    from ikeabot.dispatch import dispatch
    from ikeabot.dispatch.team import Team

    wall = time.perf_counter()
    team = team if team is not None else Team.from_program(program)
    recorder = None
    if options.frames_dir is not None or options.video_dir is not None:
        from .render import Recorder

        recorder = Recorder(options.frames_dir, options.video_dir)
    executor = PhysicsExecutor(program, kit, team, options.noise, options.seed, options.layout, options.limits,
                               on_step=recorder if options.video_dir is not None else None, prepare=options.prepare,
                               pipelined=options.pipelined)
    if recorder is not None:
        recorder.attach(executor.world, kit.base)
        recorder.key("frame_start", executor, f"t = {executor.now:.1f} s   start")
        executor.on_end = lambda rec: recorder.key(f"step_{rec.step + 1:02d}_{rec.action}", executor,
                                                   _key_caption(rec))
    attempts = 3 if options.recover else 1
    result = dispatch(program, team=team, executor=executor, max_attempts=attempts,
                      max_replans=2 if options.recover else 0)
    sim_end = executor.now
    if executor.unstable is None:
        verdict: Verdict = verify(program, executor.mapping, kit, executor.world, executor.crew, result.final_state,
                                  options.tolerances, settle=executor.settle)
    else:
        verdict = _not_verified(executor.unstable)
    if recorder is not None:
        recorder.key("frame_end", executor, f"t = {executor.now:.1f} s   end: "
                                            + ("goal met" if verdict.goal_met else "goal NOT met"))
    executor.world.close()  # (the physics thread of a pipelined world; nothing steps after this)
    steps = []
    for r in executor.records:
        j = r.to_json()
        j["paper_s"] = paper_seconds(r.action)
        steps.append(j)
    causes = []
    for r in executor.records:
        if not r.ok:
            causes.append(f"step {r.step + 1} `{r.grounded}` failed: {r.cause}" + (f" ({r.detail})" if r.detail else ""))
    if result.failure is not None:
        for f in result.failure.failures:
            line = f"step {f.step + 1} `{f.text}`: {f.message}"
            if not any(line.startswith(f"step {f.step + 1} ") for line in causes):
                causes.append(line)
    causes += [c for c in verdict.failures()]
    if executor.unstable is not None and not any(r.cause == "unstable" for r in executor.records):
        causes.append(f"unstable: {executor.unstable.what}")  # (while no step ran, or in the final settling)
    if executor.teleports:
        causes.append(f"{executor.teleports} teleports (state written outside physics)")
    success = not causes and verdict.ok and executor.teleports == 0
    report = SimReport(success, verdict.goal_met, verdict.parts, steps, sim_end, time.perf_counter() - wall,
                       executor.teleports, executor.crew.collisions, causes, verdict.checks,
                       [e.text() for e in executor.world.guard.events], _dispatch_json(result),
                       None, options.seed, options.noise.to_json(), list(executor.crew.collision_log),
                       dict(executor.world.guard.warnings))
    if recorder is not None:
        report.render = recorder.close().to_json()
    return report


def _not_verified(event) -> Verdict:
    """The verdict on a run whose physics diverged: nothing is read back from a NaN state."""
    from .verify import Check

    return Verdict(False, [Check("physics stable", False, f"the state was not verified: {event.what}")], {}, [])


def _key_caption(record) -> str:
    """A step's key frame: when it ended, which step, how it went."""
    how = "ok" if record.ok else f"FAILED: {record.cause}"
    return f"t = {record.end_s:.1f} s   step {record.step + 1} {record.action} {how}"


def _dispatch_json(result) -> dict:
    try:
        return result.schedule_json()
    except Exception:  # noqa: BLE001 - the schedule is extra information
        return {"makespan_s": result.makespan}
