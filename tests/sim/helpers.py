"""Shared fixtures of the simulator's tests: the example kits as `ikeabot preplan` left them."""
from __future__ import annotations

from pathlib import Path

from abpl.driver import compile_paths
from ikeabot.sim.kit import kit_from_spec, load_assembly

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
KITS = ("lack_table", "lack_stool", "chair", "bookshelf", "bench")


def kit_of(name: str):
    """The kit with its target assembly (tests/sim/data/NAME/assembly.json, from `ikeabot preplan`)."""
    return load_assembly(DATA / name / "assembly.json", kit_from_spec(ROOT / "examples" / name / "parts.yaml"))


def program_of(*paths, text: str | None = None):
    if text is not None:
        from abpl.driver import compile_text

        result = compile_text(text, path=str(paths[0]))
    else:
        result = compile_paths([str(p) for p in paths])
    assert result.ok, [d.message for d in result.errors]
    return result.program


def kit_program(name: str, recipe: bool = True):
    files = [DATA / name / "blueprint.abpl"] + ([DATA / name / "recipe.abpl"] if recipe else [])
    return program_of(*files)


def recipe_tasks(name: str) -> list:
    """What each step of the kit's stored recipe means physically (ikeabot.sim.tasks.task_of), read as the
    executor reads it: open roots (the flip's robots) bound in recipe order, the state advanced step by step."""
    from abpl.ir.evaluate import apply_effects
    from ikeabot.dispatch.bind import complete
    from ikeabot.dispatch.executor import Job
    from ikeabot.sim.mapping import build_mapping
    from ikeabot.sim.tasks import task_of

    program = kit_program(name)
    m = build_mapping(program, kit_of(name))
    state = program.initial_state()
    tasks = []
    for k, step in enumerate(program.steps):
        action = program.action(step.action)
        binding = dict(step.binding)
        if len(binding) < len(action.roots()):
            binding = next(complete(program, action, step, state))
        robots = tuple(program.objects[o].path for r, o in sorted(binding.items())
                       if r.kind == "param" and program.is_subtype(program.objects[o].type, "Robot"))
        tasks.append(task_of(program, m, Job(k, k, action.name, tuple(sorted(binding.items())), robots, step.text),
                             state))
        state = apply_effects(program, action, binding, state)
    return tasks
