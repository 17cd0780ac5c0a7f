"""Completing a step's binding against a state, and what a step reads and writes.

A recipe step binds some roots of its action (parameters, members of group
parameters, symbols given with `with`); the rest are chosen at execution:
elements of a group parameter from the step's `choices`, symbols from the
members of their group (abpl.ir.evaluate.symbol_members). `complete` searches
those choices depth first, testing each precondition with the reference
semantics (abpl.ir.evaluate.holds) as soon as every root it mentions is bound.
"""
from __future__ import annotations

from collections.abc import Callable, Iterator

from abpl.ir.evaluate import distinct_ok, eval_obj, holds, symbol_members
from abpl.ir.model import Action, Condition, Const, Program, PropTerm, Root, Step

Binding = dict[Root, int]


def term_roots(term) -> set[Root]:
    if isinstance(term, Const):
        return set()
    obj = term.obj if isinstance(term, PropTerm) else term
    return set() if obj.root.kind == "world" else {obj.root}


def condition_roots(cond: Condition) -> set[Root]:
    return term_roots(cond.left) | term_roots(cond.right)


def root_text(action: Action, root: Root) -> str:
    if root.kind == "symbol":
        return action.symbols[root.index].text
    p = action.params[root.index]
    return p.name if root.element is None else f"{p.name}[{root.element}]"


def param_candidates(program: Program, action: Action, step: Step, root: Root) -> tuple[int, ...]:
    choices = dict(step.choices)
    if root.index in choices:
        return choices[root.index]
    return program.objects_of_type(action.params[root.index].type)


def complete(program: Program, action: Action, step: Step, state: tuple,
             accept: Callable[[Binding], bool] | None = None,
             rank: Callable[[Root, int], object] | None = None,
             check_pre: bool = True, late=()) -> Iterator[Binding]:
    """Complete bindings of the step's roots under which every precondition holds in `state`.

    `accept` filters complete bindings (idle robots, no conflicts); `rank`
    orders the candidates of an open root (lower first). Roots in `late` (and
    the symbols of groups they own) are chosen last: the dispatcher puts the
    robots there, so that the parts and holes are found once, not once per
    pair of robots."""
    roots = action.roots()
    if late:
        late = set(late)
        owned = {Root.symbol(s.id) for s in action.symbols if s.owner.root in late}
        roots = tuple([r for r in roots if r not in late and r not in owned] +
                      [r for r in roots if r in late] + [r for r in roots if r in owned])
    start: Binding = dict(step.binding)
    # each condition is tested at the first position where all its roots are bound
    ready: dict[int, list[Condition]] = {}
    if check_pre:
        # roots the step binds already count as bound from the start (-1)
        position = {r: (-1 if r in start else i) for i, r in enumerate(roots)}
        for cond in action.pre:
            needed = [position[r] for r in condition_roots(cond) if r in position]
            ready.setdefault(max(needed, default=-1), []).append(cond)

    def ok_at(i: int, current: Binding) -> bool:
        return all(holds(program, c, current, state) for c in ready.get(i, ()))

    if not ok_at(-1, start) or not distinct_ok(action, start):
        return
    others: dict[Root, list[Root]] = {}  # root → the roots it must differ from
    for a, b in action.distinct:
        others.setdefault(a, []).append(b)
        others.setdefault(b, []).append(a)

    def differs(root: Root, current: Binding) -> bool:
        obj = current[root]
        return all(current.get(o) != obj for o in others.get(root, ()))

    def extend(i: int, current: Binding) -> Iterator[Binding]:
        if i == len(roots):
            if accept is None or accept(current):
                yield dict(current)
            return
        root = roots[i]
        if root in current:
            if ok_at(i, current):
                yield from extend(i + 1, current)
            return
        if root.kind == "param":
            candidates = param_candidates(program, action, step, root)
        else:
            candidates = symbol_members(program, action.symbols[root.index], current)
        if rank is not None:
            candidates = sorted(candidates, key=lambda o: rank(root, o))
        for obj in candidates:
            current[root] = obj
            if differs(root, current) and ok_at(i, current):
                yield from extend(i + 1, current)
            del current[root]

    yield from extend(0, start)


# ------------------------------------------------------------- reads / writes
def _var(program: Program, term: PropTerm, binding: Binding) -> int | None:
    obj = eval_obj(program, term.obj, binding)
    return None if obj is None else program.var_of(obj, term.prop)


def accesses(program: Program, action: Action, binding: Binding) -> tuple[frozenset[int], frozenset[int]]:
    """(variables read, variables written) by the action under a complete binding."""
    reads, writes = set(), set()
    for cond in action.pre:
        for term in (cond.left, cond.right):
            if isinstance(term, PropTerm):
                reads.add(_var(program, term, binding))
    for eff in action.post:
        writes.add(_var(program, eff.target, binding))
        if isinstance(eff.value, PropTerm):
            reads.add(_var(program, eff.value, binding))
    reads.discard(None)
    writes.discard(None)
    return frozenset(reads), frozenset(writes)


def root_possibilities(program: Program, action: Action, step: Step) -> dict[Root, set[int]]:
    """Every object each root could be bound to by the step, whatever the state."""
    bound = dict(step.binding)
    out: dict[Root, set[int]] = {}
    for root in action.roots():
        if root in bound:
            out[root] = {bound[root]}
        elif root.kind == "param":
            out[root] = set(param_candidates(program, action, step, root))
        else:
            sym = action.symbols[root.index]
            members: set[int] = set()
            owner_root = sym.owner.root
            owners = [None] if owner_root.kind == "world" else sorted(out.get(owner_root, ()))
            for o in owners:
                b = {} if o is None else {owner_root: o}
                members.update(symbol_members(program, sym, b))
            out[root] = members
    return out


def possible_accesses(program: Program, action: Action, step: Step) -> tuple[frozenset[int], frozenset[int]]:
    """(variables possibly read, possibly written) by the step under any binding it may get."""
    poss = root_possibilities(program, action, step)

    def vars_of(term: PropTerm) -> set[int]:
        root = term.obj.root
        objs = [None] if root.kind == "world" else sorted(poss.get(root, ()))
        out = set()
        for o in objs:
            v = _var(program, term, {} if o is None else {root: o})
            if v is not None:
                out.add(v)
        return out

    reads, writes = set(), set()
    for cond in action.pre:
        for term in (cond.left, cond.right):
            if isinstance(term, PropTerm):
                reads |= vars_of(term)
    for eff in action.post:
        writes |= vars_of(eff.target)
        if isinstance(eff.value, PropTerm):
            reads |= vars_of(eff.value)
    return frozenset(reads), frozenset(writes)


# ------------------------------------------------------------------- texts
def value_text(program: Program, value) -> str:
    if value is None or isinstance(value, bool):
        return repr(value)
    return program.objects[value].path or "<world>"


def term_text(program: Program, term, binding: Binding) -> str:
    """A term with its roots replaced by the objects bound to them: `robot[1].arm.holding`."""
    if isinstance(term, Const):
        return repr(term.value)
    obj_term = term.obj if isinstance(term, PropTerm) else term
    obj = eval_obj(program, obj_term, binding)
    base = "?" if obj is None else (program.objects[obj].path or "<world>")
    return f"{base}.{term.prop}" if isinstance(term, PropTerm) else base


def grounded_text(program: Program, action: Action, binding: Binding) -> str:
    args = []
    for i, p in enumerate(action.params):
        if p.size is None:
            args.append(value_text(program, binding.get(Root.param(i))))
        else:
            args.append("[" + ", ".join(value_text(program, binding.get(Root.param(i, k))) for k in range(p.size)) + "]")
    text = f"{action.name}({', '.join(args)})"
    if action.symbols:
        syms = ", ".join(f"{s.text}={value_text(program, binding.get(Root.symbol(s.id)))}" for s in action.symbols)
        text += " with {" + syms + "}"
    return text
