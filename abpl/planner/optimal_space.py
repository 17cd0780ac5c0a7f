"""The search spaces of `--optimal`: admissible heuristics stronger than h_max where they pay.

Ground space: LM-cut (lmcut.py) instead of h_max. LM-cut dominates h_max (tested), so A*
expands no more states; its rounds cost one h_max each over the relaxed task, whose goal
part has one pseudo-operator per ground alternative of each goal. A goal of many `!=`
conditions has thousands (shelf: 8^6 forms), where a round costs seconds; above
`max_goal_alternatives` the space keeps h_max.

Lazy space (the task is too large to ground): operator counting (opcount.py), an LP over
the flow operators of the lifted actions, built once from the relaxed-reachable view of
the initial state, and the maximum with the lazy space's layer count (h_max) unless the
LP alone is asked for.
"""

from __future__ import annotations

from ..analysis.structure import Structure
from ..analysis.symmetry import Canonicalizer, generators, var_permutation
from ..ir.model import Program
from .bind import RelaxedView
from .heuristics import HMax, RelaxedTask
from .lazy import LazySpace
from .lmcut import LMCut
from .opcount import OperatorCounting
from .space import GroundSpace
from .task import Task


class OptimalGroundSpace(GroundSpace):
    max_goal_alternatives = 256

    def __init__(self, task: Task):
        super().__init__(task, optimal=True)
        rt = RelaxedTask(task)
        alternatives = sum(len(g) for g in task.goals)
        self._h = LMCut(task, rt) if alternatives <= self.max_goal_alternatives else HMax(task, rt)
        self.heuristic_name = "lmcut" if isinstance(self._h, LMCut) else "hmax"


def relaxed_fixpoint(space: LazySpace, symmetries=()) -> RelaxedView:
    """Every fact relaxed-reachable from the initial state (the lazy space's layered exploration
    run to its fixpoint), closed under the object permutations `symmetries`: the search visits
    canonical images of reachable states, which an initial state that singles out a member
    (W0002) does not reach itself."""
    program = space.program
    view = RelaxedView(program, space.init)
    maps = [(perm, var_permutation(program, perm)) for perm in symmetries]
    while True:
        space.explore(view, lambda v: None)
        added = False
        for perm, vmap in maps:
            for var, values in enumerate(view.sets):
                for val in list(values):
                    img = perm[val] if type(val) is int else val
                    added |= view.add(vmap[var], img)
        if not added:
            return view


class OptimalLazySpace(LazySpace):
    """The lazy space with the operator-counting heuristic (and the layer count, when `layers`)."""

    heuristic_name = "opcount"
    defer_heuristic = True  # an LP per state: A* evaluates a state when it is popped (search.py)

    def __init__(self, program: Program, structure: Structure | None = None,
                 canonicalizer: Canonicalizer | None = None, layers: bool = False):
        super().__init__(program, structure, optimal=True, canonicalizer=canonicalizer)
        gens = generators(program, self.structure) if canonicalizer is not None else ()
        self.opcount = OperatorCounting(program, self.binder, self.actions, self.goals, relaxed_fixpoint(self, gens))
        self.layers = layers

    def heuristic(self, state: tuple) -> tuple[float, frozenset]:
        h = self.opcount(state)
        if self.layers and h != float("inf"):
            h = max(h, super().heuristic(state)[0])
        return h, frozenset()
