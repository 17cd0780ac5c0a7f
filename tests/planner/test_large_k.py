"""Large tasks (issue #12 item 4): what the quotient search computes per state from the parent's.

Each incremental piece against its plain definition: the interned refinement trees
(analysis/symmetry/incremental.py) and the colour cursor (planner/colour_cursor.py)
against `Canonicalizer.reference_colours`; difference states (planner/qstate.py)
against the tuples they stand for; the quotient's context from the cursor and goal
tracker against `QuotientSpace.reference_context`; the counted goal test against the
direct one. Hypothesis draws the generated programs and the walks."""

from __future__ import annotations

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.analysis.structure import Structure
from abpl.analysis.symmetry import Canonicalizer
from abpl.analysis.symmetry.incremental import TreeColours
from abpl.driver import compile_text
from abpl.planner.colour_cursor import ColourCursor
from abpl.planner.lazy import LazySpace
from abpl.planner.planner import plan
from abpl.planner.qstate import CHECKPOINT, DiffState, zobrist
from abpl.planner.quotient import QuotientSpace
from abpl.planner.search import SearchConfig, search
from abpl.planner.validate import execute_plan
from abpl.testing.generate import generate
from test_quotient import scaled

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                    suppress_health_check=list(HealthCheck))


def _program(seed: int):
    result = compile_text(generate(seed).text(), f"gen{seed}.abpl")
    assert result.ok, [d.message for d in result.errors]
    return result.program


def _tree_of_states(program, n: int, seed: int) -> list[DiffState]:
    """DiffStates of a branching random walk: each new one a successor of an earlier one."""
    lazy = LazySpace(program, Structure.of(program))
    rng = random.Random(seed)
    nodes = [DiffState.root(program.initial_state())]
    for _ in range(n):
        node = rng.choice(nodes[-4:]) if rng.random() < 0.8 else rng.choice(nodes)
        values = node.values()
        succ = lazy.successors(values, symmetry=False)
        if not succ:
            continue
        _, new = rng.choice(succ)
        child = node.child(values, {v: x for v, x in enumerate(new) if x != values[v]})
        if child.diff:
            nodes.append(child)
    return nodes


def _assert_cursor_agrees(program, nodes, seed: int) -> None:
    canon = Canonicalizer(program)
    trees = TreeColours(canon)
    cursor = ColourCursor(trees)
    order = list(nodes)
    random.Random(seed).shuffle(order)  # jumps between branches, back and forth
    for node in order + order[::-1]:
        ref = canon.reference_colours(node.values())
        assert list(cursor.colours(node)) == ref
        assert trees.colours(node.values()) == ref


@pytest.mark.parametrize("name,k", [("lack", 3), ("gripper", 3), ("shelf", 3), ("lack", 6)])
def test_tree_colours_and_cursor_match_the_reference_on_walks(name, k):
    program = scaled(name, k)
    nodes = _tree_of_states(program, 120, seed=k)
    assert len(nodes) > 40
    _assert_cursor_agrees(program, nodes, seed=1)


@SETTINGS
@given(seed=st.integers(0, 5000), walk=st.integers(0, 1000))
def test_tree_colours_and_cursor_match_the_reference_on_generated_programs(seed, walk):
    program = _program(seed)
    _assert_cursor_agrees(program, _tree_of_states(program, 25, walk), walk)


@SETTINGS
@given(seed=st.integers(0, 5000), walk=st.integers(0, 1000))
def test_diff_states_are_their_tuples(seed, walk):
    program = _program(seed)
    nodes = _tree_of_states(program, 40, walk)
    by_values: dict = {}
    for node in nodes:
        values = node.values()
        assert node.hash == zobrist(values)
        assert (node.full is not None) == (node.depth % CHECKPOINT == 0)
        if node.parent is not None:  # a difference holds real changes only, with the parent's values
            pv = node.parent.values()
            assert all(pv[v] == old and old != new for (v, new), old in zip(node.diff, node.olds))
            assert all(values[v] == pv[v] for v in range(len(values)) if v not in dict(node.diff))
        other = by_values.setdefault(values, node)  # equal states (reached twice) are equal
        assert other == node and hash(other) == hash(node)
    distinct = list(by_values.values())
    assert all(a != b for i, a in enumerate(distinct) for b in distinct[i + 1:])


def test_a_long_path_rebuilds_through_checkpoints():
    program = scaled("lack", 4)
    lazy = LazySpace(program, Structure.of(program))
    node = DiffState.root(program.initial_state())
    values = node.values()
    rng = random.Random(3)
    for _ in range(3 * CHECKPOINT):
        succ = lazy.successors(values, symmetry=False)
        if not succ:
            break
        _, new = rng.choice(succ)
        node = node.child(values, {v: x for v, x in enumerate(new) if x != values[v]})
        values = new
    assert node.depth > CHECKPOINT and node.values() == values


@pytest.mark.parametrize("name,k", [("lack", 4), ("gripper", 4), ("shelf", 4), ("lack", 9), ("gripper", 7)])
def test_the_fast_context_is_the_reference_context(name, k):
    """Along the greedy search and the anytime phase: the same representatives, multiplicities,
    goal parts and colours as the definition on the state's tuple; the counted goal test
    is the direct one."""
    program = scaled(name, k)
    st_ = Structure.of(program)
    space = QuotientSpace.build(program, st_, Canonicalizer(program, st_))
    fast, checked = space._context_fast, []

    def both(handle):
        a = fast(handle)
        b = space.reference_context(handle.values())
        assert list(a.colour) == list(b.colour)
        assert a.allowed == b.allowed and a.mult == b.mult and a.parts == b.parts
        assert space.is_goal(handle) == space.is_goal(handle.values())
        checked.append(handle)
        return a

    space._context_fast = both
    first = search(space, None, SearchConfig())
    assert first.solved and execute_plan(program, first.plan).ok
    assert len(checked) == first.expanded


def test_a_goal_group_parameter_may_have_more_than_1000_members():
    """Lack with 1,024 tables is a valid program (the limit is 100,000, as for a group), and
    the quotient search plans a smaller goal over 1,001 members."""
    text = scaled.__globals__["bench"].DOMAINS["gripper"](501)  # 1,002 balls
    result = compile_text(text, "gripper501.abpl")
    assert result.ok, [d.message for d in result.errors]
    res = plan(result.program, SearchConfig(improve=0, eliminate=False))
    assert res.solved and res.mode == "quotient" and execute_plan(result.program, res.plan).ok


def test_plan_restores_the_collector_thresholds():
    import gc
    old = gc.get_threshold()
    try:
        gc.set_threshold(900, 11, 12)
        res = plan(scaled("lack", 2))
        assert res.solved and gc.get_threshold() == (900, 11, 12)
    finally:
        gc.set_threshold(*old)
