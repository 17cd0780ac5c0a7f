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


Formula = Union[Atom, Not, Equal, And, Or, Exists, When]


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


@dataclass(frozen=True)
class Domain:
    name: str
    types: tuple[tuple[str, str], ...]  # (type, supertype)
    constants: tuple[TypedVar, ...]
    predicates: tuple[Predicate, ...]
    actions: tuple[ActionDef, ...]


@dataclass(frozen=True)
class Problem:
    name: str
    domain: str
    objects: tuple[TypedVar, ...]
    init: tuple[Atom, ...]
    goal: Formula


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
    bound = {v.name for x in walk(f) if isinstance(x, Exists) for v in x.vars}
    return tuple(dict.fromkeys(t for t in terms(f) if t.startswith("?") and t not in bound))


def constants(f: Formula) -> frozenset[str]:
    return frozenset(t for t in terms(f) if not t.startswith("?"))


def atoms(f: Formula) -> tuple[Atom, ...]:
    return tuple(x for x in walk(f) if isinstance(x, Atom))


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
    for a in domain.actions:
        _precondition_requirements(a.pre, out)
        for x in walk(a.eff):
            if isinstance(x, When):
                out.add(":conditional-effects")
                _precondition_requirements(x.cond, out)
    if problem is not None:
        _precondition_requirements(problem.goal, out)
    order = [":strips", ":typing", ":negative-preconditions", ":disjunctive-preconditions", ":equality",
             ":existential-preconditions", ":conditional-effects"]
    return tuple(r for r in order if r in out)
