"""Object permutations: images of states, inverse and composition, the generators."""

from __future__ import annotations

from ...ir.model import Program
from ..structure import Structure


def same_shape(program: Program, st: Structure, members) -> bool:
    """Can a group instance be permuted: do its members' subtrees have the same shape?"""
    shapes = {tuple((st.role[x], program.objects[x].type) for x in st.layout[m]) for m in members}
    return len(shapes) == 1


def permute_state(program: Program, state: tuple, perm, var_obj=None, var_prop=None, is_ref=None) -> tuple:
    """The image of a state under an object permutation."""
    var_obj = var_obj or tuple(v.object for v in program.variables)
    var_prop = var_prop or tuple(v.prop for v in program.variables)
    is_ref = is_ref or tuple(not v.type.is_bool for v in program.variables)
    index = program._var_index
    new = [None] * len(state)
    for var, val in enumerate(state):
        if is_ref[var] and val is not None:
            val = perm[val]
        new[index[(perm[var_obj[var]], var_prop[var])]] = val
    return tuple(new)


def invert(perm) -> tuple[int, ...]:
    inv = [0] * len(perm)
    for i, p in enumerate(perm):
        inv[p] = i
    return tuple(inv)


def compose(f, g) -> tuple[int, ...]:
    """f after g: o -> f[g[o]]."""
    return tuple(f[x] for x in g)


def is_automorphism_of_tree(program: Program, perm) -> bool:
    """Does perm map every object to one of the same role and keep parent/child slots?"""
    st = Structure.of(program)
    for o in range(len(program.objects)):
        if st.role[o] != st.role[perm[o]] or program.objects[o].type != program.objects[perm[o]].type:
            return False
        s = st.slot[o]
        if s is not None and st.slot[perm[o]][0] != perm[s[0]]:
            return False
    return True


def generators(program: Program, structure: Structure | None = None) -> tuple[tuple[int, ...], ...]:
    """Object permutations generating the symmetry group: swap two neighbouring members of a
    group instance, carrying their sub-objects along."""
    st = structure or Structure.of(program)
    n = len(program.objects)
    out = []
    for g in st.instances:
        if not same_shape(program, st, g.members):
            continue
        for a, b in zip(g.members, g.members[1:]):
            perm = list(range(n))
            for x, y in zip(st.layout[a], st.layout[b]):
                perm[x], perm[y] = y, x
            out.append(tuple(perm))
    return tuple(out)


def var_permutation(program: Program, perm) -> tuple[int, ...]:
    """Where each state variable goes under an object permutation."""
    index = program._var_index
    return tuple(index[(perm[v.object], v.prop)] for v in program.variables)
