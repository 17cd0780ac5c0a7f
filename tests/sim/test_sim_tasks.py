"""What a step means physically, from its effects (ikeabot.sim.tasks)."""
from __future__ import annotations

from .helpers import recipe_tasks


def test_lack_recipe_steps_become_robot_tasks():
    tasks = recipe_tasks("lack_table")
    for task in tasks:
        if task.kind == "attach":
            (part, ph), (target, th) = task.holes
            assert target == "table_top" and part.startswith("leg_") and ph == 0
        if task.kind == "hand_off":
            assert task.robots == ("delivery_robot[0]", "assembly_robot[0]")
    kinds = [t.kind for t in tasks]
    assert kinds == ["tool_undock"] + ["pick_up", "hand_off", "attach"] * 4 + ["flip"]
