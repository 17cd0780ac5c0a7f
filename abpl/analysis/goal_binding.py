"""Goals whose binding is forced and exact: their ground conditions can replace the schema.

A goal schema holds when *some* binding of its roots satisfies its conditions.
When every root has no choice except order (`forced`) and the conditions cannot
tell those orders apart (`exact`), the goal holds exactly when the conditions hold
under one canonical binding, so a backend can state them ground.

- Forced: a group parameter `p(T) [n]` where T has exactly n objects, a single
  parameter whose type has exactly one object, and the symbols of one owner's
  group (owner resolved through the forced roots) covering every member of that
  group of their type. Elements of one family must be pairwise `distinct`.
- Exact: for each family (the elements of one group parameter; the symbols of one
  owner term and group), every adjacent transposition on its own maps the
  schema onto itself (`signature` of schema_symmetry.py, without
  the combined parameter-and-symbol swaps, which tie two families together).
  The transpositions generate every permutation of each family, and a
  forced binding differs from the canonical one by exactly such permutations.
  (A symbol owned by an element of a moved family never passes: its owner moves.)

IR only: this module imports nothing from the planner.
"""

from __future__ import annotations

from operator import attrgetter

from ..ir.model import Program, Root, Schema
from .schema_symmetry import Swaps, signature
from .structure import Structure


def _owner_key(s) -> str:
    t = s.owner
    return repr(("o", t.root, t.path))


def families(schema: Schema) -> list[list[Root]]:
    """The elements of each group parameter, and the symbols of each owner term and group."""
    out: list[list[Root]] = []
    for pi, p in enumerate(schema.params):
        if p.size is not None:
            out.append([Root.param(pi, k) for k in range(p.size)])
    by_group: dict = {}
    for s in schema.symbols:
        by_group.setdefault((_owner_key(s), s.group, s.type), []).append(Root.symbol(s.id))
    out.extend(by_group.values())
    return out


def is_exact(schema: Schema) -> bool:
    """Every adjacent transposition of every family is, on its own, a symmetry of the schema
    (checked on the facts it moves: schema_symmetry.Swaps, same answer as comparing
    signatures, see `reference_is_exact`)."""
    fixes = Swaps(schema).fixes
    return all(fixes({a: b, b: a}) for fam in families(schema) for a, b in zip(fam, fam[1:]))


def reference_is_exact(schema: Schema) -> bool:
    """The plain definition: whole signatures compared (for the differential tests)."""
    base = signature(schema, {})
    for fam in families(schema):
        for a, b in zip(fam, fam[1:]):
            if signature(schema, {a: b, b: a}) != base:
                return False
    return True


def _walk(structure: Structure, obj: int | None, path: tuple[str, ...]) -> int | None:
    if obj is None:
        return None
    return structure.down(obj, path)


_root_key = attrgetter("kind", "index", "element")  # a Root's fields as a plain tuple (C-level)


def forced_binding(program: Program, schema: Schema, structure: Structure | None = None) -> dict[Root, int] | None:
    """The canonical binding (objects in program order) when every root is forced, else None."""
    structure = structure or Structure.of(program)
    binding: dict[Root, int] = {}
    # roots as numbers once, so the pairwise checks below (quadratic in a large group parameter:
    # 523,776 pairs for 1,024 members) compare small ints instead of hashing Roots
    # (keyed by the Roots' fields as plain tuples: hashing the dataclass itself is Python code)
    key = _root_key
    number = {k: i for i, k in enumerate(dict.fromkeys(key(r) for pair in schema.distinct for r in pair))}
    pairs = [(number[key(a)], number[key(b)]) for a, b in schema.distinct]
    distinct = {(a, b) if a < b else (b, a) for a, b in pairs}

    def all_distinct(fam: list[Root]) -> bool:
        keys = [key(r) for r in fam]
        if any(k not in number for k in keys):
            return len(fam) < 2
        ids = [number[k] for k in keys]
        return all(((a, b) if a < b else (b, a)) in distinct for i, a in enumerate(ids) for b in ids[i + 1:])

    for pi, p in enumerate(schema.params):
        objs = program.objects_of_type(p.type)
        if p.size is None:
            if len(objs) != 1:
                return None
            binding[Root.param(pi)] = objs[0]
            continue
        fam = [Root.param(pi, k) for k in range(p.size)]
        if len(objs) != p.size or not all_distinct(fam):
            return None
        binding.update(zip(fam, sorted(objs)))
    groups: dict = {}  # (owner term, group, type) -> symbols, in order
    for s in schema.symbols:
        groups.setdefault((_owner_key(s), s.group, s.type), []).append(s)
    seen_instances: set = set()
    for syms in groups.values():  # symbols are listed so that an owner mentions only earlier ones
        s0 = syms[0]
        root = s0.owner.root
        owner = 0 if root.kind == "world" else binding.get(root)
        owner = _walk(structure, owner, s0.owner.path)
        if owner is None:
            return None
        members = tuple(o for o in structure.groups[owner].get(s0.group, ())
                        if program.is_subtype(program.objects[o].type, s0.type))
        fam = [Root.symbol(s.id) for s in syms]
        instance = (owner, s0.group)
        if len(members) != len(syms) or instance in seen_instances or not all_distinct(fam):
            return None
        seen_instances.add(instance)
        binding.update(zip(fam, members))
    if set(binding) != set(schema.roots()):
        return None
    by_key = {key(r): o for r, o in binding.items()}
    bound = [None] * len(number)
    for k, i in number.items():
        bound[i] = by_key[k]
    if any(bound[a] == bound[b] for a, b in pairs):
        return None
    return binding


def ground_binding(program: Program, schema: Schema, structure: Structure | None = None) -> dict[Root, int] | None:
    """The canonical binding of a goal whose binding is forced and exact, or None."""
    if not schema.roots():
        return None
    b = forced_binding(program, schema, structure)
    if b is None or not is_exact(schema):
        return None
    return b


def reference_forced_binding(program: Program, schema: Schema,
                             structure: Structure | None = None) -> dict[Root, int] | None:
    """`forced_binding` with its distinctness checks on the Roots themselves, as first written
    (for the differential tests)."""
    structure = structure or Structure.of(program)
    binding: dict[Root, int] = {}
    distinct = {frozenset(p) for p in schema.distinct}

    def all_distinct(fam: list[Root]) -> bool:
        return all(frozenset((a, b)) in distinct for i, a in enumerate(fam) for b in fam[i + 1:])

    for pi, p in enumerate(schema.params):
        objs = program.objects_of_type(p.type)
        if p.size is None:
            if len(objs) != 1:
                return None
            binding[Root.param(pi)] = objs[0]
            continue
        fam = [Root.param(pi, k) for k in range(p.size)]
        if len(objs) != p.size or not all_distinct(fam):
            return None
        binding.update(zip(fam, sorted(objs)))
    groups: dict = {}
    for s in schema.symbols:
        groups.setdefault((_owner_key(s), s.group, s.type), []).append(s)
    seen_instances: set = set()
    for syms in groups.values():
        s0 = syms[0]
        root = s0.owner.root
        owner = 0 if root.kind == "world" else binding.get(root)
        owner = _walk(structure, owner, s0.owner.path)
        if owner is None:
            return None
        members = tuple(o for o in structure.groups[owner].get(s0.group, ())
                        if program.is_subtype(program.objects[o].type, s0.type))
        fam = [Root.symbol(s.id) for s in syms]
        instance = (owner, s0.group)
        if len(members) != len(syms) or instance in seen_instances or not all_distinct(fam):
            return None
        seen_instances.add(instance)
        binding.update(zip(fam, members))
    if set(binding) != set(schema.roots()) or any(binding[a] == binding[b] for a, b in schema.distinct):
        return None
    return binding
