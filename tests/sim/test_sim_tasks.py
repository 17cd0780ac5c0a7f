"""What a step means physically, from its effects (ikeabot.sim.tasks)."""
from __future__ import annotations

from abpl.ir.evaluate import apply_effects
from ikeabot.dispatch.executor import Job
from ikeabot.sim.mapping import build_mapping
from ikeabot.sim.tasks import task_of

from .helpers import kit_of, kit_program


def test_lack_recipe_steps_become_robot_tasks():
    program = kit_program("lack_table")
    m = build_mapping(program, kit_of("lack_table"))
    state = program.initial_state()
    kinds = []
    for k, step in enumerate(program.steps):
        action = program.action(step.action)
        binding = dict(step.binding)
        if len(binding) < len(action.roots()):  # open roots (the flip's robots): bind in recipe order
            from ikeabot.dispatch.bind import complete
            binding = next(complete(program, action, step, state))
        robots = tuple(program.objects[o].path for r, o in sorted(binding.items())
                       if r.kind == "param" and program.is_subtype(program.objects[o].type, "Robot"))
        job = Job(k, k, action.name, tuple(sorted(binding.items())), robots, step.text)
        task = task_of(program, m, job, state)
        kinds.append(task.kind)
        if task.kind == "attach":
            (part, ph), (target, th) = task.holes
            assert target == "table_top" and part.startswith("leg_") and ph == 0
        if task.kind == "hand_off":
            assert task.robots == ("delivery_robot[0]", "assembly_robot[0]")
        state = apply_effects(program, action, binding, state)
    assert kinds == ["tool_undock"] + ["pick_up", "hand_off", "attach"] * 4 + ["flip"]
