"""Differential testing of every planning route on one program.

`check_program(program)` runs, on the same compiled program:

- a reference: breadth-first search over the reference semantics (ir.evaluate:
  naive bindings, `holds`, `apply_effects`), which gives the true optimal plan
  length (or proves unsolvability) on the small programs of abpl.testing.generate;
- the native planner: `--optimal` on the ground and the lazy space, with and
  without symmetry, and satisficing search in each mode (quotient, ground, lazy);
- Fast Downward `seq-opt-lmcut` on both PDDL profiles (adl, strips), whose plans
  are read back (`read_pddl_plan`, as `--plan-file` does) and executed;
- the native optimal plan written as a PDDL plan and read back on both profiles.

Every plan is executed against the program (`execute_plan`). A `Report` lists the
disagreements: a route that finds no plan where the reference has one (or the
reverse), a plan that does not execute, an optimal length that differs, a plan
shorter than the optimum, and every exception raised by a route (an internal
error). Each disagreement has a short `kind` (route and class), which the
shrinker preserves while it minimises a failing program.
"""

from __future__ import annotations

import traceback
from collections import deque
from dataclasses import dataclass, field

from ..ir.evaluate import bindings, eval_obj, holds, slot_value, term_slot
from ..ir.model import ObjTerm, Program, PropTerm

NATIVE_OPTIMAL = (("ground", True), ("ground", False), ("lazy", True), ("lazy", False))
NATIVE_SATISFICING = ("quotient", "ground", "lazy")
PROFILES = ("adl", "strips")


@dataclass(frozen=True)
class Disagreement:
    kind: str  # e.g. "native-opt-ground-sym: unsolvable" or "fd-strips: crash KeyError"
    detail: str


@dataclass
class Report:
    optimal: int | None = None  # the reference's optimal length; None: unsolvable
    reference_complete: bool = True  # False when the reference hit its state limit
    disagreements: list[Disagreement] = field(default_factory=list)
    timeouts: list[str] = field(default_factory=list)
    unsupported: list[str] = field(default_factory=list)  # profiles that reject the program (documented)

    def kinds(self) -> set[str]:
        return {d.kind for d in self.disagreements}

    @property
    def ok(self) -> bool:
        return not self.disagreements


# ------------------------------------------------------------------ reference
def _is_static(cond) -> bool:
    return not isinstance(cond.left, PropTerm) and not isinstance(cond.right, PropTerm)


def _instance(program: Program, schema, binding) -> tuple:
    """(conditions as (op, slot, slot), effects as (variable, slot)) of one binding."""
    conds = tuple((c.op, term_slot(program, c.left, binding), term_slot(program, c.right, binding)) for c in schema.pre)
    effs = tuple((program.var_of(eval_obj(program, e.target.obj, binding), e.target.prop),
                  term_slot(program, e.value, binding)) for e in getattr(schema, "post", ()))
    return conds, effs


def _true(conds, state) -> bool:
    for op, a, b in conds:
        if (slot_value(a, state) == slot_value(b, state)) != (op == "=="):
            return False
    return True


def reference_operators(program: Program) -> list[tuple]:
    """The distinct (conditions, effects) of every binding (ir.evaluate.bindings, the naive cross
    product) of every action whose static conditions hold (ir.evaluate.holds)."""
    init = program.initial_state()
    out: dict = {}
    for a in program.actions:
        static = [c for c in a.pre if _is_static(c)]
        for b in bindings(program, a):
            if all(holds(program, c, b, init) for c in static):
                out.setdefault(_instance(program, a, b), None)
    return list(out)


def reference_goal_holds(program: Program, goal_instances, state) -> bool:
    return all(any(_true(conds, state) for conds in insts) for insts in goal_instances)


def reference_search(program: Program, max_states: int = 200_000):
    """(optimal length or None, complete): breadth-first search on the reference semantics
    (every binding by naive enumeration; `apply_effects`' rule: effects read the old state)."""
    ops = reference_operators(program)
    goal_instances = [list(dict.fromkeys(_instance(program, g, b)[0] for b in bindings(program, g)))
                      for g in program.goals]
    init = program.initial_state()
    if reference_goal_holds(program, goal_instances, init):
        return 0, True
    dist = {init: 0}
    queue = deque([init])
    while queue:
        s = queue.popleft()
        for conds, effs in ops:
            if _true(conds, s):
                new = list(s)
                for var, slot in effs:
                    new[var] = slot_value(slot, s)
                t = tuple(new)
                if t in dist:
                    continue
                dist[t] = dist[s] + 1
                if reference_goal_holds(program, goal_instances, t):
                    return dist[t], True
                if len(dist) >= max_states:
                    return None, False
                queue.append(t)
    return None, True


# ------------------------------------------------------------------ routes
def _crash(report: Report, route: str, exc: BaseException) -> None:
    tb = traceback.format_exception(type(exc), exc, exc.__traceback__)
    report.disagreements.append(Disagreement(f"{route}: crash {type(exc).__name__}", "".join(tb[-6:]).strip()))


def _check_plan(report: Report, program: Program, route: str, steps, optimal_route: bool) -> None:
    from ..planner.task import step_text
    from ..planner.validate import execute_plan

    ex = execute_plan(program, steps)
    if not ex.ok:
        where = f"step {ex.failure.index + 1} {ex.failure.text}: {ex.failure.reason} {ex.failure.false_conditions}" \
            if ex.failure else f"goals unmet {ex.unmet_goals}"
        report.disagreements.append(Disagreement(f"{route}: plan does not execute",
                                                 where + "; plan: " + "; ".join(step_text(program, s) for s in steps)))
        return
    if report.optimal is None:
        if report.reference_complete:
            report.disagreements.append(Disagreement(f"{route}: plan for an unsolvable task",
                                                     "; ".join(step_text(program, s) for s in steps)))
        return
    if len(steps) < report.optimal:
        report.disagreements.append(Disagreement(f"{route}: plan shorter than the optimum",
                                                 f"{len(steps)} < {report.optimal}"))
    elif optimal_route and len(steps) != report.optimal:
        report.disagreements.append(Disagreement(f"{route}: optimal length differs",
                                                 f"{len(steps)} != {report.optimal}; plan: " +
                                                 "; ".join(step_text(program, s) for s in steps)))


def _check_unsolved(report: Report, route: str, status: str, message: str) -> None:
    if status in ("timeout", "memout"):
        report.timeouts.append(route)
        return
    if report.optimal is not None:
        report.disagreements.append(Disagreement(f"{route}: {status}", f"reference plan of {report.optimal} steps; "
                                                 f"{message}"))


def check_native(report: Report, program: Program, time_limit: float) -> tuple | None:
    """The native routes; returns one optimal plan (for the PDDL plan round trip)."""
    from ..planner.planner import plan
    from ..planner.search import SearchConfig

    best = None
    for mode, sym in NATIVE_OPTIMAL:
        route = f"native-opt-{mode}-{'sym' if sym else 'nosym'}"
        try:
            res = plan(program, SearchConfig(optimal=True, symmetry=sym, time_limit=time_limit), mode=mode)
        except Exception as exc:  # an internal error is a finding
            _crash(report, route, exc)
            continue
        if res.solved:
            _check_plan(report, program, route, res.plan, True)
            best = best or res.plan
        else:
            _check_unsolved(report, route, res.status, res.message)
    for mode in NATIVE_SATISFICING:
        route = f"native-{mode}"
        try:
            res = plan(program, SearchConfig(time_limit=time_limit), mode=mode)
        except Exception as exc:
            _crash(report, route, exc)
            continue
        if res.solved:
            _check_plan(report, program, route, res.plan, False)
        else:
            _check_unsolved(report, route, res.status, res.message)
    return best


def check_pddl(report: Report, program: Program, native_plan, timeout: float, fd: bool = True) -> None:
    from ..backends.pddl import PddlUnsupported, emit_pddl, equivalent_plans, read_pddl_plan, write_pddl_plan
    from ..planner.external import run_fast_downward

    for profile in PROFILES:
        route = f"pddl-{profile}"
        try:
            domain, problem = emit_pddl(program, profile)
        except PddlUnsupported as exc:
            report.unsupported.append(f"{profile}: {exc}")
            continue
        except Exception as exc:
            _crash(report, route + " emit", exc)
            continue
        if native_plan is not None:  # a native plan written as PDDL and read back (--plan-file)
            try:
                text = write_pddl_plan(program, native_plan, profile)
                back = read_pddl_plan(program, text, profile)
                if not equivalent_plans(program, back, tuple(native_plan)):  # same steps up to unused roots
                    report.disagreements.append(Disagreement(f"{route} plan round trip: differs", text))
            except Exception as exc:
                _crash(report, route + " plan round trip", exc)
        if not fd:
            continue
        route = f"fd-{profile}"
        ext = run_fast_downward(domain, problem, "seq-opt-lmcut", timeout)
        if ext.status == "timeout":
            report.timeouts.append(route)
            continue
        if ext.status == "error":
            report.disagreements.append(Disagreement(f"{route}: planner error", ext.message))
            continue
        if ext.status == "unsolvable":
            _check_unsolved(report, route, "unsolvable", ext.message)
            continue
        try:
            steps = read_pddl_plan(program, ext.plan_text, profile)
        except Exception as exc:
            _crash(report, route + " read plan", exc)
            continue
        _check_plan(report, program, route, steps, True)


def check_program(program: Program, fd: bool = True, time_limit: float = 30.0, fd_timeout: float = 60.0,
                  max_states: int = 200_000) -> Report:
    report = Report()
    report.optimal, report.reference_complete = reference_search(program, max_states)
    native_plan = check_native(report, program, time_limit)
    check_pddl(report, program, native_plan, fd_timeout, fd)
    return report


def uses(program: Program) -> set[str]:
    """Which language constructs a program uses (for coverage counts)."""
    out = set()
    for t in program.types:
        if t.base and t.base != "Object":
            out.add("inheritance")
        for s in t.subobjects:
            out.add("group" if s.size is not None else "sub-object")
        if t.anonymous and t.name != program.objects[0].type:
            out.add("inline type")
        if any(isinstance(p.default, str) for p in t.properties):
            out.add("object default")
    for v in program.variables:
        out.add("bool property" if v.type.is_bool else "reference property")
        if v.initial_span is not None:
            out.add("initial assignment")
    for s in program.actions + program.goals:
        kind = "goal" if s in program.goals else "action"
        if s.params:
            out.add(f"{kind} with parameters")
        if any(p.size is not None for p in s.params):
            out.add(f"group parameter in {kind}")
        if s.symbols:
            out.add(f"symbolic index in {kind}")
        for c in s.pre:
            out.add(f"`{c.op}`")
            for t in (c.left, c.right):
                if isinstance(t, ObjTerm) and t.root.kind == "world":
                    out.add("top-level object in a schema")
            if any(getattr(t, "value", 0) is None and not isinstance(t, (ObjTerm, PropTerm)) for t in (c.left, c.right)):
                out.add("None")
    if len(program.goals) > 1:
        out.add("several goals")
    return out
