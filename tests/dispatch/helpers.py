"""Shared fixtures of the dispatcher tests: compiled programs and checks on a run."""
from __future__ import annotations

from pathlib import Path

from ikeabot.dispatch.command import compile_program
from ikeabot.dispatch.team import load_team

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
BLUEPRINT = ROOT / "examples" / "lack_table" / "blueprint.abpl"
PLAN_RECIPE = DATA / "lack_plan_recipe.abpl"
TEAM_BLUEPRINT = DATA / "lack_team_blueprint.abpl"
TEAM_RECIPE = DATA / "lack_team_recipe.abpl"
HOLES_RECIPE = DATA / "lack_team_recipe_holes.abpl"
TEAM2 = ROOT / "examples" / "lack_table" / "team.yaml"
TEAM4 = ROOT / "examples" / "lack_table" / "team4.yaml"


def compiled(blueprint, recipe, team_path=None):
    team = load_team(team_path) if team_path else None
    program, problems = compile_program(str(blueprint), str(recipe), team)
    assert program is not None, problems
    return program, team


def check_run(result):
    """No robot does two things at once, no step runs twice, every step starts after its predecessors end."""
    steps = [e.step for e in result.timeline.executions]
    assert len(steps) == len(set(steps)), steps
    ends = {e.step: e.end for e in result.timeline.executions}
    starts = {e.step: e.start for e in result.timeline.executions}
    for a, b in result.order.edges:
        if a in ends and b in starts:
            assert starts[b] >= ends[a] - 1e-9, (a, b)
    for robot in result.timeline.robots:
        mine = result.timeline.for_robot(robot)
        for x, y in zip(mine, mine[1:]):
            assert y.start >= x.end - 1e-9, (robot, x, y)
