"""What the parameter analyses say about one schema, in the form the PDDL builder uses.

- `unused`: roots left out of the action (analysis/unused_roots.py); read back by
  completing them with any distinct objects. `satisfiable` is False when the program
  has too few objects for them (the action is then never applicable and is dropped).
- `const_params`: a single parameter whose type has one object is that object.
- `fixed`: symbols of a fixable forced family (analysis/forced_symbols.py) bound to
  member k of their owner's group: symbol -> (family, k).
- `replaced`: roots used only through one sub-object, bound through it (`leg` through
  `leg.hole`, analysis/determined_roots.py): root -> member.
- `dropped_distinct`: distinct pairs not tested: those with an unused root, those of a
  fixed family (different members), and those the others imply (analysis/implied_distinct.py).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from ...analysis.determined_roots import determined_roots
from ...analysis.forced_symbols import ForcedFamily, forced_families
from ...analysis.implied_distinct import implied_distinct
from ...analysis.unused_roots import unused_roots
from ...ir.model import Program, Root, Schema


@dataclass(frozen=True)
class SchemaFacts:
    unused: frozenset[Root]
    satisfiable: bool
    const_params: tuple[tuple[Root, int], ...]
    families: tuple[ForcedFamily, ...]  # the fixable ones
    fixed: tuple[tuple[Root, tuple[int, int]], ...]  # symbol -> (index into families, member position)
    replaced: tuple[tuple[Root, str], ...]
    dropped_distinct: frozenset[frozenset[Root]]

    def fixed_map(self) -> dict[Root, tuple[ForcedFamily, int]]:
        return {r: (self.families[fi], k) for r, (fi, k) in self.fixed}


def schema_facts(program: Program, schema: Schema) -> SchemaFacts:
    unused = unused_roots(schema)
    gone = unused.roots
    consts = []
    for pi, p in enumerate(schema.params):
        r = Root.param(pi)
        if p.size is None and r not in gone:
            objs = program.objects_of_type(p.type)
            if len(objs) == 1:
                consts.append((r, objs[0]))
    families = tuple(f for f in forced_families(program, schema) if f.fixable)
    fixed = tuple((r, (fi, k)) for fi, f in enumerate(families) for k, r in enumerate(f.symbols))
    const_roots = {r for r, _ in consts}
    replaced = tuple((r, m) for r, m in sorted(determined_roots(schema).exclusive_subobject().items())
                     if r not in gone and r not in const_roots)
    family_pairs = frozenset(frozenset(p) for f in families for p in itertools.combinations(f.symbols, 2))
    with_unused = frozenset(frozenset(p) for p in schema.distinct if set(p) & gone)
    dropped = family_pairs | with_unused | implied_distinct(schema, family_pairs | with_unused)
    return SchemaFacts(gone, unused.satisfiable(program), tuple(consts), families, fixed, replaced,
                       frozenset(p for p in dropped if p in {frozenset(q) for q in schema.distinct}))
