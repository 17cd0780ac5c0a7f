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


def kit(tables: int, out: Path) -> tuple[Path, Path]:
    """`tables` Lack tables on stdlib assembly (lack_team_blueprint.abpl scaled) and a hand-off recipe with
    every hole given, as benchmarks/dispatch.py generates them."""
    blue = TEAM_BLUEPRINT.read_text()
    blue = blue.replace("object table_top(TableTop) {}", f"group table_top(TableTop) [{tables}] {{}}") \
               .replace("group leg(Leg) [4] {}", f"group leg(Leg) [{4 * tables}] {{}}") \
               .replace("goal assembly(table_top(TableTop)) {\n  table_top.upside_down == False;\n}",
                        "goal assembly(table_top(TableTop) [%d]) {\n%s}" % (
                            tables, "".join(f"  table_top[{k}].upside_down == False;\n" for k in range(tables))))
    lines = []
    for i in range(4 * tables):
        t, h = divmod(i, 4)
        lines += [f"step pick_up_leg(deliverer, leg[{i}]);",
                  f"step hand_off(deliverer, assembler, leg[{i}]);",
                  f"step attach_leg_to_top(assembler, leg[{i}], table_top[{t}]) with "
                  f"{{ table_top.hole[0] = table_top[{t}].hole[{h}]; }};"]
    for t in range(tables):
        legs = ", ".join(f"leg[{4 * t + k}]" for k in range(4))
        lines.append(f"step flip_table([deliverer, assembler], [{legs}], table_top[{t}]);")
    bp, rp = out / "kit.abpl", out / "kit_recipe.abpl"
    bp.write_text(blue)
    rp.write_text("\n".join(lines) + "\n")
    return bp, rp


def team_of(delivery: int, assembly: int):
    from ikeabot.dispatch.team import RobotSpec, Team

    robots = [RobotSpec("assembler" if k == 0 else f"assembler_{k + 1}", "assembly", "AssemblyRobot", ("torq",))
              for k in range(assembly)]
    robots += [RobotSpec("deliverer" if k == 0 else f"deliverer_{k + 1}", "delivery", "DeliveryRobot")
               for k in range(delivery)]
    return Team(tuple(robots), source="test")
