"""Recipe backend, partial order and recipe execution."""

from __future__ import annotations

import random

import networkx as nx
import pytest

from abpl.backends.recipe import emit_recipe
from abpl.driver import compile_paths
from abpl.planner.partial_order import deorder
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.validate import execute_plan, execute_recipe, validate_steps

from planner_cases import GOLDENS, ROOT, SOLVABLE


@pytest.mark.parametrize("name", sorted(SOLVABLE))
def test_emitted_recipe_checks_and_executes(programs, name, tmp_path):
    program = programs[name]
    result = plan(program)
    text = emit_recipe(program, result.plan, deorder(program, result.plan))
    path = tmp_path / "recipe.abpl"
    path.write_text(text)
    compiled = compile_paths([str(SOLVABLE[name]), str(path)])
    assert compiled.ok, [d.message for d in compiled.errors]
    assert len(compiled.program.steps) == len(result.plan)
    ex = execute_recipe(compiled.program)
    assert ex.ok, ex.failure
    assert ex.bindings == result.plan  # `with` pins every symbolic index: the same steps come back


@pytest.mark.parametrize("name", sorted(SOLVABLE))
def test_every_linearisation_of_the_partial_order_is_a_plan(programs, name):
    program = programs[name]
    steps = plan(program).plan
    order = deorder(program, steps)
    assert nx.is_directed_acyclic_graph(order)
    rng = random.Random(7)
    for _ in range(10):
        sequence, graph = [], order.copy()
        while graph:
            ready = sorted(n for n in graph if graph.in_degree(n) == 0)
            pick = rng.choice(ready)
            sequence.append(steps[pick])
            graph.remove_node(pick)
        assert execute_plan(program, tuple(sequence)).ok


def test_lack_partial_order_lets_robots_work_in_parallel(programs):
    program = programs["lack"]
    steps = plan(program).plan
    order = deorder(program, steps)
    assert nx.dag_longest_path_length(order) < len(steps) - 1


def test_recipe_golden(programs, golden):
    program = programs["lack"]
    steps = plan(program).plan
    golden(GOLDENS / "lack.recipe.abpl", emit_recipe(program, steps, deorder(program, steps)))
    golden(GOLDENS / "lack.optimal.recipe.abpl",
           emit_recipe(program, plan(program, SearchConfig(optimal=True)).plan))


def test_listing_3_fails_at_the_hand_over():
    lack = ROOT / "examples" / "lack_table"
    compiled = compile_paths([str(lack / "blueprint.abpl"), str(lack / "recipe.abpl")])
    assert compiled.ok
    ex = execute_recipe(compiled.program)
    assert not ex.ok and ex.steps_applied == 1
    assert ex.failure.index == 1
    assert ex.failure.text == "attach_leg_to_top(robot[1], leg[1], table_top)"
    assert ex.failure.false_conditions == ("robot.arm.holding == leg",)
    report = validate_steps(compiled.program)
    assert not report.ok
    rendered = report.render(compiled.sources)
    assert "E0701" in rendered and "robot.arm.holding == leg" in rendered


def test_recipe_with_open_members_is_completed_at_execution(tmp_path):
    lack = ROOT / "examples" / "lack_table"
    recipe = "".join(f"step pick_up_leg(robot[0], leg[{i}]);\nstep attach_leg_to_top(robot[0], leg[{i}], table_top);\n"
                     for i in range(4)) + "step flip_table(robot, leg, table_top);\n"
    path = tmp_path / "recipe.abpl"
    path.write_text(recipe)
    compiled = compile_paths([str(lack / "blueprint.abpl"), str(path)])
    assert compiled.ok
    ex = execute_recipe(compiled.program)
    assert ex.ok, ex.failure
    assert execute_plan(compiled.program, ex.bindings).ok


def test_recipe_short_of_the_goal(tmp_path):
    lack = ROOT / "examples" / "lack_table"
    path = tmp_path / "recipe.abpl"
    path.write_text("step pick_up_leg(robot[0], leg[0]);\n")
    compiled = compile_paths([str(lack / "blueprint.abpl"), str(path)])
    ex = execute_recipe(compiled.program)
    assert ex.failure is None and not ex.goals_hold and ex.unmet_goals == ("assembly",)
    assert "E0702" in validate_steps(compiled.program).render(compiled.sources)
