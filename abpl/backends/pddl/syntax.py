"""A small frozen model of PDDL: formulas, actions, domains and problems as data.

Terms are strings: a variable starts with `?`, anything else is a constant or object.
The backend builds these values; `printer.py` writes them; `requirements` is derived
from what a domain and problem use, so it never claims more than the text needs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union


@dataclass(frozen=True, order=True)
class Atom:
    pred: str
    args: tuple[str, ...] = ()


@dataclass(frozen=True)
class Not:
    arg: "Formula"


@dataclass(frozen=True)
class Equal:
    a: str
    b: str


@dataclass(frozen=True)
class And:
    items: tuple["Formula", ...]


@dataclass(frozen=True)
class Or:
    items: tuple["Formula", ...]


@dataclass(frozen=True)
class TypedVar:
    name: str  # "?leg" (or an object name in :objects / :constants)
    type: str


@dataclass(frozen=True)
class Exists:
    vars: tuple[TypedVar, ...]
    body: "Formula"


@dataclass(frozen=True)
class When:
    cond: "Formula"
    effect: "Formula"  # a literal or a conjunction of literals


@dataclass(frozen=True)
class Forall:
    """A universal effect: `effect` (a literal) for every object of the variables' types."""
    vars: tuple[TypedVar, ...]
    effect: "Formula"


Formula = Union[Atom, Not, Equal, And, Or, Exists, When, Forall]


@dataclass(frozen=True)
class Predicate:
    name: str
    params: tuple[TypedVar, ...]


@dataclass(frozen=True)
class ActionDef:
    name: str
    params: tuple[TypedVar, ...]
    pre: Formula
    eff: Formula
    cost: int | None = None  # `(increase (total-cost) cost)`; None: the domain has no action costs


@dataclass(frozen=True)
class Derived:
    """A derived predicate (PDDL 2.2 axiom): `pred` holds of its arguments exactly when `body` does."""
    pred: Predicate
    body: Formula


@dataclass(frozen=True)
class Domain:
    name: str
    types: tuple[tuple[str, str], ...]  # (type, supertype)
    constants: tuple[TypedVar, ...]
    predicates: tuple[Predicate, ...]  # the derived ones included
    actions: tuple[ActionDef, ...]
    derived: tuple[Derived, ...] = ()


@dataclass(frozen=True)
class Problem:
    name: str
    domain: str
    objects: tuple[TypedVar, ...]
    init: tuple[Atom, ...]
    goal: Formula
    metric: bool = False  # `(= (total-cost) 0)` in the initial state, `(:metric minimize (total-cost))`


def conj(items) -> Formula:
    """A conjunction without repeats (first occurrence kept), nested ones flattened."""
    out: list = []
    for it in items:
        for x in (it.items if isinstance(it, And) else (it,)):
            if x not in out:
                out.append(x)
    return And(tuple(out))


def walk(f: Formula):
    """Every sub-formula, f first."""
    yield f
    if isinstance(f, Not):
        yield from walk(f.arg)
    elif isinstance(f, (And, Or)):
        for x in f.items:
            yield from walk(x)
    elif isinstance(f, Exists):
        yield from walk(f.body)
    elif isinstance(f, Forall):
        yield from walk(f.effect)
    elif isinstance(f, When):
        yield from walk(f.cond)
        yield from walk(f.effect)


def terms(f: Formula) -> tuple[str, ...]:
    """The terms of a formula's atoms and equalities, in order (with repeats)."""
    out: list[str] = []
    for x in walk(f):
        if isinstance(x, Atom):
            out.extend(x.args)
        elif isinstance(x, Equal):
            out.extend((x.a, x.b))
    return tuple(out)


def variables(f: Formula) -> tuple[str, ...]:
    """The free variables of a formula, in order of first occurrence."""
    bound = {v.name for x in walk(f) if isinstance(x, (Exists, Forall)) for v in x.vars}
    return tuple(dict.fromkeys(t for t in terms(f) if t.startswith("?") and t not in bound))


def constants(f: Formula) -> frozenset[str]:
    return frozenset(t for t in terms(f) if not t.startswith("?"))


def atoms(f: Formula) -> tuple[Atom, ...]:
    return tuple(x for x in walk(f) if isinstance(x, Atom))


def substitute(f: Formula, mapping: dict[str, str]) -> Formula:
    """f with its terms renamed by `mapping` (free and bound alike: a renaming, not capture-aware)."""
    r = lambda t: mapping.get(t, t)  # noqa: E731
    if isinstance(f, Atom):
        return Atom(f.pred, tuple(map(r, f.args)))
    if isinstance(f, Not):
        return Not(substitute(f.arg, mapping))
    if isinstance(f, Equal):
        return Equal(r(f.a), r(f.b))
    if isinstance(f, And):
        return And(tuple(substitute(x, mapping) for x in f.items))
    if isinstance(f, Or):
        return Or(tuple(substitute(x, mapping) for x in f.items))
    if isinstance(f, Exists):
        return Exists(tuple(TypedVar(r(v.name), v.type) for v in f.vars), substitute(f.body, mapping))
    if isinstance(f, When):
        return When(substitute(f.cond, mapping), substitute(f.effect, mapping))
    if isinstance(f, Forall):
        return Forall(tuple(TypedVar(r(v.name), v.type) for v in f.vars), substitute(f.effect, mapping))
    raise TypeError(f"not a PDDL formula: {f!r}")


def inline_derived(domain: Domain) -> Domain:
    """The same domain without derived predicates: every derived atom in a precondition replaced
    by its definition (PDDL's semantics of non-recursive axioms; the bound variables of each copy
    renamed apart). For tools without `:derived-predicates`, e.g. unified-planning's validator."""
    defs = {d.pred.name: d for d in domain.derived}
    if not defs:
        return domain
    count = [0]

    def expand(f: Formula) -> Formula:
        if isinstance(f, Atom) and f.pred in defs:
            d = defs[f.pred]
            count[0] += 1
            bound = {v.name: f"{v.name}_d{count[0]}" for x in walk(d.body) if isinstance(x, Exists) for v in x.vars}
            return substitute(d.body, {**bound, **{p.name: a for p, a in zip(d.pred.params, f.args)}})
        if isinstance(f, Not):
            return Not(expand(f.arg))
        if isinstance(f, (And, Or)):
            return type(f)(tuple(expand(x) for x in f.items))
        if isinstance(f, Exists):
            return Exists(f.vars, expand(f.body))
        return f
    actions = tuple(ActionDef(a.name, a.params, expand(a.pre), a.eff, a.cost) for a in domain.actions)
    preds = tuple(p for p in domain.predicates if p.name not in defs)
    return Domain(domain.name, domain.types, domain.constants, preds, actions)


def _precondition_requirements(f: Formula, out: set) -> None:
    for x in walk(f):
        if isinstance(x, Not):
            out.add(":negative-preconditions")
        elif isinstance(x, Equal):
            out.add(":equality")
        elif isinstance(x, Exists):
            out.add(":existential-preconditions")
        elif isinstance(x, Or):
            out.add(":disjunctive-preconditions")


def requirements(domain: Domain, problem: Problem | None = None) -> tuple[str, ...]:
    """The `:requirements` the domain (and problem goal) use: `:strips :typing` and what else appears."""
    out = {":strips", ":typing"}
    for d in domain.derived:
        out.add(":derived-predicates")
        _precondition_requirements(d.body, out)
    for a in domain.actions:
        _precondition_requirements(a.pre, out)
        if a.cost is not None:
            out.add(":action-costs")
        for x in walk(a.eff):
            if isinstance(x, (When, Forall)):  # (PDDL 1.2: `forall` effects are conditional effects)
                out.add(":conditional-effects")
            if isinstance(x, When):
                _precondition_requirements(x.cond, out)
    if problem is not None:
        _precondition_requirements(problem.goal, out)
    order = [":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
             ":existential-preconditions", ":conditional-effects", ":derived-predicates", ":action-costs"]
    return tuple(r for r in order if r in out)
