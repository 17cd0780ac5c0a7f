"""A schema compiled for binding: its terms over root indices, its conditions and constraints.

A term names a value in a state once the schema's roots are bound: a constant
(`Value`), an object reached from a root by fixed sub-object names (`ObjectAt`),
or a property of such an object (`PropertyOf`). Root `WORLD_ROOT` is the world
object (object 0), whatever the binding.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..analysis.schema_symmetry import order_constraints
from ..ir.model import Const, ObjTerm, Program, Root, Schema

WORLD_ROOT = -1


@dataclass(frozen=True, slots=True)
class Value:
    """A constant: None, a bool, or an object id."""

    value: object


@dataclass(frozen=True, slots=True)
class ObjectAt:
    """The object reached from root `root` through the fixed sub-objects `path`."""

    root: int
    path: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class PropertyOf:
    """The property `prop` of the object reached from `root` through `path`."""

    root: int
    path: tuple[str, ...]
    prop: str


Term = Value | ObjectAt | PropertyOf


@dataclass(frozen=True, slots=True)
class Condition:
    """A precondition `left op right`; `roots`: the root indices it reads (not the world)."""

    op: str  # "==" | "!="
    left: Term
    right: Term
    roots: frozenset[int]


@dataclass(frozen=True, slots=True)
class SymbolOwner:
    """Where a symbol root takes its members from: group `group` of the object `owner`
    names, members of type `type`."""

    owner: Term
    group: str
    type: str


def compile_term(term, index: dict[Root, int]) -> Term:
    if isinstance(term, Const):
        return Value(term.value)
    if isinstance(term, ObjTerm):
        r = WORLD_ROOT if term.root.kind == "world" else index[term.root]
        return ObjectAt(r, term.path)
    r = WORLD_ROOT if term.obj.root.kind == "world" else index[term.obj.root]
    return PropertyOf(r, term.obj.path, term.prop)


def term_roots(t: Term) -> frozenset:
    """The roots a term reads (none for a constant or a term on the world)."""
    if isinstance(t, Value) or t.root == WORLD_ROOT:
        return frozenset()
    return frozenset((t.root,))


@dataclass(frozen=True)
class CompiledSchema:
    schema: Schema
    roots: tuple[Root, ...]
    index: dict
    conds: tuple[Condition, ...]
    base: tuple  # per root: tuple of candidate objects (params), or None (symbols)
    sym_owner: tuple[SymbolOwner | None, ...]  # per root: where a symbol's members come from, else None
    distinct: tuple  # (i, j)
    order: tuple  # (i, j): binding[i] < binding[j] (schema symmetry)
    props: tuple  # per root: ((cond index, term of this root, other term), …) for '==' narrowing
    families: tuple  # tuples of root indices that must all be distinct (a group parameter, a symbol group)


def compile_schema(program: Program, schema: Schema) -> CompiledSchema:
    roots = schema.roots()
    index = {r: i for i, r in enumerate(roots)}
    conds = []
    for c in schema.pre:
        left, right = compile_term(c.left, index), compile_term(c.right, index)
        conds.append(Condition(c.op, left, right, term_roots(left) | term_roots(right)))
    base, sym_owner = [], []
    by_type: dict = {}  # (a group parameter of 1,000 elements has 1,000 roots of one type)
    for r in roots:
        if r.kind == "param":
            t = schema.params[r.index].type
            objs = by_type.get(t)
            if objs is None:
                objs = by_type[t] = program.objects_of_type(t)
            base.append(objs)
            sym_owner.append(None)
        else:
            s = schema.symbols[r.index]
            base.append(None)
            sym_owner.append(SymbolOwner(compile_term(s.owner, index), s.group, s.type))
    props = [[] for _ in roots]
    for ci, cond in enumerate(conds):
        if cond.op != "==":
            continue
        for mine, other in ((cond.left, cond.right), (cond.right, cond.left)):
            # narrowing reads the other side's value before this root is bound, so that side
            # must not depend on it (`p.at == p` is checked once p is bound, not narrowed)
            if not isinstance(mine, Value) and mine.root != WORLD_ROOT and mine.root not in term_roots(other):
                props[mine.root].append((ci, mine, other))
    distinct = tuple((index[a], index[b]) for a, b in schema.distinct if a in index and b in index)
    order = tuple((index[a], index[b]) for a, b in order_constraints(schema))
    fam: dict = {}
    for i, r in enumerate(roots):
        if r.kind == "param" and r.element is not None:
            fam.setdefault(("p", r.index), []).append(i)
        elif r.kind == "symbol":
            fam.setdefault(("s", sym_owner[i]), []).append(i)
    dset = set(distinct) | {(b, a) for a, b in distinct}
    families = tuple(tuple(f) for f in fam.values()
                     if len(f) > 1 and all((a, b) in dset for a in f for b in f if a != b))
    return CompiledSchema(schema, roots, index, tuple(conds), tuple(base), tuple(sym_owner), distinct,
                          order, tuple(tuple(p) for p in props), families)
