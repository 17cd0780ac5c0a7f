"""The PDDL model (abpl/backends/pddl/syntax.py) and its printer: formulas print as PDDL, the
requirements are derived from what is used, declarations come out sorted, and a printed
domain and problem parse with Fast Downward's PDDL parser (and unified-planning's reader,
which has no derived predicates, where there are none); the miniscoping of an action's
existential variables into derived predicates (emit.quantify)."""

from __future__ import annotations

import pytest

from abpl.backends.pddl import emit_model, emit_pddl
from abpl.backends.pddl.emit import quantify
from abpl.backends.pddl.printer import formula, print_domain, print_problem
from abpl.backends.pddl.syntax import (ActionDef, And, Atom, Derived, Domain, Equal, Exists, Forall, Not, Or, Predicate,
                                       Problem, TypedVar, When, atoms, conj, constants, requirements, variables)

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


def test_universal_effects_print_bind_their_variable_and_need_conditional_effects():
    eff = Forall((TypedVar("?w", "arm"),), Not(Atom("last", ("?x", "?w"))))
    d = _domain(And(()), And((eff, Atom("last", ("?x", "?y")))))
    assert requirements(d) == (":strips", ":typing", ":conditional-effects")  # (PDDL 1.2's BNF)
    assert formula(eff) == "(forall (?w - arm) (not (last ?x ?w)))"
    assert variables(And((eff,))) == ("?x",)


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
    task = _fd_parse(d, p)
    assert {a.name for a in task.actions} == {a.name for a in domain.actions}
    assert sorted(x.name for x in task.axioms) == sorted(x.pred.name for x in domain.derived)
    if not domain.derived:
        parsed = PDDLReader().parse_problem(str(d), str(p))
        assert {a.name for a in parsed.actions} == {a.name for a in domain.actions}
    if profile == "strips":
        assert requirements(domain, problem) == (":strips", ":typing")
        assert not domain.derived


def _fd_parse(d, p):
    from fast_downward.translate.pddl_parser import open as fd_open
    return fd_open(str(d), str(p))


def test_derived_predicates_print_declared_and_required(tmp_path):
    part = Predicate("part", (TypedVar("?x", "thing"),))
    body = Exists((Y,), And((Atom("on", ("?y",)), Atom("r", ("?x", "?y")))))
    preds = (Predicate("on", (TypedVar("?o", "object"),)), Predicate("r", (TypedVar("?a", "object"), TypedVar("?b", "object"))), part)
    d = Domain("d", (("thing", "object"),), (), preds,
               (ActionDef("act", (X,), And((Atom("part", ("?x",)),)), And((Atom("on", ("?x",)),))),), (Derived(part, body),))
    assert requirements(d) == (":strips", ":typing", ":existential-preconditions", ":derived-predicates")
    text = print_domain(d)
    assert "  (:derived (part ?x - thing)\n    (exists (?y - thing) (and (on ?y) (r ?x ?y))))\n" in text
    assert text.index("(:derived") < text.index("(:action")
    prob = Problem("p", "d", (TypedVar("t", "thing"),), (Atom("on", ("t",)), Atom("r", ("t", "t"))), And((Atom("on", ("t",)),)))
    (tmp_path / "d.pddl").write_text(text)
    (tmp_path / "p.pddl").write_text(print_problem(prob))
    task = _fd_parse(tmp_path / "d.pddl", tmp_path / "p.pddl")
    assert [a.name for a in task.axioms] == ["part"]


H = TypedVar("?h", "thing")


def test_quantify_splits_independent_existentials_into_derived_predicates():
    # two hidden variables that share no conjunct: a product in Fast Downward, a sum as axioms
    pre = And((Atom("up", ("?x",)), Atom("r", ("?x", "?y")), Atom("s", ("?h",)), Atom("r", ("?h", "c"))))
    f, parts = quantify(pre, (Y, H), (X,), "act", True, set())
    assert f == And((Atom("up", ("?x",)), Atom("abpl_act_part0", ("?x",)), Atom("abpl_act_part1", ())))
    assert parts == (Derived(Predicate("abpl_act_part0", (X,)), Exists((Y,), And((Atom("r", ("?x", "?y")),)))),
                     Derived(Predicate("abpl_act_part1", ()), Exists((H,), And((Atom("s", ("?h",)), Atom("r", ("?h", "c")))))))


def test_quantify_keeps_one_exists_for_connected_variables_and_in_strips():
    linked = And((Atom("r", ("?x", "?y")), Atom("r", ("?y", "?h"))))  # ?y and ?h share a conjunct
    assert quantify(linked, (Y, H), (X,), "act", True, set()) == (Exists((Y, H), linked), ())
    inequality = And((Atom("p", ("?y",)), Atom("p", ("?h",)), Not(Equal("?y", "?h"))))  # the `!=` links them
    assert quantify(inequality, (Y, H), (), "act", True, set()) == (Exists((Y, H), inequality), ())
    split = And((Atom("p", ("?y",)), Atom("p", ("?h",))))
    assert quantify(split, (Y, H), (), "act", False, set()) == (Exists((Y, H), split), ())


def test_quantify_keeps_the_exists_of_a_variable_in_no_conjunct():
    pre = And((Atom("p", ("?y",)), Atom("p", ("?h",))))  # ?z is in no conjunct: false if its type is empty
    Z = TypedVar("?z", "thing")
    assert len(quantify(pre, (Y, H), (X,), "act", True, set())[1]) == 2
    assert quantify(pre, (Y, H, Z), (X,), "act", True, set()) == (Exists((Y, H, Z), pre), ())


def test_quantify_never_reuses_a_taken_predicate_name():
    taken = {"abpl_act_part0"}
    _, parts = quantify(And((Atom("p", ("?y",)), Atom("p", ("?h",)))), (Y, H), (), "act", True, taken)
    assert [d.pred.name for d in parts] == ["abpl_act_part0_", "abpl_act_part1"]
    assert {"abpl_act_part0_", "abpl_act_part1"} <= taken


def test_lack_flip_names_no_robot_and_no_leg(programs):
    domain, _ = emit_model(programs["lack"], "adl")
    flip = next(a for a in domain.actions if a.name == "flip_table")
    assert flip.params == ()  # one table: its holes are constants; robots unused; legs through their holes
    # adl: "some leg's hole points at it" is a fact per hole (analysis/consumed_targets.py: a table
    # hole is attached to once, so at most one leg hole points at it); no derived predicate
    assert not domain.derived
    assert {a for a in flip.pre.items if isinstance(a, Atom) and a.pred == "abpl_attached_to_pointed"} == {
        Atom("abpl_attached_to_pointed", (f"table_top_hole_{i}",)) for i in range(4)}
    assert not any(isinstance(x, Exists) for x in flip.pre.items)
    unsplit, _ = emit_model(programs["lack"], "adl", split=False)  # (emitted split in two stages: test_pddl_split)
    attach = next(a for a in unsplit.actions if a.name == "attach_leg_to_top")
    assert [v.name for v in attach.params] == ["?leg", "?table_top_hole_0", "?robot_arm", "?leg_hole"]  # no old value
    domain, _ = emit_model(programs["lack"], "strips")
    flip = next(a for a in domain.actions if a.name == "flip_table")
    assert [v.name for v in flip.params] == ["?leg2_hole", "?leg3_hole", "?leg0_hole", "?leg1_hole"]
