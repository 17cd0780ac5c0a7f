"""The PDDL model (abpl/backends/pddl/syntax.py) and its printer: formulas print as PDDL, the
requirements are derived from what is used, declarations come out sorted, and a printed
domain and problem parse with unified-planning's PDDL reader."""

from __future__ import annotations

import pytest

from abpl.backends.pddl import emit_model, emit_pddl
from abpl.backends.pddl.printer import formula, print_domain, print_problem
from abpl.backends.pddl.syntax import (ActionDef, And, Atom, Domain, Equal, Exists, Not, Or, Predicate, Problem,
                                       TypedVar, When, conj, constants, requirements, variables)

X, Y = TypedVar("?x", "thing"), TypedVar("?y", "thing")


def _domain(pre, eff=And((Atom("on", ("?x",)),)), params=(X,)) -> Domain:
    return Domain("d", (("thing", "object"),), (), (Predicate("on", (TypedVar("?o", "object"),)),),
                  (ActionDef("act", params, pre, eff),))


def test_formulas_print_as_pddl():
    f = And((Atom("on", ("?x",)), Not(Equal("?x", "?y")), Or((Atom("p"), Not(Atom("q")))),
             Exists((Y,), Atom("r", ("?x", "?y")))))
    assert formula(f) == "(and (on ?x) (not (= ?x ?y)) (or (p) (not (q))) (exists (?y - thing) (r ?x ?y)))"
    assert formula(When(Atom("a", ("?x",)), Not(Atom("b", ("?x",))))) == "(when (a ?x) (not (b ?x)))"


def test_free_variables_and_constants():
    f = And((Atom("on", ("?x", "c1")), Exists((Y,), Atom("r", ("?x", "?y", "c2")))))
    assert variables(f) == ("?x",)
    assert constants(f) == {"c1", "c2"}


def test_conj_flattens_and_drops_repeats():
    a, b = Atom("a"), Atom("b")
    assert conj([a, And((b, a)), b]) == And((a, b))
    assert conj([]) == And(())


@pytest.mark.parametrize("pre, expected", [
    (And((Atom("on", ("?x",)),)), ()),
    (And((Not(Atom("on", ("?x",))),)), (":negative-preconditions",)),
    (And((Not(Equal("?x", "?y")),)), (":negative-preconditions", ":equality")),
    (Exists((Y,), Atom("on", ("?y",))), (":existential-preconditions",)),
    (Or((Atom("on", ("?x",)), Atom("p"))), (":disjunctive-preconditions",)),
])
def test_requirements_follow_the_preconditions(pre, expected):
    assert requirements(_domain(pre)) == (":strips", ":typing") + expected


def test_delete_effects_need_no_negative_preconditions_but_when_needs_conditional_effects():
    d = _domain(And(()), And((Not(Atom("on", ("?x",))),)))
    assert requirements(d) == (":strips", ":typing")
    d = _domain(And(()), And((When(Not(Atom("on", ("?x",))), Atom("on", ("?x",))),)))
    assert requirements(d) == (":strips", ":typing", ":negative-preconditions", ":conditional-effects")


def test_a_negative_goal_adds_negative_preconditions():
    d = _domain(And(()))
    p = Problem("p", "d", (TypedVar("t", "thing"),), (Atom("on", ("t",)),), And((Not(Atom("on", ("t",))),)))
    assert ":negative-preconditions" in requirements(d, p)
    assert ":negative-preconditions" in print_domain(d, p)


def test_declarations_are_sorted_whatever_the_order_built():
    acts = (ActionDef("zeta", (), And(()), And(())), ActionDef("alpha", (), And(()), And(())))
    preds = (Predicate("z", ()), Predicate("a", ()))
    d1 = Domain("d", (("b", "object"), ("a", "object")), (), preds, acts)
    d2 = Domain("d", (("a", "object"), ("b", "object")), (), preds[::-1], acts[::-1])
    text = print_domain(d1)
    assert text == print_domain(d2)
    assert text.index("(:action alpha") < text.index("(:action zeta")
    assert text.index("    (a)") < text.index("    (z)")


@pytest.mark.parametrize("profile", ["adl", "strips"])
@pytest.mark.parametrize("name", ["lack", "gripper", "shelf"])
def test_emitted_model_prints_the_emitted_text_and_parses(programs, name, profile, tmp_path):
    from unified_planning.io import PDDLReader

    domain, problem = emit_model(programs[name], profile)
    assert (print_domain(domain, problem), print_problem(problem)) == emit_pddl(programs[name], profile)
    d, p = tmp_path / "d.pddl", tmp_path / "p.pddl"
    d.write_text(print_domain(domain, problem))
    p.write_text(print_problem(problem))
    parsed = PDDLReader().parse_problem(str(d), str(p))
    assert {a.name for a in parsed.actions} == {a.name for a in domain.actions}
    if profile == "strips":
        assert requirements(domain, problem) == (":strips", ":typing")


def test_lack_flip_names_no_robot_and_no_leg(programs):
    domain, _ = emit_model(programs["lack"], "adl")
    flip = next(a for a in domain.actions if a.name == "flip_table")
    assert flip.params == ()  # one table: its holes are constants; robots unused; legs through their holes
    assert isinstance(flip.pre, Exists) and all(v.name.endswith("_hole") for v in flip.pre.vars)
    domain, _ = emit_model(programs["lack"], "strips")
    flip = next(a for a in domain.actions if a.name == "flip_table")
    assert [v.name for v in flip.params] == ["?leg2_hole", "?leg3_hole", "?leg0_hole", "?leg1_hole"]
