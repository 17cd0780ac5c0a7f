"""The relaxed order keeps a step that takes a hand after a team action whose hands it would keep full."""
from __future__ import annotations

import networkx as nx

from ikeabot.dispatch import dispatch
from ikeabot.dispatch.allocate import Allocator
from ikeabot.dispatch.order import partial_order, relax, robot_owners

from .helpers import ROOT, check_run, compiled

STOOL = ROOT / "tests" / "sim" / "data" / "lack_stool"


def positions(program, action):
    return [k for k, s in enumerate(program.steps) if s.action == action]


def test_no_post_is_picked_up_before_the_flip_that_needs_both_hands():
    # the stool: legs, flip_shelf (both robots' hands free), then posts. The post's pick-up and the flip
    # share only the robots' `holding`; dropping that edge let the delivery robot take a post, hand it on,
    # and both hands stayed full until the post was attached, which waits for the flip: a deadlock.
    program, _ = compiled(STOOL / "blueprint.abpl", STOOL / "recipe.abpl")
    alloc = Allocator(program)
    steps = program.steps
    relaxed = relax(program, steps, partial_order(program, steps), robot_owners(program, alloc.all_robots))
    flip, = positions(program, "flip_shelf")
    for k in positions(program, "pick_up_post") + positions(program, "pick_up_seat"):
        assert nx.has_path(relaxed, flip, k), program.steps[k]
    # the legs' pick-ups are not held back by the flip (it needs them attached)
    assert not any(nx.has_path(relaxed, flip, k) for k in positions(program, "pick_up_leg"))
    result = dispatch(program)
    assert result.ok, result.failure
    check_run(result)
    assert len(result.timeline.executions) == len(steps)


def test_the_lack_order_is_unchanged_by_the_rule():
    program, _ = compiled(ROOT / "examples" / "lack_table" / "blueprint.abpl",
                          ROOT / "tests" / "dispatch" / "data" / "lack_plan_recipe.abpl")
    alloc = Allocator(program)
    steps = program.steps
    relaxed = relax(program, steps, partial_order(program, steps), robot_owners(program, alloc.all_robots))
    assert not any(d.get("reason") == "hands" for _, _, d in relaxed.edges(data=True))


def test_a_step_only_a_wrong_role_could_do_says_so():
    # the stool's last leg fails (no recovery): the assembly robot keeps holding it, so undock_tool's
    # preconditions hold only with the delivery robot, which may not do it. The report said
    # "0 preconditions are false: " before; asked about that step, the diagnoser says whose role it is.
    # The run's report puts the undock (step 15) among the steps not started: it waits for the flip
    # (step 14, its predecessor in the recipe), which waits for the failed leg (step 13).
    from ikeabot.dispatch.allocate import Allocator
    from ikeabot.dispatch.core import Ledger
    from ikeabot.dispatch.execute import explain
    from ikeabot.dispatch.timed import FaultModel

    program, _ = compiled(STOOL / "blueprint.abpl", STOOL / "recipe.abpl")
    faults = FaultModel(script=(("attach_leg_to_shelf(*, leg[3], *", 1, "missed hole"),))
    result = dispatch(program, faults=faults, max_attempts=1, max_replans=0)
    assert not result.ok
    assert [f.step + 1 for f in result.failure.failures] == [13], result.failure.render()
    assert result.failure.blocked[14] == [13] and result.failure.blocked[13] == [12], result.failure.blocked
    assert "step 15 waits for 14" in result.failure.render()
    assert "0 preconditions" not in result.failure.render()
    ledger = Ledger.create(program, program.steps, Allocator(program), state=result.final_state)
    undock = explain(ledger, 14)
    assert undock.reason == "role", undock.message
    assert "delivery_robot[0]" in undock.message and "preconditions are false" not in undock.message
