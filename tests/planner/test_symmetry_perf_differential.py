"""The fast paths of analysis.symmetry against plain definitions: colour refinement (cells,
worklist, baseline first round), individualisation-refinement in `permutation`, the
canonical image and the verified member swaps of `state_swaps`. Every result must be
identical to the definition's, on walked states, on random assignments (references into
a member's own subtree, many references into one object) and with few rounds (the cap)."""

from __future__ import annotations

import random
import sys

import pytest

from planner_cases import DATA, ROOT, walk_states  # noqa: E402

for p in (str(ROOT), str(ROOT / "benchmarks")):
    if p not in sys.path:
        sys.path.insert(0, p)

from abpl.analysis.symmetry import (Canonicalizer, generators, invert, is_automorphism_of_tree,  # noqa: E402
                                    member_swap, permute_state, state_swaps)
from abpl.driver import compile_paths, compile_text  # noqa: E402
from abpl.planner.lazy import LazySpace  # noqa: E402
from planner import gripper_text, lack_text, shelf_text  # noqa: E402



def _programs():
    out = {
        "lack2": compile_text(lack_text(2), "lack2.abpl").program,
        "lack5": compile_text(lack_text(5, 3), "lack5.abpl").program,
        "gripper3": compile_text(gripper_text(3), "gripper3.abpl").program,
        "shelf3": compile_text(shelf_text(3), "shelf3.abpl").program,
    }
    paths = {"blueprint": ROOT / "examples" / "lack_table" / "blueprint.abpl",
             "lack_broken": DATA / "lack_broken.abpl", "gripper": DATA / "gripper.abpl"}
    for name, path in paths.items():
        if path.exists():
            r = compile_paths([str(path)])
            if r.ok:
                out[name] = r.program
    return out


PROGRAMS = _programs()


def walked(program, n=60, seed=0):
    """Reachable states along a seeded random walk (restarting at dead ends)."""
    space = LazySpace(program)
    return walk_states(program, lambda state: space.successors(state, symmetry=False), n=n, seed=seed)


def random_states(program, n=25, seed=0):
    """Arbitrary assignments from the variables' domains (not necessarily reachable)."""
    rng = random.Random(seed)
    doms = [program.domain(v) for v in program.variables]
    out = []
    for i in range(n):
        p_set = rng.random()  # sparse to dense
        out.append(tuple(rng.choice(d) if rng.random() < p_set else (None if None in d else d[0])
                         for d in doms))
    return out


def states_of(program, seed=0):
    states = walked(program, seed=seed) + random_states(program, seed=seed)
    rng = random.Random(seed + 1)
    gens = generators(program)
    if gens:  # symmetric images too
        for s in list(states[::4]):
            perm = tuple(range(len(program.objects)))
            for _ in range(6):
                g = rng.choice(gens)
                perm = tuple(g[x] for x in perm)
            states.append(permute_state(program, s, perm))
    return states


# ------------------------------------------------------------------ definitions
def reference_permutation(canon: Canonicalizer, state: tuple) -> tuple[int, ...]:
    """The canonical permutation as defined: `reference_colours`, then individualisation
    of tied linked groups by rescaled colours and a fresh refinement."""
    st = canon.st
    program = canon.program
    incoming = canon.incoming(state)
    colour = canon.reference_colours(state, None, incoming)

    def linked(m):
        return any(incoming[x] or any(canon.is_ref[v] and state[v] is not None for v in canon.own_vars[x])
                   for x in st.layout[m])

    orders = {}
    for gi, g in enumerate(st.instances):
        members = g.members
        if not canon.permutable[gi]:
            orders[gi] = list(members)
            continue
        order = sorted(members, key=lambda m: (colour[m], m))
        orders[gi] = order
        tied = any(colour[a] == colour[b] for a, b in zip(order, order[1:]))
        if tied and any(linked(m) for m in members):
            start = [c * (len(members) + 1) for c in colour]
            for pos, m in enumerate(order):
                for x in st.layout[m]:
                    start[x] += pos + 1
            ranks = {v: i for i, v in enumerate(sorted(set(start)))}
            colour = canon.reference_colours(state, [ranks[v] for v in start], incoming)
    n = len(program.objects)
    perm = list(range(n))
    inst_index = {(g.owner, g.name): i for i, g in enumerate(st.instances)}

    def place(src, tgt):
        perm[src] = tgt
        for name, child in st.fixed[src].items():
            place(child, st.fixed[tgt][name])
        for name, targets in st.groups[tgt].items():
            for pos, m in enumerate(orders[inst_index[(src, name)]]):
                place(m, targets[pos])

    place(0, 0)
    return tuple(perm)


def reference_state_swaps(canon: Canonicalizer, state: tuple, relevant=None):
    st = canon.st
    index = canon.program._var_index
    incoming = canon.incoming(state)
    colour = canon.reference_colours(state, None, incoming)
    out = []
    for gi, g in enumerate(st.instances):
        if not canon.permutable[gi] or len(g.members) < 2:
            continue
        if relevant is not None and not any(x in relevant for m in g.members for x in st.layout[m]):
            continue
        classes = {}
        for m in g.members:
            classes.setdefault(colour[m], []).append(m)
        for members in classes.values():
            for a, b in zip(members, members[1:]):
                tau = member_swap(st, a, b)
                ok = True
                for x, y in tau.items():
                    if any(canon.var_obj[v] not in tau for v in incoming[x]):
                        ok = False
                        break
                    for v in canon.own_vars[x]:
                        val = state[v]
                        if canon.is_ref[v] and val is not None:
                            val = tau.get(val, val)
                        if state[index[(y, canon.var_prop[v])]] != val:
                            ok = False
                            break
                    if not ok:
                        break
                if ok:
                    out.append(tau)
    return out


# ------------------------------------------------------------------------ tests
@pytest.mark.parametrize("name", sorted(PROGRAMS))
def test_colours_match_the_reference(name):
    program = PROGRAMS[name]
    canon = Canonicalizer(program)
    rng = random.Random(3)
    n = len(program.objects)
    for state in states_of(program, seed=1):
        assert canon.colours(state) == canon.reference_colours(state)
        assert canon.colours(state, None, canon.incoming(state)) == canon.reference_colours(state)
        start = [rng.randrange(4) * 7 for _ in range(n)]  # not dense, roles mixed
        assert canon.colours(state, start) == canon.reference_colours(state, start)
        start = list(canon.role_colour)
        start[rng.randrange(n)] += 1000
        assert canon.colours(state, start) == canon.reference_colours(state, start)


@pytest.mark.parametrize("rounds", [0, 1, 2, 3])
@pytest.mark.parametrize("name", ["lack5", "shelf3", "gripper3"])
def test_colours_with_few_rounds_match_the_reference(name, rounds):
    program = PROGRAMS[name]
    canon = Canonicalizer(program, rounds=rounds)
    for state in states_of(program, seed=2)[::2]:
        assert canon.colours(state) == canon.reference_colours(state)
        assert canon.permutation(state) == reference_permutation(canon, state)


@pytest.mark.parametrize("name", sorted(PROGRAMS))
def test_permutation_and_image_match_the_definition(name):
    program = PROGRAMS[name]
    canon = Canonicalizer(program, memo_size=0)
    for state in states_of(program, seed=4):
        perm = reference_permutation(canon, state)
        image, got = canon.canonical(state)
        assert got == perm
        assert is_automorphism_of_tree(program, perm)
        assert image == permute_state(program, state, perm)
        assert permute_state(program, image, invert(perm)) == state


@pytest.mark.parametrize("name", sorted(PROGRAMS))
def test_state_swaps_match_the_definition(name):
    program = PROGRAMS[name]
    canon = Canonicalizer(program)
    rng = random.Random(5)
    n = len(program.objects)
    for state in states_of(program, seed=6):
        assert state_swaps(canon, state) == reference_state_swaps(canon, state)
        relevant = {rng.randrange(n) for _ in range(3)}
        assert state_swaps(canon, state, relevant) == reference_state_swaps(canon, state, relevant)
        for tau in state_swaps(canon, state):
            perm = list(range(n))
            for x, y in tau.items():
                perm[x] = y
            assert permute_state(program, state, perm) == state


def test_large_lack_states_match_the_reference():
    """lack with 12 tables: states with partly assembled tables (pick up, attach, flip)."""
    program = compile_text(lack_text(12), "lack12.abpl").program
    canon = Canonicalizer(program, memo_size=0)
    states = walked(program, n=120, seed=8)
    for state in states[::6] + [states[-1]]:
        assert canon.colours(state) == canon.reference_colours(state)
        assert canon.canonical(state)[1] == reference_permutation(canon, state)
        assert state_swaps(canon, state) == reference_state_swaps(canon, state)


@pytest.mark.parametrize("name", ["lack5", "blueprint", "gripper3"])
def test_narrow_labels_force_respacing_with_the_same_results(name, monkeypatch):
    """Cells with almost no room between labels: splits respace the labels (same order)."""
    from abpl.analysis.symmetry import cells
    monkeypatch.setattr(cells, "WIDTH", 4)
    monkeypatch.setattr(cells, "HALF", 2)
    program = PROGRAMS.get(name) or PROGRAMS["lack5"]
    canon = Canonicalizer(program, memo_size=0)
    for state in states_of(program, seed=10)[::2]:
        assert canon.colours(state) == canon.reference_colours(state)
        assert canon.canonical(state)[1] == reference_permutation(canon, state)
        assert state_swaps(canon, state) == reference_state_swaps(canon, state)
