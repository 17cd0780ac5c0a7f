"""Who may do a step, and in which order eligible steps are offered robots (Section VIII).

- A step's robots are the objects bound to its robot-typed parameters
  (a group parameter of robots, or several robot parameters, make it a team
  action).
- Team actions take priority over singleton actions: they are considered
  first, and once a team action's preconditions hold its robots are claimed —
  each finishes its current action and then takes no other work until the
  team starts.
- A robot does one action at a time.
- Delivery robots (a type that is, or extends, `DeliveryRobot`) get no
  singleton assignments other than delivery actions (pick-ups and hand-offs,
  by action-name pattern) but do join team actions.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass

from abpl.ir.model import Action, Program, Root

DELIVERY_PATTERNS = ("pick_up*", "pickup*", "fetch*", "deliver*", "hand_off*", "handoff*", "carry*")


@dataclass(frozen=True)
class Roles:
    robot_type: str = "Robot"
    delivery_type: str = "DeliveryRobot"
    delivery_actions: tuple[str, ...] = DELIVERY_PATTERNS


class Allocator:
    def __init__(self, program: Program, roles: Roles = Roles()) -> None:
        self.program = program
        self.roles = roles
        has_robot = program.has_type(roles.robot_type)
        self.robots = program.objects_of_type(roles.robot_type) if has_robot else ()
        self._robot_set = set(self.robots)

    # robots
    def is_robot(self, obj: int) -> bool:
        return obj in self._robot_set

    def is_delivery_robot(self, obj: int) -> bool:
        return self.program.has_type(self.roles.delivery_type) and \
            self.program.is_subtype(self.program.objects[obj].type, self.roles.delivery_type)

    def robot_roots(self, action: Action) -> list[Root]:
        out = []
        if not self.program.has_type(self.roles.robot_type):
            return out
        for i, p in enumerate(action.params):
            if self.program.is_subtype(p.type, self.roles.robot_type):
                out.extend([Root.param(i)] if p.size is None else [Root.param(i, k) for k in range(p.size)])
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

    def priority(self, action: Action, step_position: int) -> tuple:
        """Team actions first, then the recipe's order."""
        return (0 if self.is_team(action) else 1, step_position)
