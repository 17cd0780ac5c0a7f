"""An operator-counting heuristic (Pommerening et al. 2014) built from the lifted actions.

h(s) is the optimum of a linear program over Y_F >= 0, the number of times a *flow
operator* F is used in a plan from s, minimising the plan's length (every action
costs 1). Every constraint holds for the use counts of every plan, so the LP
optimum (rounded up: the costs are integers) is admissible.

Flow operators. An action's roots split into the *flow roots* (those its effects
and its conditions on a property the action writes depend on, plus the owners of
their symbols) and the rest, which only prevail conditions read (the legs of
`flip_table`, found through the holes they are attached to). A flow operator is one
binding of the flow roots and one ground form of it (instantiate.py): its effects and
*consumed* facts (preconditions on a variable it writes) are fixed; the other roots
stay open. So `flip_table` has one flow operator per table, not one per 4 legs.

Constraints:
- *Flow* (the state equation): for every fact f some operator consumes,
  sum of its producers' Y - sum of its consumers' Y >= -[f holds in s]
  (producers counted even when the variable may already hold f, consumers only
  when they always consume it: both bounds err on the safe side). On Lack this is
  "every attach of leg x by robot r needs a pick of x by r".
- *Counting landmarks* for an operator used at most once (it consumes a fact that
  nothing produces: `flip_table` consumes `upside_down == True`) and for every goal
  (a pseudo-operator used exactly once): take a set of its `==`/`!=` conditions whose
  facts are distinct in every binding (different variables: different properties,
  or one path from two roots that must be distinct, such as two elements of a group
  parameter; or different values in the same way), the *clique*. When the operator
  is applied, its clique's facts hold, so at least m = |clique| - (largest matching
  of the clique's conditions to facts true in s that could satisfy them) of them
  were achieved from s on: sum of n_G * Y_G >= m * Y_F, where n_G counts the effects
  of G among the facts any completion of the clique could need. (Y_F <= 1 makes
  m * min(1, Y_F) = m * Y_F.) Each condition of a clique also gets a row of its own where
  its facts are fewer than the clique's (a goal fact nothing achieves is a dead end). On Lack: 4 attaches per table to flip, one flip per
  table still upside down: with the flow rows, 9 per table, the optimal length.

`OperatorCounting(...)(state)` returns h (inf when the LP is infeasible: a dead end), solving
the LP after its exact symmetry reduction (lp_reduce.py);
`reference_value(state)` builds and solves the same LP from scratch with plain loops
(the differential tests' twin of the incremental matrices).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from ..ir.model import Program
from .bind import Binder, Query
from .compiled import WORLD_ROOT, PropertyOf, Value
from .instantiate import CompiledAction, instantiate
from .lp_reduce import reduce_lp

EPS = 1e-6


@dataclass(frozen=True)
class FlowOp:
    """One flow operator: the action, its flow-root binding (None for open roots), the
    facts it consumes and its effects (both (variable, value), sorted)."""

    action: int
    binding: tuple
    consumes: tuple
    effects: tuple


@dataclass(frozen=True, eq=False)
class Clique:
    """Conditions of one operator (or goal) whose facts are distinct in every binding: per
    condition, the facts a completion could need as {variable: frozenset of values}, and
    their union."""

    conds: tuple  # per condition: {var: frozenset(values)}
    facts: frozenset


@dataclass(frozen=True)
class Landmark:
    """sum over G of n_G * Y_G >= m(s) * Y_owner (owner None: a goal, Y = 1)."""

    owner: int | None
    clique: Clique


def flow_roots(ca: CompiledAction) -> frozenset:
    """The roots an action's effects and its conditions on the properties it writes read,
    with the owners of their symbols (a symbol is bound after its owner)."""
    cs = ca.cs
    written = {t.prop for t, _ in ca.effects if type(t) is PropertyOf}
    roots: set = set()
    for target, value in ca.effects:
        for t in (target, value):
            if type(t) is not Value and t.root != WORLD_ROOT:
                roots.add(t.root)
    for cond in cs.conds:
        if any(type(t) is PropertyOf and t.prop in written for t in (cond.left, cond.right)):
            roots |= cond.roots
    stack = list(roots)
    while stack:
        so = cs.sym_owner[stack.pop()]
        if so is not None and type(so.owner) is not Value and so.owner.root != WORLD_ROOT \
                and so.owner.root not in roots:
            roots.add(so.owner.root)
            stack.append(so.owner.root)
    return frozenset(roots)


class _Facts:
    """The facts a condition's open roots can give, over each root's possible objects."""

    def __init__(self, binder: Binder, ca: CompiledAction, view):
        self.binder, self.ca, self.view = binder, ca, view

    def domain(self, i: int, bound: tuple) -> tuple:
        cs = self.ca.cs
        if bound[i] is not None:
            return (bound[i],)
        if cs.base[i] is not None:
            return cs.base[i]
        so = cs.sym_owner[i]
        owner_t = so.owner
        owners = (0,) if owner_t.root == WORLD_ROOT else self.domain(owner_t.root, bound)
        out: set = set()
        program, structure = self.binder.program, self.binder.structure
        for o in owners:
            b = list(bound)
            if owner_t.root != WORLD_ROOT:
                b[owner_t.root] = o
            owner = self.binder.obj_of(owner_t, b)
            if owner is None:
                continue
            for m in structure.groups[owner].get(so.group, ()):
                if program.is_subtype(program.objects[m].type, so.type):
                    out.add(m)
        return tuple(sorted(out))

    def of(self, cond, bound: tuple) -> dict | None:
        """{var: values} of the facts that satisfy `cond` in some completion of `bound`, or
        None when the condition is not a property against a value (`p == q`: left out)."""
        left, right = cond.left, cond.right
        lp, rp = type(left) is PropertyOf, type(right) is PropertyOf
        if lp == rp:
            return None
        prop_t, other = (left, right) if lp else (right, left)
        roots = sorted({t.root for t in (prop_t, other) if type(t) is not Value and t.root != WORLD_ROOT})
        out: dict = {}
        binder, view = self.binder, self.view
        for objs in itertools.product(*(self.domain(r, bound) for r in roots)):
            b = list(bound)
            for r, o in zip(roots, objs):
                b[r] = o
            var = binder.var_of(prop_t, b)
            if var is None:
                continue
            if type(other) is Value:
                val = other.value
            else:
                val = binder.obj_of(other, b)
                if val is None:
                    continue
            if cond.op == "==":
                vals = {val}
            else:
                vals = {u for u in view.values(var) if u != val}
            if vals:
                out.setdefault(var, set()).update(vals)
        return {v: frozenset(s) for v, s in out.items()}


def _distinct_facts(cs, c1, c2, bound: tuple) -> bool:
    """True when c1 and c2 need different facts in every binding extending `bound`."""
    def sides(c):
        return (c.left, c.right) if type(c.left) is PropertyOf else (c.right, c.left)

    (p1, o1), (p2, o2) = sides(c1), sides(c2)
    dset = set(cs.distinct) | {(b, a) for a, b in cs.distinct}

    def apart(t1, t2) -> bool:
        if type(t1) is Value or type(t2) is Value:
            return type(t1) is Value and type(t2) is Value and t1.value != t2.value
        if t1.path != t2.path or getattr(t1, "prop", None) != getattr(t2, "prop", None):
            return False
        r1, r2 = t1.root, t2.root
        if r1 == r2:
            return False
        if (r1, r2) in dset:
            return True
        b1 = 0 if r1 == WORLD_ROOT else bound[r1]
        b2 = 0 if r2 == WORLD_ROOT else bound[r2]
        return b1 is not None and b2 is not None and b1 != b2

    if p1.prop != p2.prop:
        return True
    return apart(p1, p2) or (c1.op == "==" and c2.op == "==" and apart(o1, o2))


def _cliques(binder: Binder, ca: CompiledAction, bound: tuple, view, skip) -> list[Clique]:
    """Cliques covering the usable conditions not in `skip` (greedy, in condition order)."""
    cs = ca.cs
    facts = _Facts(binder, ca, view)
    usable = []
    for ci, cond in enumerate(cs.conds):
        if ci in skip:
            continue
        f = facts.of(cond, bound)
        if f:
            usable.append((ci, f))
    out: list[Clique] = []
    covered: set = set()
    for ci, f in usable:
        if ci in covered:
            continue
        members = [(ci, f)]
        for cj, g in usable:
            if cj != ci and all(_distinct_facts(cs, cs.conds[cj], cs.conds[ck], bound) for ck, _ in members):
                members.append((cj, g))
        covered.update(c for c, _ in members)
        union = frozenset((v, x) for _, m in members for v, xs in m.items() for x in xs)
        out.append(Clique(tuple(m for _, m in members), union))
        for _, m in members:  # a condition alone, where it needs fewer facts than its clique's union
            own = frozenset((v, x) for v, xs in m.items() for x in xs)
            if own != union:
                out.append(Clique((m,), own))
    unique: dict = {}
    for c in out:
        unique.setdefault((c.facts, tuple(frozenset(d.items()) for d in c.conds)), c)
    return list(unique.values())


def matching(options: list[set]) -> int:
    """Size of a largest matching of the rows to distinct items in their option sets (Kuhn)."""
    owner: dict = {}

    def augment(i: int, seen: set) -> bool:
        for x in options[i]:
            if x in seen:
                continue
            seen.add(x)
            if x not in owner or augment(owner[x], seen):
                owner[x] = i
                return True
        return False

    return sum(1 for i in range(len(options)) if augment(i, set()))


def needed(clique: Clique, state: tuple) -> int:
    """How many of the clique's facts must still be achieved from `state` (at least)."""
    options = []
    for cond in clique.conds:
        true = set()
        for var, vals in cond.items():
            if state[var] in vals:
                true.add((var, state[var]))
        options.append(true)
    return len(options) - matching(options)


class OperatorCounting:
    """The LP heuristic over flow operators; built once per program (a relaxed-reachable view
    of the initial state bounds the bindings), evaluated per state."""

    def __init__(self, program: Program, binder: Binder, actions: list[CompiledAction],
                 goals: list[CompiledAction], view):
        self.program = program
        ops: list[FlowOp] = []
        self._owner_cliques: list = []  # per op: the cliques of its open conditions
        for ai, ca in enumerate(actions):
            if not ca.effects:
                continue  # changes nothing: never in a shortest plan
            first = flow_roots(ca)
            written_props = {t.prop for t, _ in ca.effects if type(t) is PropertyOf}
            flow_conds = {ci for ci, c in enumerate(ca.cs.conds)
                          if any(type(t) is PropertyOf and t.prop in written_props for t in (c.left, c.right))}
            seen = set()
            for b in binder.bindings(ca.cs, view, Query(first=first, every_order=True)):
                fb = tuple(o if i in first else None for i, o in enumerate(b))
                forms = instantiate(binder, ca, b, view)
                if not forms:  # this completion's open conditions clash (`p != q` on one variable):
                    # another completion may not, and all that do share the flow parts
                    partial = {ca.cs.roots[i]: b[i] for i in first}
                    for other in binder.bindings(ca.cs, view, Query.extending(partial)):
                        forms = instantiate(binder, ca, other, view)
                        if forms:
                            break
                cliques = None
                for pre, eff in forms:
                    written = {v for v, _ in eff}
                    cons = tuple(sorted((v, x) for v, x in pre if v in written and (v, x) not in eff))
                    key = (fb, cons, eff)
                    if key in seen or not eff:
                        continue
                    seen.add(key)
                    if cliques is None:
                        cliques = _cliques(binder, ca, fb, view, flow_conds)
                    ops.append(FlowOp(ai, fb, cons, tuple(eff)))
                    self._owner_cliques.append(cliques)
        self.ops = tuple(ops)
        n = len(ops)
        produced: dict = {}
        consumers: dict = {}
        for i, op in enumerate(ops):
            for f in op.effects:
                produced.setdefault(f, []).append(i)
            for f in op.consumes:
                consumers.setdefault(f, []).append(i)
        # flow rows: one per consumed fact
        self.flow_facts = tuple(sorted(consumers, key=lambda f: (f[0], repr(f[1]))))
        once = [any(f not in produced for f in op.consumes) for op in ops]
        self.once = tuple(once)
        landmarks: list[Landmark] = []
        for i, op in enumerate(ops):
            if once[i]:
                landmarks.extend(Landmark(i, c) for c in self._owner_cliques[i])
        for ca in goals:
            bound = tuple([None] * len(ca.cs.roots))
            landmarks.extend(Landmark(None, c) for c in _cliques(binder, ca, bound, view, set()))
        self.landmarks = tuple(landmarks)
        # the matrix: rows A_ub x <= b_ub (each >= row negated)
        rows, cols, vals = [], [], []
        r = 0
        for f in self.flow_facts:
            for i in produced.get(f, ()):
                rows.append(r), cols.append(i), vals.append(-1.0)
            for i in consumers[f]:
                rows.append(r), cols.append(i), vals.append(1.0)
            r += 1
        self._achievers = []
        for lm in self.landmarks:
            ach: dict = {}
            for f in lm.clique.facts:  # (the producers of a fact, once per effect adding it)
                for i in produced.get(f, ()):
                    ach[i] = ach.get(i, 0) + 1
            ach = dict(sorted(ach.items()))
            self._achievers.append(ach)
            for i, k in ach.items():
                rows.append(r), cols.append(i), vals.append(-float(k))
            r += 1
        self._n_rows = r
        self._base = (np.array(rows, dtype=np.int64), np.array(cols, dtype=np.int64), np.array(vals))
        self._n = n
        self._cost = np.ones(n)

    def rhs_and_owner_terms(self, state: tuple) -> tuple[np.ndarray, list, bool]:
        """b_ub, the (row, owner, m) terms of the landmark rows, and whether a goal row can
        never hold (needed facts without achievers)."""
        nf = len(self.flow_facts)
        b = np.zeros(self._n_rows)
        for r, (var, val) in enumerate(self.flow_facts):
            b[r] = 1.0 if state[var] == val else 0.0
        terms = []
        dead = False
        for j, lm in enumerate(self.landmarks):
            m = needed(lm.clique, state)
            if m == 0:
                continue
            if lm.owner is None:
                b[nf + j] = -float(m)
                if not self._achievers[j]:
                    dead = True
            else:
                terms.append((nf + j, lm.owner, float(m)))
        return b, terms, dead

    def __call__(self, state: tuple) -> float:
        b, terms, dead = self.rhs_and_owner_terms(state)
        if dead:
            return math.inf
        rows, cols, vals = self._base
        if terms:
            rows = np.concatenate([rows, np.array([t[0] for t in terms], dtype=np.int64)])
            cols = np.concatenate([cols, np.array([t[1] for t in terms], dtype=np.int64)])
            vals = np.concatenate([vals, np.array([t[2] for t in terms])])
        if self._n_rows == 0 or self._n == 0:
            return 0.0
        a, b_red, cost = reduce_lp(rows, cols, vals, b, self._n_rows, self._n)
        res = linprog(cost, A_ub=a, b_ub=b_red, bounds=(0, None), method="highs")
        if res.status == 2:
            return math.inf
        if res.status != 0:
            raise RuntimeError(f"operator-counting LP: {res.message}")
        return float(math.ceil(res.fun - EPS))

    def reference_value(self, state: tuple) -> float:
        """The same LP written out row by row with dense lists (no incremental matrix)."""
        n = len(self.ops)
        a_rows, b_rows = [], []
        for f in self.flow_facts:
            row = [0.0] * n
            for i, op in enumerate(self.ops):
                if f in op.effects:
                    row[i] -= 1.0
                if f in op.consumes:
                    row[i] += 1.0
            a_rows.append(row)
            b_rows.append(1.0 if state[f[0]] == f[1] else 0.0)
        for lm in self.landmarks:
            m = needed(lm.clique, state)
            row = [0.0] * n
            for i, op in enumerate(self.ops):
                row[i] -= sum(1 for f in op.effects if f in lm.clique.facts)
            if lm.owner is None:
                b_rows.append(-float(m))
            else:
                row[lm.owner] += float(m)
                b_rows.append(0.0)
            a_rows.append(row)
        if not a_rows or n == 0:
            return 0.0 if all(x >= 0 for x in b_rows) else math.inf
        res = linprog(np.ones(n), A_ub=np.array(a_rows), b_ub=np.array(b_rows), bounds=(0, None), method="highs")
        if res.status == 2:
            return math.inf
        return float(math.ceil(res.fun - EPS))
