"""The grounded multi-valued (SAS+) task and the plan steps the planner returns.

Variables are the IR's state variables (Program.variables): one per mutable
property of every object. An operator is an action with every root bound:
preconditions and effects are (variable, value) pairs. A goal is a
disjunction: Program.goals must all hold, and each holds when one of its
ground alternatives (a conjunction of facts) does.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..ir.model import Program, Root

Fact = tuple[int, object]  # (variable id, value)


@dataclass(frozen=True)
class Operator:
    action: str
    binding: tuple[tuple[Root, int], ...]  # every root of the action, in Schema.roots() order
    pre: tuple[Fact, ...]
    eff: tuple[Fact, ...]

    def apply(self, state: tuple) -> tuple:
        new = list(state)
        for var, val in self.eff:
            new[var] = val
        return tuple(new)

    def applicable(self, state: tuple) -> bool:
        return all(state[v] == x for v, x in self.pre)


@dataclass(frozen=True)
class Task:
    program: Program
    init: tuple
    operators: tuple[Operator, ...]
    goals: tuple[tuple[tuple[Fact, ...], ...], ...]  # per goal: its alternatives

    def is_goal(self, state: tuple) -> bool:
        tests = self.__dict__.get("_goal_tests")
        if tests is None:
            tests = tuple(_GoalTrie(goal) if len(goal) > _TRIE_MIN else goal for goal in self.goals)
            object.__setattr__(self, "_goal_tests", tests)  # derived, not a field: eq/hash unchanged
        for t in tests:
            if isinstance(t, _GoalTrie):
                if not t.holds(state):
                    return False
            elif not any(all(state[v] == x for v, x in alt) for alt in t):
                return False
        return True

    def reference_is_goal(self, state: tuple) -> bool:
        """Reference for is_goal: every alternative of every goal tested."""
        return all(any(all(state[v] == x for v, x in alt) for alt in goal) for goal in self.goals)


_TRIE_MIN = 16  # goals with more alternatives are tested through a trie


class _GoalTrie:
    """The alternatives of one goal as a trie over their facts (each alternative in its own
    order): a node maps a variable to {value: child}, so a state follows at most one child per
    variable, and the goal holds when it reaches the end of an alternative. A goal of six
    `!= None` conditions over eight values (8^6 alternatives) is tested in six steps."""

    __slots__ = ("root",)

    def __init__(self, alternatives):
        root: list = [False, {}]  # [ends an alternative, {var: {value: node}}]
        for alt in alternatives:
            node = root
            for var, val in alt:
                by_val = node[1].setdefault(var, {})
                child = by_val.get(val)
                if child is None:
                    child = by_val[val] = [False, {}]
                node = child
            node[0] = True
        self.root = root

    def holds(self, state: tuple) -> bool:
        stack = [self.root]
        while stack:
            end, children = stack.pop()
            if end:
                return True
            for var, by_val in children.items():
                child = by_val.get(state[var])
                if child is not None:
                    stack.append(child)
        return False


@dataclass(frozen=True)
class PlanStep:
    """One step of a plan: an action and a complete binding of its roots to concrete objects."""

    action: str
    binding: tuple[tuple[Root, int], ...]

    def as_dict(self) -> dict[Root, int]:
        return dict(self.binding)


def step_args(program: Program, step: PlanStep) -> list[str]:
    """The step's arguments as recipe text: object paths, `[a, b]` for a group parameter."""
    action = program.action(step.action)
    b = step.as_dict()
    out = []
    for i, p in enumerate(action.params):
        if p.size is None:
            out.append(program.objects[b[Root.param(i)]].path)
        else:
            out.append("[" + ", ".join(program.objects[b[Root.param(i, k)]].path for k in range(p.size)) + "]")
    return out


def step_text(program: Program, step: PlanStep) -> str:
    """`pick_up_leg(robot[0], leg[1])`: the action and its arguments."""
    return f"{step.action}({', '.join(step_args(program, step))})"


def root_text(program: Program, action, root: Root) -> str:
    """How a root is written in the action's namespace: `leg[2]`, `table_top.hole[0]`."""
    if root.kind == "symbol":
        return action.symbols[root.index].text
    p = action.params[root.index]
    return p.name if root.element is None else f"{p.name}[{root.element}]"
