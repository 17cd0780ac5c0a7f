"""The hole hierarchy of a large kit's blueprint (ikeabot.preplan.blocks, links; docs/preplanner.md,
`blueprint.abpl`): blocks, connectors, and what they make unreachable."""
import subprocess
from types import SimpleNamespace

import pytest

from ikeabot.preplan.blocks import hole_hierarchy
from ikeabot.preplan.blueprint import generate_blueprint, hierarchy, hole_groups, witness_recipe
from ikeabot.preplan.build import plan_build
from ikeabot.preplan.search import plan_assembly
from ikeabot.preplan.spec import load_kit

from clis import ABPLC
from preplan_helpers import EXAMPLES


@pytest.fixture(scope="module")
def bookshelf():
    kit = load_kit(EXAMPLES / "bookshelf" / "parts.yaml")
    asm = plan_assembly(kit).best
    return kit, asm, plan_build(kit, asm)


def test_the_bookshelf_hierarchy(bookshelf):
    kit, asm, _ = bookshelf
    h = hierarchy(kit, asm)
    assert h.connectors == {"dowel": (("shelf", "hole"), ("side", "hole"))}
    side, shelf = h.of("side", "hole"), h.of("shelf", "hole")
    assert side.holes == ((0, 1), (2, 3), (4, 5)) and side.partner == "shelf"    # a row per shelf
    assert shelf.holes == ((0, 1), (2, 3)) and shelf.partner == "side"           # an end per side
    assert h.of("dowel", "hole") is None                                         # a connector stays flat


def test_the_small_kits_have_no_hierarchy():
    for name in ("lack_table", "chair"):
        kit = load_kit(EXAMPLES / name / "parts.yaml")
        assert hierarchy(kit, plan_assembly(kit).best).blocks == {}    # exact goals: flat, as before


def _abstract(types: dict, matings: list):
    """A kit and assembly of plain values: {type: number of holes}, matings ((inst, hole), (inst, hole))."""
    kit = SimpleNamespace(parts=[SimpleNamespace(name=t, holes=[SimpleNamespace(index=i, through=None)
                                                               for i in range(n)]) for t, n in types.items()])
    asm = SimpleNamespace(matings=[SimpleNamespace(a=a, b=b) for a, b in matings],
                          type_of=lambda i: i.rsplit("_", 1)[0])
    groups = hole_groups(kit, asm)
    return hole_hierarchy(kit, asm, groups, lambda t, i: (next(g.name for g in groups[t] if i in g.holes), i))


def test_direct_blocks_and_what_stays_flat():
    """Two posts of four holes and two bars of four, screwed directly: a post's holes 0, 1 go to one bar and
    2, 3 to the other, a bar's likewise: blocks of two without a connector. A stretcher's two holes join the two
    posts (one type): not a connector, and each of its holes reaches another post: two blocks of one."""
    m = [(("post_0", 0), ("bar_0", 0)), (("post_0", 1), ("bar_0", 1)), (("post_0", 2), ("bar_1", 0)),
         (("post_0", 3), ("bar_1", 1)), (("post_1", 0), ("bar_0", 2)), (("post_1", 1), ("bar_0", 3)),
         (("post_1", 2), ("bar_1", 2)), (("post_1", 3), ("bar_1", 3))]
    h = _abstract({"post": 4, "bar": 4}, m)
    assert h.connectors == {}
    assert h.of("post", "hole").holes == ((0, 1), (2, 3)) and h.of("post", "hole").partner == "bar"
    assert h.of("bar", "hole").holes == ((0, 1), (2, 3))
    # post_1 split differently (0, 2 | 1, 3): the type has no one hierarchy, its class stays flat
    crossed = m[:4] + [(("post_1", 0), ("bar_0", 2)), (("post_1", 2), ("bar_0", 3)),
                       (("post_1", 1), ("bar_1", 2)), (("post_1", 3), ("bar_1", 3))]
    assert _abstract({"post": 4, "bar": 4}, crossed).of("post", "hole") is None
    s = _abstract({"post": 1, "stretcher": 2}, [(("post_0", 0), ("stretcher_0", 0)), (("post_1", 0), ("stretcher_0", 1))])
    assert s.connectors == {} and s.of("stretcher", "hole").holes == ((0,), (1,))


def _execute(tmp_path, blueprint: str, steps: list[str]) -> subprocess.CompletedProcess:
    bp, rc = tmp_path / "blueprint.abpl", tmp_path / "recipe.abpl"
    bp.write_text(blueprint)
    rc.write_text("\n".join(["step undock_tool(assembly_robot[0]);"] + steps) + "\n")
    return subprocess.run([*ABPLC, "check", "--execute", str(bp), str(rc)], capture_output=True, text=True)


def _bring(part: str) -> list[str]:
    return [f"step pick_up_{part.split('[')[0].replace('_base', '')}(delivery_robot[0], {part});",
            f"step hand_off(delivery_robot[0], assembly_robot[0], {part});"]


def test_a_dowel_between_the_two_sides_is_rejected(tmp_path, bookshelf):
    """The recipe the flat goal admitted (tests/sim/data/bookshelf/flat_goal): dowel[0] into side_base, then the
    second side onto dowel[0]'s free end. The new blueprint's attach of a side onto a dowel needs the dowel on a
    shelf and not on a side: step 7 fails, naming both preconditions."""
    kit, asm, build = bookshelf
    steps = (_bring("dowel[0]") + ["step attach_dowel_to_side(assembly_robot[0], dowel[0], side_base);"]
             + _bring("side[0]") + ["step attach_side_to_dowel(assembly_robot[0], side[0], dowel[0], shelf[0]);"])
    p = _execute(tmp_path, generate_blueprint(kit, asm, build), steps)
    assert p.returncode == 1
    assert "step 7 `attach_side_to_dowel(assembly_robot[0], side[0], dowel[0], shelf[0])` cannot be executed" in p.stdout
    assert "precondition `dowel.on_side == None` is false" in p.stdout
    assert "precondition `dowel.on_shelf == shelf.block[0]` is false" in p.stdout


def test_both_ends_of_a_shelf_on_one_side_are_rejected(tmp_path, bookshelf):
    """What a per-part flag ("a dowel joins one side and one shelf") let through: shelf[0]'s end on side_base's
    first row, then its other end onto dowels of side_base's second row. The block rule refuses it."""
    kit, asm, build = bookshelf
    steps = []
    for k in range(4):   # two dowels into each of side_base's first two rows
        steps += _bring(f"dowel[{k}]") + [f"step attach_dowel_to_side(assembly_robot[0], dowel[{k}], side_base);"]
    steps += _bring("shelf[0]") + ["step attach_shelf_to_dowel(assembly_robot[0], shelf[0], dowel[0], side_base);",
                                   "step fasten_shelf_to_dowel(assembly_robot[0], shelf[0], dowel[1], side_base);"]
    text = generate_blueprint(kit, asm, build)
    ok = _execute(tmp_path, text, steps)   # one end of the shelf on one row: every step executes
    assert "cannot be executed" not in ok.stdout and "executes but does not reach the goal" in ok.stdout, ok.stdout
    for variant, why in (("_first", "`shelf.block[1].partner != side` is false"),
                         ("", "`dowel.on_side == side.block[0]` is false")):
        p = _execute(tmp_path, text, steps + [f"step fasten_shelf_to_dowel{variant}(assembly_robot[0], shelf[0], "
                                              f"dowel[2], side_base);"])
        assert p.returncode == 1 and "step 18 " in p.stdout and why in p.stdout, p.stdout


def _mini_spec() -> str:
    """The bookshelf with two shelves (a side of two rows, 0.6 m) and eight dowels: still a large kit."""
    text = (EXAMPLES / "bookshelf" / "parts.yaml").read_text()
    for old, new in (("{side: 2, shelf: 3, dowel: 12}", "{side: 2, shelf: 2, dowel: 8}"),
                     ("[0.30, 0.018, 1.00]", "[0.30, 0.018, 0.60]"), ("[0.15, 0.009, 0.50]", "[0.15, 0.009, 0.30]"),
                     ("0.509]", "0.559]"),
                     ("           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.075, 0.018, 0.959], "
                      "direction: [0, -1, 0]},\n", ""),
                     (",\n           {diameter: 0.008, kind: panel, mates_with: [dowel], position: [0.225, 0.018, 0.959], "
                      "direction: [0, -1, 0]} ]", " ]")):
        assert old in text
        text = text.replace(old, new)
    return text


@pytest.fixture(scope="module")
def mini(tmp_path_factory):
    """(spec, preplanner output directory) of the two-shelf kit."""
    from ikeabot.cli import main

    d = tmp_path_factory.mktemp("mini")
    spec = d / "parts.yaml"
    spec.write_text(_mini_spec())
    (d / "dowel.ply").write_bytes((EXAMPLES / "bookshelf" / "dowel.ply").read_bytes())
    assert main(["preplan", str(spec), "-o", str(d / "out"), "--no-render", "-q"]) == 0
    return spec, d / "out"


def _maps(program, kit, pairs) -> bool:
    from ikeabot.sim.kit import KitError
    from ikeabot.sim.mapping import build_mapping

    try:
        build_mapping(program, kit, pairs=pairs)
    except KitError:
        return False
    return True


def test_a_small_shelf_plans_and_its_recipe_builds_the_assembly(mini):
    """The two-shelf kit's blueprint has the blocks, the native planner's recipe executes to the goal and its
    final pairs map onto the preplanner's assembly.json (ikeabot.sim.mapping)."""
    from abpl.driver import compile_paths
    from ikeabot.sim.kit import kit_from_spec, load_assembly
    from ikeabot.sim.mapping import build_mapping, final_pairs

    spec, out = mini
    text = (out / "blueprint.abpl").read_text()
    assert "group block(SideBlock) [2] {}" in text and "property(SideBlock) on_side = None;" in text
    recipe = out / "recipe.abpl"
    p = subprocess.run([*ABPLC, "plan", str(out / "blueprint.abpl"), "--emit", "recipe", "-o", str(recipe)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    result = compile_paths([str(out / "blueprint.abpl"), str(recipe)])
    assert result.ok
    kit = load_assembly(out / "assembly.json", kit_from_spec(spec))
    m = build_mapping(result.program, kit)
    matings = {frozenset((tuple(a), tuple(b))) for a, b in kit.matings}
    pairs = final_pairs(result.program)
    assert len(pairs) == 16 and all(frozenset((m.spot_of[a], m.spot_of[b])) in matings for a, b in pairs)


def _walks(program, n: int, seed: int) -> list[tuple]:
    """The attached pairs of the goal states that n random walks reach. A walk undocks, then repeatedly takes a
    fasten or brings a part (pick up, hand off) and attaches it, every binding (part, block, hole) at random,
    mostly a move that joins a dowel's second end when there is one; it stops at the goal or a dead end."""
    import random

    from abpl.analysis.structure import Structure
    from abpl.planner.lazy import LazySpace

    space = LazySpace(program, Structure.of(program))
    names = [a.name for a in program.actions]
    ons = [v for v in program.variables if v.prop.startswith("on_")]
    rng = random.Random(seed)

    def succ(state, prefix, one_each=False):  # one_each: one binding per action (fresh parts of a type are alike)
        out = {}
        for label, s in space.successors(state, symmetry=False):
            if names[label[0]].startswith(prefix):
                out.setdefault(label[0] if one_each else len(out), s)
        return list(out.values())

    def complete(state):  # connectors with both ends joined
        return len({v.object for v in ons}) - len({v.object for v in ons if state[v.id] is None})

    found = []
    for _ in range(n):
        state = program.initial_state()
        for _ in range(200):
            if space.is_goal(state):
                break
            moves = succ(state, "undock_tool")[:1] or succ(state, "fasten_")
            for s1 in succ(state, "pick_up_", one_each=True):
                for s2 in succ(s1, "hand_off"):
                    moves += succ(s2, "attach_")
            moves = moves or succ(state, ("stand_", "flip_"))
            if not moves:
                break
            best = [m for m in moves if complete(m) > complete(state)]
            state = rng.choice(best if best and rng.random() < 0.85 else moves)
        if space.is_goal(state):
            pairs = {}
            for v in program.variables:
                o = state[v.id]
                if v.prop == "attached_to" and o is not None:
                    pairs.setdefault(frozenset((v.object, o)), (min(v.object, o), max(v.object, o)))
            found.append(tuple(sorted(pairs.values())))
    return found


def test_every_goal_state_random_walks_reach_is_the_assembly(mini, monkeypatch):
    """Random walks through the two-shelf blueprint's actions (any order, any blocks and holes): every goal state
    they reach maps onto assembly.json. The same walks through the blueprint written without the hierarchy (the
    flat goal: every hole attached) reach goal states that do not."""
    from abpl.driver import compile_text
    from ikeabot.preplan import blueprint
    from ikeabot.preplan.blocks import NONE
    from ikeabot.sim.kit import kit_from_spec, load_assembly

    spec, out = mini
    kit = load_assembly(out / "assembly.json", kit_from_spec(spec))
    program = compile_text((out / "blueprint.abpl").read_text(), path="blueprint.abpl").program
    reached = _walks(program, 4, seed=1)
    assert len(reached) >= 3 and all(_maps(program, kit, pairs) for pairs in reached)
    pkit = load_kit(spec)
    asm = plan_assembly(pkit).best
    monkeypatch.setattr(blueprint, "hierarchy", lambda *a, **k: NONE)
    flat = compile_text(generate_blueprint(pkit, asm, plan_build(pkit, asm)), path="flat.abpl").program
    assert "block" not in str(flat.objects[-1].path)
    loose = _walks(flat, 4, seed=1)
    assert loose and not all(_maps(flat, kit, pairs) for pairs in loose)


def test_the_witness_recipe_names_the_first_links(bookshelf):
    kit, asm, build = bookshelf
    steps = witness_recipe(kit, asm, build).splitlines()
    firsts = [s for s in steps if "_first(" in s]
    # the search's order: side_base's six dowels, a shelf on each row's first dowel (an attach: always a first
    # link), then the dowels into the shelves' far ends and the second side onto its first dowel (an attach);
    # only its later rows' first dowels are fastens that are first links
    assert firsts and all(s.startswith("step fasten_side_to_dowel_first(") for s in firsts)
    assert len(firsts) == 2
