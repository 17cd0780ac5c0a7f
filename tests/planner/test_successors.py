"""Differential tests: ground, lazy and reference successor generation agree; grounding agrees with the cross product."""

from __future__ import annotations

import pytest

from abpl.analysis.structure import Structure
from abpl.ir.evaluate import apply_effects, bindings, holds
from abpl.planner.bind import Binder, Query, StateView, compile_schema
from abpl.planner.ground import ground
from abpl.planner.lazy import LazySpace
from abpl.planner.space import SuccessorGenerator
from abpl.planner.space import reference_successors as reference_task_successors

from planner_cases import walk_states


def reference_successors(program, state):
    """Successors by the IR's evaluator over the cross product of the roots."""
    out = set()
    for action in program.actions:
        for b in bindings(program, action):
            if all(holds(program, c, b, state) for c in action.pre):
                new = apply_effects(program, action, b, state)
                if new != state:
                    out.add(new)
    return out


@pytest.mark.parametrize("name", ["lack", "gripper", "lack_broken", "exclusive", "no_flip"])
def test_ground_lazy_and_reference_successors_agree(programs, name):
    program = programs[name]
    task = ground(program, None, symmetric=False)
    gen = SuccessorGenerator(task)
    lazy = LazySpace(program)
    for state in walk_states(program, gen, n=12):
        fast = {s for _, s in gen(state) if s != state}
        assert fast == {s for _, s in reference_task_successors(task, state) if s != state}
        assert fast == reference_successors(program, state)
        assert {s for _, s in lazy.successors(state)} == fast


@pytest.mark.parametrize("name", ["lack", "gripper", "exclusive"])
def test_binder_finds_exactly_the_naive_bindings_without_symmetry_breaking(programs, name):
    program = programs[name]
    binder = Binder(program, Structure.of(program))
    state = program.initial_state()
    for schema in tuple(program.actions) + tuple(program.goals):
        cs = compile_schema(program, schema)
        mine = {tuple(b) for b in binder.bindings(cs, StateView(program, state), Query.extending({}))}
        ref = {tuple(b[r] for r in cs.roots) for b in bindings(program, schema)
               if all(holds(program, c, b, state) for c in schema.pre)}
        assert mine == ref, schema.name


def test_symmetry_breaking_keeps_one_binding_per_ground_action(programs):
    program = programs["lack"]
    binder = Binder(program, Structure.of(program))
    flip = compile_schema(program, program.action("flip_table"))
    robots = [b[:2] for b in binder.bindings(flip, StateView(program, program.initial_state()), Query(partial={}))]
    assert robots == []  # no leg is attached: flip_table is not applicable
    task = ground(program, None)
    flips = [op for op in task.operators if op.action == "flip_table"]
    # one operator per assignment of the four holes to the (ordered) legs, robots in one order
    assert len({(op.pre, op.eff) for op in flips}) == len(flips) == 24


def test_grounding_is_reachability_driven(programs):
    program = programs["lack"]
    task = ground(program, None)
    naive = sum(1 for _ in bindings(program, program.action("flip_table")))
    assert len([o for o in task.operators if o.action == "flip_table"]) < naive / 10


@pytest.mark.parametrize("name", ["lack", "gripper", "shelf"])
def test_binder_memo_follows_a_growing_relaxed_view(programs, name):
    """The binder caches owners per holder set of a view; a view that grows between calls must
    give the bindings a fresh view with the same facts gives."""
    from abpl.planner.bind import RelaxedView
    from abpl.planner.ground import compile_action, instantiate

    program = programs[name]
    structure = Structure.of(program)
    binder = Binder(program, structure)
    actions = [compile_action(program, a) for a in program.actions]
    init = program.initial_state()
    view = RelaxedView(program, init)
    added = []
    for _ in range(4):
        new = []
        for ca in actions:
            got = list(binder.bindings(ca.cs, view))
            fresh = RelaxedView(program, init)
            for var, val in added:
                fresh.add(var, val)
            assert got == list(Binder(program, structure).bindings(ca.cs, fresh))
            for b in got:
                for _, eff in instantiate(binder, ca, b, view):
                    new.extend(eff)
        for var, val in new:
            if view.add(var, val):
                added.append((var, val))
    assert added


@pytest.mark.parametrize("name", ["lack", "gripper", "shelf"])
def test_first_roots_get_one_completion_each(programs, name):
    """bindings(Query(first=...)) yields one completion for every binding of the first roots that has
    one (an abandoned completion must not leave its roots bound for the next)."""
    from abpl.planner.bind import RelaxedView
    from abpl.planner.ground import compile_action, instantiate
    from abpl.planner.lazy import _effect_roots

    program = programs[name]
    binder = Binder(program, Structure.of(program))
    actions = [compile_action(program, a) for a in program.actions]
    view = RelaxedView(program, program.initial_state())
    checked = 0
    for _ in range(3):
        new = []
        for ca in actions:
            full = list(binder.bindings(ca.cs, view))
            first = _effect_roots(ca)
            if first is not None:
                got = list(binder.bindings(ca.cs, view, Query(first=first)))
                def key(b):
                    return tuple(b[i] for i in sorted(first))
                assert sorted(map(key, got)) == sorted(set(map(key, full)))
                assert set(got) <= set(full)
                checked += len(got)
            for b in full:
                for _, eff in instantiate(binder, ca, b, view):
                    new.extend(eff)
        for var, val in new:
            view.add(var, val)
    assert checked > 0


@pytest.mark.parametrize("name", ["lack", "gripper", "shelf", "exclusive", "lack_broken"])
def test_orbit_pruned_successors_cover_the_same_canonical_states(programs, name):
    """One successor per orbit of the state's automorphisms: the canonical images of the
    pruned successors are those of all successors, on canonical states of a walk (as the
    search sees them); every generator used is an automorphism of its state."""
    from abpl.analysis.symmetry import Canonicalizer, permute_state, state_swaps

    program = programs[name]
    structure = Structure.of(program)
    canon = Canonicalizer(program, structure)
    lazy = LazySpace(program, structure, canonicalizer=canon)
    gen = SuccessorGenerator(ground(program, None, symmetric=False))
    n_all = n_pruned = 0
    for raw in walk_states(program, gen, n=12):
        state = canon.canonical(raw)[0]
        full = lazy.successors(state, symmetry=False)
        pruned = lazy.successors(state)
        assert {s for _, s in pruned} <= {s for _, s in full}
        assert {canon.canonical(s)[0] for _, s in pruned} == {canon.canonical(s)[0] for _, s in full}
        for tau in state_swaps(canon, state):
            perm = [tau.get(o, o) for o in range(len(program.objects))]
            assert permute_state(program, state, perm) == state
        n_all += len(full)
        n_pruned += len(pruned)
    if name in ("lack", "shelf"):
        assert n_pruned < n_all  # interchangeable free legs / dowels / holes
