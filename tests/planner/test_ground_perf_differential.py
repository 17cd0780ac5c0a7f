"""Differential tests of the optimised ground mode against the reference implementations beside it.

- grounding: the worklist relaxed reachability (symmetry closure of new facts only,
  memoised instantiation) against the plain fixpoint; the easy-goal fast path against
  the binder; the whole task against one built from the reference pieces;
- heuristics: the integer-keyed exploration against the (cost, fact) Dijkstra (same
  costs and supporters), h_FF / helpful actions against the reference relaxed plan,
  h_max / h_add against the naive fixpoints;
- successors: the index on each operator's rarest precondition against testing every operator;
- the increasing-sequence enumeration against the brute-force cross product.

Programs: the planner's example programs and the benchmark generators at several k.
"""

from __future__ import annotations

import itertools
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from abpl.analysis.structure import Structure
from abpl.analysis.symmetry import generators
from abpl.driver import compile_paths, compile_text
from abpl.planner.bind import Binder
from abpl.planner.ground import (_combine, _disjoint_product, _increasing, _simple_goal_alternatives, compile_action, ground, ground_goals,
                                 instantiate, reference_ground_goals, reference_relaxed_reachable,
                                 relaxed_reachable)
from abpl.planner.heuristics import HAdd, HFF, HMax, RelaxedTask, reference_hadd, reference_hmax, reference_hff
from abpl.planner.planner import plan
from abpl.planner.search import SearchConfig
from abpl.planner.space import SuccessorGenerator, reference_successors
from abpl.planner.task import Operator, Task, _GoalTrie

from planner_cases import DATA, ROOT, walk_states  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
from planner import gripper_text, lack_text, shelf_text  # noqa: E402

FILES = {
    "lack_example": ROOT / "examples" / "lack_table" / "blueprint.abpl",
    "gripper_example": DATA / "gripper.abpl",
    "shelf_example": DATA / "shelf.abpl",
    "lack_broken": DATA / "lack_broken.abpl",
    "no_flip": DATA / "no_flip.abpl",
    "exclusive": DATA / "exclusive.abpl",
}
GENERATED = {f"lack{k}": (lack_text, k) for k in (1, 2)}
GENERATED |= {f"gripper{k}": (gripper_text, k) for k in (1, 2, 4, 8)}
GENERATED |= {f"shelf{k}": (shelf_text, k) for k in (1, 2)}
NAMES = list(FILES) + list(GENERATED)

_cache: dict = {}


def program_of(name):
    if name not in _cache:
        if name in FILES:
            result = compile_paths([str(FILES[name])])
        else:
            fn, k = GENERATED[name]
            result = compile_text(fn(k), f"{name}.abpl")
        assert result.ok, [d.message for d in result.errors]
        _cache[name] = result.program
    return _cache[name]


def walk(program, task, n=30, seed=0):
    return walk_states(program, SuccessorGenerator(task), n=n, seed=seed)


def reference_ground(program, symmetric=True):
    """The task from the reference pieces (plain fixpoint, every goal through the binder)."""
    structure = Structure.of(program)
    binder = Binder(program, structure)
    actions = [compile_action(program, a) for a in program.actions]
    init = program.initial_state()
    gens = generators(program, structure) if symmetric else ()
    view, found = reference_relaxed_reachable(program, binder, actions, init, None, gens)
    ops = []
    for ai, b in sorted(found):
        ca = actions[ai]
        for pre, eff in instantiate(binder, ca, b, view):
            ops.append(Operator(program.actions[ai].name, tuple(zip(ca.cs.roots, b)), pre, eff))
    return Task(program, init, tuple(ops), reference_ground_goals(program, binder, view))


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("symmetric", [True, False])
def test_relaxed_reachability_matches_the_plain_fixpoint(name, symmetric):
    program = program_of(name)
    structure = Structure.of(program)
    binder = Binder(program, structure)
    actions = [compile_action(program, a) for a in program.actions]
    gens = generators(program, structure) if symmetric else ()
    init = program.initial_state()
    view, found = relaxed_reachable(program, binder, actions, init, None, gens)
    rview, rfound = reference_relaxed_reachable(program, binder, actions, init, None, gens)
    assert view.sets == rview.sets
    assert set(found) == set(rfound)
    assert {k: v for k, v in view.rev.items() if v} == {k: v for k, v in rview.rev.items() if v}


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("symmetric", [True, False])
def test_ground_task_matches_the_reference_task(name, symmetric):
    program = program_of(name)
    task = ground(program, None, symmetric=symmetric)
    ref = reference_ground(program, symmetric)
    assert task.operators == ref.operators
    assert task.goals == ref.goals
    assert task.init == ref.init


@pytest.mark.parametrize("name", NAMES)
def test_goal_fast_path_matches_the_binder(name):
    program = program_of(name)
    structure = Structure.of(program)
    binder = Binder(program, structure)
    actions = [compile_action(program, a) for a in program.actions]
    view, _ = relaxed_reachable(program, binder, actions, program.initial_state(), None,
                                generators(program, structure))
    assert ground_goals(program, binder, view) == reference_ground_goals(program, binder, view)
    for goal in program.goals:
        ca = compile_action(program, goal)
        fast = _simple_goal_alternatives(binder, ca, view, None)
        if fast is not None:
            assert fast == reference_ground_goals(program, binder, view)[program.goals.index(goal)]


@pytest.mark.parametrize("name", ["lack1", "lack2", "gripper4", "gripper8", "lack_example"])
def test_goal_fast_path_is_taken_for_group_goals(name):
    """The benchmark goals (a group parameter, one condition per element) skip the binder."""
    program = program_of(name)
    binder = Binder(program, Structure.of(program))
    actions = [compile_action(program, a) for a in program.actions]
    view, _ = relaxed_reachable(program, binder, actions, program.initial_state())
    for goal in program.goals:
        assert _simple_goal_alternatives(binder, compile_action(program, goal), view, None) is not None


@pytest.mark.parametrize("name", NAMES)
def test_exploration_and_hff_match_the_reference(name):
    program = program_of(name)
    task = ground(program, None)
    rt = RelaxedTask(task)
    hff, hmax, hadd = HFF(task, rt), HMax(task, rt), HAdd(task, rt)
    gen = SuccessorGenerator(task)
    size = len(task.operators) + sum(len(g) for g in task.goals)
    for state in walk(program, task, n=25 if size < 2000 else 6, seed=len(name)):
        assert rt.state_facts(state) == [rt.fid[(v, x)] for v, x in enumerate(state) if (v, x) in rt.fid]
        for use_max in (False, True):
            for stop in (False, True):
                assert rt.explore(state, use_max, stop) == rt.reference_explore(state, use_max, stop)
        assert hff.evaluate(state) == reference_hff(task, state, rt)
        if size < 2000:  # the naive fixpoints are quadratic
            assert hmax(state) == reference_hmax(task, state)
            assert hadd(state) == reference_hadd(task, state)
        assert gen(state) == reference_successors(task, state)
        assert task.is_goal(state) == task.reference_is_goal(state)


@pytest.mark.parametrize("name", ["lack1", "gripper4", "shelf2", "lack_example", "gripper_example"])
@pytest.mark.parametrize("optimal", [False, True])
def test_ground_search_is_deterministic(name, optimal):
    program = program_of(name)
    runs = [plan(program, SearchConfig(optimal=optimal), mode="ground") for _ in range(2)]
    a, b = runs
    assert a.solved and (a.plan, a.expanded, a.generated, a.evaluated) == (b.plan, b.expanded, b.generated,
                                                                           b.evaluated)


def reference_increasing(domains):
    return sorted(t for t in itertools.product(*domains) if all(x < y for x, y in zip(t, t[1:])))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(st.integers(0, 9), max_size=6).map(lambda d: tuple(sorted(set(d)))),
                min_size=1, max_size=5))
def test_increasing_sequences_match_brute_force(domains):
    got = _increasing(domains, 10_000)
    assert got is not None and sorted(got) == reference_increasing(domains)
    small = _increasing(domains, 2)
    assert small is None or sorted(small) == reference_increasing(domains)


def _goal_program(n_items: int, size: int, conds: list[tuple[int, str]], extra_single: bool) -> str:
    body = "\n".join(f"  x[{i}].{c};" for i, c in conds)
    single = "goal one(y(Item)) {\n  y.flag == True;\n  y.at != None;\n}\n" if extra_single else ""
    return f"""type Room {{}}
type Item {{
  property(Room) at = None;
  property(bool) flag = False;
}}
object room_a(Room) {{}}
object room_b(Room) {{}}
group item(Item) [{n_items}] {{}}
action place(i(Item), r(Room)) {{
  pre {{ i.at == None; }}
  post {{ i.at = r; }}
}}
action mark(i(Item), r(Room)) {{
  pre {{ i.at == r; }}
  post {{ i.flag = True; }}
}}
goal many(x(Item) [{size}]) {{
{body}
}}
{single}"""


CONDS = ["at == room_a", "at == room_b", "at != None", "at != room_a", "flag == True", "flag != False",
         "flag == False"]


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_goal_fast_path_matches_the_binder_on_generated_goals(data):
    n_items = data.draw(st.integers(1, 5))
    size = data.draw(st.integers(1, n_items))
    symmetric = data.draw(st.booleans())
    if symmetric:
        cs = data.draw(st.lists(st.sampled_from(CONDS), min_size=1, max_size=2, unique=True))
        conds = [(i, c) for i in range(size) for c in cs]
    else:
        conds = data.draw(st.lists(st.tuples(st.integers(0, size - 1), st.sampled_from(CONDS)),
                                   min_size=1, max_size=5, unique=True))
    result = compile_text(_goal_program(n_items, size, conds, data.draw(st.booleans())), "gen.abpl")
    if not result.ok:
        return
    program = result.program
    structure = Structure.of(program)
    binder = Binder(program, structure)
    actions = [compile_action(program, a) for a in program.actions]
    for gens in ((), generators(program, structure)):
        for state in (program.initial_state(),):
            view, _ = relaxed_reachable(program, binder, actions, state, None, gens)
            ref = reference_ground_goals(program, binder, view)
            assert ground_goals(program, binder, view) == ref
            for gi, goal in enumerate(program.goals):
                fast = _simple_goal_alternatives(binder, compile_action(program, goal), view, None)
                assert fast is None or fast == ref[gi]
            for limit in (0, 1, 3):
                try:
                    got = ground_goals(program, binder, view, limit)
                except Exception as e:  # noqa: BLE001
                    got = type(e)
                try:
                    want = reference_ground_goals(program, binder, view, limit)
                except Exception as e:  # noqa: BLE001
                    want = type(e)
                assert got == want
    task = ground(program, None)
    assert task.goals == reference_ground(program).goals and task.operators == reference_ground(program).operators


_values = st.sampled_from([None, True, False, 0, 1, 2, 3])


@st.composite
def _choices(draw):
    """Choices of ground forms as instantiate builds them: per choice, alternatives naming the
    same variables (sometimes different ones, sometimes shared between choices)."""
    out = []
    for _ in range(draw(st.integers(0, 4))):
        pv = draw(st.lists(st.integers(0, 7), max_size=2, unique=True))
        ev = draw(st.lists(st.integers(0, 7), max_size=2, unique=True))
        alts = []
        for _ in range(draw(st.integers(0, 4))):
            if draw(st.integers(0, 9)) == 0:  # now and then an alternative on other variables
                pv2 = draw(st.lists(st.integers(0, 7), max_size=2, unique=True))
            else:
                pv2 = pv
            alts.append((tuple((v, draw(_values)) for v in pv2), tuple((v, draw(_values)) for v in ev)))
        out.append(alts)
    return out


@settings(max_examples=400, deadline=None)
@given(_choices())
def test_disjoint_product_matches_the_general_combination(choices):
    fast = _disjoint_product(choices)
    assert fast is None or fast == _combine(choices)


def test_disjoint_product_is_taken_for_a_disjunctive_goal(monkeypatch):
    import abpl.planner.instantiate as instantiate_module

    program = program_of("shelf2")
    binder = Binder(program, Structure.of(program))
    actions = [compile_action(program, a) for a in program.actions]
    view, _ = relaxed_reachable(program, binder, actions, program.initial_state())
    goal = compile_action(program, program.goals[0])
    (b,) = list(binder.bindings(goal.cs, view))

    def general(choices):
        raise AssertionError("the general combination ran")

    monkeypatch.setattr(instantiate_module, "_combine", general)
    forms = instantiate(binder, goal, b, view)
    assert len(forms) > 1 and all(not eff for _, eff in forms)
    assert len(set(forms)) == len(forms)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(st.tuples(st.integers(0, 4), _values), max_size=4).map(
           lambda fs: tuple(sorted(dict(fs).items()))), max_size=12),
       st.lists(st.tuples(_values, _values, _values, _values, _values), min_size=1, max_size=8))
def test_goal_trie_matches_testing_every_alternative(alternatives, states):
    trie = _GoalTrie(alternatives)
    for state in states:
        assert trie.holds(state) == any(all(state[v] == x for v, x in alt) for alt in alternatives)


def test_goal_trie_is_used_for_many_alternatives():
    program = program_of("shelf2")
    task = ground(program, None)
    assert max(len(g) for g in task.goals) > 16
    for state in walk(program, task, n=20, seed=4):
        assert task.is_goal(state) == task.reference_is_goal(state)
    assert any(isinstance(t, _GoalTrie) for t in task.__dict__["_goal_tests"])
    assert task == Task(task.program, task.init, task.operators, task.goals)  # the index is no field
