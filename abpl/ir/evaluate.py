"""Evaluating IR terms under a binding (roots → object ids) and a state (a tuple of values).

The reference semantics of actions and goals; the planner's fast paths are
tested against these functions.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from .model import Condition, Const, ObjTerm, Program, PropTerm, Root, Schema, Symbol, Term

Binding = Mapping[Root, int]


def eval_obj(program: Program, term: ObjTerm, binding: Binding) -> int | None:
    """The object an ObjTerm denotes, or None if a root is unbound."""
    obj = Program.WORLD if term.root.kind == "world" else binding.get(term.root)
    if obj is None:
        return None
    for name in term.path:
        member = program.objects[obj].member(name)
        if member is None or member.is_group:
            return None
        obj = member.objects[0]
    return obj


def eval_term(program: Program, term: Term, binding: Binding, state: tuple):
    """The value of a term: a bool, an object id, or None."""
    if isinstance(term, Const):
        return term.value
    if isinstance(term, ObjTerm):
        return eval_obj(program, term, binding)
    obj = eval_obj(program, term.obj, binding)
    if obj is None:
        raise KeyError(f"unbound term {term.text}")
    var = program.var_of(obj, term.prop)
    if var is None:
        raise KeyError(f"{program.objects[obj].path} has no property {term.prop}")
    return state[var]


def term_slot(program: Program, term: Term, binding: Binding) -> tuple:
    """A term under a binding: ("v", variable) for a property, ("c", value) otherwise."""
    if isinstance(term, PropTerm):
        return ("v", program.var_of(eval_obj(program, term.obj, binding), term.prop))
    if isinstance(term, ObjTerm):
        return ("c", eval_obj(program, term, binding))
    return ("c", term.value)


def slot_value(slot: tuple, state: tuple):
    """A slot's value in a state."""
    return state[slot[1]] if slot[0] == "v" else slot[1]


def holds(program: Program, cond: Condition, binding: Binding, state: tuple) -> bool:
    left = eval_term(program, cond.left, binding, state)
    right = eval_term(program, cond.right, binding, state)
    return (left == right) if cond.op == "==" else (left != right)


def symbol_members(program: Program, symbol: Symbol, binding: Binding) -> tuple[int, ...]:
    """The members a symbol may stand for, given the binding of its owner."""
    owner = eval_obj(program, symbol.owner, binding)
    if owner is None:
        return ()
    member = program.objects[owner].member(symbol.group)
    if member is None or not member.is_group:
        return ()
    return tuple(o for o in member.objects if program.is_subtype(program.objects[o].type, symbol.type))


def param_candidates(program: Program, schema: Schema, root: Root) -> tuple[int, ...]:
    return program.objects_of_type(schema.params[root.index].type)


def distinct_ok(schema: Schema, binding: Binding) -> bool:
    for a, b in schema.distinct:
        if a in binding and b in binding and binding[a] == binding[b]:
            return False
    return True


def bindings(program: Program, schema: Schema, partial: Binding | None = None) -> Iterator[dict[Root, int]]:
    """Every complete, distinctness-respecting binding of a schema's roots (naive enumeration).

    This is the reference the planner's reachability-driven grounding is tested
    against; it enumerates the cross product and is only for small tasks.
    """
    roots = schema.roots()
    start = dict(partial or {})

    def extend(i: int, current: dict[Root, int]) -> Iterator[dict[Root, int]]:
        if i == len(roots):
            yield dict(current)
            return
        root = roots[i]
        if root in current:
            if distinct_ok(schema, current):
                yield from extend(i + 1, current)
            return
        if root.kind == "param":
            candidates = param_candidates(program, schema, root)
        else:
            candidates = symbol_members(program, schema.symbols[root.index], current)
        for obj in candidates:
            current[root] = obj
            if distinct_ok(schema, current):
                yield from extend(i + 1, current)
            del current[root]

    yield from extend(0, start)


def apply_effects(program: Program, action, binding: Binding, state: tuple) -> tuple:
    """The successor state: every effect evaluated against the state before the action."""
    new = list(state)
    for effect in action.post:
        obj = eval_obj(program, effect.target.obj, binding)
        var = program.var_of(obj, effect.target.prop)
        new[var] = eval_term(program, effect.value, binding, state)
    return tuple(new)
