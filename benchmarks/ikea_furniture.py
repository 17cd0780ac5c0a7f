"""IKEA furniture benchmark for the geometric preplanner.

For every model of the IKEA Furniture Assembly Environment
(../shared/benchmarks/ikea-furniture/objects/*.xml, beside the checkout): import it as a part
specification (parts in their own frames, the assembled layout unused), run
the preplanner, then compare the recovered relative part poses with the
model's assembled layout (the top-level bodies' pos/quat).

Comparison: the recovered assembly is aligned to the layout through its base
part (every layout body of the base's type x the 24 rotations of a cube
about the base's centre of mass, to allow for symmetric bases); each
recovered instance is assigned to a layout body of its type (Hungarian).
A part's pose error is the Hausdorff distance between its hole positions,
hole axis tips (2 cm in) and centre of mass placed by the recovered pose and
by the layout pose - a point-set distance, so symmetric parts count as
equal; the layout pose may also be turned by any allowed rotation of one of
the part's sites about that site's axis. A model is recovered when every
part is within RECOVERED_MM.

Models the README says are not laid out assembled (toy_table*,
three_blocks*, block, bench_bjursta_0210, chair_ingolf_0650) are reported
as such, not scored; so are models whose connection sites (read from the
site labels alone) do not link all parts into one assembly.

Usage: .venv/bin/python benchmarks/ikea_furniture.py [--objects DIR] [MODEL ...]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from itertools import product
from pathlib import Path

import networkx as nx
import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ikeabot.geometry.transforms import (apply_points, inverse, make_pose,  # noqa: E402
                                         quat_wxyz_to_matrix, rotation_about_line)
from ikeabot.preplan.errors import InfeasibleError, SpecError  # noqa: E402
from ikeabot.preplan.ikea_env import IkeaEnvError, convert_model, read_model  # noqa: E402
from ikeabot.preplan.score import ScoringParams, params_for  # noqa: E402
from ikeabot.preplan.search import plan_assembly  # noqa: E402
from ikeabot.preplan.spec import load_kit  # noqa: E402

OBJECTS = Path(__file__).resolve().parents[2] / "shared" / "benchmarks" / "ikea-furniture" / "objects"
RECOVERED_MM = 20.0
"""Mated sites lie up to ~17 mm apart in the models' own layouts."""
# The benchmark's README: "toy_table*, three_blocks*, block, bench_bjursta_0210
# and chair_ingolf_0650 are not [laid out fully assembled], and should be
# reported as such rather than scored."
NOT_ASSEMBLED = ("toy_table", "three_blocks", "block", "bench_bjursta_0210", "chair_ingolf_0650")


def laid_out_assembled(name: str) -> bool:
    return not any(name == p or (p in ("toy_table", "three_blocks") and name.startswith(p))
                   for p in NOT_ASSEMBLED)
CUBE_ROTATIONS = [R for R in Rotation.create_group("O").as_matrix()]


def layout_poses(model, bodies) -> dict:
    """Assembled layout (ground truth): the top-level body poses."""
    return {b.name: make_pose(quat_wxyz_to_matrix(model.body_quat[b.body_id]), model.body_pos[b.body_id])
            for b in bodies}


def type_frame_poses(imp, gt) -> dict:
    """Layout pose of each body's part-type frame (identical parts share the
    geometry of one body; ``imp.frames`` relates the others to it)."""
    return {name: T @ imp.frames.get(name, np.eye(4)) for name, T in gt.items()}


def sites_connect_all_parts(bodies) -> bool:
    """Do the connection-site labels (A-B on one body, B-A on another) link
    every part into one assembly? (Read from the sites alone, not the layout.)"""
    G = nx.Graph()
    G.add_nodes_from(b.name for b in bodies)
    for a in bodies:
        for b in bodies:
            if a.name < b.name and any(s["label"] == t["partner"] for s in a.sites for t in b.sites):
                G.add_edge(a.name, b.name)
    return nx.is_connected(G)


def layout_gap(bodies, poses) -> float:
    """Largest distance (m) from a connection site to the nearest site of its
    partner label on another body, in the layout."""
    world = []
    for b in bodies:
        T = poses[b.name]
        for s in b.sites:
            world.append((b.name, s["label"], s["partner"], apply_points(T, s["pos"][None])[0]))
    worst = 0.0
    for name, label, partner, p in world:
        d = [np.linalg.norm(p - q) for n2, l2, _, q in world if l2 == partner and n2 != name]
        worst = max(worst, min(d) if d else np.inf)
    return worst


def eval_points(kit, ptype):
    part = kit.part(ptype)
    Q = np.array([h.position for h in part.holes]).reshape(-1, 3)
    E = np.array([h.direction for h in part.holes]).reshape(-1, 3)
    return np.concatenate([Q, Q + 0.02 * E, part.center[None]])


def part_variants(kit, ptype):
    """Local transforms of the layout pose allowed by the sites' rotations."""
    out = [np.eye(4)]
    for h in kit.part(ptype).holes:
        if h.angles:
            out += [rotation_about_line(h.position, h.direction, a) for a in h.angles if abs(a) > 1e-9]
    return out


def hausdorff(A, B):
    d = np.linalg.norm(A[:, None] - B[None], axis=2)
    return float(max(d.min(0).max(), d.min(1).max()))


def compare(kit, imp, asm, gt):
    """Largest part pose error (m) of the recovered assembly vs the layout."""
    pts = {t.name: eval_points(kit, t.name) for t in kit.parts}
    variants = {t.name: part_variants(kit, t.name) for t in kit.parts}
    root = asm.placed[0]
    rec = {p.instance: p for p in asm.placed}
    by_type = {}
    for inst, t in imp.types.items():
        by_type.setdefault(t, []).append(imp.instances[inst])
    com = kit.part(root.type).center
    best = (np.inf, None)
    for body, S in product(by_type[root.type], CUBE_ROTATIONS):
        Sl = make_pose(S, com - S @ com)
        G = gt[body] @ Sl @ inverse(root.pose)
        worst = 0.0
        for t, bodies in by_type.items():
            insts = [i for i in rec if rec[i].type == t]
            C = np.zeros((len(insts), len(bodies)))
            for a, inst in enumerate(insts):
                A = apply_points(G @ rec[inst].pose, pts[t])
                for b, bname in enumerate(bodies):
                    C[a, b] = min(hausdorff(A, apply_points(gt[bname] @ V, pts[t])) for V in variants[t])
            r, c = linear_sum_assignment(C)
            worst = max(worst, float(C[r, c].max()) if len(r) else 0.0)
            if worst >= best[0]:
                break
        if worst < best[0]:
            best = (worst, body)
    return best[0]


def run(models, params):
    rows = []
    for path in models:
        name = path.stem
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            try:
                imp = convert_model(path, Path(tmp) / "parts.yaml")
                kit = load_kit(Path(tmp) / "parts.yaml")
            except (IkeaEnvError, SpecError) as exc:
                rows.append((name, "-", "import failed", "-", "-", exc.problems[0][:80]))
                continue
            bodies, _, model = read_model(path)
            gt = layout_poses(model, bodies)
            gap = layout_gap(bodies, gt)
            gt = type_frame_poses(imp, gt)
            n = sum(p.count for p in kit.parts)
            t1 = time.perf_counter()
            try:
                result = plan_assembly(kit, params_for(kit, params))
                asm, err = result.best, None
            except InfeasibleError as exc:
                asm, err = None, exc.problems[0].split(": ", 1)[-1]
            dt = time.perf_counter() - t1
            if not sites_connect_all_parts(bodies):
                rows.append((name, n, "not scored", "-", f"{dt:.3f}",
                             "connection sites do not connect all parts (no single assembly exists)"))
                continue
            if not laid_out_assembled(name):
                rows.append((name, n, "not scored", "-", f"{dt:.3f}",
                             f"not laid out assembled (README; largest site gap {gap * 1000:.0f} mm)"))
                continue
            if asm is None:
                rows.append((name, n, "no", "-", f"{dt:.3f}", err[:90]))
                continue
            e = compare(kit, imp, asm, gt) * 1000
            ok = e <= RECOVERED_MM
            note = "" if result.complete else "search budget exhausted"
            if gap * 1000 > RECOVERED_MM:
                note = (note + "; " if note else "") + f"layout has unmated sites (gap {gap * 1000:.0f} mm)"
            rows.append((name, n, "yes" if ok else "no", f"{e:.1f}", f"{dt:.3f}", note))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="*", help="model names (default: all)")
    ap.add_argument("--objects", default=str(OBJECTS))
    ap.add_argument("--time-limit", type=float, default=1.5, help="search time limit per model (s)")
    args = ap.parse_args(argv)
    objects = Path(args.objects)
    models = sorted(objects.glob("*.xml")) if not args.models else [objects / f"{m}.xml" for m in args.models]
    params = ScoringParams(time_limit_s=args.time_limit)
    rows = run(models, params)
    print("| model | parts | recovered | pose error (mm) | time (s) | note |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(str(x) for x in r) + " |")
    scored = [r for r in rows if r[2] in ("yes", "no")]
    rec = [r for r in scored if r[2] == "yes"]
    times = [float(r[4]) for r in scored]
    print()
    print(f"models: {len(rows)}, scored: {len(scored)}, not laid out assembled: "
          f"{sum(r[2] == 'not scored' and 'README' in r[5] for r in rows)}, sites not connecting all parts: "
          f"{sum(r[2] == 'not scored' and 'connect' in r[5] for r in rows)}, "
          f"import failures: {sum(r[2] == 'import failed' for r in rows)}")
    if scored:
        print(f"recovered: {len(rec)}/{len(scored)} ({100 * len(rec) / len(scored):.1f}%); "
              f"preplanner time median {statistics.median(times):.3f} s, max {max(times):.3f} s, "
              f"{sum(t < 2 for t in times)}/{len(times)} under 2 s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
