"""The dispatcher: a discrete-event simulation of a team running a recipe (Sections VI, VIII).

At every event time (the start, then each time actions finish) the
dispatcher offers the eligible steps to the idle robots:

1. a step is *eligible* when the steps it waits for (the partial order,
   dispatch.order) are done;
2. it is *executable* when some completion of its binding satisfies its
   preconditions in the current state, does not touch a state variable that
   a running action writes (or write one that a running action reads), and
   its robots are idle and allowed to do it (dispatch.allocate);
3. team actions are offered first and claim their robots; then singleton
   actions in recipe order.

Effects are applied when an action finishes. When nothing runs and steps
remain, those whose predecessors are done can never become executable: the
run stops with a FailureReport naming each and its false preconditions.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from abpl.ir.evaluate import apply_effects
from abpl.ir.model import Program, Root, Step

from .allocate import Allocator, Roles
from .bind import accesses, complete, grounded_text, root_text, value_text
from .durations import DurationTable
from .order import partial_order
from .report import Diagnoser, FailureReport
from .timeline import Execution, Timeline


@dataclass
class Running:
    position: int
    binding: dict
    robots: tuple[int, ...]
    reads: frozenset
    writes: frozenset
    start: float
    end: float


@dataclass
class DispatchResult:
    program: Program
    steps: tuple[Step, ...]
    order: nx.DiGraph
    timeline: Timeline
    failure: FailureReport | None
    final_state: tuple
    bindings: dict[int, dict] = field(default_factory=dict)  # position → complete binding used

    @property
    def ok(self) -> bool:
        return self.failure is None

    @property
    def makespan(self) -> float:
        return self.timeline.makespan

    def to_json(self) -> dict:
        return {"ok": self.ok, "makespan": self.makespan, "timeline": self.timeline.to_json(),
                "order": sorted([a + 1, b + 1] for a, b in self.order.edges),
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


def dispatch(program: Program, steps=None, durations: DurationTable | None = None,
             roles: Roles | None = None, order: nx.DiGraph | None = None) -> DispatchResult:
    """Run `steps` (the program's recipe by default, or a plan as Steps) and return the timeline."""
    steps = tuple(program.steps if steps is None else steps)
    if steps and not isinstance(steps[0], Step):
        steps = steps_from_plan(program, steps)
    durations = durations or DurationTable()
    alloc = Allocator(program, roles or Roles())
    order = partial_order(program, steps) if order is None else order
    for s in steps:
        if program.action(s.action) is None:
            raise ValueError(f"step {s.index + 1}: unknown action {s.action!r}")
    state = program.initial_state()
    pending = set(range(len(steps)))
    done: set[int] = set()
    running: list[Running] = []
    busy: set[int] = set()
    last_writer: dict[int, int] = {}
    timeline = Timeline(tuple(program.objects[r].path for r in alloc.robots))
    used: dict[int, dict] = {}
    t = 0.0

    def conflicts(reads, writes) -> bool:
        return any((writes & (r.reads | r.writes)) or (reads & r.writes) for r in running)

    def rank(root: Root, obj: int):  # idle robots first, then declaration order
        return (obj in busy, obj)

    def allocate() -> None:
        claimed: set[int] = set()
        eligible = [k for k in sorted(pending) if all(p in done for p in order.predecessors(k))]
        eligible.sort(key=lambda k: alloc.priority(program.action(steps[k].action), k))
        for k in eligible:
            step = steps[k]
            action = program.action(step.action)
            team = alloc.is_team(action)

            def accept(b, action=action, team=team) -> bool:
                robots = alloc.robots_of(action, b)
                if claimed & set(robots) or not alloc.role_ok(action, robots):
                    return False
                if not team and busy & set(robots):
                    return False
                reads, writes = accesses(program, action, b)
                return not conflicts(reads, writes)

            binding = next(complete(program, action, step, state, accept=accept, rank=rank), None)
            if binding is None:
                continue
            robots = alloc.robots_of(action, binding)
            if busy & set(robots):  # a team waits for its robots to finish their current action
                claimed.update(robots)
                continue
            reads, writes = accesses(program, action, binding)
            end = t + durations.duration(action.name)
            running.append(Running(k, binding, robots, reads, writes, t, end))
            busy.update(robots)
            claimed.update(robots)
            pending.discard(k)
            used[k] = binding

    while True:
        allocate()
        if not running:
            break
        t = min(r.end for r in running)
        finished = sorted((r for r in running if r.end == t), key=lambda r: r.position)
        for r in finished:
            running.remove(r)
            action = program.action(steps[r.position].action)
            state = apply_effects(program, action, r.binding, state)
            for v in r.writes:
                last_writer[v] = r.position
            busy.difference_update(r.robots)
            done.add(r.position)
            timeline.executions.append(Execution(
                r.position, action.name, steps[r.position].text, grounded_text(program, action, r.binding),
                tuple((root_text(action, root), value_text(program, obj)) for root, obj in sorted(r.binding.items())),
                tuple(program.objects[x].path for x in r.robots), r.start, r.end, alloc.is_team(action)))

    failure = None
    if pending:
        diag = Diagnoser(program, alloc, steps, last_writer)
        frontier = [k for k in sorted(pending) if all(p in done for p in order.predecessors(k))]
        blocked = {k: sorted(p for p in order.predecessors(k) if p not in done) for k in sorted(pending)
                   if k not in frontier}
        failure = FailureReport([diag.explain(k, state) for k in frontier], blocked, len(done), len(steps), t)
    return DispatchResult(program, steps, order, timeline, failure, state, used)
