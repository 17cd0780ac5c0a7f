"""Group symmetry: canonical images are real symmetric images; warnings for broken symmetry."""

from __future__ import annotations

import itertools
import random

import pytest

from abpl.analysis import analyse
from abpl.analysis.symmetry import Canonicalizer, generators, invert, is_automorphism_of_tree, permute_state
from abpl.diagnostics import codes
from abpl.planner.ground import ground
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.space import SuccessorGenerator
from abpl.planner.validate import execute_plan

from planner_cases import walk_states


def random_symmetry(program, rng, steps=8):
    gens = generators(program)
    perm = tuple(range(len(program.objects)))
    for _ in range(steps):
        g = rng.choice(gens)
        perm = tuple(g[p] for p in perm)
    return perm


def reachable(task, limit=20000):
    gen = SuccessorGenerator(task)
    seen = {task.init}
    frontier = [task.init]
    while frontier and len(seen) < limit:
        s = frontier.pop()
        for _, t in gen(s):
            if t not in seen:
                seen.add(t)
                frontier.append(t)
    return seen


@pytest.mark.parametrize("name", ["lack", "gripper", "lack_broken"])
def test_canonical_image_is_a_symmetric_state(programs, name):
    program = programs[name]
    canon = Canonicalizer(program)
    task = ground(program, None)
    for state in walk_states(program, SuccessorGenerator(task), n=40, seed=3):
        image, perm = canon.canonical(state)
        assert is_automorphism_of_tree(program, perm)
        assert permute_state(program, state, perm) == image
        assert permute_state(program, image, invert(perm)) == state
        assert task.is_goal(image) == task.is_goal(state)


@pytest.mark.parametrize("name", ["lack", "gripper"])
def test_canonical_image_is_invariant_under_symmetries_in_most_states(programs, name):
    program = programs[name]
    canon = Canonicalizer(program)
    rng = random.Random(4)
    task = ground(program, None)
    agree = total = 0
    for state in walk_states(program, SuccessorGenerator(task), n=40, seed=5):
        sigma = random_symmetry(program, rng)
        other = permute_state(program, state, sigma)
        total += 1
        agree += canon.canonical(other)[0] == canon.canonical(state)[0]
    assert agree >= 0.75 * total


def test_naive_vs_canonical_state_counts(programs):
    """Canonicalisation reduces the reachable space to at least the orbits (brute force over the group)."""
    program = programs["lack"]
    task = ground(program, None)
    states = reachable(task)
    canon = Canonicalizer(program)
    canonical = {canon.canonical(s)[0] for s in states}
    gens = generators(program)
    orbit_rep = {}
    for s in sorted(states, key=repr):
        if s in orbit_rep:
            continue
        orbit = {s}
        frontier = [s]
        while frontier:
            x = frontier.pop()
            for g in gens:
                y = permute_state(program, x, g)
                if y not in orbit:
                    orbit.add(y)
                    frontier.append(y)
        for y in orbit:
            orbit_rep[y] = s
    orbits = len(set(orbit_rep.values()))
    assert orbits <= len(canonical) < len(states) / 10


@pytest.mark.parametrize("name", ["lack", "gripper", "lack_broken"])
def test_symmetry_reduction_keeps_optimal_length(programs, name):
    program = programs[name]
    with_sym = plan(program, SearchConfig(optimal=True))
    without = plan(program, SearchConfig(optimal=True, symmetry=False))
    assert with_sym.solved and without.solved
    assert len(with_sym.plan) == len(without.plan)
    # less search: LM-cut is perfect on lack_broken (7 expansions for 7 steps either way), so the
    # saving shows in the states evaluated; never more expansions
    assert with_sym.expanded <= without.expanded and with_sym.evaluated < without.evaluated
    assert execute_plan(program, with_sym.plan).ok


def test_interchangeable_members_in_the_lack_blueprint(programs):
    info = analyse(programs["lack"])
    assert info.diagnostics == ()
    by_name = {g.text: g for g in info.groups}
    assert set(by_name) == {"leg", "robot", "table_top.hole"}
    assert all(len(g.classes) == 1 for g in info.groups)


def test_broken_symmetry_is_reported_at_the_assignment(programs):
    program = programs["lack_broken"]
    info = analyse(program)
    assert [d.code for d in info.diagnostics] == [codes.SYMMETRY_BROKEN] * 2
    texts = " ".join(d.message for d in info.diagnostics)
    assert "`leg[2]`" in texts and "`table_top.hole[1]`" in texts
    lines = sorted(d.span.line for d in info.diagnostics)
    assert lines == [19, 23]  # the two literal-index assignments
    legs = next(g for g in info.groups if g.text == "leg")
    assert sorted(map(len, legs.classes)) == [1, 3]


@pytest.mark.parametrize("name", ["lack", "gripper", "shelf", "lack_broken"])
def test_fast_colour_refinement_matches_the_reference(programs, name):
    program = programs[name]
    canon = Canonicalizer(program)
    task = ground(program, None)
    rng = random.Random(11)
    for state in walk_states(program, SuccessorGenerator(task), n=40, seed=7):
        assert canon.colours(state) == canon.reference_colours(state)
        start = [rng.randrange(3) for _ in program.objects]
        assert canon.colours(state, start) == canon.reference_colours(state, start)


def test_canonical_memo_returns_what_a_fresh_canonicaliser_computes(programs):
    program = programs["lack"]
    task = ground(program, None)
    memo = Canonicalizer(program)
    states = walk_states(program, SuccessorGenerator(task), n=40, seed=9)
    for state in states + states:
        assert memo.canonical(state) == Canonicalizer(program, memo_size=0).canonical(state)
