"""The ground forms of one binding of an action (or goal) schema.

A binding fixes the roots; what `!=`, property-to-property comparisons and copied
values leave open is chosen per fact: each choice gives one ground form, a pair
(precondition facts, effect facts), facts as (state variable, value) sorted by variable.
"""

from __future__ import annotations

import itertools
import operator
from dataclasses import dataclass

from ..ir.model import Program, Schema
from .bind import Binder
from .compiled import CompiledSchema, PropertyOf, compile_schema, compile_term


class GroundingTooLarge(Exception):
    """More operators (or goal alternatives) than the limit: search lazily instead."""


def value_key(v):
    if v is None:
        return (0, 0)
    if isinstance(v, bool):
        return (1, int(v))
    return (2, v)


@dataclass(frozen=True)
class CompiledAction:
    cs: CompiledSchema
    effects: tuple  # (target term, value term)


def compile_action(program: Program, action: Schema) -> CompiledAction:
    cs = compile_schema(program, action)
    effects = tuple((compile_term(e.target, cs.index), compile_term(e.value, cs.index))
                    for e in getattr(action, "post", ()))
    return CompiledAction(cs, effects)


def instantiate(binder: Binder, ca: CompiledAction, bound: tuple, view,
                limit: int | None = None) -> list[tuple[tuple, tuple]]:
    """The ground (pre, eff) pairs of one binding: one per choice of the values that
    `!=`, property-to-property comparisons and copied values leave open."""
    choices: list[list[tuple[tuple, tuple]]] = []  # each: alternatives of (pre facts, eff facts)
    for cond in ca.cs.conds:
        op, left, right = cond.op, cond.left, cond.right
        lp, rp = type(left) is PropertyOf, type(right) is PropertyOf
        if not lp and not rp:
            continue
        if lp and rp:
            x, y = binder.var_of(left, bound), binder.var_of(right, bound)
            xs, ys = sorted(view.values(x), key=value_key), sorted(view.values(y), key=value_key)
            if x == y:
                if op == "!=":
                    return []
                continue
            if op == "==":
                alts = [(((x, u), (y, u)), ()) for u in xs if u in view.values(y)]
            else:
                alts = [(((x, u), (y, w)), ()) for u in xs for w in ys if u != w]
        else:
            var = binder.var_of(left if lp else right, bound)
            v = binder.values_of(right if lp else left, bound, view)[0]
            if op == "==":
                alts = [(((var, v),), ())]
            else:
                alts = [(((var, u),), ()) for u in sorted(view.values(var), key=value_key) if u != v]
        choices.append(alts)
    for target, value in ca.effects:
        t = binder.var_of(target, bound)
        if type(value) is PropertyOf:
            src = binder.var_of(value, bound)
            choices.append([(((src, u),), ((t, u),)) for u in sorted(view.values(src), key=value_key)])
        else:
            choices.append([((), ((t, binder.values_of(value, bound, view)[0]),))])
    if limit is not None:
        total = 1
        for c in choices:
            total *= len(c)
        if total > limit:
            raise GroundingTooLarge(f"one binding of {ca.cs.schema.name} has {total} ground forms")
    fast = _disjoint_product(choices)
    if fast is not None:
        return fast
    return _combine(choices)


def _combine(choices: list) -> list[tuple[tuple, tuple]]:
    """The ground forms of a binding from its choices (the reference for _disjoint_product): per
    combination, the union of the precondition facts (dropped if two disagree on a variable)
    and of the effect facts (a later one wins), each sorted by variable."""
    out = []
    for combo in itertools.product(*choices):
        pre: dict = {}
        eff: dict = {}
        ok = True
        for p, e in combo:
            for var, val in p:
                if pre.setdefault(var, val) != val:
                    ok = False
            for var, val in e:
                eff[var] = val
        if ok:
            out.append((tuple(sorted(pre.items())), tuple(sorted(eff.items()))))
    return out


def _disjoint_product(choices: list) -> list[tuple[tuple, tuple]] | None:
    """_combine when every alternative of a choice names the same variables in the same places and
    no variable is named by two choices (a goal of six `!= None` conditions): no combination
    conflicts or overwrites, so each form is its facts in one fixed order. None: otherwise."""
    if len(choices) < 2:
        return None
    pre_vars: list = []
    eff_vars: list = []
    pre_parts, eff_parts = [], []
    for alts in choices:
        if not alts:
            return []
        p0, e0 = alts[0]
        pv, ev = tuple(v for v, _ in p0), tuple(v for v, _ in e0)
        for p, e in alts:
            if len(p) != len(pv) or len(e) != len(ev) or any(f[0] != v for f, v in zip(p, pv)) \
                    or any(f[0] != v for f, v in zip(e, ev)):
                return None
        pre_vars.extend(pv)
        eff_vars.extend(ev)
        pre_parts.append([p for p, _ in alts])
        eff_parts.append([e for _, e in alts])
    if len(set(pre_vars)) != len(pre_vars) or len(set(eff_vars)) != len(eff_vars):
        return None
    if not all(isinstance(v, int) for v in pre_vars + eff_vars):
        return None
    pre_order = sorted(range(len(pre_vars)), key=pre_vars.__getitem__)
    eff_order = sorted(range(len(eff_vars)), key=eff_vars.__getitem__)
    chain = itertools.chain.from_iterable

    def arrange(order):
        if order == list(range(len(order))):
            return lambda parts: tuple(chain(parts))
        if len(order) == 1:
            return lambda parts: tuple(chain(parts))
        get = operator.itemgetter(*order)
        return lambda parts: get(tuple(chain(parts)))

    pre_of, eff_of = arrange(pre_order), arrange(eff_order)
    if not eff_vars:
        return [(pre_of(combo), ()) for combo in itertools.product(*pre_parts)]
    return [(pre_of(pc), eff_of(ec)) for pc, ec in
            zip(itertools.product(*pre_parts), itertools.product(*eff_parts))]


def first_instance(binder: Binder, ca: CompiledAction, bound: tuple, view) -> tuple | None:
    """The preconditions of the first ground form of a binding (in `instantiate`'s order of
    choices), without enumerating the others (a goal with six `!= None` conditions has 8^6
    forms over eight possible values): a depth-first search over each condition's choices
    that backtracks only where two conditions read one variable and disagree."""
    choices: list[list[tuple]] = []  # per condition: its alternatives, each a tuple of facts
    for cond in ca.cs.conds:
        op, left, right = cond.op, cond.left, cond.right
        lp, rp = type(left) is PropertyOf, type(right) is PropertyOf
        if not lp and not rp:
            continue
        if lp and rp:
            x, y = binder.var_of(left, bound), binder.var_of(right, bound)
            if x == y:
                if op == "!=":
                    return None
                continue
            xs, ys = sorted(view.values(x), key=value_key), sorted(view.values(y), key=value_key)
            alts = [((x, u), (y, w)) for u in xs for w in ys if (u == w) == (op == "==")]
        else:
            var = binder.var_of(left if lp else right, bound)
            v = binder.values_of(right if lp else left, bound, view)[0]
            if op == "==":
                alts = [((var, v),)]
            else:  # (None is a value: it cannot also mean "no value")
                alts = [((var, u),) for u in sorted(view.values(var), key=value_key) if u != v]
        if not alts:
            return None
        choices.append(alts)
    pre: dict = {}
    pos = [0] * len(choices)  # per condition: the alternative tried next
    added: list[list] = [[] for _ in choices]  # per condition: the variables its choice set
    k = 0
    while 0 <= k < len(choices):  # iterative depth-first search (goals may have 1,000s of conditions)
        for var in added[k]:
            del pre[var]
        added[k] = []
        while pos[k] < len(choices[k]):
            facts = choices[k][pos[k]]
            pos[k] += 1
            if all(pre.get(var, val) == val for var, val in facts):
                for var, val in facts:
                    if var not in pre:
                        pre[var] = val
                        added[k].append(var)
                break
        else:
            pos[k] = 0
            k -= 1
            continue
        k += 1
    if k < 0:
        return None
    return tuple(sorted(pre.items()))


def instance_reads(binder: Binder, ca: CompiledAction, bound: tuple) -> tuple[int, ...]:
    """The variables whose relaxed value sets `instantiate` reads for a binding: both sides of
    a property-to-property comparison, the property of a `!=`, the source of a copied value
    (a `p == constant` condition gives one fact whatever the view). Value sets only grow, so
    the same sizes mean the same sets and the same ground forms."""
    out = []
    for cond in ca.cs.conds:
        op, left, right = cond.op, cond.left, cond.right
        lp, rp = type(left) is PropertyOf, type(right) is PropertyOf
        if lp and rp:
            terms = (left, right)
        elif (lp or rp) and op != "==":
            terms = (left if lp else right,)
        else:
            continue
        for t in terms:
            v = binder.var_of(t, bound)
            if v is not None:
                out.append(v)
    for _, value in ca.effects:
        if type(value) is PropertyOf:
            v = binder.var_of(value, bound)
            if v is not None:
                out.append(v)
    return tuple(out)
