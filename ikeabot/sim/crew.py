"""The robots of a run in the scene: one robot model per team entry (adapter to ikeabot.sim.robot).

`add_robot(spec, prefix, start, part_bodies)` adds one youBot with its Torq tool docked
(ikeabot.sim.robot.youbot.add_robot), its inactive grasp welds on every part body (`add_holds`)
and no self-collision (`exclude_self`), and returns `(RobotNames, Holds)`: the names the skills
use. Kept apart from the scene builder so the scene depends on this one adapter only.
"""
from __future__ import annotations


def add_robot(spec, prefix: str, start, part_bodies):
    from .robot.youbot import add_holds, add_robot as add_youbot, exclude_self

    names = add_youbot(spec, prefix, tuple(start))
    holds = add_holds(spec, names, list(part_bodies))
    exclude_self(spec, names)
    return names, holds


def payload_kg() -> float:
    """What one robot can carry (YOUBOT.md: 0.5 kg; two youBots together 1 kg, Section IX)."""
    try:
        from .robot.youbot import PAYLOAD_KG  # type: ignore[attr-defined]
    except ImportError:
        return 0.5
    return float(PAYLOAD_KG)
