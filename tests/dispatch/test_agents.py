"""Agents: robot arguments chained through a robot's own state get one robot, and keep their order."""
from __future__ import annotations

import networkx as nx

from ikeabot.cli import main
from ikeabot.dispatch import dispatch
from ikeabot.dispatch.agents import agents
from ikeabot.dispatch.allocate import Allocator
from ikeabot.dispatch.core import Claim, Ledger
from ikeabot.dispatch.order import partial_order, relax, robot_owners
from ikeabot.dispatch.policy import propose

from .helpers import DATA, ROOT, TEAM4, check_run, compiled

TOOL_BLUEPRINT = DATA / "lack_tool_blueprint.abpl"
TOOL_RECIPE = DATA / "lack_tool_recipe.abpl"  # 1 undock, 4 x (pick, hand-off, attach), dock, flip


def positions(program, action):
    return [k for k, s in enumerate(program.steps) if s.action == action]


def test_agents_follow_the_robots_state():
    program, team = compiled(TOOL_BLUEPRINT, TOOL_RECIPE, TEAM4)
    alloc = Allocator(program, team=team)
    ag = agents(program, program.steps, alloc.robot_roots)
    undock, = positions(program, "undock_tool")
    dock, = positions(program, "dock_tool")
    robot, giver, taker = (alloc.robot_roots(program.action(a))[i] for a, i in
                           (("undock_tool", 0), ("hand_off", 0), ("hand_off", 1)))
    tool = ag.of[(undock, robot)]
    # every hand-off's taker, every attachment and the dock continue the undock's chain (tool_coupled)
    for k in positions(program, "hand_off"):
        assert ag.of[(k, taker)] == tool
    for k in positions(program, "attach_leg_to_top") + [dock]:
        assert ag.of[(k, robot)] == tool
    # each leg's pick-up and hand-off (giver) are an agent of their own: the deliverer is free in between
    delivery = {ag.of[(k, giver)] for k in positions(program, "hand_off")}
    assert len(delivery) == 4 and tool not in delivery
    for k in positions(program, "pick_up_leg"):
        assert ag.of[(k, robot)] in delivery
    # the flip needs only free arms: its robots continue no chain
    flip, = positions(program, "flip_table")
    assert all(len(ag.members[ag.of[(flip, r)]]) == 1 for r in alloc.robot_roots(program.action("flip_table")))


def test_relaxed_order_keeps_what_a_robots_own_state_implies():
    program, team = compiled(TOOL_BLUEPRINT, TOOL_RECIPE, TEAM4)
    alloc = Allocator(program, team=team)
    steps = program.steps
    order = partial_order(program, steps)
    owners = robot_owners(program, alloc.all_robots)
    dock, = positions(program, "dock_tool")
    undock, = positions(program, "undock_tool")
    attaches = set(positions(program, "attach_leg_to_top"))
    # without agents the relaxed order let dock_tool run right after undock_tool, before every attachment
    loose = relax(program, steps, order, owners)
    assert nx.ancestors(loose, dock) == {undock}
    kept = relax(program, steps, order, owners, agents(program, steps, alloc.robot_roots))
    assert attaches <= nx.ancestors(kept, dock)
    # the hand-offs to the assembler wait for its undock (it cannot undock holding a leg)
    for k in positions(program, "hand_off"):
        assert undock in nx.ancestors(kept, k)
    # two pick-ups by the deliverer are still unordered (another delivery robot may do either)
    a, b = positions(program, "pick_up_leg")[:2]
    assert not nx.has_path(kept, a, b) and not nx.has_path(kept, b, a)


def test_each_robot_that_coupled_a_tool_attaches_its_own_share():
    # four robots, a recipe with one undock_tool and one dock_tool: the dispatcher widens it for the team
    # (dispatch.widen), so both assembly robots couple a tool, attach legs and dock their own tool
    program, team = compiled(TOOL_BLUEPRINT, TOOL_RECIPE, TEAM4)
    result = dispatch(program, team=team)
    assert result.ok, result.failure.render()
    assert result.goal_met
    check_run(result)
    ex = result.timeline.executions
    undock = {e.robots[0]: e for e in ex if e.action == "undock_tool"}
    dock = {e.robots[0]: e for e in ex if e.action == "dock_tool"}
    assert set(undock) == set(dock) == {"assembler", "assembler_2"}
    took = {}
    for e in ex:
        if e.action == "hand_off":
            taker = e.robots[1]
            assert e.start >= undock[taker].end and e.end <= dock[taker].start
            took[e.grounded.split(", ")[-1].rstrip(")")] = taker
    attached = {}
    for e in ex:
        if e.action == "attach_leg_to_top":
            (robot,) = e.robots
            leg = e.grounded.split(", ")[1]
            assert took[leg] == robot and e.end <= dock[robot].start  # the robot that took it, before its dock
            attached[robot] = attached.get(robot, 0) + 1
    assert attached == {"assembler": 2, "assembler_2": 2}
    # the delivery robots still share the pick-ups
    assert {e.robots[0] for e in ex if e.action == "pick_up_leg"} == {"deliverer", "deliverer_2"}


def test_a_claim_against_the_agent_is_rejected_and_not_proposed():
    program, team = compiled(TOOL_BLUEPRINT, TOOL_RECIPE, TEAM4)
    alloc = Allocator(program, team=team)
    ledger = Ledger.create(program, program.steps, alloc)
    first = propose(ledger)
    undock, = positions(program, "undock_tool")
    claim = next(c for c in first if c.step == undock)
    for c in first:
        assert ledger.accept(c, 0.0) is None
    for c in ledger.startable():
        ledger.start(c.id, 0.0)
    for c in list(first):
        ledger.finish(c.id, 30.0, True)
    tooled = claim.robots[0]
    other = next(r for r in alloc.robots if alloc.role(r) == "assembly" and r != tooled)
    hand = next(c for c in propose(ledger) if ledger.steps[c.step].action == "hand_off")
    assert hand.robots[1] == tooled
    wrong = dict(hand.binding)
    taker = alloc.robot_roots(program.action("hand_off"))[1]
    wrong[taker] = other
    bad = Claim("x:0", hand.step, tuple(sorted(wrong.items())), alloc.robots_of(program.action("hand_off"), wrong),
                hand.attempt)
    why = ledger.check(bad)
    assert why is not None and "must be " + alloc.name(tooled) in why


def test_assemble_with_four_robots_binds_the_hand_off_to_the_tooled_robot(tmp_path, capsys):
    # the assemble pipeline's recipe: one undock_tool, then hand-offs and attachments; with four robots
    # the second assembly robot once took a leg it could never attach (its tool was docked); now the
    # recipe is widened for the team: each assembly robot couples its tool and takes only legs it attaches
    out = tmp_path / "out"
    code = main(["assemble", str(ROOT / "examples" / "lack_table" / "parts.yaml"), "--team", str(TEAM4),
                 "-o", str(out), "--until", "dispatch"])
    assert code == 0, capsys.readouterr().err
    import json
    steps = json.loads((out / "schedule.json").read_text())["steps"]
    undocked = {s["robots"][0]: s["end_s"] for s in steps if s["action"] == "undock_tool"}
    assert len(undocked) == 2
    taker = {}
    for s in steps:
        if s["action"] == "hand_off":
            assert s["robots"][1] in undocked and s["start_s"] >= undocked[s["robots"][1]]
            taker[s["grounded"].split(", ")[-1].rstrip(")")] = s["robots"][1]
    for s in steps:
        if s["action"].startswith("attach"):
            assert s["robots"] == [taker[s["grounded"].split(", ")[1]]]
