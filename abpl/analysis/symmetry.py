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

Cost: the refinement works on cells with a worklist (Canonicalizer's docstring);
`reference_colours` is the plain definition, and the differential tests
(tests/test_symmetry_perf_differential.py) check that colours, permutations,
images and state swaps are the definitions' exactly.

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
    """Maps states to canonical symmetric images (a pure function of the state).

    Implementation (same results as the plain definitions, see `reference_colours`):
    the refinement keeps *cells* (the colour classes) labelled by integers that are
    spaced apart, so a cell can split without renumbering the others; the labels are
    always in the order of the reference colours, which is all a signature comparison
    needs. Each round recomputes signatures only for objects next to an object whose
    label changed (a worklist): the other members of a cell still share one signature.
    When a cell splits, its largest part keeps the label (its members did not change).
    The first round from the roles starts from the objects whose values or incoming
    references differ from a fixed per-role baseline. Individualisation splits cells of
    the current (stable) colouring and refines from the objects next to the split ones.
    """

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
        self._setup()

    def _same_shape(self, members) -> bool:
        shapes = {tuple((self.st.role[x], self.program.objects[x].type) for x in self.st.layout[m]) for m in members}
        return len(shapes) == 1

    # -- static tables of the fast paths
    def _setup(self) -> None:
        st, program = self.st, self.program
        n, nv = len(program.objects), len(program.variables)
        is_ref, own_vars = self.is_ref, self.own_vars
        self._n = n
        self._parent = tuple(-1 if s is None else s[0] for s in st.slot)
        self._ref_vars = tuple(v for v in range(nv) if is_ref[v])
        self._bool_vars = tuple(v for v in range(nv) if not is_ref[v])
        self._own_refs = tuple(tuple(v for v in own_vars[o] if is_ref[v]) for o in range(n))
        rc = self.role_colour
        # per role: the same properties and the same children roles for every member, so that
        # the members whose values are at the baseline share one first-round signature
        rep: dict[int, int] = {}
        always = []
        uniform: dict[int, bool] = {}
        static = []
        for o in range(n):
            s = (tuple(self.var_prop[v] for v in own_vars[o]),
                 tuple(rc[c] for c in self.fixed_children[o]),
                 tuple(tuple(sorted(rc[m] for m in g)) for g in self.group_children[o]))
            static.append(s)
            r = rep.setdefault(rc[o], o)
            if static[r] != s:
                uniform[rc[o]] = False
        for o in range(n):
            if not uniform.get(rc[o], True):
                always.append(o)
        self._always = frozenset(always)
        init = program.initial_state()
        base = [None] * nv
        for o in range(n):
            r = rep[rc[o]]
            if len(own_vars[r]) == len(own_vars[o]):
                for v, w in zip(own_vars[o], own_vars[r]):
                    if not is_ref[v]:
                        base[v] = init[w]
        self._base_bools = tuple(base[v] for v in self._bool_vars)
        # the role colouring as cells: spaced labels and their intervals
        self._role_labels = tuple(c * _WIDTH + _HALF for c in rc)
        # objects and variables of a subtree are contiguous ranges (depth-first numbering)?
        self._contiguous = all(st.layout[m] == tuple(range(m, m + len(st.layout[m]))) for m in range(n))
        var_ranges = []
        if self._contiguous:
            for m in range(n):
                vs = [v for x in st.layout[m] for v in own_vars[x]]
                if vs and vs != list(range(vs[0], vs[0] + len(vs))):
                    self._contiguous = False
                    break
                var_ranges.append((vs[0], vs[0] + len(vs)) if vs else (0, 0))
        self._var_range = tuple(var_ranges)
        # per permutable instance: members' subtrees aligned variable by variable?
        self._aligned = []
        for gi, g in enumerate(st.instances):
            ok = self._contiguous and self.permutable[gi]
            if ok:
                shapes = set()
                for m in g.members:
                    shapes.add(tuple((self.var_obj[v] - m, self.var_prop[v], is_ref[v])
                                     for v in range(*self._var_range[m])))
                ok = len(shapes) == 1
            self._aligned.append(ok)
        self._ref_pos = tuple(
            tuple(i for i, v in enumerate(range(*self._var_range[m])) if is_ref[v]) if self._contiguous else ()
            for m in range(n)) if self._contiguous else ()
        self._inst_objects = tuple(frozenset(x for m in g.members for x in st.layout[m]) for g in st.instances)
        inst_index = {(g.owner, g.name): i for i, g in enumerate(st.instances)}
        self._group_slots = tuple(tuple((name, inst_index[(o, name)]) for name in st.groups[o]) for o in range(n))
        self._fixed_slots = tuple(tuple(st.fixed[o].items()) for o in range(n))
        # same properties in the same order for every object of a role: the fast image
        self._same_props = all(static[rep[rc[o]]][0] == static[o][0] for o in range(n))
        self._swaps: dict = {}
        # per instance: its members' subtrees as one range of objects, and their reference variables
        spans = []
        for g in st.instances:
            objs = sorted(x for m in g.members for x in st.layout[m])
            if objs and objs == list(range(objs[0], objs[0] + len(objs))):
                spans.append((objs[0], objs[0] + len(objs),
                              tuple(v for x in objs for v in own_vars[x] if is_ref[v])))
            else:
                spans.append(None)
        self._inst_span = tuple(spans)
        self._ascending = all(list(g.members) == sorted(g.members) for g in st.instances)  # ties: index order
        # subtrees without groups (fixed sub-objects only): placed as a whole range
        has_groups = [bool(st.groups[o]) for o in range(n)]
        for o in reversed(range(n)):
            if not has_groups[o] and any(has_groups[c] for c in self.fixed_children[o]):
                has_groups[o] = True
        self._flat = tuple(self._contiguous and not has_groups[o] for o in range(n))
        self._size = tuple(len(st.layout[o]) for o in range(n))
        # the same child slots in the same order for every object of a role: place by position
        slot_names = {}
        self._aligned_slots = True
        for o in range(n):
            names = (tuple(st.fixed[o]), tuple(st.groups[o]))
            if slot_names.setdefault(rc[o], names) != names:
                self._aligned_slots = False
        self._sig_plan = tuple((own_vars[o], all(is_ref[v] for v in own_vars[o]), self.fixed_children[o],
                                self.group_children[o]) for o in range(n))
        labels = self._role_labels
        self._static1 = tuple((tuple(labels[c] for c in self.fixed_children[o]),
                               tuple(tuple(sorted(labels[m] for m in g)) for g in self.group_children[o]))
                              for o in range(n))
        self._pair1 = tuple((self.var_prop[v], labels[self.var_obj[v]]) for v in range(nv))
        role_cells = _Cells(list(self._role_labels))
        self._role_members = role_cells.members
        self._role_bounds = role_cells.bounds

    # -- colours
    def colours(self, state: tuple, start: list[int] | None = None, incoming=None, prep=None) -> list[int]:
        """Colour refinement from `start` (default: the roles) to a stable colouring.

        Same result as `reference_colours` (the plain definition, kept for the
        differential tests), computed on cells (see the class docstring)."""
        if self.rounds <= 0:
            return list(self.role_colour if start is None else start)
        inc = prep if prep is not None else self._prepare(state, incoming)
        cells = self._refined(state, inc, start)
        return self._dense(cells)

    def _prepare(self, state: tuple, incoming=None) -> dict:
        """Per state: the references into each object, {object: [variables]} (referenced
        objects only)."""
        if incoming is not None:
            return {o: list(vs) for o, vs in enumerate(incoming) if vs}
        inc: dict = {}
        for v in self._ref_vars:
            x = state[v]
            if x is not None:
                lst = inc.get(x)
                if lst is None:
                    inc[x] = [v]
                else:
                    lst.append(v)
        return inc

    def _refined(self, state: tuple, inc: dict, start=None) -> "_Cells":
        """The cells after refinement from `start` (default: the roles)."""
        n = self._n
        if start is None:
            colour = list(self._role_labels)
            # first round: only objects off the baseline can have another signature than
            # the other members of their role
            work = set(self._always)
            for x, vs in inc.items():
                work.add(x)
                for v in vs:
                    work.add(self.var_obj[v])
            bools = self._bool_vars
            if bools:
                base = self._base_bools
                if len(bools) == 1:
                    if state[bools[0]] is not base[0]:
                        work.add(self.var_obj[bools[0]])
                else:
                    vals = _getter(bools)(state)
                    if vals != base:
                        var_obj = self.var_obj
                        for v, x, b in zip(bools, vals, base):
                            if x is not b:
                                work.add(var_obj[v])
        else:
            values = sorted(set(start))
            rank = {c: i * _WIDTH + _HALF for i, c in enumerate(values)}
            colour = [rank[c] for c in start]
            work = range(n)
        if start is None:
            cells = _Cells(colour, dict(self._role_members), dict(self._role_bounds))
        else:
            cells = _Cells(colour)
        cells.stable = self._refine(state, inc, cells, work, self.rounds, start is None)
        return cells

    def _dense(self, cells: "_Cells") -> list[int]:
        out = [0] * self._n
        members = cells.members
        for i, label in enumerate(sorted(members)):
            for o in members[label]:
                out[o] = i
        return out

    def _refine(self, state: tuple, inc: dict, cells: "_Cells", work, rounds: int, roles: bool = False) -> bool:
        """Up to `rounds` synchronous refinement rounds; `work`: the objects that may have
        another signature than the other members of their cell. True when stable.
        `roles`: the cells are the roles' (the first round's signatures read static parts)."""
        colour = cells.colour
        members = cells.members
        var_prop, var_obj = self.var_prop, self.var_obj
        plans = self._sig_plan

        def own_codes(ov, all_ref) -> tuple:  # an object's values, references by colour
            if not ov:
                return ()
            if all_ref:
                return tuple([NONE_CODE if (x := state[v]) is None else colour[x] for v in ov])
            return tuple([NONE_CODE if (x := state[v]) is None else TRUE_CODE if x is True
                          else FALSE_CODE if x is False else colour[x] for v in ov])

        def signature(o):
            ov, all_ref, fc, gc = plans[o]
            own = own_codes(ov, all_ref)
            io = inc.get(o)
            if io:
                if len(io) == 1:
                    v = io[0]
                    io = ((var_prop[v], colour[var_obj[v]]),)
                else:
                    io = tuple(sorted([(var_prop[v], colour[var_obj[v]]) for v in io]))
            else:
                io = ()
            return (own, io,
                    tuple([colour[c] for c in fc]) if fc else (),
                    tuple([tuple(sorted([colour[m] for m in g])) for g in gc]) if gc else ())

        static1, pair1 = self._static1, self._pair1

        def signature1(o):  # `signature` while the colouring is the roles'
            ov, all_ref, fc, gc = plans[o]
            own = own_codes(ov, all_ref)
            io = inc.get(o)
            if io:
                io = (pair1[io[0]],) if len(io) == 1 else tuple(sorted([pair1[v] for v in io]))
            else:
                io = ()
            return (own, io) + static1[o]

        general = signature
        if roles:
            signature = signature1
        for _ in range(rounds):
            if not work:
                return True
            touched: dict = {}
            for o in work:
                label = colour[o]
                t = touched.get(label)
                if t is None:
                    if len(members[label]) > 1:
                        touched[label] = [o]
                else:
                    t.append(o)
            splits = []
            for label, objs in touched.items():
                cell = members[label]
                if len(objs) == 1 and len(cell) == 2:  # a pair: same signature or apart
                    o = objs[0]
                    r = cell[1] if cell[0] == o else cell[0]
                    s, t = signature(o), signature(r)
                    if s != t:
                        splits.append((label, [[o], [r]] if s < t else [[r], [o]]))
                    continue
                parts: dict = {}
                for o in objs:
                    s = signature(o)
                    p = parts.get(s)
                    if p is None:
                        parts[s] = [o]
                    else:
                        p.append(o)
                if len(objs) < len(cell):
                    for r in cell:
                        if r not in work:
                            break
                    s = signature(r)
                    if len(parts) == 1 and s in parts:
                        continue  # the cell does not split
                    rest = [o for o in cell if o not in work]
                    p = parts.get(s)
                    if p is None:
                        parts[s] = rest
                    else:
                        p.extend(rest)
                if len(parts) > 1:
                    splits.append((label, [parts[s] for s in sorted(parts)]))
            if not splits:
                return True
            changed = cells.split(splits)
            work = self._neighbours(state, inc, changed)
            signature = general
        return False

    def _neighbours(self, state: tuple, inc: dict, changed) -> set:
        """The objects whose signature reads the colour of a changed object."""
        parent, var_obj, own_refs = self._parent, self.var_obj, self._own_refs
        out = {parent[x] for x in changed}
        out.discard(-1)
        add = out.add
        for x in changed:
            vs = inc.get(x)
            if vs:
                for v in vs:
                    add(var_obj[v])
            vs = own_refs[x]
            if vs:
                for v in vs:
                    t = state[v]
                    if t is not None:
                        add(t)
        return out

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
        return self._permutation(state, self._prepare(state))

    def _permutation(self, state: tuple, inc: dict) -> tuple[int, ...]:
        st = self.st
        n = self._n
        if self.rounds <= 0:
            return self._permutation_plain(state, inc)
        cells = self._refined(state, inc)
        colour = cells.colour
        layout = st.layout
        orders: list = [None] * len(st.instances)
        for gi, g in enumerate(st.instances):
            members = g.members
            if not self.permutable[gi]:
                orders[gi] = members
                continue
            if len(members) < 2:
                orders[gi] = members
                continue
            order = sorted(members, key=colour.__getitem__ if self._ascending else lambda m: (colour[m], m))
            orders[gi] = order
            if len({colour[m] for m in members}) < len(members) and self._instance_linked(gi, state, inc):
                # individualise: the members (and their subtrees) apart, in this order
                by_cell: dict = {}
                count: dict = {}
                inside = set()
                for pos, m in enumerate(order, 1):
                    sub = layout[m]
                    inside.update(sub)
                    for x in sub:
                        label = colour[x]
                        d = by_cell.get(label)
                        if d is None:
                            by_cell[label] = {pos: [x]}
                            count[label] = 1
                        else:
                            count[label] += 1
                            p = d.get(pos)
                            if p is None:
                                d[pos] = [x]
                            else:
                                p.append(x)
                splits = []
                cell_members = cells.members
                for label, parts in by_cell.items():
                    cell = cell_members[label]
                    if count[label] < len(cell):
                        parts[0] = [o for o in cell if o not in inside]
                    elif len(parts) == 1:
                        continue
                    # parts were added in position order; 0 (the others) goes first
                    splits.append((label, [parts[k] for k in sorted(parts)]))
                changed = cells.split(splits)
                work = self._neighbours(state, inc, changed) if cells.stable else range(n)
                cells.stable = self._refine(state, inc, cells, work, self.rounds)
        return self._place(orders)

    def _permutation_plain(self, state: tuple, inc: dict) -> tuple[int, ...]:
        """`rounds` <= 0: the colouring is the start colouring (as the definition)."""
        incoming = [inc.get(o, []) for o in range(self._n)]
        st = self.st
        colour = self.colours(state, None, incoming)
        orders: list = [None] * len(st.instances)
        for gi, g in enumerate(st.instances):
            members = g.members
            if not self.permutable[gi]:
                orders[gi] = members
                continue
            order = sorted(members, key=lambda m: (colour[m], m))
            orders[gi] = order
            tied = any(colour[a] == colour[b] for a, b in zip(order, order[1:]))
            if tied and any(self._linked(m, state, inc) for m in members):
                start = [c * (len(members) + 1) for c in colour]
                for pos, m in enumerate(order):
                    start[m] += pos + 1
                    for x in st.layout[m][1:]:
                        start[x] += pos + 1
                colour = self.colours(state, _rerank(start), incoming)
        return self._place(orders)

    def _place(self, orders) -> tuple[int, ...]:
        perm = list(range(self._n))
        if self._aligned_slots:
            fixed_children, group_children, slots = self.fixed_children, self.group_children, self._group_slots
            srcs, tgts = [0], [0]
            i = 0
            flat, size = self._flat, self._size
            while i < len(srcs):
                src, tgt = srcs[i], tgts[i]
                i += 1
                if flat[src]:
                    k = size[src]
                    if k == 1:
                        perm[src] = tgt
                    else:
                        perm[src:src + k] = range(tgt, tgt + k)
                    continue
                perm[src] = tgt
                fc = fixed_children[src]
                if fc:
                    srcs.extend(fc)
                    tgts.extend(fixed_children[tgt])
                for (_, gi), targets in zip(slots[src], group_children[tgt]):
                    srcs.extend(orders[gi])
                    tgts.extend(targets)
            return tuple(perm)
        st = self.st
        fixed_slots, group_slots, fixed, groups = self._fixed_slots, self._group_slots, st.fixed, st.groups
        stack = [(0, 0)]
        pop, push = stack.pop, stack.append
        while stack:
            src, tgt = pop()
            perm[src] = tgt
            for name, child in fixed_slots[src]:
                push((child, fixed[tgt][name]))
            for name, gi in group_slots[src]:
                targets = groups[tgt][name]
                for pos, m in enumerate(orders[gi]):
                    push((m, targets[pos]))
        return tuple(perm)

    def _instance_linked(self, gi: int, state: tuple, inc: dict) -> bool:
        """any(self._linked(m, ...) for m in the members of instance gi)."""
        span = self._inst_span[gi]
        if span is None:
            return any(self._linked(m, state, inc) for m in self.st.instances[gi].members)
        lo, hi, refs = span
        if len(inc) < hi - lo:
            for x in inc:
                if lo <= x < hi:
                    return True
        else:
            for x in range(lo, hi):
                if x in inc:
                    return True
        for v in refs:
            if state[v] is not None:
                return True
        return False

    def _linked(self, m: int, state: tuple, incoming) -> bool:
        """Is a member's subtree referenced from, or referring to, any object?
        `incoming`: the list of `incoming` or the dict of `_prepare`."""
        get = incoming.get if isinstance(incoming, dict) else (lambda x: incoming[x])
        if self._contiguous:
            for x in range(m, m + len(self.st.layout[m])):
                if get(x):
                    return True
            lo = self._var_range[m][0]
            for i in self._ref_pos[m]:
                if state[lo + i] is not None:
                    return True
            return False
        for x in self.st.layout[m]:
            if get(x):
                return True
            for v in self.own_vars[x]:
                if self.is_ref[v] and state[v] is not None:
                    return True
        return False

    # -- member swaps (state_swaps)
    def _member_swap(self, a: int, b: int) -> dict[int, int]:
        tau = self._swaps.get((a, b))
        if tau is None:
            tau = self._swaps[(a, b)] = member_swap(self.st, a, b)
        return dict(tau)

    def _class_swaps(self, gi: int, members: list[int], state: tuple, inc: dict, out: list) -> None:
        """The verified swaps of consecutive members (of one colour class of instance gi)."""
        if not self._aligned[gi]:
            for a, b in zip(members, members[1:]):
                if self._swap_fixes(gi, a, b, state, inc):
                    out.append(self._member_swap(a, b))
            return
        size = self._size[members[0]]
        ranges = self._var_range
        lo0, hi0 = ranges[members[0]]
        t = hi0 - lo0
        refs = self._ref_pos[members[0]]
        var_obj = self.var_obj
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
                out.append(self._member_swap(a, b))

    def _swap_fixes(self, gi: int, a: int, b: int, state: tuple, inc: dict) -> bool:
        """Does the swap of members a and b of instance gi fix the state? (as `_fixes`)"""
        if not self._aligned[gi]:
            incoming = _IncomingList(inc)
            return _fixes(member_swap(self.st, a, b), state, incoming, self.var_index, self.var_obj,
                          self.var_prop, self.is_ref, self.own_vars)
        s = len(self.st.layout[a])
        a_end, b_end = a + s, b + s
        var_obj = self.var_obj
        for first in (a, b):
            for x in range(first, first + s):
                vs = inc.get(x)
                if vs:
                    for v in vs:
                        src = var_obj[v]
                        if not (a <= src < a_end or b <= src < b_end):
                            return False
        va, va_end = self._var_range[a]
        vb = self._var_range[b][0]
        sa = state[va:va_end]
        sb = state[vb:vb + (va_end - va)]
        refs = self._ref_pos[a]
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

    def canonical(self, state: tuple) -> tuple[tuple, tuple[int, ...]]:
        """The canonical image and the permutation; memoised per state (a pure function of it)."""
        hit = self._memo.get(state)
        if hit is not None:
            return hit
        perm = self.permutation(state)
        out = (self._image(state, perm), perm)
        if len(self._memo) < self.memo_size:
            self._memo[state] = out
        return out

    def _image(self, state: tuple, perm) -> tuple:
        """`permute_state` with the tables of this canonicaliser."""
        if not self._same_props:
            return permute_state(self.program, state, perm, self.var_obj, self.var_prop, self.is_ref)
        own_vars = self.own_vars
        new = list(state)
        for o in [o for o, t in zip(range(self._n), perm) if o != t]:
            for v, w in zip(own_vars[o], own_vars[perm[o]]):
                new[w] = state[v]
        return tuple([perm[x] if r and x is not None else x for x, r in zip(new, self.is_ref)])


_WIDTH = 1 << 40  # spacing of the initial cell labels
_HALF = _WIDTH >> 1


def _getter(indices):
    from operator import itemgetter
    return itemgetter(*indices)


class _Cells:
    """A colouring as cells: `colour[o]` is the label of o's cell, `members[label]` its
    objects, `bounds[label]` the interval [lo, hi) the cell may use for its parts. Labels
    (and intervals) are in the order of the reference colours."""

    __slots__ = ("colour", "members", "bounds", "stable")

    def __init__(self, colour: list[int], members: dict | None = None, bounds: dict | None = None):
        self.colour = colour
        self.stable = True
        if members is not None:  # (the lists are never changed in place)
            self.members, self.bounds = members, bounds
            return
        members = {}
        for o, label in enumerate(colour):
            m = members.get(label)
            if m is None:
                members[label] = [o]
            else:
                m.append(o)
        self.members = members
        self.bounds = {label: (label - _HALF, label + _HALF) for label in members}
        self.stable = True

    def split(self, splits) -> list[int]:
        """Replace cells by their parts: splits = [(label, [part, ...] in order)]. The
        largest part keeps the label; the objects that got a new label are returned."""
        plans = []
        for label, parts in splits:
            plan = self._plan(label, parts)
            if plan is None:
                self._respace()
                return self.split([(self.colour[parts[0][0]], parts) for _, parts in splits])
            plans.append(plan)
        colour, members, bounds = self.colour, self.members, self.bounds
        changed: list[int] = []
        for label, parts, keep, intervals in plans:
            for i, part in enumerate(parts):
                lo, hi = intervals[i]
                if i == keep:
                    members[label] = part
                    bounds[label] = (lo, hi)
                    continue
                new = (lo + hi) >> 1
                members[new] = part
                bounds[new] = (lo, hi)
                for o in part:
                    colour[o] = new
                changed.extend(part)
        return changed

    def _plan(self, label: int, parts):
        lo, hi = self.bounds[label]
        k = len(parts)
        if k == 2:
            if len(parts[0]) >= len(parts[1]):  # keep the first: (label, hi) for the second
                if hi - label < 2:
                    return None
                mid = (label + 1 + hi) >> 1
                return label, parts, 0, ((lo, mid), (mid, hi))
            if label - lo < 1:
                return None
            mid = (lo + label + 1) >> 1
            if mid > label:
                mid = label
            return label, parts, 1, ((lo, mid), (mid, hi))
        keep, best = 0, -1
        for i, part in enumerate(parts):
            if len(part) > best:
                keep, best = i, len(part)
        below, above = keep, k - 1 - keep
        # [lo, label) in below+1 pieces (the last one is the kept part's), likewise (label, hi)
        wb = (label - lo) // (below + 1) if below else 0
        wa = (hi - label - 1) // (above + 1) if above else 0
        if (below and wb < 1) or (above and wa < 1):
            return None
        intervals = []
        for i in range(below):
            intervals.append((lo + i * wb, lo + (i + 1) * wb))
        k_lo = lo + below * wb
        k_hi = label + 1 + wa if above else hi
        intervals.append((k_lo, k_hi))
        for i in range(above):
            a = k_hi + i * wa
            intervals.append((a, a + wa if i < above - 1 else hi))
        return label, parts, keep, intervals

    def _respace(self) -> None:
        """Fresh, evenly spaced labels in the same order."""
        colour = self.colour
        members: dict = {}
        bounds: dict = {}
        width = max(_WIDTH, 4 * (len(colour) + 1))  # room for any split of one cell
        half = width >> 1
        for i, label in enumerate(sorted(self.members)):
            new = i * width + half
            objs = self.members[label]
            members[new] = objs
            bounds[new] = (new - half, new + half)
            for o in objs:
                colour[o] = new
        self.members.clear()  # in place: callers hold these dicts
        self.members.update(members)
        self.bounds.clear()
        self.bounds.update(bounds)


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
                canon._class_swaps(gi, members, state, inc, out)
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


class _IncomingList:
    """`incoming[x]` over the dict of `Canonicalizer._prepare`."""

    __slots__ = ("inc",)

    def __init__(self, inc: dict):
        self.inc = inc

    def __getitem__(self, x: int):
        return self.inc.get(x, ())
