"""Group symmetry: which members are interchangeable, and canonical states.

Actions and goals never name a particular group member (indices in them are
symbolic, ABPL.md "Group semantics"), so every permutation of the members of
one group instance — carrying each member's sub-objects along, nested groups
included — maps the transition system and the goals onto themselves. Only
states tell members apart. Searching over one *canonical* representative per
set of symmetric states is therefore sound and keeps optimal plan lengths.

The package, one job per module:

- `canonical`: colour refinement and the canonical image of a state
  (`Canonicalizer`); `reference_colours` is the plain definition, and the
  differential tests (tests/planner/test_symmetry_perf_differential.py) check
  that colours, permutations, images and state swaps are the definitions' exactly;
- `cells`: the colouring as cells with spaced labels (what the refinement works on);
- `permutations`: object permutations (images of states, inverse, composition,
  the generators of the group);
- `swaps`: automorphisms of one state (verified member swaps);
- `singled_out`: the analysis of the initial state, which reports (W0002) a member
  that an initial-state assignment singles out (its colour differs from its siblings').
"""

from .canonical import Canonicalizer
from .permutations import compose, generators, invert, is_automorphism_of_tree, permute_state, var_permutation
from .singled_out import GroupSymmetry, SymmetryInfo, _fallback_span, analyse
from .swaps import member_swap, state_swaps

__all__ = ["Canonicalizer", "GroupSymmetry", "SymmetryInfo", "analyse", "compose", "generators", "invert",
           "is_automorphism_of_tree", "member_swap", "permute_state", "state_swaps", "var_permutation"  # _fallback_span: for planner/validate.py
           ]
