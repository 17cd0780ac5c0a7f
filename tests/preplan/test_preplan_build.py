"""The build orientation and order (ikeabot.preplan.build): every part's place above the floor,
the assembly standing at every step; decided from geometry, whatever the parts are called."""
import json

import numpy as np
import pytest

from ikeabot.geometry.transforms import apply_points
from ikeabot.preplan.build import FLOOR_TOL, plan_build
from ikeabot.preplan.search import plan_assembly
from ikeabot.preplan.spec import load_kit

from preplan_helpers import EXAMPLES, THICK


def solve(path):
    kit = load_kit(path)
    asm = plan_assembly(kit).best
    return kit, asm, plan_build(kit, asm)


def lowest(kit, asm, inst, up):
    p = next(p for p in asm.placed if p.instance == inst)
    return float((apply_points(p.pose, kit.part(p.type).geometry.mesh.vertices) @ up).min())


def assert_above_floor(kit, asm, build):
    """Phase 1 parts above the floor the base lies on; phase 2 parts above the floor the
    re-oriented phase 1 parts stand on (the resting pose)."""
    base = asm.placed[0].instance
    first = [i for i, ph in build.phase.items() if ph == 1]
    floor = lowest(kit, asm, base, build.up)
    for inst in first:
        assert lowest(kit, asm, inst, build.up) >= floor - FLOOR_TOL, inst
    if build.between:
        floor2 = min(lowest(kit, asm, i, build.rest.up) for i in first)
        for inst in (i for i, ph in build.phase.items() if ph == 2):
            assert lowest(kit, asm, inst, build.rest.up) >= floor2 - FLOOR_TOL, inst


BENCH_LIKE = """
parts: {plank: 1, panel: 2}
attach_parts: {screw: 4}
hole_diameters: [0.006]
attach_diameters: {screw: 0.006}
plank: {box: [1.0, 0.3, 0.04], center: [0.5, 0.15, 0.02], holes: [
  {diameter: screw, position: [0.1, 0.08, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.1, 0.22, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.9, 0.08, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.9, 0.22, 0.0], direction: [0, 0, 1]}]}
panel: {box: [0.04, 0.3, 0.4], center: [0.02, 0.15, 0.2], holes: [
  {diameter: screw, position: [0.02, 0.08, 0.4], direction: [0, 0, -1]},
  {diameter: screw, position: [0.02, 0.22, 0.4], direction: [0, 0, -1]}]}
"""

CHAIR_LIKE = """
parts: {plate: 1, peg: 4, board: 1}
base_part: plate
attach_parts: {screw: 6}
hole_diameters: [0.006]
attach_diameters: {screw: 0.006}
plate: {box: [0.4, 0.4, 0.03], center: [0.2, 0.2, 0.015], holes: [
  {diameter: screw, position: [0.04, 0.04, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.36, 0.04, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.04, 0.36, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.36, 0.36, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.10, 0.385, 0.03], direction: [0, 0, -1]},
  {diameter: screw, position: [0.30, 0.385, 0.03], direction: [0, 0, -1]}]}
peg: {box: [0.4, 0.04, 0.04], center: [0.2, 0.02, 0.02], holes: [
  {diameter: screw, position: [0.0, 0.02, 0.02], direction: [1, 0, 0]}]}
board: {box: [0.4, 0.03, 0.45], center: [0.2, 0.015, 0.225], holes: [
  {diameter: screw, position: [0.10, 0.015, 0.0], direction: [0, 0, 1]},
  {diameter: screw, position: [0.30, 0.015, 0.0], direction: [0, 0, 1]}]}
"""


def test_bench_like_assembly_is_built_upside_down_and_flipped(tmp_path):
    # the plank lies as the furniture rests, the panels hang below it: in the floor
    (tmp_path / "k.yaml").write_text(BENCH_LIKE)
    kit, asm, build = solve(tmp_path / "k.yaml")
    assert np.allclose(build.rest.up, [0, 0, 1]) and build.rest.reorientation is None
    assert np.allclose(build.up, [0, 0, -1], atol=1e-6)        # upside down
    assert build.feasible and build.reorientation == "flip" and not build.between
    assert_above_floor(kit, asm, build)
    # as it rests (the old build), the panels' places are in the floor
    assert lowest(kit, asm, "panel_0", build.rest.up) < lowest(kit, asm, "plank", build.rest.up) - 0.1


def test_chair_like_assembly_flips_between_its_legs_and_its_back(tmp_path):
    # pegs below the plate, the board above it: no one orientation holds both above the floor
    (tmp_path / "k.yaml").write_text(CHAIR_LIKE)
    kit, asm, build = solve(tmp_path / "k.yaml")
    assert build.feasible and build.reorientation == "flip" and build.between
    assert {i for i, ph in build.phase.items() if ph == 2} == {"board"}
    assert {i for i, ph in build.phase.items() if ph == 1} == {"plate", "peg_0", "peg_1", "peg_2", "peg_3"}
    assert_above_floor(kit, asm, build)


def test_the_names_do_not_decide(tmp_path):
    # the bench-like kit with its parts renamed: the same build
    renamed = BENCH_LIKE.replace("plank", "zz_top").replace("panel", "aa_side")
    (tmp_path / "a.yaml").write_text(BENCH_LIKE)
    (tmp_path / "b.yaml").write_text(renamed)
    _, _, a = solve(tmp_path / "a.yaml")
    _, _, b = solve(tmp_path / "b.yaml")
    assert np.allclose(a.up, b.up) and a.reorientation == b.reorientation


@pytest.mark.parametrize("name, up, turn, after", [
    ("lack_table", [0, 0, 1], "flip", set()),                 # as before: holes up, flip at the end
    ("lack_stool", [0, 0, 1], "flip", {"post_0", "post_1", "post_2", "post_3", "seat"}),
    ("chair", [0, 0, -1], "flip", {"back"}),
    ("bench", [0, 0, -1], "flip", set()),
    ("bookshelf", [0, 1, 0], "tip", set()),                   # a side alone on its edge stands, not with a shelf
])
def test_example_kits(name, up, turn, after):
    kit, asm, build = solve(EXAMPLES / name / "parts.yaml")
    assert build.feasible
    assert np.allclose(build.up, up, atol=1e-6) and build.reorientation == turn
    assert {i for i, ph in build.phase.items() if ph == 2} == after
    assert_above_floor(kit, asm, build)


def test_assembly_json_is_in_the_build_frame_and_the_build_is_found_again(tmp_path):
    from ikeabot.assemble.inputs import assembly_from_json
    from ikeabot.preplan.output import assembly_data

    kit = load_kit(EXAMPLES / "bench" / "parts.yaml")
    result = plan_assembly(kit)
    build = plan_build(kit, result.best)
    data = json.loads(json.dumps(assembly_data(kit, result, build)))
    assert data["reorientation"] == "flip" and data["build"]["base_up"] == [0.0, 0.0, -1.0]
    assert data["rest_up"] == [0.0, 0.0, -1.0]                 # the bench rests the other way up
    top = np.asarray(data["parts"]["top"]["pose"])
    assert np.allclose(top[:3, :3] @ [0, 0, 1], [0, 0, -1])    # the top lies upside down
    for inst, p in data["parts"].items():                      # every part above the top's lowest point
        assert p["center"][2] > top[2, 3] - 0.05, inst
    again = plan_build(kit, assembly_from_json(kit, data, tmp_path / "assembly.json"))
    assert np.allclose(again.up, [0, 0, 1]) and again.reorientation == "flip" and not again.between


def test_an_assembly_that_cannot_stand_says_why(tmp_path):
    # a small cube as the base, a large plate screwed by its corner onto the cube's top: lying on
    # the cube it tips over, on the cube's sides too, and below the cube it is in the floor
    (tmp_path / "k.yaml").write_text("""
parts: {cube: 1, plate: 1}
base_part: cube
attach_parts: {screw: 1}
hole_diameters: [0.006]
attach_diameters: {screw: 0.006}
cube: {box: [0.05, 0.05, 0.05], center: [0.025, 0.025, 0.025], holes: [
  {diameter: screw, position: [0.025, 0.025, 0.05], direction: [0, 0, -1]}]}
plate: {box: [0.6, 0.6, 0.01], center: [0.3, 0.3, 0.005], holes: [
  {diameter: screw, position: [0.02, 0.02, 0.0], direction: [0, 0, 1]}]}
""")
    kit, asm, build = solve(tmp_path / "k.yaml")
    assert not build.feasible
    assert "cannot be attached" in build.reason and "plate" in build.reason
    assert np.allclose(build.up, [0, 0, 1])                     # as before: the base part's own frame


def _mating_phase(asm, build, a, b):
    """The phase of the mating between instances a and b that is not the first by which b joins."""
    from ikeabot.preplan.screws import mating_verbs
    return [build.phase_of_mating(k, m) for k, (m, v) in enumerate(zip(asm.matings, mating_verbs(asm)))
            if {m.a[0], m.b[0]} == {a, b} and v == "fasten"]


def test_a_screw_entering_by_the_face_on_the_floor_waits_for_the_flip(tmp_path):
    # the bench-like kit built upside down: each panel's second screw goes in through the 40 mm plank
    # from its seat face, which lies on the floor until the flip (through the 400 mm panel: no screw)
    from ikeabot.preplan import screws as S
    from ikeabot.preplan.build import _Model

    (tmp_path / "k.yaml").write_text(BENCH_LIKE)
    kit, asm, build = solve(tmp_path / "k.yaml")
    assert build.reorientation == "flip" and not build.between and build.steps_after
    assert _mating_phase(asm, build, "plank", "panel_0") == [2]
    assert _mating_phase(asm, build, "plank", "panel_1") == [2]
    attaches = [build.phase_of_mating(k, m) for k, (m, v) in enumerate(zip(asm.matings, S.mating_verbs(asm)))
                if v == "attach"]
    assert attaches == [1, 1]                                    # the panels themselves go on before it
    model = _Model(kit, asm)
    (screw,) = [s for s in S.screws(kit, asm) if s.verb == "fasten" and "panel_0" in
                (asm.matings[s.mating].a[0], asm.matings[s.mating].b[0])]
    (way,) = screw.ways
    assert way.part == "plank" and way.through_m == pytest.approx(0.04)
    assert S.on_floor(way, build.up, model.floor(["plank"], build.up))                # as built
    assert not S.on_floor(way, build.rest.up, model.floor(model.order, build.rest.up))  # after the flip
    assert list(screw.long) == [("panel_0", pytest.approx(0.4))]


def test_the_blueprint_fastens_after_the_flip_and_takes_the_tool_again(tmp_path):
    from ikeabot.preplan.blueprint import generate_blueprint, witness_recipe

    (tmp_path / "k.yaml").write_text(BENCH_LIKE)
    kit, asm, build = solve(tmp_path / "k.yaml")
    text = generate_blueprint(kit, asm, build)
    fasten = text[text.index("action fasten_panel_to_plank"):]
    fasten = fasten[:fasten.index("\n}\n")]
    attach = text[text.index("action attach_panel_to_plank"):]
    attach = attach[:attach.index("\n}\n")]
    assert "plank.upside_down == False;" in fasten and "plank.upside_down == True;" in attach
    assert "then drive the plank-panel fasteners" in text
    steps = witness_recipe(kit, asm, build).splitlines()
    flip = next(i for i, l in enumerate(steps) if "flip_plank" in l)
    assert "undock_tool" in steps[flip + 1]
    assert [l.split("(")[0] for l in steps[flip + 2:]] == ["step fasten_panel_to_plank"] * 2
    assert all("fasten_" not in l for l in steps[:flip])


def test_assembly_json_lists_the_matings_made_after_the_flip(tmp_path):
    from ikeabot.preplan.output import assembly_data

    kit = load_kit(EXAMPLES / "bench" / "parts.yaml")
    result = plan_assembly(kit)
    data = assembly_data(kit, result, plan_build(kit, result.best))
    later = data["build"]["fastened_after_reorientation"]
    pairs = sorted(tuple(sorted([m["a"][0], m["b"][0]])) for m in later)
    assert pairs == [("top", "trestle_0"), ("top", "trestle_1")]
    assert data["build"]["after_reorientation"] == []           # every part goes on before the flip


def test_a_screw_going_in_from_the_side_is_not_moved(tmp_path):
    # the bench's stretcher: its second screw goes in level through the 40 mm trestle, before the flip
    kit, asm, build = solve(EXAMPLES / "bench" / "parts.yaml")
    fastens = _mating_phase(asm, build, "trestle_1", "stretcher") + _mating_phase(asm, build, "trestle_0", "stretcher")
    assert fastens == [1]


def test_a_bolt_through_a_pass_through_hole_enters_at_its_other_end(tmp_path):
    from ikeabot.preplan import screws as S

    (tmp_path / "k.yaml").write_text("""
parts: {plate: 1, peg: 1}
attach_parts: {bolt: 1}
hole_diameters: [0.006]
attach_diameters: {bolt: 0.006}
plate: {box: [0.3, 0.3, 0.03], center: [0.15, 0.15, 0.015], holes: [
  {diameter: bolt, position: [0.15, 0.15, 0.03], direction: [0, 0, -1], pass_through: 0.03}]}
peg: {box: [0.04, 0.04, 0.2], center: [0.02, 0.02, 0.1], holes: [
  {diameter: bolt, position: [0.02, 0.02, 0.0], direction: [0, 0, 1]}]}
""")
    kit = load_kit(tmp_path / "k.yaml")
    asm = plan_assembly(kit).best
    (screw,) = S.screws(kit, asm)
    assert screw.verb == "attach" and screw.driven
    (way,) = screw.ways
    m = asm.matings[0]
    plate_hole = m.a[1] if m.a[0] == "plate" else m.b[1]
    other = kit.part("plate").holes[kit.part("plate").holes[plate_hole].through]
    pose = asm.pose("plate")
    assert way.part == "plate" and way.through_m == pytest.approx(0.03)
    assert np.allclose(way.entry, apply_points(pose, np.asarray(other.position)[None])[0])


def test_a_pressed_joint_has_nothing_driven_in():
    # the bookshelf's dowels: no fastener named, so no way in and nothing waits for the stand-up
    from ikeabot.preplan import screws as S

    kit, asm, build = solve(EXAMPLES / "bookshelf" / "parts.yaml")
    assert all(not s.ways and not s.driven for s in S.screws(kit, asm))
    assert not build.steps_after


def test_a_screw_no_build_can_drive_is_a_preplan_error(tmp_path):
    # two 100 mm blocks: a second screw would pass 100 mm of either, in any orientation
    from ikeabot.preplan.errors import InfeasibleError

    (tmp_path / "k.yaml").write_text(THICK)
    kit = load_kit(tmp_path / "k.yaml")
    asm = plan_assembly(kit).best
    with pytest.raises(InfeasibleError) as exc:
        plan_build(kit, asm)
    (line,) = exc.value.problems
    assert "no build can drive every fastener" in line and "cannot be driven" in line
    assert "the screw joining base hole" in line and "100 mm, more than a fastener's 60 mm" in line

