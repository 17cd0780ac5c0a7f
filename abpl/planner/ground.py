"""Grounding the IR into a SAS+ task, driven by relaxed reachability (Fast Downward translate style).

Only bindings whose preconditions are relaxed-reachable (reachable.py) become
operators, so `flip_table(robot[2], leg[4], table_top)` is instantiated for the
legs that can be attached to that table's holes, not for all (4k)^4 leg tuples;
each binding gives its ground forms (instantiate.py), the goals their ground
alternatives (goals.py). Where even that is too large, `GroundingTooLarge` tells
the caller to search lazily (lazy.py) instead.
"""

from __future__ import annotations

from ..analysis.structure import Structure
from ..analysis.symmetry import generators
from ..ir.model import Program
from .bind import Binder
from .goals import ground_goals
from .instantiate import GroundingTooLarge, compile_action
from .reachable import relaxed_reachable
from .task import Operator, Task

# re-exported: the grounding's parts, imported from here by the searches and the tests
from .goals import _increasing, _simple_goal_alternatives, reference_ground_goals  # noqa: E402,F401
from .instantiate import (CompiledAction, _combine, _disjoint_product, first_instance,  # noqa: E402,F401
                          instantiate, value_key)
from .reachable import reference_relaxed_reachable  # noqa: E402,F401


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
