"""analysis/none_only.py: objects whose reference property is only compared with None.

- On Lack it finds the table tops' holes (the flip reads the legs' holes, which
  consumed_targets encodes), not the robots' arms (their value is compared with a leg).
- Its claim, on hypothesis-drawn generated programs (abpl.testing.generate): reachable states
  that agree on every other property and on which of these properties are None satisfy the
  same conditions of every action and goal binding, and their successors agree in the same sense.
- The emitted adl PDDL keeps only the None atom of such an object (no value atom, no
  old-value parameter); the differential suite checks the plans (tests/differential,
  benchmarks/differential.py: about a quarter of the generated programs have such objects).
"""

from __future__ import annotations

from collections import deque

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.analysis.none_only import none_only
from abpl.backends.pddl import emit_model
from abpl.backends.pddl.naming import NONE
from abpl.backends.pddl.syntax import atoms
from abpl.driver import compile_text
from abpl.ir.evaluate import apply_effects, bindings, holds
from abpl.testing.generate import generate


def test_lack_table_holes(programs):
    program = programs["lack"]
    found = none_only(program)
    tops = program.objects_of_type("TableTop")
    holes = {h for t in tops for h in program.objects[t].member("hole").objects}
    assert found == {"attached_to": frozenset(holes)}  # the legs' holes: analysis/consumed_targets.py
    domain, problem = emit_model(program, "adl", split=False)  # (emitted split in two stages: test_pddl_split)
    attach = next(a for a in domain.actions if a.name == "attach_leg_to_top")
    writes = [a.args for a in atoms(attach.eff) if a.pred == "attached_to"]
    assert writes == [("?table_top_hole_0", NONE)]  # the delete of the None atom only
    assert all(not (a.pred == "attached_to" and a.args[0].startswith("table_top_hole") and a.args[1] != "abpl_none")
               for a in problem.init)
    domain, _ = emit_model(program, "strips")  # strips: every value, as before
    attach = next(a for a in domain.actions if a.name == "attach_leg_to_top")
    assert any(getattr(x, "pred", None) == "attached_to" and x.args == ("?table_top_hole_0", "?leg_hole")
               for x in attach.eff.items)


def _reachable(program, limit: int = 1500) -> list[tuple]:
    init = program.initial_state()
    seen, queue = {init: None}, deque([init])
    grounded = [(a, b) for a in program.actions for b in bindings(program, a)]
    while queue and len(seen) < limit:
        s = queue.popleft()
        for a, b in grounded:
            if all(holds(program, c, b, s) for c in a.pre):
                t = apply_effects(program, a, b, s)
                if t not in seen:
                    seen[t] = None
                    queue.append(t)
    return list(seen)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(min_value=0, max_value=100_000))
def test_states_agreeing_on_none_behave_alike(seed):
    result = compile_text(generate(seed).text(), f"gen{seed}.abpl")
    assert result.ok
    program = result.program
    found = none_only(program)
    flagged = {v.id for v in program.variables if v.object in found.get(v.prop, ())}
    if not flagged:
        return

    def key(s):
        return tuple((x is None) if i in flagged else x for i, x in enumerate(s))
    grounded = [(a, b) for a in program.actions for b in bindings(program, a)][:400]
    goals = [(g, b) for g in program.goals for b in bindings(program, g)][:400]
    first: dict = {}
    for s in _reachable(program):
        r = first.setdefault(key(s), s)
        if r is s:
            continue
        for a, b in grounded:
            ok = all(holds(program, c, b, s) for c in a.pre)
            assert ok == all(holds(program, c, b, r) for c in a.pre), (seed, a.name)
            if ok:
                assert key(apply_effects(program, a, b, s)) == key(apply_effects(program, a, b, r)), (seed, a.name)
        for g, b in goals:
            assert all(holds(program, c, b, s) for c in g.pre) == all(holds(program, c, b, r) for c in g.pre)


def test_a_value_compared_with_an_object_is_not_flagged():
    text = """type Spot { property(Object) at = None; }
type Thing {}
object s(Spot) {}
object u(Spot) {}
object t(Thing) {}
action put(x(Spot), y(Thing)) { pre { x.at == None; } post { x.at = y; } }
goal done() { s.at == t; u.at != None; }
"""
    program = compile_text(text, "t.abpl").program
    u = program.object_by_path("u")
    assert none_only(program) == {}  # `x.at` reaches s, which the goal compares with t; so u goes too
    text = text.replace("s.at == t;", "s.at != None;")
    program = compile_text(text, "t.abpl").program
    assert none_only(program) == {"at": frozenset({program.object_by_path("s"), u})}
