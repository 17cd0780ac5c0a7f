"""Which robot arguments of a recipe must be one and the same robot: the recipe's *agents*.

With dynamic allocation a step's robot arguments are interchangeable, but not
independently of each other: the robot that picks `leg[0]` up must be the one
that hands it off, the robot that takes it in the hand-off the one that
attaches it, and the robot that undocked its tool the one whose attachments
need `tool_coupled == True`. Such arguments form an *agent*: a chain through
a robot's own state.

Going through the recipe in its order, a robot argument (a step's robot root
the recipe binds to robot R) *continues* the chain of the step that last
gave one of R's state variables a value the argument's preconditions want
there other than None/False (`robot.arm.holding == leg` after a pick-up put
`leg` there; `robot.tool_coupled == True` after `undock_tool`). A chain ends
where a step sets the variable back to None/False (an attachment frees the
arm): the next pick-up by R starts a new agent, which any robot of R's type
and role may be. The arguments of one agent are given the same robot at run
time (dispatch.core: the first of them that is claimed fixes it), and the
orderings between its steps through R's state are kept (dispatch.order.relax),
so the partial order stays sound for each robot's own state.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from abpl.ir.model import Const, Program, PropTerm, Root

from .bind import _var

Arg = tuple[int, Root]  # (step position, robot root)


@dataclass(frozen=True)
class Agents:
    of: dict = field(default_factory=dict)  # Arg -> agent id
    members: dict = field(default_factory=dict)  # agent id -> tuple of Args, in recipe order
    named: dict = field(default_factory=dict)  # agent id -> the robot the recipe named

    def same(self, a: Arg, b: Arg) -> bool:
        x, y = self.of.get(a), self.of.get(b)
        return x is not None and x == y

    def merged(self, other: "Agents", base: int) -> "Agents":
        """These agents and `other`'s, whose step positions start at `base` (steps appended by a
        re-plan); agent ids kept apart."""
        shift = 1 + max(self.members, default=-1)
        of = dict(self.of)
        of.update({(base + k, r): g + shift for (k, r), g in other.of.items()})
        members = dict(self.members)
        members.update({g + shift: tuple((base + k, r) for k, r in m) for g, m in other.members.items()})
        named = dict(self.named)
        named.update({g + shift: r for g, r in other.named.items()})
        return Agents(of, members, named)


def _wants_something(term) -> bool:
    """A precondition's other side may want a value other than None/False (an object, True, a copy)."""
    return not (isinstance(term, Const) and term.value in (None, False))


def agents(program: Program, steps, robot_roots) -> Agents:
    """The agents of `steps` (by position); `robot_roots(action)` lists an action's robot roots."""
    parent: dict[Arg, Arg] = {}

    def find(a: Arg) -> Arg:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    giver: dict[int, Arg] = {}  # robot state variable -> the argument whose chain holds it
    named_of: dict[Arg, int] = {}
    for pos, step in enumerate(steps):
        action = program.action(step.action)
        bound = dict(step.binding)
        roots = [r for r in robot_roots(action) if r in bound]
        for root in roots:
            arg = (pos, root)
            parent[arg] = arg
            named_of[arg] = bound[root]
            for cond in action.pre:
                if cond.op != "==":
                    continue
                for term, other in ((cond.left, cond.right), (cond.right, cond.left)):
                    if not (isinstance(term, PropTerm) and term.obj.root == root):
                        continue
                    if not _wants_something(other):
                        continue
                    v = _var(program, term, {root: bound[root]})
                    if v in giver:
                        parent[find(arg)] = find(giver[v])
        for root in roots:
            for eff in action.post:
                if eff.target.obj.root != root:
                    continue
                v = _var(program, eff.target, {root: bound[root]})
                if v is None:
                    continue
                if isinstance(eff.value, Const) and eff.value.value in (None, False):
                    giver.pop(v, None)
                else:
                    giver[v] = (pos, root)
    groups: dict[Arg, list[Arg]] = {}
    for arg in parent:
        groups.setdefault(find(arg), []).append(arg)
    of, members, named = {}, {}, {}
    for g, (head, args) in enumerate(sorted(groups.items(), key=lambda kv: min(kv[1]))):
        args.sort()
        members[g] = tuple(args)
        named[g] = named_of[args[0]]
        for a in args:
            of[a] = g
    return Agents(of, members, named)
