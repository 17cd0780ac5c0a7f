"""analysis/holder_writes.py: properties written at most once per holder, and the adl PDDL
that encodes them by their writers (no old-value parameter).

- On Lack (the blueprint and the scaled benchmark) it finds `Leg.hole.attached_to`, held
  through `Robot.arm.holding`; each broken premise of the pattern makes it find nothing.
- Its claim, checked against the reference semantics on hypothesis-drawn programs of a
  family around Lack (holders with or without an arm, parts with or without a sub-object,
  1-3 holders, parts and holes, optional release, detach, first-write and reading actions,
  goals reading the property with == and !=): a breadth-first search over states that carry
  the set of (writer, object) writes made so far never meets a second write by one holder
  of one object, nor a first write after any other write.
- On drawn programs of the family every planning route agrees with the reference search
  (abpl.testing.differential: Fast Downward seq-opt on both profiles, plans read back and
  executed, the native optimal plan's PDDL round trip).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from abpl.analysis.holder_writes import holder_writes
from abpl.backends.pddl import emit_model
from abpl.driver import compile_text
from abpl.ir.evaluate import apply_effects, bindings, eval_obj, holds
from abpl.planner.external import fast_downward_script
from abpl.testing.differential import check_program

HAS_FD = fast_downward_script() is not None


@dataclass(frozen=True)
class Family:
    holders: int = 2
    parts: int = 2
    tops: int = 1
    holes: int = 2  # per top
    arm: bool = True  # the holder's property is on a sub-object `arm`
    part_sub: bool = True  # the written property is on the part's sub-object `hole`
    acquire_needs_none: bool = True  # premise (Q)
    writer_clears: bool = True  # premise (W b)
    release: bool = False  # an action `h.q = None` without preconditions (keeps the pattern)
    detach: bool = False  # an action writing None into the property (breaks it)
    top_write: bool = True  # the writer also fills the top's hole (old value fixed: None)
    place: bool = False  # a first write: `x.P == None` required
    finish: bool = True  # an action reading `part.π.P == top.hole[i]` for every hole
    ne_goal: bool = False  # the goal also asks `part[0].π.P != top[0].hole[0]` (a negated read)

    def text(self) -> str:
        q = "arm.holding" if self.arm else "holding"
        x = "part.hole" if self.part_sub else "part"
        holder_type = "type Holder {\n  object arm {\n    property(Object) holding = None;\n  }\n}\n" if self.arm else \
            "type Holder {\n  property(Object) holding = None;\n}\n"
        spot = "type Spot {\n  property(Object) attached_to = None;\n}\n"
        part = "type Part {\n  object hole(Spot) {}\n}\n" if self.part_sub else \
            "type Part {\n  property(Object) attached_to = None;\n}\n"
        top = f"type Top {{\n  group hole(Spot) [{self.holes}] {{}}\n  property(bool) done = False;\n}}\n"
        objs = (f"group top(Top) [{self.tops}] {{}}\ngroup part(Part) [{self.parts}] {{}}\n"
                f"group holder(Holder) [{self.holders}] {{}}\n")
        acts = []
        pre = f"    holder.{q} == None;\n" + (f"    {x}.attached_to == None;\n" if self.acquire_needs_none else "")
        acts.append(f"action acquire(holder(Holder), part(Part)) {{\n  pre {{\n{pre}  }}\n"
                    f"  post {{\n    holder.{q} = part;\n  }}\n}}\n")
        pre = f"    holder.{q} == part;\n" + ("    top.hole[0].attached_to == None;\n" if self.top_write else "")
        post = (f"    holder.{q} = None;\n" if self.writer_clears else "") + \
            (f"    top.hole[0].attached_to = {x};\n" if self.top_write else "") + f"    {x}.attached_to = top.hole[0];\n"
        acts.append(f"action attach(holder(Holder), part(Part), top(Top)) {{\n  pre {{\n{pre}  }}\n  post {{\n{post}  }}\n}}\n")
        if self.release:
            acts.append(f"action release(holder(Holder)) {{\n  post {{\n    holder.{q} = None;\n  }}\n}}\n")
        if self.detach:
            acts.append(f"action detach(part(Part)) {{\n  post {{\n    {x}.attached_to = None;\n  }}\n}}\n")
        if self.place:
            acts.append(f"action place(part(Part), top(Top)) {{\n  pre {{\n    {x}.attached_to == None;\n"
                        f"    top.hole[0].attached_to == None;\n  }}\n  post {{\n    {x}.attached_to = top.hole[0];\n"
                        f"    top.hole[0].attached_to = {x};\n  }}\n}}\n")
        if self.finish and self.parts >= self.holes:
            xs = "part[{i}].hole" if self.part_sub else "part[{i}]"
            conds = "".join(f"    {xs.format(i=i)}.attached_to == top.hole[{i}];\n" for i in range(self.holes))
            acts.append(f"action finish(part(Part) [{self.holes}], top(Top)) {{\n  pre {{\n{conds}"
                        f"    top.done == False;\n  }}\n  post {{\n    top.done = True;\n  }}\n}}\n")
            goal = "".join(f"  top[{i}].done == True;\n" for i in range(self.tops))
        else:
            xs = "part[0].hole" if self.part_sub else "part[0]"
            goal = f"  {xs}.attached_to == top[0].hole[0];\n"
        if self.ne_goal:
            xs = "part[1].hole" if self.part_sub else "part[1]"
            goal += f"  {xs}.attached_to != top[0].hole[0];\n" if self.parts > 1 else ""
        goal_params = f"top(Top) [{self.tops}], part(Part) [{self.parts}]"
        return holder_type + spot + part + top + objs + "\n".join(acts) + f"goal g({goal_params}) {{\n{goal}}}\n"

    def program(self):
        result = compile_text(self.text(), "family.abpl")
        assert result.ok, ([d.message for d in result.errors], self.text())
        return result.program

    def pattern_holds(self) -> bool:
        return self.acquire_needs_none and self.writer_clears and not self.detach


families = st.builds(Family, holders=st.integers(1, 3), parts=st.integers(1, 3), tops=st.integers(1, 2),
                     holes=st.integers(1, 2), arm=st.booleans(), part_sub=st.booleans(),
                     acquire_needs_none=st.booleans(), writer_clears=st.booleans(), release=st.booleans(),
                     detach=st.booleans(), top_write=st.booleans(), place=st.booleans(), finish=st.booleans(),
                     ne_goal=st.booleans())


def test_lack_attachment_is_written_once_per_robot(programs):
    for program in (programs["lack"], compile_text(_lack_text(3), "lack3.abpl").program):
        (hw,) = holder_writes(program)
        assert (hw.prop, hw.owner_type, hw.path, hw.holder_prop) == ("attached_to", "Leg", ("hole",), "holding")
        assert [(a, e) for a, e, _ in hw.holder_writes] == [("attach_leg_to_top", 2)] and not hw.first_writes
        assert hw.value_read and hw.holder_types == ("Robot.arm",)
        legs = program.objects_of_type("Leg")
        assert hw.objects == {program.objects[o].member("hole").objects[0] for o in legs}


def _lack_text(k: int) -> str:
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from planner import lack_text
    return lack_text(k)


@pytest.mark.parametrize("broken", ["acquire_needs_none", "writer_clears", "detach"])
def test_each_broken_premise_finds_nothing(broken):
    family = Family(**{broken: broken == "detach"})
    assert not family.pattern_holds()
    assert holder_writes(family.program()) == ()
    assert holder_writes(Family().program())  # the intact family does


def test_an_old_value_parameter_remains_without_the_pattern():
    # (top_write=False: the attach does not fill the top's hole, so analysis/consumed_targets.py,
    # which would encode the property first, does not apply either)
    domain, _ = emit_model(Family(writer_clears=False, top_write=False).program(), "adl")
    attach = next(a for a in domain.actions if a.name == "attach")
    assert attach.params[-1].name.endswith("_attached_to")  # the old value, as before
    domain, _ = emit_model(Family(top_write=False).program(), "adl")
    attach = next(a for a in domain.actions if a.name == "attach")
    assert not any(v.name.endswith("_attached_to") for v in attach.params)
    domain, _ = emit_model(Family().program(), "strips")  # strips: unchanged (no universal effects)
    attach = next(a for a in domain.actions if a.name == "attach")
    assert attach.params[-1].name.endswith("_attached_to")


def _written_once_per_holder(program, hw, limit: int = 20_000) -> int:
    """Breadth-first search over (state, writes so far); asserts the analysis' claim on every
    transition. Returns the number of states visited."""
    writers = {(a, e): h for a, e, h in hw.holder_writes}
    firsts = set(hw.first_writes)
    init = (program.initial_state(), frozenset())
    seen, queue = {init}, deque([init])
    grounded = [(a, b) for a in program.actions for b in bindings(program, a)]
    while queue and len(seen) < limit:
        state, written = queue.popleft()
        for a, b in grounded:
            if not all(holds(program, c, b, state) for c in a.pre):
                continue
            new = set(written)
            for i, e in enumerate(a.post):
                x = eval_obj(program, e.target.obj, b)
                if e.target.prop != hw.prop or x not in hw.objects:
                    continue
                if (a.name, i) in firsts:
                    assert not any(w[1] == x for w in written), "a first write after another write"
                    key = ("first", x)
                else:
                    key = (eval_obj(program, writers[(a.name, i)], b), x)
                assert key not in written, f"{key} written twice ({a.name})"
                new.add(key)
            nxt = (apply_effects(program, a, b, state), frozenset(new))
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return len(seen)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(families)
def test_claim_holds_in_every_reachable_state(family):
    program = family.program()
    found = holder_writes(program)
    if family.pattern_holds():
        assert [h.prop for h in found] == ["attached_to"]
    for hw in found:
        assert _written_once_per_holder(program, hw) > 1


def test_the_claim_check_fails_where_the_pattern_does():
    # without `holder.arm.holding = None` a holder may write one part twice: the check sees it
    program = Family(writer_clears=False, holders=1, parts=1, tops=2, holes=1, top_write=False).program()
    assert holder_writes(program) == ()
    from abpl.analysis.holder_writes import HolderWrites
    attach = program.action("attach")
    hole = program.objects[program.objects_of_type("Part")[0]].member("hole").objects[0]
    fake = HolderWrites("attached_to", "Part", ("hole",), frozenset({hole}), "holding",
                        (("attach", 0, attach.pre[0].left.obj),), (), ("Holder.arm",),
                        frozenset(program.objects_of_type("Holder.arm")), True)
    with pytest.raises(AssertionError, match="written twice"):
        _written_once_per_holder(program, fake)


@pytest.mark.skipif(not HAS_FD, reason="Fast Downward (up-fast-downward) is not installed")
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(families.filter(lambda f: f.pattern_holds() and f.holders * f.parts * f.tops * f.holes <= 12))
def test_every_route_agrees_on_the_family(family):
    program = family.program()
    assert holder_writes(program)
    report = check_program(program, fd=True, time_limit=20.0, fd_timeout=60.0, max_states=100_000)
    assert report.reference_complete
    assert not [r for r in report.timeouts if not r.startswith("native")]  # (the native routes' time
    # limits, which a loaded machine can hit, are the native planner's tests' business)
    assert report.ok, (report.disagreements, family.text())


@pytest.mark.skipif(not HAS_FD, reason="Fast Downward (up-fast-downward) is not installed")
@pytest.mark.parametrize("family", [Family(), Family(holders=3, parts=2, holes=2, place=True, release=True),
                                    Family(arm=False, part_sub=False, ne_goal=True, parts=2, holes=1, tops=2),
                                    Family(holders=2, parts=3, holes=2, top_write=False)])
def test_every_route_agrees_on_fixed_members(family):
    program = family.program()
    assert holder_writes(program)
    report = check_program(program, fd=True, time_limit=20.0, fd_timeout=60.0)
    assert report.reference_complete and not [r for r in report.timeouts if not r.startswith("native")]
    assert report.ok, (report.disagreements, family.text())
