"""Why a step can never become executable: the step, the false precondition, the values."""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from abpl.ir.evaluate import eval_obj, holds
from abpl.ir.model import Condition, Const, ObjTerm, Program, PropTerm

from .bind import complete, grounded_text, term_text, value_text


@dataclass(frozen=True)
class FalseCondition:
    condition: str  # as written in the action: `robot.arm.holding == leg`
    grounded: str  # with objects: `robot[1].arm.holding == leg[1]`
    left: str  # value of the left side in the state
    right: str
    location: str | None  # where the condition is written
    notes: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {"condition": self.condition, "grounded": self.grounded, "left": self.left, "right": self.right,
                "location": self.location, "notes": list(self.notes)}


@dataclass(frozen=True)
class StepFailure:
    step: int  # position in the dispatched steps (0-based; printed 1-based)
    text: str
    location: str | None
    reason: str  # "precondition" | "role" | "no-robot"
    message: str
    grounded: str | None = None
    conditions: tuple[FalseCondition, ...] = ()
    help: str | None = None

    def to_json(self) -> dict:
        return {"step": self.step, "text": self.text, "location": self.location, "reason": self.reason,
                "message": self.message, "grounded": self.grounded,
                "conditions": [c.to_json() for c in self.conditions], "help": self.help}


@dataclass
class FailureReport:
    failures: list[StepFailure]  # steps whose predecessors are done but that cannot run
    blocked: dict[int, list[int]] = field(default_factory=dict)  # step → pending steps it waits for
    done: int = 0
    total: int = 0
    time: float = 0.0

    @property
    def first(self) -> StepFailure:
        return self.failures[0]

    def to_json(self) -> dict:
        return {"failures": [f.to_json() for f in self.failures],
                "blocked": {str(k + 1): [d + 1 for d in v] for k, v in sorted(self.blocked.items())},
                "done": self.done, "total": self.total, "time": self.time}

    def render(self) -> str:
        lines = [f"dispatch failed at t = {self.time:g} s: {self.done} of {self.total} steps done; "
                 f"{len(self.failures)} step{'s' if len(self.failures) != 1 else ''} can never become executable"]
        for f in self.failures:
            lines.append(f"error: step {f.step + 1} `{f.text}` can never become executable: {f.message}")
            if f.location:
                lines.append(f"  --> {f.location}")
            if f.grounded:
                lines.append(f"  = as bound: {f.grounded}")
            for c in f.conditions:
                lines.append(f"  = precondition `{c.condition}` is false: `{c.grounded}` "
                             f"({c.left} {'!=' if '==' in c.condition else '=='} {c.right})"
                             + (f", declared at {c.location}" if c.location else ""))
                for n in c.notes:
                    lines.append(f"  = note: {n}")
            if f.help:
                lines.append(f"  = help: {f.help}")
        if self.blocked:
            waits = "; ".join(f"step {k + 1} waits for {', '.join(str(d + 1) for d in v)}"
                              for k, v in sorted(self.blocked.items()))
            lines.append(f"not started: {waits}")
        return "\n".join(lines)


def span_text(span) -> str | None:
    return None if span is None else f"{span.file}:{span.line}:{span.col}"


def cond_text(cond: Condition) -> str:
    return f"{cond.left.text} {cond.op} {cond.right.text}"


class Diagnoser:
    """Explains, for a step whose predecessors are done, why no binding lets it run."""

    def __init__(self, program: Program, allocator, steps, last_writer: dict[int, int], max_bindings: int = 20000):
        self.program = program
        self.alloc = allocator
        self.steps = steps
        self.last_writer = last_writer
        self.max_bindings = max_bindings

    def explain(self, position: int, state: tuple) -> StepFailure:
        program, step = self.program, self.steps[position]
        action = program.action(step.action)
        loc = span_text(step.span)
        bound = dict(step.binding)
        robots = [bound[r] for r in self.alloc.robot_roots(action) if r in bound]
        if robots and len(robots) == len(self.alloc.robot_roots(action)) and not self.alloc.role_ok(action, robots):
            names = ", ".join(program.objects[r].path for r in robots if self.alloc.is_delivery_robot(r))
            return StepFailure(position, step.text, loc, "role",
                               f"{names} is a delivery robot ({self.alloc.roles.delivery_type}) and gets no singleton "
                               f"action other than delivery ({', '.join(self.alloc.roles.delivery_actions)})",
                               help=f"give `{step.action}` to an assembly robot, or make it a team action")
        if next(complete(program, action, step, state,
                         accept=lambda b: self.alloc.role_ok(action, self.alloc.robots_of(action, b))), None) is not None:
            return StepFailure(position, step.text, loc, "no-robot",
                               "its preconditions hold, but no robot that may do it is available")
        # the binding that gets closest: fewest false preconditions
        best, best_false = None, None
        for b in itertools.islice(complete(program, action, step, state, check_pre=False), self.max_bindings):
            false = [c for c in action.pre if not holds(program, c, b, state)]
            if best is None or len(false) < len(best_false):
                best, best_false = b, false
                if len(false) == 1:
                    break
        if best is None:
            return StepFailure(position, step.text, loc, "precondition",
                               "no objects can be given to its open arguments (the distinct members it needs do not exist)")
        if not best_false:  # every precondition holds, but only with robots whose role may not do the step
            names = ", ".join(program.objects[r].path for r in self.alloc.robots_of(action, best))
            return StepFailure(position, step.text, loc, "role",
                               f"its preconditions hold only with {names}, whose role may not do it (a delivery "
                               f"robot gets no singleton action other than delivery: "
                               f"{', '.join(self.alloc.roles.delivery_actions)})",
                               grounded_text(program, action, best),
                               help="an earlier step must free a robot that may do it (the one that failed, or "
                                    "one the team lacks)")
        conds = tuple(self._false(c, best, state, position) for c in best_false)
        n = len(conds)
        from .bind import condition_roots
        open_roots = any(condition_roots(c) - set(bound) for c in best_false)
        message = (f"precondition `{conds[0].condition}` is false" if n == 1
                   else f"{n} preconditions are false: " + ", ".join(f"`{c.condition}`" for c in conds))
        if open_roots:
            message += " (for the closest choice of its open arguments)"
        return StepFailure(position, step.text, loc, "precondition", message, grounded_text(program, action, best),
                           conds, self._help(action, best, best_false, state))

    def _false(self, cond: Condition, binding, state, position: int) -> FalseCondition:
        program = self.program
        lv = _value(program, cond.left, binding, state)
        rv = _value(program, cond.right, binding, state)
        grounded = f"{term_text(program, cond.left, binding)} {cond.op} {term_text(program, cond.right, binding)}"
        notes = []
        if cond.op == "==":
            for prop_term, wanted in ((cond.left, rv), (cond.right, lv)):
                if isinstance(prop_term, PropTerm) and wanted is not None and not isinstance(wanted, bool):
                    notes.extend(self._where_is(prop_term, wanted, binding, state))
        return FalseCondition(cond_text(cond), grounded, value_text(program, lv), value_text(program, rv),
                              span_text(cond.span), tuple(notes))

    def _owner_robot(self, obj: int | None) -> int | None:
        while obj is not None:
            if self.alloc.is_robot(obj):
                return obj
            obj = self.program.objects[obj].parent
        return None

    def _where_is(self, term: PropTerm, wanted: int, binding, state) -> list[str]:
        """Where the wanted value is now: `leg[1]` is in robot[0].arm.holding — a missing hand-off."""
        program = self.program
        target_obj = eval_obj(program, term.obj, binding)
        target_var = program.var_of(target_obj, term.prop)
        notes = []
        for var in program.variables:
            if var.id == target_var or var.prop != term.prop or state[var.id] != wanted:
                continue
            writer = self.last_writer.get(var.id)
            by = f" (set by step {writer + 1} `{self.steps[writer].text}`)" if writer is not None else " (initially)"
            note = f"{value_text(program, wanted)} is in {var.name}{by}, not in {program.variables[target_var].name}"
            giver, taker = self._owner_robot(var.object), self._owner_robot(target_obj)
            if giver is not None and taker is not None and giver != taker:
                g, t = program.objects[giver].path, program.objects[taker].path
                note += (f": {g} has {value_text(program, wanted)} but {t} is to use it, "
                         f"and no step hands it off from {g} to {t}")
            notes.append(note)
        return notes

    def _help(self, action, binding, false, state) -> str | None:
        program = self.program
        for cond in false:
            if cond.op != "==" or not isinstance(cond.left, PropTerm):
                continue
            prop = cond.left.prop
            setters = sorted({a.name for a in program.actions for e in a.post if e.target.prop == prop})
            handers = [a.name for a in program.actions
                       if len(self.alloc.robot_roots(a)) >= 2 and any(e.target.prop == prop for e in a.post)]
            target = term_text(program, cond.left, binding)
            wanted = term_text(program, cond.right, binding)
            if handers:
                return (f"add an earlier step that makes `{target}` equal `{wanted}`, e.g. `{handers[0]}` "
                        f"(actions that set `{prop}`: {', '.join(setters)})")
            if setters:
                extra = ""
                wanted_value = _value(program, cond.right, binding, state)
                if wanted_value is not None and not isinstance(wanted_value, bool) and any(self._owner_robot(v.object) is not None and v.prop == prop for v in program.variables):
                    extra = ("; the blueprint has no hand-off action (import `assembly` for `hand_off`), "
                             "so the robot that picks a part up must also be the one that uses it")
                return f"add an earlier step that makes `{target}` equal `{wanted}` (actions that set `{prop}`: {', '.join(setters)}){extra}"
            return f"no action sets `{prop}`; no step can make `{target}` {wanted}"
        return None


def _value(program, term, binding, state):
    if isinstance(term, Const):
        return term.value
    if isinstance(term, ObjTerm):
        return eval_obj(program, term, binding)
    obj = eval_obj(program, term.obj, binding)
    var = program.var_of(obj, term.prop)
    return state[var]
