"""Automorphisms of one state: the member swaps that map a state onto itself."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..structure import Structure

if TYPE_CHECKING:
    from .canonical import Canonicalizer


def member_swap(st: Structure, a: int, b: int) -> dict[int, int]:
    """The transposition of two members of one group instance (same shape), carrying each
    one's sub-objects along, nested groups position by position: {object: image}, moved
    objects only."""
    out: dict[int, int] = {}

    def pair(x: int, y: int) -> None:
        out[x], out[y] = y, x
        for name, child in st.fixed[x].items():
            pair(child, st.fixed[y][name])
        for name, members in st.groups[x].items():
            for m, n in zip(members, st.groups[y][name]):
                pair(m, n)

    pair(a, b)
    return out


def state_swaps(canon: Canonicalizer, state: tuple, relevant: set[int] | None = None) -> list[dict[int, int]]:
    """Automorphisms of a state (permutations mapping it onto itself), each a member swap:
    for every permutable group instance (optionally only those whose members' subtrees hold
    an object of `relevant`), the swaps of members that are consecutive (in index order)
    within one colour class of the state's colour refinement, kept only when verified —
    a colour class is a candidate, not a proof. Verification is local: the swap moves the
    two subtrees only, so it fixes the state iff each moved object's values are the images
    of its partner's and no unmoved object refers into the moved ones."""
    st = canon.st
    inc = canon._prepare(state)
    colour = None
    out = []
    for gi, g in enumerate(st.instances):
        if not canon.permutable[gi] or len(g.members) < 2:
            continue
        if relevant is not None and canon._inst_objects[gi].isdisjoint(relevant):
            continue
        if colour is None:
            colour = canon._refined(state, inc).colour if canon.rounds > 0 else canon.colours(state)
        classes: dict[int, list[int]] = {}
        for m in g.members:
            c = colour[m]
            cls = classes.get(c)
            if cls is None:
                classes[c] = [m]
            else:
                cls.append(m)
        for members in classes.values():
            if len(members) > 1:
                class_swaps(canon, gi, members, state, inc, out)
    return out


def fixes(tau, state, incoming, index, var_obj, var_prop, is_ref, own_vars) -> bool:
    for x, y in tau.items():
        for v in incoming[x]:
            if var_obj[v] not in tau:
                return False
        for v in own_vars[x]:
            val = state[v]
            if is_ref[v] and val is not None:
                val = tau.get(val, val)
            if state[index[(y, var_prop[v])]] != val:
                return False
    return True


class IncomingList:
    """`incoming[x]` over the dict of `Canonicalizer._prepare`."""

    __slots__ = ("inc",)

    def __init__(self, inc: dict):
        self.inc = inc

    def __getitem__(self, x: int):
        return self.inc.get(x, ())


def cached_member_swap(canon: "Canonicalizer", a: int, b: int) -> dict[int, int]:
    """`member_swap`, memoised on the canonicaliser (a fresh dict each call)."""
    tau = canon._swaps.get((a, b))
    if tau is None:
        tau = canon._swaps[(a, b)] = member_swap(canon.st, a, b)
    return dict(tau)


def class_swaps(canon: "Canonicalizer", gi: int, members: list[int], state: tuple, inc: dict, out: list) -> None:
    """The verified swaps of consecutive members (of one colour class of instance gi)."""
    if not canon._aligned[gi]:
        for a, b in zip(members, members[1:]):
            if swap_fixes(canon, gi, a, b, state, inc):
                out.append(cached_member_swap(canon, a, b))
        return
    size = canon._size[members[0]]
    ranges = canon._var_range
    lo0, hi0 = ranges[members[0]]
    t = hi0 - lo0
    refs = canon._ref_pos[members[0]]
    var_obj = canon.var_obj
    prev = None
    for b in members:
        b_end = b + size
        ext = None  # sources outside b's subtree of references into it
        if inc:
            for x in range(b, b_end):
                vs = inc.get(x)
                if vs:
                    for v in vs:
                        src = var_obj[v]
                        if not b <= src < b_end:
                            if ext is None:
                                ext = [src]
                            else:
                                ext.append(src)
        if prev is None:
            prev = (b, ext)
            continue
        a, exa = prev
        prev = (b, ext)
        a_end = a + size
        ok = True
        if exa is not None:
            for src in exa:
                if not b <= src < b_end:
                    ok = False
                    break
        if ok and ext is not None:
            for src in ext:
                if not a <= src < a_end:
                    ok = False
                    break
        if not ok:
            continue
        va = ranges[a][0]
        vb = ranges[b][0]
        sa = state[va:va + t]
        sb = state[vb:vb + t]
        if sa == sb:
            for i in refs:
                x = sa[i]
                if x is not None and (a <= x < a_end or b <= x < b_end):
                    ok = False
                    break
        else:
            mapped = list(sa)
            for i in refs:
                x = mapped[i]
                if x is not None:
                    if a <= x < a_end:
                        mapped[i] = x - a + b
                    elif b <= x < b_end:
                        mapped[i] = x - b + a
            ok = tuple(mapped) == sb
        if ok:
            out.append(cached_member_swap(canon, a, b))


def swap_fixes(canon: "Canonicalizer", gi: int, a: int, b: int, state: tuple, inc: dict) -> bool:
    """Does the swap of members a and b of instance gi fix the state? (as `fixes`)"""
    if not canon._aligned[gi]:
        incoming = IncomingList(inc)
        return fixes(member_swap(canon.st, a, b), state, incoming, canon.var_index, canon.var_obj,
                      canon.var_prop, canon.is_ref, canon.own_vars)
    s = len(canon.st.layout[a])
    a_end, b_end = a + s, b + s
    var_obj = canon.var_obj
    for first in (a, b):
        for x in range(first, first + s):
            vs = inc.get(x)
            if vs:
                for v in vs:
                    src = var_obj[v]
                    if not (a <= src < a_end or b <= src < b_end):
                        return False
    va, va_end = canon._var_range[a]
    vb = canon._var_range[b][0]
    sa = state[va:va_end]
    sb = state[vb:vb + (va_end - va)]
    refs = canon._ref_pos[a]
    if sa == sb:
        for i in refs:
            x = sa[i]
            if x is not None and (a <= x < a_end or b <= x < b_end):
                return False
        return True
    mapped = list(sa)
    for i in refs:
        x = mapped[i]
        if x is not None:
            if a <= x < a_end:
                mapped[i] = x - a + b
            elif b <= x < b_end:
                mapped[i] = x - b + a
    return tuple(mapped) == sb
