"""Splitting an action into two stages under a lock, where that grounds far fewer operators.

A PDDL action grounds one operator per binding of its variables (Fast Downward turns the
existential ones into parameters too), so a product of independent choices: Lack's
`attach_leg_to_top` has (arm, leg) for the hand and (leg, table hole) for the holes,
2·4k·4k operators. When the action's literals fall into two sets that only share a few
variables S and touch disjoint fluent predicates, the action can be done in two steps:

- stage 1, `A` itself over the variables of its set: requires `(abpl_free)` and its
  conditions, applies its effects, deletes `(abpl_free)` and adds `(abpl_A_args S)`;
- stage 2, `abpl_finish_A` over the variables of the other set: requires `(abpl_A_args S)`
  and its conditions, applies its effects, deletes `(abpl_A_args S)`, adds `(abpl_free)`.

Every stage 1 requires `(abpl_free)`, and so does every other action unless it *commutes*
with every stage 1 (neither writes a fluent predicate the other reads or writes: Lack's flip
and unlinks, which touch no hand); the goal requires it, and it holds initially. Stage 1
costs what A cost (1), stage 2 costs 0 (the domain gets action costs if it had none: every
other action costs 1, unlinks 0).
Lack: 2·4k + 16k² operators instead of 32k² (`benchmarks/RESULTS.md`, PDDL benchmark).

**Claim.** The plans of the split task, with the lock-free steps a plan puts between two
stages moved before the first and each stage 2 joined to its stage 1, are exactly the plans
of the original task, at the same cost; a state of the split task where `(abpl_free)` holds
is a state of the original task (with the lock).

*Proof.* Call the literals (preconditions and effects) of A over the variables X, and let
L1, L2 be the two sets (every literal in exactly one), with Xi the variables of Li and
S = X1 ∩ X2. The split is made only when (a) for every predicate p that A writes, all of
A's literals on p, and on derived predicates whose definitions read p, are in one set,
(b) every variable of S is a parameter of A (not existential), and (c) A's precondition is a
conjunction of literals (under one `exists`) and its effect a conjunction of literals. By
(a), the atoms stage 1 writes are of predicates that stage 2 neither reads nor writes, and
conversely. By (b), A's existential variables H fall into H1 (in L1 only) and H2 (in L2
only), so ∃H (L1 ∧ L2) is (∃H1 L1) ∧ (∃H2 L2), the two stages' preconditions (miniscoping).
(1) Lock: `(abpl_free)` and the atoms `(abpl_A_args _)` of all split actions hold at most one
at a time (initially only `abpl_free`; each stage deletes the one it requires and adds one,
and no other action adds or deletes them). So after a stage-1 step of A with S = s, the
steps possible until A's stage 2 with S = s are lock-free actions (those that commute with
every stage 1; they neither read nor write the lock, so it stays taken), and no plan ends in
between (the goal requires `abpl_free`). A lock-free step B right after a stage 1 can be
moved before it: B writes nothing stage 1 reads or writes and reads nothing it writes, so in
any state (stage 1, B) applies iff (B, stage 1) does, with the same successor. Moving every
such step before its stage 1, one at a time, turns any plan into one of the same cost that
visits the same states after every pair, in which every stage 1 is directly followed by its
stage 2. Such plans are sequences of steps of unsplit actions and of pairs (stage 1,
stage 2) of one action and one binding of S.
(2) A pair is one step of A. Let σ1 bind X1 and σ2 bind X2, agreeing on S: together one
binding σ of X, and every binding of X is such a pair. Stage 1 applies in state s iff
L1's preconditions hold under σ1 in s, and leads to s1 = s with L1's effects. Stage 2's
preconditions (L2's) read no predicate that L1 writes, so they hold in s1 iff in s; its
effects write atoms disjoint from L1's, so s2 = s with L1's and L2's effects, which is what
A under σ does in s (PDDL applies deletes before adds over one set of ground atoms, and the
two sets of written atoms are disjoint). So (stage 1, stage 2) under (σ1, σ2) applies in s
iff A under σ does, with the same successor (apart from the lock, which is back).
(3) Costs: stage 1 costs A's cost, stage 2 costs 0, so a pair costs one step; every other
action keeps its cost (1 for ABPL steps, 0 for unlinks). So the plans correspond one to one
(a step of A is the pair of its two restrictions) with equal costs, and the optimal costs
are equal. ∎

The choice of the two sets does not affect exactness: it is a size estimate (`_estimate`:
the objects each variable can take given the static relations with already counted
variables, from the problem's objects and initial state), and A is split only when its
two stages together estimate at most 3/4 of A's operators. The strips profile is not split.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

from .syntax import (ActionDef, And, Atom, Domain, Equal, Exists, Forall, Not, Predicate, Problem, TypedVar, When, conj,
                     variables, walk)

FREE = Atom("abpl_free")
GAIN = 0.75  # split only when the two stages estimate at most this share of the action's operators
MAX_BLOCKS = 12  # literal blocks tried in every 2-partition (an action has a handful)


def finish_name(name: str) -> str:
    """The stage-2 action of a split action `name`."""
    return f"abpl_finish_{name}"


def args_pred(name: str) -> str:
    """`(abpl_NAME_args S)`: stage 1 of `name` ran with these values of the shared variables."""
    return f"abpl_{name}_args"


@dataclass(frozen=True)
class Split:
    """A split action: the original's parameters (its plan layout), each stage's parameters."""
    name: str
    finish: str  # stage 2's action name (`finish_name(name)`, unless that was taken)
    params: tuple[str, ...]  # the original action's parameter names, in order
    first: tuple[str, ...]  # stage 1's parameter names (a sub-sequence of params)
    second: tuple[str, ...]  # stage 2's
    between: frozenset[str] = frozenset()  # the actions that may run between the stages (lock-free)


def _literals(f) -> list | None:
    """The literals of a conjunction (atoms, negated atoms, (in)equalities), or None."""
    items = f.items if isinstance(f, And) else (f,)
    out = []
    for x in items:
        inner = x.arg if isinstance(x, Not) else x
        if not isinstance(inner, (Atom, Equal)):
            return None
        out.append(x)
    return out


def _pred(lit) -> str | None:
    inner = lit.arg if isinstance(lit, Not) else lit
    return inner.pred if isinstance(inner, Atom) else None


class _Sizes:
    """Object counts per type and the static relations of the initial state, for `_estimate`."""

    def __init__(self, domain: Domain, problem: Problem):
        written = {x.pred for act in domain.actions for x in walk(act.eff) if isinstance(x, Atom)}
        self.derived = {d.pred.name: d.body for d in domain.derived}
        self.static = {p.name for p in domain.predicates} - written - set(self.derived)
        sup = dict(domain.types)
        self.objects: dict[str, set[str]] = {}
        for v in tuple(domain.constants) + tuple(problem.objects):
            t = v.type
            while True:
                self.objects.setdefault(t, set()).add(v.name)
                if t == "object" or t not in sup:
                    break
                t = sup[t]
        self.objects["object"] = {v.name for v in tuple(domain.constants) + tuple(problem.objects)}
        self.facts: dict[str, set[tuple]] = {}
        for a in problem.init:
            if a.pred in self.static:
                self.facts.setdefault(a.pred, set()).add(a.args)
        self._fan: dict = {}

    def fan(self, pred: str, fixed: tuple, j: int) -> int:
        """The most values position j of a static relation takes once the positions in `fixed`
        are given: (position, constant) pairs, a constant of None standing for any one value."""
        key = (pred, fixed, j)
        if key not in self._fan:
            count: dict = {}
            for args in self.facts.get(pred, ()):
                if all(c is None or args[i] == c for i, c in fixed):
                    count.setdefault(tuple(args[i] for i, _ in fixed), set()).add(args[j])
            self._fan[key] = max((len(s) for s in count.values()), default=0)
        return self._fan[key]


def _estimate(sizes: _Sizes, types: dict[str, str], lits: list) -> int:
    """About how many ground operators the literals' variables have: variables are counted one
    at a time, the cheapest first; a variable's factor is the objects of its type, or fewer when
    a static relation ties it to constants and counted variables (the most values it then takes)."""
    vs = list(dict.fromkeys(v for lit in lits for v in variables(lit)))
    dom = {v: len(sizes.objects.get(types.get(v, "object"), ())) for v in vs}
    counted: set[str] = set()
    total = 1
    while len(counted) < len(vs):
        best = None
        for v in vs:
            if v in counted:
                continue
            f = dom[v]
            for lit in lits:
                if not (isinstance(lit, Atom) and lit.pred in sizes.static and v in lit.args):
                    continue
                others = [(i, a) for i, a in enumerate(lit.args) if a != v]
                if all(not a.startswith("?") or a in counted for _, a in others):
                    fixed = tuple((i, None if a.startswith("?") else a) for i, a in others)
                    f = min(f, sizes.fan(lit.pred, fixed, lit.args.index(v)))
            if best is None or f < best[1]:
                best = (v, f)
        counted.add(best[0])
        total *= best[1]
    return total


def _depends(pred: str | None, derived: dict) -> set[str]:
    """A predicate and, if it is derived, every predicate its definition reads (transitively)."""
    out: set[str] = set()
    todo = [pred] if pred is not None else []
    while todo:
        p = todo.pop()
        if p not in out:
            out.add(p)
            if p in derived:
                todo.extend(x.pred for x in walk(derived[p]) if isinstance(x, Atom))
    return out


def _plan_split(act: ActionDef, sizes: _Sizes):
    """The best two literal sets of `act` (pre1, eff1, pre2, eff2, hidden names), or None."""
    hidden: tuple[TypedVar, ...] = ()
    pre = act.pre
    if isinstance(pre, Exists):
        hidden, pre = pre.vars, pre.body
    pres, effs = _literals(pre), _literals(act.eff)
    if pres is None or effs is None or any(isinstance(x, (When, Forall)) for x in walk(act.eff)):
        return None
    types = {v.name: v.type for v in act.params + hidden}
    lits = [("pre", x) for x in pres] + [("eff", x) for x in effs]
    written = {_pred(x) for x in effs}
    parent: dict = {}  # union-find: a literal joins every written predicate it depends on

    def find(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x
    free: list[int] = []
    for i, (_, x) in enumerate(lits):
        deps = _depends(_pred(x), sizes.derived) & written  # (a derived atom: its definition's predicates)
        if not deps:
            free.append(i)
        for p in deps:
            parent[find(("lit", i))] = find(("pred", p))
    block: dict = {}
    for i in range(len(lits)):
        if i not in free:
            block.setdefault(find(("lit", i)), []).append(i)
    blocks = list(block.values())
    if len(blocks) < 2 or len(blocks) > MAX_BLOCKS:
        return None
    hidden_names = {v.name for v in hidden}
    whole = _estimate(sizes, types, [x for _, x in lits])
    best = None
    for sides in product((0, 1), repeat=len(blocks) - 1):
        sides = (0,) + sides  # (the first block on side 0: each partition once)
        if 1 not in sides:
            continue
        part = [[i for b, s in zip(blocks, sides) if s == k for i in b] for k in (0, 1)]
        vs = [set(v for i in part[k] for v in variables(lits[i][1])) for k in (0, 1)]
        for i in free:  # a condition goes where its variables are; one spanning both goes to side 1
            fv = set(variables(lits[i][1]))
            k = 0 if fv <= vs[0] else 1
            part[k].append(i)
            vs[k] |= fv
        shared = vs[0] & vs[1]
        if shared & hidden_names or not {v.name for v in act.params} <= vs[0] | vs[1]:
            continue
        est = [_estimate(sizes, types, [lits[i][1] for i in part[k]]) for k in (0, 1)]
        if best is None or sum(est) < best[0]:
            best = (sum(est), part, est)
    if best is None or best[0] > GAIN * whole:
        return None
    _, part, est = best
    first, second = (part[0], part[1]) if est[0] <= est[1] else (part[1], part[0])
    pick = lambda idx, kind: [lits[i][1] for i in sorted(idx) if lits[i][0] == kind]  # noqa: E731
    return pick(first, "pre"), pick(first, "eff"), pick(second, "pre"), pick(second, "eff"), hidden


def _stage_pre(lits: list, hidden: tuple[TypedVar, ...]):
    vs = {v for x in lits for v in variables(x)}
    h = tuple(v for v in hidden if v.name in vs)
    body = conj(lits)
    return Exists(h, body) if h else body


def _with_free(pre):
    if isinstance(pre, Exists):
        return Exists(pre.vars, conj([FREE, pre.body]))
    return conj([FREE, pre])


def _touches(act: ActionDef, derived: dict, static: set[str]) -> tuple[set[str], set[str]]:
    """The fluent predicates an action reads and writes (a derived atom reads its definition's;
    every atom of an effect counts as written, the conditions of `when` too)."""
    reads = set().union(*(_depends(x.pred, derived) for x in walk(act.pre) if isinstance(x, Atom)))
    writes = {x.pred for x in walk(act.eff) if isinstance(x, Atom)}
    return reads - static, writes


def _commute(b: tuple[set[str], set[str]], first: tuple[set[str], set[str]]) -> bool:
    """Whether an action touching `b` commutes with a stage 1 touching `first`: neither writes a
    predicate the other reads or writes."""
    (rb, wb), (r1, w1) = b, first
    return not (wb & (r1 | w1)) and not (w1 & rb)


def split_actions(domain: Domain, problem: Problem,
                  eligible: frozenset[str]) -> tuple[Domain, Problem, tuple[Split, ...]]:
    """The domain and problem with every `eligible` action split where that pays (module doc),
    and the splits made. Unchanged when nothing is split."""
    sizes = _Sizes(domain, problem)
    taken = {a.name for a in domain.actions} | {p.name for p in domain.predicates}
    actions: list[ActionDef] = []
    splits: list[Split] = []
    preds: list[Predicate] = []
    stage2: set[str] = set()
    for act in domain.actions:
        plan = _plan_split(act, sizes) if act.name in eligible else None
        if plan is None:
            actions.append(act)
            continue
        pre1, eff1, pre2, eff2, hidden = plan
        v1 = {v for x in pre1 + eff1 for v in variables(x)}
        v2 = {v for x in pre2 + eff2 for v in variables(x)}
        p1 = tuple(p for p in act.params if p.name in v1)
        p2 = tuple(p for p in act.params if p.name in v2)
        shared = tuple(p for p in act.params if p.name in v1 and p.name in v2)
        fin, args = finish_name(act.name), args_pred(act.name)
        while fin in taken or args in taken:
            fin, args = fin + "_", args + "_"
        taken |= {fin, args}
        stage2.add(fin)
        rec = Atom(args, tuple(p.name for p in shared))
        preds.append(Predicate(args, tuple(TypedVar(p.name, "object") for p in shared)))
        actions.append(ActionDef(act.name, p1, _stage_pre(pre1, hidden), conj(eff1 + [Not(FREE), rec]), act.cost))
        actions.append(ActionDef(fin, p2, _stage_pre([rec] + pre2, hidden), conj(eff2 + [Not(rec), FREE]), 0))
        splits.append(Split(act.name, fin, tuple(p.name for p in act.params), tuple(p.name for p in p1),
                            tuple(p.name for p in p2)))
    if not splits:
        return domain, problem, ()
    firsts = [a for a in actions if a.name in {s.name for s in splits}]
    derived = {d.pred.name: d.body for d in domain.derived}
    stage1 = [_touches(a, derived, sizes.static) for a in firsts]
    out, free = [], set()
    for a in actions:
        touches = _touches(a, derived, sizes.static)
        lock = a.name not in stage2 and (a in firsts or not all(_commute(touches, t) for t in stage1))
        cost = 1 if a.cost is None else a.cost
        out.append(ActionDef(a.name, a.params, _with_free(a.pre) if lock else a.pre, a.eff, cost))
        if not lock and a.name not in stage2:
            free.add(a.name)
    splits = [Split(x.name, x.finish, x.params, x.first, x.second, frozenset(free)) for x in splits]
    dom = Domain(domain.name, domain.types, domain.constants,
                 domain.predicates + (Predicate(FREE.pred, ()),) + tuple(preds), tuple(out), domain.derived)
    prob = Problem(problem.name, problem.domain, problem.objects, problem.init + (FREE,),
                   conj([problem.goal, FREE]), True)
    return dom, prob, tuple(splits)
