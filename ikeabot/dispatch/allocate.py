"""Who may do a step, and in which order eligible steps are offered robots (Section VIII).

- A step's robots are the objects bound to its robot-typed parameters
  (a group parameter of robots, or several robot parameters, make it a team
  action).
- The team is the team file's robots (`Team`), or the blueprint's robot
  objects; only robots on the team, and not stopped, do work. Each has a role:
  `delivery` or `assembly`.
- Robot arguments are interchangeable (dynamic allocation): a robot root may
  be given any robot on the team whose ABPL type fits the parameter and whose
  role is the role of the robot the recipe named (when the team has a robot of
  that role left; else any role): a delivery robot's pick-up goes to a delivery
  robot, the hand-off to an assembly robot, so a part ends up where the recipe
  meant it to be used. `keep_robots` keeps the recipe's robots.
- Team actions take priority over singleton actions: they are considered
  first, and once a team action's preconditions hold its robots are claimed —
  each finishes its current action and then takes no other work until the
  team starts.
- A robot does one action at a time.
- Delivery robots get no singleton assignments other than delivery actions
  (pick-ups and hand-offs, by action-name pattern) but do join team actions;
  assembly robots do every attachment they can do alone.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass

from abpl.ir.model import Action, Program, Root, Step

from .team import Team

PRIORITIES = ("critical", "paper")
DELIVERY_PATTERNS = ("pick_up*", "pickup*", "fetch*", "deliver*", "hand_off*", "handoff*", "carry*")


@dataclass(frozen=True)
class Roles:
    robot_type: str = "Robot"
    delivery_type: str = "DeliveryRobot"
    delivery_actions: tuple[str, ...] = DELIVERY_PATTERNS


class Allocator:
    def __init__(self, program: Program, roles: Roles = Roles(), team: Team | None = None,
                 keep_robots: bool = False, priority: str = "critical") -> None:
        if priority not in PRIORITIES:
            raise ValueError(f"priority {priority!r}: expected one of {', '.join(PRIORITIES)}")
        self.program = program
        self.roles = roles
        self.keep_robots = keep_robots
        self.priority_rule = priority
        has_robot = program.has_type(roles.robot_type)
        self.team = team if team is not None else Team.from_program(program, roles.robot_type, roles.delivery_type)
        self.all_robots = program.objects_of_type(roles.robot_type) if has_robot else ()
        members = []
        for spec in self.team.robots:
            obj = program.object_by_path(spec.name)
            if obj is None or obj not in self.all_robots:
                raise ValueError(f"team robot {spec.name!r} is not a robot object of the program")
            members.append(obj)
        self.robots = tuple(members)  # the team, in team order
        self._robot_set = set(self.all_robots)
        self._role = {obj: spec.role for obj, spec in zip(self.robots, self.team.robots)}
        self._spec = {obj: spec for obj, spec in zip(self.robots, self.team.robots)}
        self._roots: dict[str, list[Root]] = {}
        self._candidates: dict = {}  # memo of candidates()
        self._open: dict = {}  # memo of open_step()
        self._actions = {a.name: a for a in program.actions}

    def action(self, name: str) -> Action | None:
        return self._actions.get(name)

    # robots
    def is_robot(self, obj: int) -> bool:
        return obj in self._robot_set

    def on_team(self, obj: int) -> bool:
        return obj in self._role

    def name(self, obj: int) -> str:
        return self.program.objects[obj].path

    def spec(self, obj: int):
        return self._spec.get(obj)

    def role(self, obj: int) -> str:
        """The robot's role on the team; a blueprint robot not on the team by its type."""
        if obj in self._role:
            return self._role[obj]
        typ = self.program.objects[obj].type
        return "delivery" if self.program.has_type(self.roles.delivery_type) and \
            self.program.is_subtype(typ, self.roles.delivery_type) else "assembly"

    def is_delivery_robot(self, obj: int) -> bool:
        return self.role(obj) == "delivery"

    def robot_roots(self, action: Action) -> list[Root]:
        cached = self._roots.get(action.name)
        if cached is not None:
            return cached
        out = []
        if self.program.has_type(self.roles.robot_type):
            for i, p in enumerate(action.params):
                if self.program.is_subtype(p.type, self.roles.robot_type):
                    out.extend([Root.param(i)] if p.size is None else [Root.param(i, k) for k in range(p.size)])
        self._roots[action.name] = out
        return out

    def robots_of(self, action: Action, binding) -> tuple[int, ...]:
        return tuple(binding[r] for r in self.robot_roots(action) if r in binding)

    def is_team(self, action: Action) -> bool:
        return len(self.robot_roots(action)) > 1

    def is_delivery_action(self, action: Action) -> bool:
        return any(fnmatch.fnmatchcase(action.name, p) for p in self.roles.delivery_actions)

    def role_ok(self, action: Action, robots) -> bool:
        """Delivery robots take singleton work only if it is a delivery action."""
        if self.is_team(action) or self.is_delivery_action(action):
            return True
        return not any(self.is_delivery_robot(r) for r in robots)

    def priority(self, action: Action, step_position: int, urgency: float = 0.0) -> tuple:
        """The order in which eligible steps are offered robots (lowest first). `paper`: team actions
        first, then the recipe's order. `critical`: the steps with the longest path to the end first
        (`urgency`, seconds), team actions first among equals, then the recipe's order."""
        team = 0 if self.is_team(action) else 1
        if self.priority_rule == "paper":
            return (team, step_position)
        return (-urgency, team, step_position)

    # dynamic allocation
    def candidates(self, action: Action, root: Root, named: int | None, live) -> tuple[int, ...]:
        """The team robots (among `live`) that may be given `root`: the recipe's robot with
        keep_robots; else every live robot whose type fits the parameter (not a delivery robot for a
        singleton non-delivery action) and whose role is the role of the robot the recipe named
        (any role if the team has no live robot of that role)."""
        if self.keep_robots and named is not None:
            return (named,) if named in live else ()
        key = (action.name, root.index, root.element, named, tuple(sorted(live)))
        got = self._candidates.get(key)
        if got is None:
            got = self._candidates[key] = self._candidates_of(action, root, named, live)
        return got

    def _candidates_of(self, action: Action, root: Root, named: int | None, live) -> tuple[int, ...]:
        ptype = action.params[root.index].type
        fit = [r for r in self.robots if r in live and self.program.is_subtype(self.program.objects[r].type, ptype)]
        if not self.is_team(action) and not self.is_delivery_action(action):
            fit = [r for r in fit if not self.is_delivery_robot(r)]
        if named is not None:
            same = [r for r in fit if self.role(r) == self.role(named)]
            if same or any(self.role(r) == self.role(named) for r in live):
                fit = same
        return tuple(fit)

    def open_step(self, step: Step, robots=None) -> tuple[Step, dict[Root, int]]:
        """The step with its robot roots unbound (and their candidates left to `candidates`), and the
        robots the recipe named per root. With keep_robots the step is unchanged."""
        key = (step.index, step.text, None if robots is None else tuple(sorted(robots)))
        got = self._open.get(key)
        if got is None or got[0] is not step:
            got = self._open[key] = (step, self._open_step(step, robots))
        step_open, named = got[1]
        return step_open, dict(named)

    def _open_step(self, step: Step, robots=None) -> tuple[Step, dict[Root, int]]:
        action = self._actions[step.action]
        roots = set(self.robot_roots(action))
        named = {r: o for r, o in step.binding if r in roots}
        if self.keep_robots or not roots:
            return step, named
        binding = tuple((r, o) for r, o in step.binding if r not in roots)
        robot_params = {r.index for r in roots}
        choices = tuple((i, c) for i, c in step.choices if i not in robot_params)
        pool = self.robots if robots is None else tuple(r for r in self.robots if r in robots)
        choices += tuple((i, pool) for i in sorted(robot_params))
        from dataclasses import replace
        return replace(step, binding=binding, choices=choices), named
