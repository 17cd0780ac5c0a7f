"""The example kits: each preplans to the intended furniture and its
blueprint compiles (and, once the compiler can, plans)."""
import subprocess

import numpy as np
import pytest

from ikeabot.geometry.transforms import apply_dirs, apply_points, inverse
from ikeabot.preplan.blueprint import generate_blueprint, witness_recipe
from ikeabot.preplan.search import plan_assembly
from ikeabot.preplan.spec import load_kit
from ikeabot.preplan.build import plan_build

from clis import ABPLC
from preplan_helpers import EXAMPLES, abplc_check

KITS = ["lack_table", "lack_stool", "chair", "bench", "bookshelf"]


@pytest.fixture(scope="module")
def solved():
    out = {}
    for k in KITS:
        kit = load_kit(EXAMPLES / k / "parts.yaml")
        r = plan_assembly(kit)
        out[k] = (kit, r.best, plan_build(kit, r.best))
    return out


def world_bounds(kit, asm, inst):
    p = next(p for p in asm.placed if p.instance == inst)
    pts = apply_points(p.pose, kit.part(p.type).geometry.mesh.vertices)
    return pts.min(0), pts.max(0)


def up(rest):
    return rest.up


def height(kit, asm, rest, inst):
    lo, hi = world_bounds(kit, asm, inst)
    c = (lo + hi) / 2
    return float(np.dot(rest.up, c))


def test_every_kit_is_plausible(solved):
    for k, (kit, asm, _) in solved.items():
        assert len(asm.placed) == sum(p.count for p in kit.parts), k
        assert not asm.free, k


def test_stool_posts_between_shelf_and_seat_legs_below(solved):
    kit, asm, build = solved["lack_stool"]
    rest = build.rest
    assert rest.reorientation == "flip"
    h = {p.instance: height(kit, asm, rest, p.instance) for p in asm.placed}
    legs = [h[f"leg_{i}"] for i in range(4)]
    posts = [h[f"post_{i}"] for i in range(4)]
    assert max(legs) < h["shelf"] < min(posts) <= max(posts) < h["seat"]
    # every post joins shelf and seat
    for i in range(4):
        partners = {m.a[0] for m in asm.matings if m.b[0] == f"post_{i}"} | {
            m.b[0] for m in asm.matings if m.a[0] == f"post_{i}"}
        assert partners == {"shelf", "seat"}


def test_chair_back_stands_on_the_seat_and_legs_below(solved):
    kit, asm, build = solved["chair"]
    rest = build.rest
    assert rest.reorientation is None and np.allclose(rest.up, [0, 0, 1])
    to_seat = inverse(asm.pose("seat"))                     # look at it in the seat's frame

    def bounds(inst):
        p = next(p for p in asm.placed if p.instance == inst)
        pts = apply_points(to_seat @ p.pose, kit.part(p.type).geometry.mesh.vertices)
        return pts.min(0), pts.max(0)
    back_lo, back_hi = bounds("back")
    assert np.allclose(back_lo, [0, 0.42, 0.03]) and np.allclose(back_hi, [0.45, 0.45, 0.53])
    for i in range(4):
        lo, hi = bounds(f"leg_{i}")
        assert np.isclose(hi[2], 0.0) and np.isclose(lo[2], -0.45)


def test_bench_trestles_face_each_other(solved):
    kit, asm, build = solved["bench"]
    assert build.rest.reorientation is None
    xs = []
    for i in range(2):
        T = asm.pose(f"trestle_{i}")
        d = apply_dirs(T, [[-1.0, 0, 0]])[0]               # the stretcher hole's inward direction
        c = apply_points(T, [[0.02, 0.175, 0.225]])[0]
        xs.append((c[0], d[0]))
    (x0, d0), (x1, d1) = sorted(xs)
    assert d0 < -0.99 and d1 > 0.99                         # inward into each panel: facing each other
    lo, hi = world_bounds(kit, asm, "stretcher")
    assert np.isclose(hi[0] - lo[0], 0.92)


def test_bookshelf_dowels_and_shelves(solved):
    kit, asm, build = solved["bookshelf"]
    assert build.rest.reorientation is None
    assert len(asm.matings) == 24                           # each dowel joins a side and a shelf
    for i in range(12):
        partners = sorted(asm.type_of(m.a[0] if m.b[0] == f"dowel_{i}" else m.b[0])
                          for m in asm.matings if f"dowel_{i}" in (m.a[0], m.b[0]))
        assert partners == ["shelf", "side"]
    shelf_z = sorted(round(world_bounds(kit, asm, f"shelf_{i}")[0][2], 3) for i in range(3))
    assert shelf_z == [0.05, 0.5, 0.95]


def test_thirty_identical_dowels_stay_fast(tmp_path):
    holes_a = ",\n".join(f"  {{diameter: 0.008, kind: panel, mates_with: [dowel], position: [{0.02 + 0.03 * i:.2f}, 0.05, 0.02], "
                         f"direction: [0, 0, -1]}}" for i in range(30))
    holes_b = ",\n".join(f"  {{diameter: 0.008, kind: panel, mates_with: [dowel], position: [{0.02 + 0.03 * i:.2f}, 0.05, 0.0], "
                         f"direction: [0, 0, 1]}}" for i in range(30))
    spec = tmp_path / "parts.yaml"
    spec.write_text(f"""
parts: {{lower: 1, upper: 1, dowel: 30}}
lower: {{box: [0.92, 0.1, 0.02], center: [0.46, 0.05, 0.01], holes: [
{holes_a}]}}
upper: {{box: [0.91, 0.1, 0.019], center: [0.455, 0.05, 0.0095], holes: [
{holes_b}]}}
dowel: {{box: [0.008, 0.008, 0.03], center: [0.004, 0.004, 0.015], collides: false, holes: [
  {{diameter: 0.008, kind: dowel, mates_with: [panel], position: [0.004, 0.004, 0.015], direction: [0, 0, 1]}},
  {{diameter: 0.008, kind: dowel, mates_with: [panel], position: [0.004, 0.004, 0.015], direction: [0, 0, -1]}}]}}
""")
    kit = load_kit(spec)
    r = plan_assembly(kit)
    assert len(r.best.placed) == 32 and len(r.best.matings) == 60
    # interchangeable dowels: no permutation is explored twice
    assert r.nodes < 200


@pytest.mark.parametrize("kit_name", KITS)
def test_blueprint_compiles_with_its_witness_recipe(solved, tmp_path, kit_name):
    kit, asm, rest = solved[kit_name]
    bp, rc = tmp_path / "blueprint.abpl", tmp_path / "recipe.abpl"
    bp.write_text(generate_blueprint(kit, asm, rest))
    rc.write_text(witness_recipe(kit, asm, rest))
    c = abplc_check(bp, rc)
    assert c.returncode == 0, c.stdout + c.stderr


@pytest.mark.parametrize("kit_name", KITS)
def test_blueprint_plans_to_its_goal(solved, tmp_path, kit_name):
    kit, asm, rest = solved[kit_name]
    bp = tmp_path / "blueprint.abpl"
    bp.write_text(generate_blueprint(kit, asm, rest))
    p = subprocess.run([*ABPLC, "plan", str(bp)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    steps = [l for l in p.stdout.splitlines() if l.startswith("step ")]
    n_joined = len({m.b[0] for m in asm.matings})
    assert sum("attach_" in l for l in steps) == n_joined          # every part that joins is attached once
    turn = [i for i, l in enumerate(steps) if "flip_" in l or "_upright(" in l]
    assert len(turn) == (1 if rest.reorientation else 0)
    if rest.reorientation and not rest.steps_after:
        assert turn == [len(steps) - 1]                               # the re-orientation at the end
    if rest.between:                                                  # parts attached after it
        after = " ".join(steps[turn[0] + 1:])
        assert all(f"attach_{asm.type_of(i)}_to" in after for i, ph in rest.phase.items() if ph == 2)
    if rest.steps_after:                                              # and fasteners driven after it
        later = [k for k, m in enumerate(asm.matings) if rest.phase_of_mating(k, m) == 2]
        n = sum(1 for l in steps[turn[0] + 1:] if "attach_" in l or "fasten_" in l)
        assert n == len(later)
        assert any("undock_tool" in l for l in steps[turn[0] + 1:])   # the flip docked the tool


@pytest.mark.parametrize("kit_name", KITS)
def test_witness_recipe_executes_to_the_goal(solved, tmp_path, kit_name):
    kit, asm, rest = solved[kit_name]
    bp, rc = tmp_path / "blueprint.abpl", tmp_path / "recipe.abpl"
    bp.write_text(generate_blueprint(kit, asm, rest))
    rc.write_text(witness_recipe(kit, asm, rest))
    p = subprocess.run([*ABPLC, "check", "--execute", str(bp), str(rc)], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "every goal holds" in p.stdout
