"""What a step means physically, derived from its effects on the symbolic state.

`task_of(program, mapping, job, state)` compares the state before the step with the state its
effects produce (abpl's reference `apply_effects`) and returns one `Task`:

| effect | task |
|---|---|
| a robot's `…holding` becomes a part, and another robot's becomes None | `hand_off` (giver, taker) |
| a robot's `…holding` becomes a part | `pick_up` |
| a spot's `attached_to` becomes another spot, the robot held the part | `attach` (place + screw) |
| the same, in an action with two robots (the part held by one) | `place_team` (holder first) |
| a spot's `attached_to` becomes another spot, both parts installed | `fasten` (screw only) |
| a part's `upside_down` / `on_its_side` changes | `flip` (the team turns the subassembly) |
| a robot's `tool_coupled` becomes True / False | `tool_undock` / `tool_dock` (the Torq tool) |

A step with none of these effects (pure bookkeeping) is `none` and takes no time.
"""
from __future__ import annotations

from dataclasses import dataclass

from abpl.ir.evaluate import apply_effects
from abpl.ir.model import Program

from .mapping import Mapping

TOOL_PROP = "tool_coupled"


class TaskError(Exception):
    """A step whose effects have no physical reading (a bug in the blueprint's vocabulary for physics)."""


@dataclass(frozen=True)
class Task:
    kind: str  # pick_up | hand_off | attach | place_team | fasten | flip | tool_dock | tool_undock | none
    robots: tuple[str, ...]  # robot names doing it (giver first for a hand-off)
    part: str | None = None  # the instance picked up, handed over, placed, or flipped
    onto: str | None = None  # attach / fasten: the instance joined to
    holes: tuple = ()  # attach / fasten: ((part, hole), (onto, hole))
    flip_prop: str | None = None

    def text(self) -> str:
        args = [self.part, self.onto] if self.onto else [self.part] if self.part else []
        return f"{self.kind}({', '.join(list(self.robots) + [a for a in args if a])})"


def task_of(program: Program, mapping: Mapping, job, state: tuple) -> Task:
    action = program.action(job.action)
    new = apply_effects(program, action, dict(job.binding), state)
    changed = [v for v in program.variables if state[v.id] != new[v.id]]
    robots = tuple(job.robots)
    gains, losses, joins, flips, tools = [], [], [], [], []
    for v in changed:
        robot = mapping.robot_of(program, v.object)
        if v.prop == TOOL_PROP and robot is not None:
            tools.append((mapping.robots[robot], bool(new[v.id])))
        elif robot is not None and not v.type.is_bool:
            if new[v.id] in mapping.part_of:
                gains.append((mapping.robots[robot], mapping.part_of[new[v.id]]))
            if state[v.id] in mapping.part_of:
                losses.append((mapping.robots[robot], mapping.part_of[state[v.id]]))
        elif v.prop == "attached_to" and v.object in mapping.spot_of and new[v.id] in mapping.spot_of:
            joins.append((mapping.spot_of[v.object], mapping.spot_of[new[v.id]]))
        elif v.type.is_bool and v.prop in mapping.flip_props and v.object in mapping.part_of:
            flips.append((mapping.part_of[v.object], v.prop))
    if flips:  # (a flip may also dock the team's tools: its action docks what is coupled)
        part, prop = flips[0]
        return Task("flip", robots, part, flip_prop=prop)
    if tools:
        robot, on = tools[0]
        return Task("tool_undock" if on else "tool_dock", (robot,))
    if gains:
        taker, part = gains[0]
        giver = next((r for r, p in losses if p == part and r != taker), None)
        if giver is not None:
            return Task("hand_off", (giver, taker), part)
        return Task("pick_up", (taker,), part)
    if joins:
        (a, ha), (b, hb) = joins[0]
        released = {p for _, p in losses}
        if b in released and a not in released:
            (a, ha), (b, hb) = (b, hb), (a, ha)
        moving, fixed = (a, ha), (b, hb)
        kind = "attach" if moving[0] in released else "fasten"
        if kind == "attach" and len(robots) > 1:  # a team action (ikeabot.preplan.two_hands): robot[0] held it
            holder = next(r for r, p in losses if p == moving[0])
            return Task("place_team", (holder,) + tuple(r for r in robots if r != holder), moving[0], fixed[0],
                        (moving, fixed))
        return Task(kind, robots[:1] if robots else (), moving[0], fixed[0], (moving, fixed))
    return Task("none", robots)

