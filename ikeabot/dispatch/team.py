"""A robot team: who is on it, what each can do, where each starts (the `--team` YAML file).

The data model is shared by the dispatcher (roles, capabilities, durations)
and the physics executor (one robot model per entry, at its start pose).
Without a team file the blueprint's robot objects are the team
(`Team.from_program`), with the paper's durations.
"""
from __future__ import annotations

from dataclasses import dataclass, field

ROLES = ("delivery", "assembly")


@dataclass(frozen=True)
class RobotSpec:
    name: str  # the blueprint object it is, e.g. `robot[0]` (or a name the team file maps to one)
    role: str  # one of ROLES
    type: str  # the ABPL type that gives its capabilities, e.g. `AssemblyRobot`
    tools: tuple[str, ...] = ()  # tools it carries, e.g. ("torq",)
    speed: float = 1.0  # factor on every duration (2.0 = twice as fast) in the timed executor, and on base/arm speed limits in physics
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x (m), y (m), yaw (degrees) on the floor


@dataclass(frozen=True)
class Team:
    robots: tuple[RobotSpec, ...]
    durations: tuple[tuple[str, float], ...] = field(default=())  # (action-name pattern, seconds) overriding the paper's

    def robot(self, name: str) -> RobotSpec | None:
        return next((r for r in self.robots if r.name == name), None)
