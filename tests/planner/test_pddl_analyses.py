"""The parameter analyses behind the PDDL schema compilation (abpl/analysis/: unused_roots,
forced_symbols, implied_distinct, determined_roots): what they find on Lack, and that what
they claim holds on every binding of every schema of hypothesis-generated programs, in the
states a random walk reaches (bindings enumerated naively by ir.evaluate.bindings)."""

from __future__ import annotations

import random
from dataclasses import replace

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.analysis.determined_roots import determined_roots
from abpl.analysis.forced_symbols import canonical_binding, forced_families
from abpl.analysis.implied_distinct import implied_distinct
from abpl.analysis.roots_used import mentioned_roots
from abpl.analysis.unused_roots import unused_roots
from abpl.driver import compile_text
from abpl.ir.evaluate import apply_effects, bindings, holds
from abpl.ir.model import Root
from abpl.testing.generate import generate

P, S = Root.param, Root.symbol


def test_lack_flip(programs):
    program = programs["lack"]
    flip = program.action("flip_table")
    un = unused_roots(flip)
    assert un.roots == {P(0, 0), P(0, 1)} and un.satisfiable(program)
    (fam,) = forced_families(program, flip)
    assert fam.fixable and fam.group == "hole"
    assert [flip.symbols[r.index].index for r in fam.symbols] == [0, 1, 2, 3]  # by the index written
    legs = {frozenset((P(1, i), P(1, j))) for i in range(4) for j in range(i + 1, 4)}
    holes = frozenset(frozenset(p) for p in flip.distinct if all(r.kind == "symbol" for r in p))
    assert implied_distinct(flip, holes) == legs
    assert implied_distinct(flip) == legs  # the holes' own distinctness is kept and implies the legs'
    assert determined_roots(flip).exclusive_subobject() == {P(1, k): "hole" for k in range(4)}


def test_lack_small_actions(programs):
    program = programs["lack"]
    attach = program.action("attach_leg_to_top")
    assert not unused_roots(attach).params
    assert forced_families(program, attach) == ()  # one symbol over a group of four: a real choice
    det = determined_roots(attach)
    assert det.exclusive_subobject() == {P(0): "arm"}  # the leg is used bare (`holding == leg`)
    assert [(d.root, d.prop.text) for d in det.by_reference] == [(P(1), "robot.arm.holding")]


def test_two_implications_never_drop_each_other():
    # a.p == b and b.p == a: each pair would follow from the other; one must stay tested
    text = """type T { property(Object) p = None; }
group t(T) [3] {}
action go(x(T) [2], y(T) [2]) {
  pre { x[0].p == y[0]; x[1].p == y[1]; y[0].p == x[0]; y[1].p == x[1]; }
  post { x[0].p = None; }
}
"""
    program = compile_text(text, "t.abpl").program
    go = program.action("go")
    dropped = implied_distinct(go)
    assert len(dropped) == 1 and dropped < {frozenset(p) for p in go.distinct}


def test_unused_parameter_without_enough_objects_is_unsatisfiable():
    text = """type R {}
type B { property(bool) on = False; }
object r(R) {}
object b(B) {}
action lift(r(R) [2], b(B)) { pre { b.on == False; } post { b.on = True; } }
"""
    result = compile_text(text, "t.abpl")  # the front end reports it too (an error), the IR is still built
    assert any("needs 2 distinct objects" in d.message for d in result.errors)
    program = result.program
    un = unused_roots(program.action("lift"))
    assert un.roots == {P(0, 0), P(0, 1)} and not un.satisfiable(program)


# ------------------------------------------------------------- generated programs
def _states(program, n: int = 12, seed: int = 0) -> list[tuple]:
    rng = random.Random(seed)
    state, out = program.initial_state(), []
    for _ in range(n):
        out.append(state)
        steps = [(a, b) for a in program.actions for b in _satisfying(program, a, state)]
        if not steps:
            state = program.initial_state()
            continue
        a, b = rng.choice(steps)
        state = apply_effects(program, a, b, state)
    return list(dict.fromkeys(out))


def _satisfying(program, schema, state, limit: int = 400):
    out = []
    for b in bindings(program, schema):
        if all(holds(program, c, b, state) for c in schema.pre):
            out.append(b)
        if len(out) >= limit:
            break
    return out


def _effects(program, schema, b, state):
    return apply_effects(program, schema, b, state) if hasattr(schema, "post") else state


def _program(seed: int):
    result = compile_text(generate(seed).text(), f"gen{seed}.abpl")
    assert result.ok
    return result.program


SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(st.integers(min_value=0, max_value=100_000))
def test_unused_roots_change_nothing(seed):
    program = _program(seed)
    for state in _states(program):
        for schema in program.actions + program.goals:
            un = unused_roots(schema).roots
            assert not un & mentioned_roots(schema)
            if not un:
                continue
            for b in _satisfying(program, schema, state, 50):
                rest = {r: o for r, o in b.items() if r not in un}
                for b2 in bindings(program, schema, rest):  # any other objects for the unused roots
                    assert all(holds(program, c, b2, state) for c in schema.pre)
                    assert _effects(program, schema, b2, state) == _effects(program, schema, b, state)


@SETTINGS
@given(st.integers(min_value=0, max_value=100_000))
def test_implied_distinctness_holds_without_its_test(seed):
    program = _program(seed)
    states = _states(program)
    for schema in program.actions + program.goals:
        dropped = implied_distinct(schema)
        if not dropped:
            continue
        weaker = replace(schema, distinct=tuple(p for p in schema.distinct if frozenset(p) not in dropped))
        for state in states:
            for b in _satisfying(program, weaker, state):
                assert all(b[x] != b[y] for x, y in map(tuple, dropped)), (schema.name, b)


@SETTINGS
@given(st.integers(min_value=0, max_value=100_000))
def test_fixed_symbols_give_the_same_ground_action(seed):
    program = _program(seed)
    states = _states(program)
    for schema in program.actions + program.goals:
        fams = forced_families(program, schema)
        for state in states:
            for b in _satisfying(program, schema, state, 100):
                for fam in fams:  # forced: the family takes every member of the owner's group
                    owner_members = {b[r] for r in fam.symbols}
                    assert len(owner_members) == len(fam.symbols)
                c = canonical_binding(program, fams, b)
                assert all(holds(program, x, c, state) for x in schema.pre)
                assert all(c[x] != c[y] for x, y in schema.distinct)
                assert _effects(program, schema, c, state) == _effects(program, schema, b, state)
                for fam in fams:
                    if fam.fixable:
                        members = program.objects[c[fam.symbols[0]]].parent
                        group = program.objects[members].member(fam.group).objects
                        assert tuple(c[r] for r in fam.symbols) == group


@SETTINGS
@given(st.integers(min_value=0, max_value=100_000))
def test_exclusive_roots_are_used_only_through_their_sub_object(seed):
    program = _program(seed)
    for schema in program.actions + program.goals:
        from abpl.analysis.roots_used import object_terms
        for root, m in determined_roots(schema).exclusive_subobject().items():
            assert root.kind == "param"
            uses = [t.path for t, _ in object_terms(schema) if t.root == root]
            assert uses and all(p and p[0] == m for p in uses)
