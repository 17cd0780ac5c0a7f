"""Blueprint group members <-> physical parts and holes, chosen so the recipe builds assembly.json
(ikeabot.sim.mapping, ikeabot.sim.correspondence; docs/sim.md, The simulator's modules)."""
from __future__ import annotations

import json

import pytest

from ikeabot.cli import main
from ikeabot.sim.correspondence import NoCorrespondence, Variable, choose
from ikeabot.sim.kit import KitError
from ikeabot.sim.mapping import build_mapping, final_pairs

from .helpers import DATA, ROOT, kit_of, kit_program, program_of

BENCH = DATA / "bench"


def _matings(kit) -> set:
    return {frozenset((tuple(a), tuple(b))) for a, b in kit.matings}


def _paths(program, m) -> dict:
    return {program.objects[s].path: hole for s, hole in m.spot_of.items()}


def test_the_bench_maps_each_trestle_to_its_own_place():
    """The recipe attaches trestle[1].top_hole[0] to top.hole[1]; the top's physical hole 1 is trestle_0's
    (assembly.json), so literally trestle_1 went into trestle_0's place. Mapped by the group symmetry,
    trestle[1]'s spots are the holes of trestle_1 and their top holes those trestle_1 mates."""
    program, kit = kit_program("bench"), kit_of("bench")
    m = build_mapping(program, kit)
    paths = _paths(program, m)
    assert program.objects[m.object_of["trestle_1"]].path == "trestle[1]"
    top_of_1 = {hole for a, b in kit.matings for x, y in ((a, b), (b, a))
                if x[0] == "top" and y[0] == "trestle_1" for hole in [x[1]]}
    assert top_of_1 == {2, 3}
    assert {paths[f"trestle[1].top_hole[{k}]"][0] for k in (0, 1)} == {"trestle_1"}
    assert {paths["top.hole[1]"][1], paths["top.hole[3]"][1]} == top_of_1  # the recipe's partners of trestle[1]
    matings = _matings(kit)
    for a, b in final_pairs(program):
        assert frozenset((m.spot_of[a], m.spot_of[b])) in matings, (program.objects[a].path, program.objects[b].path)
    # a bijection: every hole of the kit stands for one spot at most
    assert len(set(m.spot_of.values())) == len(m.spot_of)


def test_the_bench_screws_after_the_flip_are_the_builds_after_the_flip():
    """The search asks only that the final pairs be matings; the bench's result also keeps the build's
    phases (the recipe's two screws after the flip are the matings assembly.json fastens after the
    re-orientation, whose entries lie on the floor before it). Not searched for: pinned here."""
    program, kit = kit_program("bench"), kit_of("bench")
    m = build_mapping(program, kit)
    after = {frozenset((tuple(x["a"]), tuple(x["b"])))
             for x in json.loads((BENCH / "assembly.json").read_text())["build"]["fastened_after_reorientation"]}
    recipe_after = {("top.hole[2]", "trestle[0].top_hole[1]"), ("top.hole[3]", "trestle[1].top_hole[1]")}
    paths = _paths(program, m)
    assert {frozenset((paths[a], paths[b])) for a, b in recipe_after} == after


def test_the_lack_table_still_maps_literally():
    program, kit = kit_program("lack_table"), kit_of("lack_table")
    m = build_mapping(program, kit)
    literal = build_mapping(kit_program("lack_table", recipe=False), kit)  # no steps, no pairs: literal
    assert m == literal
    assert program.objects[m.spot_at[("table_top", 3)]].path == "table_top.hole[3]"
    pairs = final_pairs(program)
    assert len(pairs) == 4
    assert all(frozenset((m.spot_of[a], m.spot_of[b])) in _matings(kit) for a, b in pairs)


@pytest.mark.parametrize("name", ["lack_stool", "chair"])
def test_the_other_kits_recipes_map_every_pair_to_a_mating(name):
    program, kit = kit_program(name), kit_of(name)
    m = build_mapping(program, kit)
    pairs = final_pairs(program)
    assert pairs and all(frozenset((m.spot_of[a], m.spot_of[b])) in _matings(kit) for a, b in pairs)


def test_the_bookshelf_recipe_maps_block_by_block():
    """The bookshelf's blueprint has nested groups (a side's three blocks of two holes, a shelf's two:
    ikeabot.preplan.blocks); its planned recipe's final pairs map onto assembly.json's matings, each
    block's spots onto the holes of one physical block (a side's row, a shelf's end), a bijection."""
    program, kit = kit_program("bookshelf"), kit_of("bookshelf")
    m = build_mapping(program, kit)
    pairs = final_pairs(program)
    assert len(pairs) == 24 and all(frozenset((m.spot_of[a], m.spot_of[b])) in _matings(kit) for a, b in pairs)
    assert len(set(m.spot_of.values())) == len(m.spot_of) == 48
    rows = {0: 0, 1: 0, 2: 1, 3: 1, 4: 2, 5: 2}  # the side's holes by row, a shelf's by end (0, 1 | 2, 3)
    for path in ("side_base", "side[0]", "shelf[0]", "shelf[1]", "shelf[2]"):
        n = 3 if path.startswith("side") else 2
        for b in range(n):
            holes = {m.spot_of[program.object_by_path(f"{path}.block[{b}].hole[{j}]")] for j in (0, 1)}
            (inst,) = {i for i, _ in holes}
            assert len({rows[h] for _, h in holes}) == 1, (path, b, holes)
            assert program.objects[m.object_of[inst]].path == path


def test_the_flat_goal_bookshelf_recipe_does_not_build_its_assembly():
    """The blueprint written before the hole hierarchy (tests/sim/data/bookshelf/flat_goal: its goal only asked
    that every hole be attached to something) had a recipe putting dowel[0] between the two sides (and dowel[1]'s
    two ends into side_base): no mapping makes that the target assembly, so it is an error before physics."""
    flat = DATA / "bookshelf" / "flat_goal"
    program, kit = program_of(flat / "blueprint.abpl", flat / "recipe.abpl"), kit_of("bookshelf")
    with pytest.raises(KitError) as err:
        build_mapping(program, kit)
    (line,) = err.value.problems
    assert "side[0].hole[0] attached to dowel[0].hole[1]" in line
    assert "side_base.hole[0] attached to dowel[0].hole[0]" in line  # the pair it cannot be matched with
    assert "does not build the target assembly" in line


def _spot(program, path):
    return program.object_by_path(path)


def test_an_impossible_final_pairing_is_a_clear_error():
    program, kit = kit_program("bench", recipe=False), kit_of("bench")
    s = lambda p: _spot(program, p)  # noqa: E731
    # both stretcher holes into trestle[0]'s one stretcher hole: each alone is a mating, not both
    both = ((s("trestle[0].stretcher_hole"), s("stretcher.hole[0]")),
            (s("trestle[0].stretcher_hole"), s("stretcher.hole[1]")))
    with pytest.raises(KitError) as err:
        build_mapping(program, kit, pairs=both)
    (line,) = err.value.problems
    assert "trestle[0].stretcher_hole attached to stretcher.hole[1]" in line
    assert "once the pairs before it are (trestle[0].stretcher_hole attached to stretcher.hole[0])" in line
    # a stretcher hole into a trestle's top hole: no mating of assembly.json joins those groups at all
    with pytest.raises(KitError) as err:
        build_mapping(program, kit, pairs=((s("trestle[1].top_hole[1]"), s("stretcher.hole[1]")),))
    (line,) = err.value.problems
    assert "trestle[1].top_hole[1] attached to stretcher.hole[1]" in line
    assert "assembly.json mates no hole the one can stand for with a hole the other can stand for" in line


def test_simulate_fails_before_physics_when_the_recipe_cannot_build_the_assembly(tmp_path, capsys):
    data = json.loads((BENCH / "assembly.json").read_text())
    data["matings"] = [m for m in data["matings"] if m["b"] != ["trestle_1", 0]]  # top hole 3 mates nothing
    asm = tmp_path / "assembly.json"
    asm.write_text(json.dumps(data))
    code = main(["simulate", str(BENCH / "blueprint.abpl"), str(BENCH / "recipe.abpl"), "--assembly", str(asm),
                 "--spec", str(ROOT / "examples" / "bench" / "parts.yaml"), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 1
    assert "error: the recipe's final state has top.hole[" in err and "does not build the target assembly" in err
    assert "Traceback" not in err and not (tmp_path / "out" / "sim.json").exists()


# ------------------------------------------------------------------ the search on plain values
def _side(obj, spot):
    return (("o", obj), ("s", spot))


def test_objects_of_a_group_are_swapped_when_their_spots_are_single():
    """Two legs of one group, each with its one hole; the recipe puts leg A (literally part a) on the
    top's hole 0, which assembly.json mates with part b: A stands for b, and B for a."""
    variables = {("o", "A"): Variable("legs", ("a", "b")), ("o", "B"): Variable("legs", ("b", "a")),
                 ("o", "T"): Variable("top", ("t",)),
                 ("s", "A.h"): Variable(("h", "A"), (0,)), ("s", "B.h"): Variable(("h", "B"), (0,)),
                 ("s", "T.h0"): Variable(("h", "T"), (0,)), ("s", "T.h1"): Variable(("h", "T"), (1,))}
    mates = {("t", 0): [("b", 0)], ("b", 0): [("t", 0)], ("t", 1): [("a", 0)], ("a", 0): [("t", 1)]}
    value = choose(variables, [(_side("A", "A.h"), _side("T", "T.h0"))], mates)
    assert value[("o", "A")] == "b" and value[("o", "B")] == "a"  # B, unconstrained, takes the part left
    literal = choose(variables, [(_side("A", "A.h"), _side("T", "T.h1"))], mates)
    assert literal[("o", "A")] == "a" and literal[("o", "B")] == "b"


def test_the_search_backtracks_and_names_the_pair_it_cannot_match():
    """Holes of a group are permuted; the first choice for the first pair (literal) leaves the second
    without an option, so the search goes back; three pairs on two matings cannot all be matched."""
    variables = {("o", "P"): Variable("p", ("p",)), ("o", "Q"): Variable("q", ("q",)),
                 **{("s", f"P{k}"): Variable("P", (k,) + tuple(h for h in (0, 1) if h != k)) for k in (0, 1)},
                 **{("s", f"Q{k}"): Variable("Q", (k,) + tuple(h for h in (0, 1) if h != k)) for k in (0, 1)}}
    mates = {("p", 0): [("q", 1)], ("q", 1): [("p", 0)], ("p", 1): [("q", 0)], ("q", 0): [("p", 1)]}
    pairs = [(_side("P", "P0"), _side("Q", "Q0")), (_side("P", "P1"), _side("Q", "Q1"))]
    value = choose(variables, pairs, mates)
    assert {(value[("s", "P0")], value[("s", "Q0")]), (value[("s", "P1")], value[("s", "Q1")])} == {(0, 1), (1, 0)}
    one_q = dict(variables)
    one_q[("s", "Q1")] = Variable("Q1", (1,))
    one_q[("s", "Q0")] = Variable("Q0", (1,))  # both Q spots stand for Q's hole 1: only one pair can mate
    with pytest.raises(NoCorrespondence) as err:
        choose(one_q, pairs, mates)
    assert err.value.pair == pairs[1] and err.value.before == (pairs[0],) and not err.value.alone


def test_a_block_is_permuted_as_a_whole_and_its_holes_within_it():
    """Part P has two blocks of two holes ((0, 1), (2, 3)); Q's holes 0 and 1 mate with P's 2 and 3. The recipe
    joins P's literal block 0 to Q: its block stands for P's block 1, its holes for 2 and 3; the other block,
    unconstrained, takes the block left (0), its holes stay in it."""
    implies = ((0, 0), (1, 0), (2, 1), (3, 1))
    holes = (0, 1, 2, 3)
    variables = {("o", "P"): Variable("p", ("p",)), ("o", "Q"): Variable("q", ("q",)),
                 ("b", "B0"): Variable(("blocks", "P"), (0, 1)), ("b", "B1"): Variable(("blocks", "P"), (1, 0)),
                 **{("s", f"P{k}"): Variable(("holes", "P"), (k,) + tuple(h for h in holes if h != k),
                                             ("b", f"B{k // 2}"), implies) for k in holes},
                 **{("s", f"Q{k}"): Variable(("holes", "Q"), (k, 1 - k)) for k in (0, 1)}}
    mates = {("p", 2): [("q", 0)], ("q", 0): [("p", 2)], ("p", 3): [("q", 1)], ("q", 1): [("p", 3)]}
    pairs = [(_side("P", "P0"), _side("Q", "Q0")), (_side("P", "P1"), _side("Q", "Q1"))]
    value = choose(variables, pairs, mates)
    assert value[("b", "B0")] == 1 and {value[("s", "P0")], value[("s", "P1")]} == {2, 3}
    assert value[("b", "B1")] == 0 and {value[("s", "P2")], value[("s", "P3")]} == {0, 1}
    # the two spots of one block cannot be split over two physical blocks: P's 1 and 2 are not one block
    split = {("p", 1): [("q", 0)], ("q", 0): [("p", 1)], ("p", 2): [("q", 1)], ("q", 1): [("p", 2)]}
    with pytest.raises(NoCorrespondence):
        choose(variables, pairs, split)


def test_the_planner_treats_a_sides_blocks_and_their_holes_as_interchangeable():
    """The symmetry analysis (what lets the bookshelf plan on the quotient) sees a dowel in any hole of any of
    side_base's blocks as one state, and two dowels in one block as another than one in each of two blocks."""
    from abpl.analysis.symmetry.canonical import Canonicalizer

    program = kit_program("bookshelf", recipe=False)
    canon = Canonicalizer(program)
    obj = program.object_by_path

    def with_dowels(*places):
        state = list(program.initial_state())
        for k, (b, j) in enumerate(places):
            spot, end, block = obj(f"side_base.block[{b}].hole[{j}]"), obj(f"dowel[{k}].hole[0]"), obj(f"side_base.block[{b}]")
            for o, prop, value in ((spot, "attached_to", end), (end, "attached_to", spot),
                                   (obj(f"dowel[{k}]"), "on_side", block), (obj(f"dowel[{k}]"), "installed", True)):
                state[program.var_of(o, prop)] = value
        return canon.canonical(tuple(state))[0]

    assert with_dowels((0, 0)) == with_dowels((2, 1)) == with_dowels((1, 0))
    assert with_dowels((0, 0), (0, 1)) == with_dowels((2, 1), (2, 0))
    assert with_dowels((0, 0), (0, 1)) != with_dowels((0, 0), (1, 1))
