"""A robot team: who is on it, what each can do, where each starts (the `--team` YAML file).

The data model is shared by the dispatcher (roles, capabilities, durations)
and the physics executor (one robot model per entry, at its start pose).
Without a team file the blueprint's robot objects are the team
(`Team.from_program`), with the paper's durations.

The file (docs/team.md):

    robots:
      - name: deliverer          # a blueprint object, or a new plain name (declared with `type`)
        role: delivery           # delivery | assembly
        type: DeliveryRobot      # the ABPL type that gives its capabilities
        tools: []                # e.g. [torq]
        speed: 1.0               # factor on every duration (2.0 = twice as fast)
        start: [0.0, -1.0, 90]   # x (m), y (m), yaw (degrees)
    durations:                   # optional: action-name pattern -> seconds, before the paper's
      pick_up*: 20

`load_team(path)` reads and checks it; a bad file raises TeamError (a
ValueError) whose message names the file, the field and what is wrong.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

ROLES = ("delivery", "assembly")
NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+\])?(\.[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+\])?)*$")
PLAIN_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")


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
    source: str | None = None  # the file it was read from, for messages

    def robot(self, name: str) -> RobotSpec | None:
        return next((r for r in self.robots if r.name == name), None)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.robots)

    @staticmethod
    def from_program(program, robot_type: str = "Robot", delivery_type: str = "DeliveryRobot") -> "Team":
        """The blueprint's robot objects, in declaration order: a `DeliveryRobot` (or subtype) has the
        delivery role, every other robot the assembly role; speed 1, start poses in a row."""
        if not program.has_type(robot_type):
            return Team(())
        robots = []
        has_delivery = program.has_type(delivery_type)
        for k, obj in enumerate(program.objects_of_type(robot_type)):
            info = program.objects[obj]
            role = "delivery" if has_delivery and program.is_subtype(info.type, delivery_type) else "assembly"
            robots.append(RobotSpec(info.path, role, info.type, start=(-1.0 + 0.8 * k, -1.0, 90.0)))
        return Team(tuple(robots))

    def to_json(self) -> dict:
        return {"robots": [{"name": r.name, "role": r.role, "type": r.type, "tools": list(r.tools),
                            "speed": r.speed, "start": list(r.start)} for r in self.robots],
                "durations": {p: s for p, s in self.durations}}


class TeamError(ValueError):
    """A bad team file: `file: field: what is wrong`."""

    def __init__(self, source: str, field_path: str, problem: str) -> None:
        self.source, self.field, self.problem = source, field_path, problem
        super().__init__(f"{source}: {field_path}: {problem}" if field_path else f"{source}: {problem}")


def _number(value, source: str, where: str, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise TeamError(source, where, f"expected a number, got {value!r}")
    if positive and value <= 0:
        raise TeamError(source, where, f"must be > 0, got {value!r}")
    return float(value)


def _robot(entry, k: int, source: str) -> RobotSpec:
    where = f"robots[{k}]"
    if not isinstance(entry, dict):
        raise TeamError(source, where, "expected a mapping with name, role, type (and tools, speed, start)")
    known = {"name", "role", "type", "tools", "speed", "start"}
    for key in entry:
        if key not in known:
            raise TeamError(source, f"{where}.{key}", f"unknown field (expected one of {', '.join(sorted(known))})")
    for key in ("name", "role", "type"):
        if key not in entry:
            raise TeamError(source, f"{where}.{key}", "missing")
        if not isinstance(entry[key], str) or not entry[key]:
            raise TeamError(source, f"{where}.{key}", f"expected a non-empty string, got {entry[key]!r}")
    name, role, typ = entry["name"], entry["role"], entry["type"]
    if not NAME_RE.match(name):
        raise TeamError(source, f"{where}.name", f"{name!r} is not an object name (e.g. `assembler`, `robot[1]`)")
    if role not in ROLES:
        raise TeamError(source, f"{where}.role", f"{role!r} is not a role (expected one of {', '.join(ROLES)})")
    if not PLAIN_NAME_RE.match(typ):
        raise TeamError(source, f"{where}.type", f"{typ!r} is not an ABPL type name")
    tools = entry.get("tools", [])
    if tools is None:
        tools = []
    if not isinstance(tools, list) or not all(isinstance(t, str) and t for t in tools):
        raise TeamError(source, f"{where}.tools", f"expected a list of tool names, got {tools!r}")
    speed = _number(entry.get("speed", 1.0), source, f"{where}.speed", positive=True)
    start = entry.get("start", [0.0, 0.0, 0.0])
    if isinstance(start, dict):
        extra = set(start) - {"x", "y", "yaw"}
        if extra:
            raise TeamError(source, f"{where}.start.{sorted(extra)[0]}", "unknown field (expected x, y, yaw)")
        start = [start.get("x", 0.0), start.get("y", 0.0), start.get("yaw", 0.0)]
    if not isinstance(start, list) or len(start) not in (2, 3):
        raise TeamError(source, f"{where}.start", f"expected [x, y] or [x, y, yaw_degrees], got {start!r}")
    pose = tuple(_number(v, source, f"{where}.start[{i}]") for i, v in enumerate(start))
    if len(pose) == 2:
        pose = pose + (0.0,)
    return RobotSpec(name, role, typ, tuple(tools), speed, pose)


def team_from_mapping(data, source: str = "team") -> Team:
    """A Team from parsed YAML; TeamError names the field that is wrong."""
    if not isinstance(data, dict):
        raise TeamError(source, "", "expected a mapping with `robots` (and optionally `durations`)")
    for key in data:
        if key not in ("robots", "durations"):
            raise TeamError(source, str(key), "unknown field (expected robots, durations)")
    if "robots" not in data:
        raise TeamError(source, "robots", "missing")
    entries = data["robots"]
    if not isinstance(entries, list) or not entries:
        raise TeamError(source, "robots", "expected a non-empty list of robots")
    robots = tuple(_robot(e, k, source) for k, e in enumerate(entries))
    seen: dict[str, int] = {}
    for k, r in enumerate(robots):
        if r.name in seen:
            raise TeamError(source, f"robots[{k}].name", f"{r.name!r} is already robots[{seen[r.name]}]")
        seen[r.name] = k
    durations = data.get("durations") or {}
    if not isinstance(durations, dict):
        raise TeamError(source, "durations", "expected a mapping of action-name pattern to seconds")
    rules = []
    for pattern, seconds in durations.items():
        if not isinstance(pattern, str) or not pattern:
            raise TeamError(source, f"durations.{pattern}", "expected an action-name pattern (e.g. `pick_up*`)")
        value = _number(seconds, source, f"durations.{pattern}")
        if value < 0:
            raise TeamError(source, f"durations.{pattern}", f"must be >= 0 seconds, got {seconds!r}")
        rules.append((pattern, value))
    return Team(robots, tuple(rules), source)


def load_team(path) -> Team:
    """Read and check a team file (YAML)."""
    import yaml

    source = str(path)
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise TeamError(source, "", f"cannot read the team file ({exc.strerror or exc})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else ""
        raise TeamError(source, where, f"not valid YAML ({getattr(exc, 'problem', None) or exc})") from None
    return team_from_mapping(data, source)


# ------------------------------------------------------------ team and blueprint
def team_declarations(team: Team, program) -> str:
    """ABPL declarations for the team's robots that the blueprint does not declare (`object NAME(TYPE) {}`).

    TeamError when a robot names an object that is not a robot, a type the blueprint lacks,
    a type that does not fit the object, or a new name that cannot be declared."""
    source = team.source or "team"
    robot_type = "Robot"
    lines = []
    for k, r in enumerate(team.robots):
        if not program.has_type(r.type):
            raise TeamError(source, f"robots[{k}].type", f"the blueprint has no type {r.type!r}")
        if program.has_type(robot_type) and not program.is_subtype(r.type, robot_type):
            raise TeamError(source, f"robots[{k}].type", f"{r.type!r} is not a robot type (it does not extend {robot_type})")
        obj = program.object_by_path(r.name)
        if obj is None:
            if not PLAIN_NAME_RE.match(r.name):
                raise TeamError(source, f"robots[{k}].name", f"{r.name!r} is not an object of the blueprint, and only a plain "
                                                             f"name (no `[k]` or `.`) can be added to it")
            lines.append(f"object {r.name}({r.type}) {{}}")
            continue
        info = program.objects[obj]
        if not program.has_type(robot_type) or not program.is_subtype(info.type, robot_type):
            raise TeamError(source, f"robots[{k}].name", f"{r.name!r} is a {info.type} in the blueprint, not a robot")
        if not program.is_subtype(info.type, r.type):
            raise TeamError(source, f"robots[{k}].type", f"{r.name} is a {info.type} in the blueprint, which is not a {r.type}")
    return "\n".join(lines)
