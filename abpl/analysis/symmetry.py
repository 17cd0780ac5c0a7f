"""Group symmetry: which members are interchangeable, and canonical states.

Actions and goals never name a particular group member (indices in them are
symbolic, ABPL.md "Group semantics"), so every permutation of the members of
one group instance — carrying each member's sub-objects along, nested groups
included — maps the transition system and the goals onto themselves. Only
states tell members apart. Searching over one *canonical* representative per
set of symmetric states is therefore sound and keeps optimal plan lengths.

Canonicalisation: colour refinement (1-dimensional Weisfeiler-Leman) over the
objects, where an object's colour combines its role in the tree, its own
values (references by the colour of their target), the references into it and
its children's colours. Members of each group instance are then placed in
colour order; ties between members linked to other objects are broken by
individualisation and refinement; other ties keep the index order. The result is the image of the state
under a real permutation (always sound); symmetric states usually, not always,
get the same image. `perm[o]` is the object o is mapped to.

The analysis of the initial state reports (W0002) a member that an
initial-state assignment singles out: its colour differs from its siblings'.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..diagnostics import codes
from ..diagnostics.diagnostic import Diagnostic, Label
from ..diagnostics.span import Span
from ..ir.model import Program
from .structure import Structure

NONE_CODE, FALSE_CODE, TRUE_CODE = -1, -2, -3


def _code_value(v, colour) -> int:
    if v is None:
        return NONE_CODE
    if v is True:
        return TRUE_CODE
    if v is False:
        return FALSE_CODE
    return colour[v]


class Canonicalizer:
    """Maps states to canonical symmetric images (a pure function of the state)."""

    def __init__(self, program: Program, structure: Structure | None = None, rounds: int = 8,
                 memo_size: int = 200_000):
        self.program = program
        self.st = structure or Structure.of(program)
        self.rounds = rounds
        roles: dict = {}
        self.role_colour = tuple(roles.setdefault((self.st.role[o.id], o.type), len(roles))
                                 for o in program.objects)
        self.var_obj = tuple(v.object for v in program.variables)
        self.var_prop = tuple(v.prop for v in program.variables)
        self.is_ref = tuple(not v.type.is_bool for v in program.variables)
        self.own_vars = tuple(tuple(v for _, v in vs) for vs in self.st.vars_of)
        n = len(program.objects)
        self.fixed_children = tuple(tuple(self.st.fixed[o].values()) for o in range(n))
        self.group_children = tuple(tuple(self.st.groups[o].values()) for o in range(n))
        # a group instance can be permuted only if its members have the same shape
        self.permutable = tuple(self._same_shape(g.members) for g in self.st.instances)
        self.var_index = program._var_index
        self._memo: dict = {}
        self.memo_size = memo_size

    def _same_shape(self, members) -> bool:
        shapes = {tuple((self.st.role[x], self.program.objects[x].type) for x in self.st.layout[m]) for m in members}
        return len(shapes) == 1

    # -- colours
    def colours(self, state: tuple, start: list[int] | None = None, incoming=None, prep=None) -> list[int]:
        """Colour refinement from `start` (default: the roles) to a stable colouring.

        Same result as `reference_colours` (the plain definition, kept for the
        differential tests); the parts of a signature that do not depend on the
        colouring (boolean and unset values) are computed once per state (`prep`)."""
        n = len(self.program.objects)
        colour = list(self.role_colour if start is None else start)
        if prep is None:
            prep = self._prepare(state, self.incoming(state) if incoming is None else incoming)
        own_fixed, own_spec, inc = prep
        fixed_children, group_children = self.fixed_children, self.group_children
        count = len(set(colour))
        for _ in range(self.rounds):
            sigs = []
            append = sigs.append
            for o in range(n):
                own = own_fixed[o]
                if own is None:
                    own = tuple(colour[x] if d else x for d, x in own_spec[o])
                io = inc[o]
                append((
                    colour[o],
                    own,
                    tuple(sorted([(p, colour[x]) for p, x in io])) if io else (),
                    tuple([colour[c] for c in fixed_children[o]]),
                    tuple([tuple(sorted([colour[m] for m in g])) for g in group_children[o]]),
                ))
            rank = {s: i for i, s in enumerate(sorted(set(sigs)))}
            colour = [rank[s] for s in sigs]
            new_count = len(rank)
            if new_count == count:
                break
            count = new_count
        return colour

    def _prepare(self, state: tuple, incoming) -> tuple:
        """Per state: each object's value codes (None when a reference needs a colour), the
        value specs, and the references into it as (property, source object)."""
        n = len(self.program.objects)
        var_prop, var_obj = self.var_prop, self.var_obj
        own_fixed: list = []
        own_spec: list = []
        for o in range(n):
            spec = []
            dynamic = False
            for v in self.own_vars[o]:
                x = state[v]
                if x is None:
                    spec.append((False, NONE_CODE))
                elif x is True:
                    spec.append((False, TRUE_CODE))
                elif x is False:
                    spec.append((False, FALSE_CODE))
                else:
                    spec.append((True, x))
                    dynamic = True
            own_spec.append(tuple(spec))
            own_fixed.append(None if dynamic else tuple(c for _, c in spec))
        inc = [tuple((var_prop[v], var_obj[v]) for v in incoming[o]) for o in range(n)]
        return own_fixed, own_spec, inc

    def reference_colours(self, state: tuple, start: list[int] | None = None, incoming=None) -> list[int]:
        """Colour refinement as defined (the reference for `colours`)."""
        n = len(self.program.objects)
        colour = list(self.role_colour if start is None else start)
        if incoming is None:
            incoming = self.incoming(state)
        count = len(set(colour))
        for _ in range(self.rounds):
            sigs = []
            for o in range(n):
                sigs.append((
                    colour[o],
                    tuple(_code_value(state[v], colour) for v in self.own_vars[o]),
                    tuple(sorted((self.var_prop[v], colour[self.var_obj[v]]) for v in incoming[o])),
                    tuple(colour[c] for c in self.fixed_children[o]),
                    tuple(tuple(sorted(colour[m] for m in g)) for g in self.group_children[o]),
                ))
            rank = {s: i for i, s in enumerate(sorted(set(sigs)))}
            colour = [rank[s] for s in sigs]
            new_count = len(rank)
            if new_count == count:
                break
            count = new_count
        return colour

    def incoming(self, state: tuple) -> list[list[int]]:
        incoming: list[list] = [[] for _ in range(len(self.program.objects))]
        for var, val in enumerate(state):
            if self.is_ref[var] and val is not None:
                incoming[val].append(var)
        return incoming

    # -- permutations
    def permutation(self, state: tuple) -> tuple[int, ...]:
        """Members of each group instance in colour order; a tie between members that are
        linked to other objects is broken by individualising them in index order and
        refining again (individualisation-refinement), so that symmetric states agree."""
        incoming = self.incoming(state)
        prep = self._prepare(state, incoming)
        colour = self.colours(state, None, incoming, prep)
        st = self.st
        orders: dict[int, list[int]] = {}
        for gi, g in enumerate(st.instances):
            members = g.members
            if not self.permutable[gi]:
                orders[gi] = list(members)
                continue
            order = sorted(members, key=lambda m: (colour[m], m))
            orders[gi] = order
            tied = any(colour[a] == colour[b] for a, b in zip(order, order[1:]))
            if tied and any(self._linked(m, state, incoming) for m in members):
                start = [c * (len(members) + 1) for c in colour]
                for pos, m in enumerate(order):
                    start[m] += pos + 1
                    for x in st.layout[m][1:]:
                        start[x] += pos + 1
                colour = self.colours(state, _rerank(start), incoming, prep)
        n = len(self.program.objects)
        perm = list(range(n))
        inst_index = {(g.owner, g.name): i for i, g in enumerate(st.instances)}

        def place(src: int, tgt: int) -> None:
            perm[src] = tgt
            for name, child in st.fixed[src].items():
                place(child, st.fixed[tgt][name])
            for name, targets in st.groups[tgt].items():
                for pos, m in enumerate(orders[inst_index[(src, name)]]):
                    place(m, targets[pos])

        place(0, 0)
        return tuple(perm)

    def _linked(self, m: int, state: tuple, incoming) -> bool:
        for x in self.st.layout[m]:
            if incoming[x]:
                return True
            for v in self.own_vars[x]:
                if self.is_ref[v] and state[v] is not None:
                    return True
        return False

    def canonical(self, state: tuple) -> tuple[tuple, tuple[int, ...]]:
        """The canonical image and the permutation; memoised per state (a pure function of it)."""
        hit = self._memo.get(state)
        if hit is not None:
            return hit
        perm = self.permutation(state)
        out = (permute_state(self.program, state, perm, self.var_obj, self.var_prop, self.is_ref), perm)
        if len(self._memo) < self.memo_size:
            self._memo[state] = out
        return out


def _rerank(values: list[int]) -> list[int]:
    rank = {v: i for i, v in enumerate(sorted(set(values)))}
    return [rank[v] for v in values]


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


# ----------------------------------------------------------------- the analysis
@dataclass(frozen=True)
class GroupSymmetry:
    owner: str  # path of the owner ("" for the top level)
    name: str
    members: tuple[int, ...]
    classes: tuple[tuple[int, ...], ...]  # members interchangeable in the initial state
    permutable: bool

    @property
    def text(self) -> str:
        return f"{self.owner}.{self.name}" if self.owner else self.name


@dataclass(frozen=True)
class SymmetryInfo:
    groups: tuple[GroupSymmetry, ...]
    diagnostics: tuple[Diagnostic, ...]

    def interchangeable(self, a: int, b: int) -> bool:
        return any(a in c and b in c for g in self.groups for c in g.classes)


def analyse(program: Program) -> SymmetryInfo:
    canon = Canonicalizer(program)
    init = program.initial_state()
    colour = canon.colours(init)
    groups, diags = [], []
    for gi, g in enumerate(canon.st.instances):
        by_colour: dict[int, list[int]] = {}
        for m in g.members:
            by_colour.setdefault(colour[m], []).append(m)
        classes = tuple(tuple(c) for c in sorted(by_colour.values()))
        owner_path = program.objects[g.owner].path
        gs = GroupSymmetry(owner_path, g.name, g.members, classes, canon.permutable[gi])
        groups.append(gs)
        if len(classes) > 1:
            diags.extend(_singled_out(program, canon, gs, init))
    diags.sort(key=lambda d: d.sort_key())
    return SymmetryInfo(tuple(groups), tuple(diags))


def _singled_out(program: Program, canon: Canonicalizer, gs: GroupSymmetry, init: tuple) -> list[Diagnostic]:
    """One warning per member outside the largest class, at the assignment that sets it apart."""
    largest = max(gs.classes, key=lambda c: (len(c), -c[0]))
    ref = largest[0]
    out = []
    ref_layout = canon.st.layout[ref]
    for cls in gs.classes:
        if cls is largest:
            continue
        for m in cls:
            var, other = _differing_var(program, canon, m, ref, ref_layout, init)
            sv = program.variables[var] if var is not None else None
            span = (sv.initial_span if sv is not None and sv.initial_span is not None else None) \
                or (other.initial_span if other is not None and other.initial_span is not None else None) \
                or program.objects[m].span or _fallback_span(program)
            path = program.objects[m].path
            what = f"`{sv.name}`" if sv is not None else "a reference to it"
            msg = (f"`{path}` is no longer interchangeable with the other members of `{gs.text}`: "
                   f"the initial state singles it out ({what})")
            siblings = ", ".join(program.objects[x].path for x in largest[:4])
            out.append(Diagnostic(
                codes.SYMMETRY_BROKEN, msg, Label(span, "literal index breaks the group's symmetry"),
                notes=(f"it differs from {siblings}{', …' if len(largest) > 4 else ''}; the planner "
                       f"treats it separately",),
                help="set the same initial value for every member (in the group body) if they are interchangeable"))
    return out


def _differing_var(program: Program, canon: Canonicalizer, m: int, ref: int, ref_layout, init):
    for a, b in zip(canon.st.layout[m], ref_layout):
        for (pa, va), (_, vb) in zip(canon.st.vars_of[a], canon.st.vars_of[b]):
            x, y = init[va], init[vb]
            if (x is None) != (y is None) or (isinstance(x, bool) and x != y):
                return va, program.variables[vb]
    # values look alike: something outside refers to this member (or a value differs by target)
    for v in program.variables:
        val = init[v.id]
        if not v.type.is_bool and val is not None and val in canon.st.layout[m]:
            return v.id, None
    for a, b in zip(canon.st.layout[m], ref_layout):
        for (_, va), (_, vb) in zip(canon.st.vars_of[a], canon.st.vars_of[b]):
            if init[va] != init[vb]:
                return va, program.variables[vb]
    return None, None


def _fallback_span(program: Program) -> Span:
    f = program.files[0] if program.files else "<input>"
    return Span(f, 0, 0, 1, 1, 1, 1)


def generators(program: Program, structure: Structure | None = None) -> tuple[tuple[int, ...], ...]:
    """Object permutations generating the symmetry group: swap two neighbouring members of a
    group instance, carrying their sub-objects along."""
    canon = Canonicalizer(program, structure)
    st = canon.st
    n = len(program.objects)
    out = []
    for gi, g in enumerate(st.instances):
        if not canon.permutable[gi]:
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


# ------------------------------------------------- automorphisms of one state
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
    program = canon.program
    index = program._var_index
    var_obj, var_prop, is_ref = canon.var_obj, canon.var_prop, canon.is_ref
    incoming = canon.incoming(state)
    colour = None
    out = []
    for gi, g in enumerate(st.instances):
        if not canon.permutable[gi] or len(g.members) < 2:
            continue
        if relevant is not None and not any(x in relevant for m in g.members for x in st.layout[m]):
            continue
        if colour is None:
            colour = canon.colours(state, None, incoming)
        classes: dict[int, list[int]] = {}
        for m in g.members:
            classes.setdefault(colour[m], []).append(m)
        for members in classes.values():
            for a, b in zip(members, members[1:]):
                tau = member_swap(st, a, b)
                if _fixes(tau, state, incoming, index, var_obj, var_prop, is_ref, canon.own_vars):
                    out.append(tau)
    return out


def _fixes(tau, state, incoming, index, var_obj, var_prop, is_ref, own_vars) -> bool:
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
