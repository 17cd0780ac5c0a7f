"""The dispatcher's loop in one process (Sections VI, VIII): a ledger, the policy and an executor.

At every event (the start, each time jobs end, a robot stopping) the
dispatcher asks the policy (dispatch.policy) what to claim, applies those
claims to the ledger (dispatch.core), starts the claims whose robots are free
on the executor (dispatch.executor's contract: the timed executor of
dispatch.timed by default, the physics executor of ikeabot.sim), and waits for
the executor to report the jobs that end:

1. a step is *eligible* when the steps it waits for (the partial order,
   dispatch.order, relaxed so that robots are interchangeable) are done;
2. it is *executable* when some completion of its binding — robots included,
   unless `keep_robots` — satisfies its preconditions in the current state,
   touches no state variable that a claimed or running step writes (nor writes
   one they read), and its robots may do it (dispatch.allocate);
3. team actions are offered first and claim their robots; then singleton
   actions in recipe order.

Effects are applied when a job ends well. A failed job is offered again
(`max_attempts` in all); after that, or when a failure left the state off the
recipe's path and nothing can run, the native planner re-plans from the
current state (dispatch.replan) and dispatching goes on with the new steps.
`kills` stop robots at given times (a fault): their steps are offered to the
others. When nothing runs and steps remain, those whose predecessors are done
can never become executable: the run stops with a FailureReport naming each
and its false preconditions (or the missing robot).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from abpl.ir.model import Program, Step

from .allocate import Allocator, Roles
from .bind import complete, root_text
from .core import DONE, DROPPED, PENDING, Ledger
from .order import partial_order
from .durations import DurationTable
from .executor import Job
from .policy import propose
from .report import Diagnoser, FailureReport, StepFailure, span_text
from .team import Team
from .timeline import Timeline


@dataclass
class DispatchResult:
    program: Program
    steps: tuple[Step, ...]
    order: nx.DiGraph
    timeline: Timeline
    failure: FailureReport | None
    final_state: tuple
    bindings: dict[int, dict] = field(default_factory=dict)  # position → complete binding used
    events: list[dict] = field(default_factory=list)
    critical_path: float = 0.0
    goal_met: bool | None = None
    mode: str = "in-process"

    @property
    def ok(self) -> bool:
        return self.failure is None

    @property
    def makespan(self) -> float:
        return self.timeline.makespan

    def utilization(self) -> dict[str, float]:
        span = self.makespan
        return {r: (self.timeline.busy(r) / span if span else 0.0) for r in self.timeline.robots}

    def to_json(self) -> dict:
        return {"ok": self.ok, "makespan": self.makespan, "timeline": self.timeline.to_json(),
                "order": sorted([a + 1, b + 1] for a, b in self.order.edges),
                "failure": None if self.failure is None else self.failure.to_json(),
                "events": self.events, "goal_met": self.goal_met}

    def schedule_json(self) -> dict:
        """OUT/schedule.json: makespan, critical path, the executed steps (1-based), utilization, events."""
        return {"makespan_s": self.makespan, "critical_path_s": self.critical_path,
                "steps": [{"step": e.step + 1, "action": e.action, "grounded": e.grounded, "robots": list(e.robots),
                           "start_s": e.start, "end_s": e.end} for e in self.timeline.ordered()],
                "utilization": self.utilization(), "events": self.events, "ok": self.ok,
                "goal_met": self.goal_met, "mode": self.mode,
                "failure": None if self.failure is None else self.failure.to_json()}

    def render(self) -> str:
        text = self.timeline.render()
        if self.failure is not None:
            text += "\n" + self.failure.render()
        return text


def steps_from_plan(program: Program, plan) -> tuple[Step, ...]:
    """Recipe steps for a plan: items with `.action` and a complete `.binding` ((Root, object) pairs or a
    dict), e.g. abpl.planner.task.PlanStep. The plan's order is deordered like a recipe without `after`."""
    from .bind import grounded_text

    out = []
    for k, item in enumerate(plan):
        action = program.action(item.action)
        if action is None:
            raise ValueError(f"plan step {k + 1}: unknown action {item.action!r}")
        binding = dict(item.binding.items() if isinstance(item.binding, dict) else item.binding)
        missing = [r for r in action.roots() if r not in binding]
        if missing:
            raise ValueError(f"plan step {k + 1}: {item.action} leaves {', '.join(root_text(action, r) for r in missing)} unbound")
        out.append(Step(k, None, action.name, tuple(sorted(binding.items())), (), (),
                        grounded_text(program, action, binding)))
    return tuple(out)


def make_job(ledger: Ledger, claim, job_id: int) -> Job:
    from .bind import grounded_text

    action = ledger.program.action(ledger.steps[claim.step].action)
    return Job(job_id, claim.step, action.name, claim.binding, ledger.robot_names(claim),
               grounded_text(ledger.program, action, dict(claim.binding)), claim.attempt)


def dispatch(program: Program, steps=None, durations: DurationTable | None = None,
             roles: Roles | None = None, order: nx.DiGraph | None = None, *, team: Team | None = None,
             executor=None, keep_robots: bool = False, kills=(), faults=None, max_attempts: int = 3,
             max_replans: int = 2, replanner=None, priority: str = "critical") -> DispatchResult:
    """Run `steps` (the program's recipe by default, or a plan as Steps) on the team and return the timeline.

    `executor`: anything with the dispatch.executor contract (default: the timed executor with
    `durations`, the team's speeds and overrides, and the fault model `faults`). `kills`: (robot name,
    seconds) pairs. `replanner(program, state) -> dispatch.replan.Replan` (default: the native planner).
    `priority`: `critical` (the longest remaining path first, team actions first among equals) or
    `paper` (team actions first, then recipe order; dispatch.allocate)."""
    steps = tuple(program.steps if steps is None else steps)
    if steps and not isinstance(steps[0], Step):
        steps = steps_from_plan(program, steps)
    alloc = Allocator(program, roles or Roles(), team, keep_robots, priority)
    ledger = Ledger.create(program, steps, alloc, order, max_attempts, max_replans,
                           estimate=estimates(durations, alloc.team).duration)
    if executor is None:
        from .timed import TimedExecutor
        executor = TimedExecutor.for_team(program, alloc.team, durations, faults)
    if replanner is None:
        from .replan import replan as replanner
    stops = []
    for name, t in kills:
        obj = program.object_by_path(name)
        if obj is None or not alloc.on_team(obj):
            raise ValueError(f"--kill {name}@{t:g}: {name!r} is not a robot on the team")
        stops.append((float(t), obj))
    stops.sort()
    run_loop(ledger, executor, stops, replanner)
    return result_of(ledger)


def estimates(durations: DurationTable | None, team: Team | None) -> DurationTable:
    """The durations the dispatcher ranks steps by: the table with the team file's overrides first."""
    table = durations or DurationTable()
    return table.with_overrides(team.durations) if team is not None else table


def run_loop(ledger: Ledger, executor, stops: list, replanner) -> None:
    jobs: dict[int, str] = {}  # job id → claim id
    proposals = 0
    while True:
        changed = True
        while changed:
            changed = False
            now = executor.now
            for claim in propose(ledger, "d", proposals):
                proposals += 1
                why = ledger.accept(claim, now)
                if why is not None:
                    raise RuntimeError(f"the dispatcher proposed an invalid claim ({why})")
            for claim in ledger.startable():
                job = ledger.start(claim.id, now)
                if job is None:
                    changed = True
                    continue
                jobs[job] = claim.id
                executor.start(make_job(ledger, claim, job), ledger.state)
        if not ledger.running():
            if ledger.needs_replan():
                result = replanner(ledger.program, ledger.state)
                if result.steps is None:
                    ledger.log("replan_failed", executor.now, cause=result.message)
                    ledger.replans = ledger.max_replans
                    break
                ledger.replace_recipe(result.steps, executor.now, result.message)
                continue
            break
        until = stops[0][0] if stops else None
        outcomes = list(executor.advance(until))
        now = executor.now
        while stops and stops[0][0] <= now:
            _, robot = stops.pop(0)
            outcomes += executor.stop_robot(ledger.alloc.name(robot))
            ledger.stop(robot, now)
        for o in outcomes:
            cid = jobs.pop(o.job, None)
            if cid is not None:
                ledger.finish(cid, o.time, o.ok, o.cause, o.detail, None if o.state_kept else o.state)


# ------------------------------------------------------------------ results
def result_of(ledger: Ledger, mode: str = "in-process") -> DispatchResult:
    failure = failure_report(ledger)
    from abpl.planner.validate import goals_unmet
    try:
        goal_met = not goals_unmet(ledger.program, ledger.state) if ledger.program.goals else None
    except Exception:  # noqa: BLE001 - a goal too large to bind is reported as unknown
        goal_met = None
    return DispatchResult(ledger.program, tuple(ledger.steps), ledger.order, ledger.timeline(), failure,
                          ledger.state, dict(ledger.bindings), ledger.events, ledger.critical_path(), goal_met, mode)


def failure_report(ledger: Ledger) -> FailureReport | None:
    pending = ledger.pending()
    exhausted = sorted(ledger.exhausted)
    if not pending and not exhausted:
        return None
    status = ledger.status
    # A step waits for its unfinished predecessors in the ledger's order, and also in the recipe's own
    # order: the ledger's is relaxed so that another robot may do a step early (dispatch.order.relax),
    # and a step that no robot could do early still waits for the step the recipe puts before it
    # (the bench's second undock for the flip that gives the tool back), rather than being one that
    # can never become executable.
    recipe = partial_order(ledger.program, ledger.steps)

    def waits(k: int) -> list[int]:
        own = {p for p in ledger.order.predecessors(k) if status[p] != DONE}
        # in the recipe's order a step dropped by a re-plan is no longer waited for; one out of attempts is
        return sorted(own | {p for p in recipe.predecessors(k)
                             if status[p] != DONE and (status[p] != DROPPED or p in ledger.exhausted)})

    frontier = [k for k in pending if not waits(k)]
    blocked = {k: waits(k) for k in pending if k not in frontier}
    failures = [explain(ledger, k) for k in frontier]
    for k in exhausted:
        causes = [e.get("cause") for e in ledger.events if e["event"] == "failed" and e.get("step") == k + 1]
        step = ledger.steps[k]
        failures.append(StepFailure(k, step.text, span_text(step.span), "failed",
                                    f"it failed {len(causes)} times ({', '.join(causes)}) and "
                                    + ("re-planning found no way on" if ledger.replans else "re-planning is off")))
    failures.sort(key=lambda f: f.step)
    done = sum(1 for s in status if s == DONE)
    total = done + len(pending) + len(exhausted)
    return FailureReport(failures, blocked, done, total, ledger.time)


def explain(ledger: Ledger, k: int) -> StepFailure:
    """Why an eligible step cannot run: a missing robot, or its false preconditions (report.Diagnoser)."""
    program, alloc = ledger.program, ledger.alloc
    step = ledger.steps[k]
    action = program.action(step.action)
    loc = span_text(step.span)
    roots = alloc.robot_roots(action)
    live = ledger.live()
    stopped = ", ".join(f"{alloc.name(r)} stopped at {t:g} s" for r, t in sorted(ledger.stopped.items()))
    note = f" ({stopped})" if stopped else ""
    if not roots:
        return StepFailure(k, step.text, loc, "no-robot",
                           f"`{action.name}` has no robot parameter, so no robot of the team can carry it out",
                           help="give the action a parameter of a robot type (e.g. `robot(Robot)`)")
    open_step, named = alloc.open_step(step, live)
    pool = set()
    for root in roots:
        cands = alloc.candidates(action, root, ledger.role_of_arg(k, root), live)
        if not cands:
            want = named.get(root)
            who = (f"{alloc.name(want)} ({alloc.role(want)})" if want is not None else
                   f"a {action.params[root.index].type}")
            return StepFailure(k, step.text, loc, "no-robot",
                               f"no robot of the team can be `{root_text(action, root)}`: it needs {who}{note}",
                               help="add a robot that may do it to the team file" if not alloc.keep_robots
                               else "drop --keep-robots to let another robot do it")
        pool.update(cands)
    if len(pool) < len(roots):
        return StepFailure(k, step.text, loc, "no-robot",
                           f"`{action.name}` needs {len(roots)} robots and {len(pool)} of the team may do it{note}",
                           help="add robots to the team file")
    diag = Diagnoser(program, alloc, [open_step if j == k else s for j, s in enumerate(ledger.steps)],
                     ledger.last_writer)
    failure = diag.explain(k, ledger.state)
    if failure.reason == "no-robot" and note:
        failure = StepFailure(k, failure.text, failure.location, failure.reason, failure.message + note)
    return failure


__all__ = ["DispatchResult", "dispatch", "steps_from_plan", "PENDING", "DROPPED", "complete"]
