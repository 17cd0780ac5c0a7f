"""Recipe backend: a plan printed in the syntax of Listing 3, with the extensions of ABPL.md.

    step s2: attach_leg_to_top(robot[1], leg[1], table_top) with { table_top.hole[0] = table_top.hole[2]; } after s1;

Arguments are concrete object paths, a list `[leg[0], leg[2]]` for a group
parameter; `with` names, in the action's parameter namespace, the concrete
member chosen for each symbolic index; `after` lists the steps this one
waits for (the partial order, when given). The output is a recipe for the
blueprint: `abplc check blueprint.abpl recipe.abpl` accepts it.
"""

from __future__ import annotations

from ..ir.model import Program, Root
from ..planner.task import PlanStep, step_args


def emit_recipe(program: Program, plan: tuple[PlanStep, ...], order=None, header: str | None = None) -> str:
    """The recipe text; `order` is a networkx DiGraph over step indices (planner.partial_order)."""
    lines = []
    if header:
        lines.extend(f"// {h}" for h in header.splitlines())
    for i, step in enumerate(plan):
        action = program.action(step.action)
        b = step.as_dict()
        text = f"step s{i + 1}: {step.action}({', '.join(step_args(program, step))})"
        withs = [f"{s.text} = {program.objects[b[Root.symbol(s.id)]].path};" for s in action.symbols]
        if withs:
            text += " with { " + " ".join(withs) + " }"
        if order is not None:
            preds = sorted(order.predecessors(i))
            if preds:
                text += " after " + ", ".join(f"s{j + 1}" for j in preds)
        lines.append(text + ";")
    return "\n".join(lines) + "\n"
