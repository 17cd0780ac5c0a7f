"""Printing the PDDL model (syntax.py) as text: deterministic, declarations sorted.

Types, predicates, derived predicates and actions are sorted by name; constants and objects keep the order
the backend gives (program order); a formula prints as built. The requirements line is
derived from the model (`syntax.requirements`).
"""

from __future__ import annotations

from .syntax import (ActionDef, And, Atom, Derived, Domain, Equal, Exists, Forall, Formula, Not, Or, Predicate, Problem,
                     TypedVar, When, requirements)


def formula(f: Formula) -> str:
    if isinstance(f, Atom):
        return "(" + " ".join((f.pred,) + f.args) + ")"
    if isinstance(f, Not):
        return f"(not {formula(f.arg)})"
    if isinstance(f, Equal):
        return f"(= {f.a} {f.b})"
    if isinstance(f, And):
        return "(and" + "".join(" " + formula(x) for x in f.items) + ")"
    if isinstance(f, Or):
        return "(or" + "".join(" " + formula(x) for x in f.items) + ")"
    if isinstance(f, Exists):
        return f"(exists ({typed(f.vars)}) {formula(f.body)})"
    if isinstance(f, Forall):
        return f"(forall ({typed(f.vars)}) {formula(f.effect)})"
    if isinstance(f, When):
        return f"(when {formula(f.cond)} {formula(f.effect)})"
    raise TypeError(f"not a PDDL formula: {f!r}")


def typed(vs: tuple[TypedVar, ...]) -> str:
    return " ".join(f"{v.name} - {v.type}" for v in vs)


def _predicate(p: Predicate) -> str:
    return "(" + " ".join([p.name] + [f"{v.name} - {v.type}" for v in p.params]) + ")"


def _action(a: ActionDef) -> str:
    eff = formula(a.eff)
    if a.cost:  # (an action of cost 0 leaves total-cost alone)
        eff = f"{eff[:-1]} (increase (total-cost) {a.cost}))" if isinstance(a.eff, And) else \
            f"(and {eff} (increase (total-cost) {a.cost}))"
    return (f"  (:action {a.name}\n"
            f"    :parameters ({typed(a.params)})\n"
            f"    :precondition {formula(a.pre)}\n"
            f"    :effect {eff})")


def _derived(d: Derived) -> str:
    return f"  (:derived {_predicate(d.pred)}\n    {formula(d.body)})"


def _block(head: str, lines: list[str]) -> str:
    return f"  ({head}\n    " + "\n    ".join(lines) + ")\n"


def print_domain(d: Domain, problem: Problem | None = None) -> str:
    """The domain's text; `problem` adds what its goal requires to `:requirements`."""
    out = [f"(define (domain {d.name})\n", f"  (:requirements {' '.join(requirements(d, problem))})\n"]
    out.append(_block(":types", sorted(f"{t} - {base}" for t, base in d.types)))
    if d.constants:
        out.append(_block(":constants", [f"{c.name} - {c.type}" for c in d.constants]))
    out.append(_block(":predicates", sorted(_predicate(p) for p in d.predicates)))
    if any(a.cost is not None for a in d.actions):
        out.append("  (:functions (total-cost) - number)\n")
    out.append("".join(_derived(x) + "\n" for x in sorted(d.derived, key=lambda x: x.pred.name)))
    out.append("".join(_action(a) + "\n" for a in sorted(d.actions, key=lambda a: a.name)))
    out.append(")\n")
    return "".join(out)


def print_problem(p: Problem) -> str:
    out = [f"(define (problem {p.name})\n", f"  (:domain {p.domain})\n"]
    if p.objects:
        out.append(_block(":objects", [f"{o.name} - {o.type}" for o in p.objects]))
    out.append(_block(":init", [formula(a) for a in p.init] + (["(= (total-cost) 0)"] if p.metric else [])))
    goal = p.goal if isinstance(p.goal, And) else And((p.goal,))
    out.append(f"  (:goal {formula(goal)})\n")
    if p.metric:
        out.append("  (:metric minimize (total-cost))\n")
    out.append(")\n")
    return "".join(out)
