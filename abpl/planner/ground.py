"""Grounding the IR into a SAS+ task, driven by relaxed reachability (Fast Downward translate style).

Starting from the initial facts, every action schema is bound against the
facts reached so far (bind.Binder: preconditions pick the join order); the
effects of the bindings found add facts; this repeats until no new fact
appears. Only bindings whose preconditions are relaxed-reachable become
operators, so `flip_table(robot[2], leg[4], table_top)` is instantiated for
the legs that can be attached to that table's holes, not for all (4k)^4 leg
tuples. Where even that is too large, `GroundingTooLarge` tells the caller to
search lazily (lazy.py) instead.
"""

from __future__ import annotations

import itertools
import operator
from dataclasses import dataclass

from ..analysis.structure import Structure
from ..analysis.symmetry import generators, var_permutation
from ..ir.model import Action, Program, Schema
from .bind import Binder, CompiledSchema, RelaxedView, _compile_term, compile_schema
from .task import Operator, Task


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
    effects = tuple((_compile_term(e.target, cs.index), _compile_term(e.value, cs.index))
                    for e in getattr(action, "post", ()))
    return CompiledAction(cs, effects)


def instantiate(binder: Binder, ca: CompiledAction, bound: tuple, view,
                limit: int | None = None) -> list[tuple[tuple, tuple]]:
    """The ground (pre, eff) pairs of one binding: one per choice of the values that
    `!=`, property-to-property comparisons and copied values leave open."""
    choices: list[list[tuple[tuple, tuple]]] = []  # each: alternatives of (pre facts, eff facts)
    for op, left, right, _ in ca.cs.conds:
        lp, rp = left[0] == "p", right[0] == "p"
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
        if value[0] == "p":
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
    for op, left, right, _ in ca.cs.conds:
        lp, rp = left[0] == "p", right[0] == "p"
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



def _instance_reads(binder: Binder, ca: CompiledAction, bound: tuple) -> tuple[int, ...]:
    """The variables whose relaxed value sets `instantiate` reads for a binding: both sides of
    a property-to-property comparison, the property of a `!=`, the source of a copied value
    (a `p == constant` condition gives one fact whatever the view). Value sets only grow, so
    the same sizes mean the same sets and the same ground forms."""
    out = []
    for op, left, right, _ in ca.cs.conds:
        lp, rp = left[0] == "p", right[0] == "p"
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
        if value[0] == "p":
            v = binder.var_of(value, bound)
            if v is not None:
                out.append(v)
    return tuple(out)


class _Instances:
    """instantiate() memoised per binding, keyed by the sizes of the value sets it reads."""

    def __init__(self, binder: Binder, view: RelaxedView):
        self.binder, self.view = binder, view
        self.memo: dict = {}  # (action index, binding) -> (reads, sizes, instances)

    def get(self, ai: int, ca: CompiledAction, b: tuple) -> tuple[list, bool]:
        """(the ground forms, whether they may differ from the last call for this binding)."""
        sets = self.view.sets
        hit = self.memo.get((ai, b))
        if hit is not None:
            reads, sizes, inst = hit
            now = tuple(len(sets[v]) for v in reads)
            if now == sizes:
                return inst, False
        else:
            reads = _instance_reads(self.binder, ca, b)
            now = tuple(len(sets[v]) for v in reads)
        inst = instantiate(self.binder, ca, b, self.view)
        self.memo[(ai, b)] = (reads, now, inst)
        return inst, True


def relaxed_reachable(program: Program, binder: Binder, actions: list[CompiledAction], state: tuple,
                      max_bindings: int | None = None, symmetries: tuple = (),
                      _instances: list | None = None) -> tuple[RelaxedView, dict]:
    """The relaxed-reachable facts from state, and the reachable bindings of each action.

    `symmetries`: object permutations (generators) under which the fact set is
    closed, so that the operators also cover every symmetric image of a state
    (the search runs on canonical images, analysis.symmetry). The closure is a
    worklist: only facts added since are mapped by the generators (each fact
    once per generator), see `reference_relaxed_reachable` for the plain fixpoint.
    The result is the least fixpoint, whatever the order facts are found in."""
    view = RelaxedView(program, state)
    found: dict[tuple[int, tuple], None] = {}
    var_maps = [(perm, var_permutation(program, perm)) for perm in symmetries]
    variables = program.variables
    is_ref = [not v.type.is_bool for v in variables]
    prop_of = [v.prop for v in variables]
    inst = _Instances(binder, view)
    if _instances is not None:
        _instances.append(inst)
    add = view.add
    # An action's bindings and ground forms read only the facts its conditions and copied values
    # name (_read_keys); it is bound again only when one of them was added since it was last
    # bound (`stamp`: a counter of additions; `touched[prop]`, `touched_fact[(prop, value)]`:
    # the last addition to prop, of that fact).
    reads = [_read_keys(ca) for ca in actions]
    touched: dict = {}
    touched_fact: dict = {}
    stamp = 0
    last_bound = [-1] * len(actions)
    pending = [(var, val) for var, s in enumerate(view.sets) for val in s] if var_maps else []
    changed = True
    while changed:
        changed = False
        while pending:
            var, val = pending.pop()
            ref = is_ref[var] and val is not None
            for perm, vmap in var_maps:
                img = perm[val] if ref else val
                t = vmap[var]
                if add(t, img):
                    pending.append((t, img))
                    stamp += 1
                    touched[prop_of[t]] = touched_fact[(prop_of[t], img)] = stamp
        for ai, ca in enumerate(actions):
            since, keys = last_bound[ai], reads[ai]
            if (since >= 0 and keys is not None and all(touched.get(p, -1) < since for p in keys[0])
                    and all(touched_fact.get(f, -1) < since for f in keys[1])):
                continue  # nothing it reads changed: the same bindings, the same effects
            stamp += 1
            last_bound[ai] = stamp
            for b in binder.bindings(ca.cs, view):
                if (ai, b) not in found:
                    found[(ai, b)] = None
                    if max_bindings is not None and len(found) > max_bindings:
                        raise GroundingTooLarge(f"more than {max_bindings} reachable action instances")
                forms, fresh = inst.get(ai, ca, b)
                if not fresh:
                    continue  # the same effects as last time, already added
                for _, eff in forms:
                    for var, val in eff:
                        if add(var, val):
                            changed = True
                            stamp += 1
                            touched[prop_of[var]] = touched_fact[(prop_of[var], val)] = stamp
                            if var_maps:
                                pending.append((var, val))
    return view, found


def _read_keys(ca: CompiledAction) -> tuple[frozenset, frozenset] | None:
    """What a schema's bindings and ground forms read of the relaxed values: the properties
    any new value of which can change them, and the (property, value) facts that can (a
    `p == constant` condition sees only that value). None: unknown, always bind again."""
    any_value, one_value = set(), set()
    for op, left, right, _ in ca.cs.conds:
        for t, other in ((left, right), (right, left)):
            if t[0] == "p":
                if op == "==" and other[0] == "c":
                    one_value.add((t[3], other[1]))
                else:
                    any_value.add(t[3])
            elif t[0] not in ("c", "o"):
                return None
    for _, value in ca.effects:
        if value[0] == "p":
            any_value.add(value[3])
        elif value[0] not in ("c", "o"):
            return None
    try:
        return frozenset(any_value), frozenset(one_value)
    except TypeError:  # an unhashable constant
        return None


def reference_relaxed_reachable(program: Program, binder: Binder, actions: list[CompiledAction], state: tuple,
                                max_bindings: int | None = None,
                                symmetries: tuple = ()) -> tuple[RelaxedView, dict]:
    """Reference for relaxed_reachable: the plain fixpoint (close every fact under every
    generator until nothing changes, instantiate every binding in every round)."""
    view = RelaxedView(program, state)
    found: dict[tuple[int, tuple], None] = {}
    var_maps = [(perm, var_permutation(program, perm)) for perm in symmetries]
    is_ref = [not v.type.is_bool for v in program.variables]
    changed = True
    while changed:
        changed = False
        grew = True
        while grew and var_maps:
            grew = False
            for perm, vmap in var_maps:
                for var in range(len(view.sets)):
                    for val in list(view.sets[var]):
                        img = perm[val] if is_ref[var] and val is not None else val
                        if view.add(vmap[var], img):
                            grew = True
        for ai, ca in enumerate(actions):
            for b in binder.bindings(ca.cs, view):
                if (ai, b) not in found:
                    found[(ai, b)] = None
                    if max_bindings is not None and len(found) > max_bindings:
                        raise GroundingTooLarge(f"more than {max_bindings} reachable action instances")
                for _, eff in instantiate(binder, ca, b, view):
                    for var, val in eff:
                        if view.add(var, val):
                            changed = True
    return view, found


def _chain(component: list[int], order: tuple) -> list[int] | None:
    """The roots of a component in the order of a chain a < b < c … covering it, if its
    order constraints are one."""
    succ, pred = {}, {}
    cset = set(component)
    for a, b in order:
        if a in cset:
            if a in succ or b in pred:
                return None
            succ[a], pred[b] = b, a
    if len(succ) != len(component) - 1:
        return None
    heads = [r for r in component if r not in pred]
    if len(heads) != 1:
        return None
    out = [heads[0]]
    while out[-1] in succ:
        out.append(succ[out[-1]])
    return out if len(out) == len(component) else None


def _increasing(domains: list[tuple], budget: int) -> list[tuple] | None:
    """Every x0 < x1 < … with x_j in domains[j] (sorted), or None above budget. Each value tried
    is at most the latest one that still leaves room for the rest, so no branch fails."""
    m = len(domains)
    latest = [None] * m
    nxt = None
    for j in range(m - 1, -1, -1):
        cands = [v for v in domains[j] if nxt is None or v < nxt]
        if not cands:
            return []
        latest[j] = nxt = cands[-1]
    out: list[tuple] = []
    seq: list = []

    def rec(j: int, lo) -> bool:
        if j == m:
            out.append(tuple(seq))
            return len(out) <= budget
        for v in domains[j]:
            if lo is not None and v <= lo:
                continue
            if v > latest[j]:
                break
            seq.append(v)
            ok = rec(j + 1, v)
            seq.pop()
            if not ok:
                return False
        return True

    if m > 500:
        return None
    return out if rec(0, None) else None


def _simple_goal_alternatives(binder: Binder, ca: CompiledAction, view, limit: int | None,
                              budget: int = 4096) -> tuple | None:
    """The ground alternatives of a goal without the general binder, when that is easy and the
    answer's order cannot matter; None: use the binder.

    Easy: every root is a parameter, every condition mentions at most one root, and the
    roots tied by `distinct` / order constraints form chains r0 < r1 < … (a group parameter
    under schema symmetry), so the bindings are increasing sequences over per-root candidate
    sets. The binder enumerates the same bindings (the differential tests check it) in
    another order, so the answer is used only when it has at most one alternative."""
    cs = ca.cs
    n = len(cs.roots)
    if any(b is None for b in cs.base) or any(a == b for a, b in cs.distinct):
        return None
    bound: list = [None] * n
    unary: list[list] = [[] for _ in range(n)]
    for cond in cs.conds:
        roots = cond[3]
        if len(roots) > 1:
            return None
        if not roots:
            if not binder.check(cond, bound, view):
                return ()
            continue
        (r,) = roots
        unary[r].append(cond)
    domains = []
    for i in range(n):
        d = []
        for o in cs.base[i]:
            bound[i] = o
            if all(binder.check(c, bound, view) for c in unary[i]):
                d.append(o)
        bound[i] = None
        domains.append(tuple(sorted(d)))
    # components of the constraint graph (distinct and order pairs)
    parent = list(range(n))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in tuple(cs.distinct) + tuple(cs.order):
        parent[find(a)] = find(b)
    comps: dict = {}
    for i in range(n):
        comps.setdefault(find(i), []).append(i)
    per_comp = []  # (roots in chain order, their value tuples)
    for comp in comps.values():
        if len(comp) == 1:
            (r,) = comp
            if any(a == b for a, b in cs.order):  # r < r
                return None
            per_comp.append(([r], [(o,) for o in domains[r]]))
            continue
        chain = _chain(comp, cs.order)
        if chain is None:
            return None
        cset = set(comp)
        dset = {frozenset(p) for p in cs.distinct if p[0] in cset}
        if any(len(p) < 2 for p in dset):
            return ()  # a root distinct from itself
        seqs = _increasing([domains[r] for r in chain], budget)
        if seqs is None:
            return None
        per_comp.append((chain, seqs))
    total = 1
    for _, seqs in per_comp:
        total *= len(seqs)
    if total > budget:
        return None
    alts: dict[tuple, None] = {}
    b = [None] * n
    for combo in itertools.product(*(seqs for _, seqs in per_comp)):
        for (chain, _), values in zip(per_comp, combo):
            for r, v in zip(chain, values):
                b[r] = v
        for pre, _ in instantiate(binder, ca, tuple(b), view, limit):
            alts[pre] = None
            if len(alts) > 1:
                return None
    if limit is not None and len(alts) > limit:
        raise GroundingTooLarge(f"goal {cs.schema.name} has more than {limit} ground forms")
    return tuple(alts)


def ground_goals(program: Program, binder: Binder, view, max_alternatives: int | None = None):
    out = []
    for goal in program.goals:
        ca = compile_action(program, goal)
        fast = _simple_goal_alternatives(binder, ca, view, max_alternatives)
        if fast is not None:
            out.append(fast)
            continue
        out.append(_goal_alternatives(binder, ca, view, max_alternatives))
    return tuple(out)


def _goal_alternatives(binder: Binder, ca: CompiledAction, view, max_alternatives: int | None) -> tuple:
    """The ground alternatives of a goal in the binder's order (the reference for the fast path)."""
    alts: dict[tuple, None] = {}
    for b in binder.bindings(ca.cs, view):
        for pre, _ in instantiate(binder, ca, b, view, max_alternatives):
            alts[pre] = None
            if max_alternatives is not None and len(alts) > max_alternatives:
                raise GroundingTooLarge(f"goal {ca.cs.schema.name} has more than {max_alternatives} ground forms")
    return tuple(alts)


def reference_ground_goals(program: Program, binder: Binder, view, max_alternatives: int | None = None):
    """Reference for ground_goals: every goal through the binder."""
    return tuple(_goal_alternatives(binder, compile_action(program, g), view, max_alternatives)
                 for g in program.goals)


def ground(program: Program, max_operators: int | None = 100_000, structure: Structure | None = None,
           symmetric: bool = True) -> Task:
    """The SAS+ task of a program (raises GroundingTooLarge above max_operators).

    symmetric: make the operator set closed under group symmetry (needed when
    the search canonicalises states and the initial state breaks a symmetry)."""
    structure = structure or Structure.of(program)
    binder = Binder(program, structure)
    actions = [compile_action(program, a) for a in program.actions]
    init = program.initial_state()
    gens = generators(program, structure) if symmetric else ()
    memo: list = []
    view, found = relaxed_reachable(program, binder, actions, init, max_operators, gens, memo)
    inst = memo[0]
    ops = []
    for ai, b in sorted(found, key=lambda k: (k[0], k[1])):
        ca = actions[ai]
        binding = tuple(zip(ca.cs.roots, b))
        for pre, eff in inst.get(ai, ca, b)[0]:
            ops.append(Operator(program.actions[ai].name, binding, pre, eff))
            if max_operators is not None and len(ops) > max_operators:
                raise GroundingTooLarge(f"more than {max_operators} operators")
    goals = ground_goals(program, binder, view, max_operators)
    return Task(program, init, tuple(ops), goals)
