"""Canonical states: colour refinement and the canonical permutation of a state.

Colour refinement (1-dimensional Weisfeiler-Leman) over the objects, where an
object's colour combines its role in the tree, its own values (references by the
colour of their target), the references into it and its children's colours.
Members of each group instance are then placed in colour order; ties between
members linked to other objects are broken by individualisation and refinement;
other ties keep the index order. The result is the image of the state under a
real permutation (always sound); symmetric states usually, not always, get the
same image. `perm[o]` is the object o is mapped to.
"""

from __future__ import annotations

from operator import itemgetter

from ...ir.model import Program
from ..structure import Structure
from . import cells as _cells
from .cells import Cells, rerank
from .permutations import permute_state, same_shape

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
        self.permutable = tuple(same_shape(program, self.st, g.members) for g in self.st.instances)
        self.var_index = program._var_index
        self._memo: dict = {}
        self.memo_size = memo_size
        self._setup()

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
        self._role_labels = tuple(c * _cells.WIDTH + _cells.HALF for c in rc)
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
        role_cells = Cells(list(self._role_labels))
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

    def _refined(self, state: tuple, inc: dict, start=None) -> "Cells":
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
            rank = {c: i * _cells.WIDTH + _cells.HALF for i, c in enumerate(values)}
            colour = [rank[c] for c in start]
            work = range(n)
        if start is None:
            cells = Cells(colour, dict(self._role_members), dict(self._role_bounds))
        else:
            cells = Cells(colour)
        cells.stable = self._refine(state, inc, cells, work, self.rounds, start is None)
        return cells

    def _dense(self, cells: "Cells") -> list[int]:
        out = [0] * self._n
        members = cells.members
        for i, label in enumerate(sorted(members)):
            for o in members[label]:
                out[o] = i
        return out

    def _refine(self, state: tuple, inc: dict, cells: "Cells", work, rounds: int, roles: bool = False) -> bool:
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
                colour = self.colours(state, rerank(start), incoming)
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


def _getter(indices):
    return itemgetter(*indices)
