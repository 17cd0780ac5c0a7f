"""A picture of the assembled furniture (pillow only): triangles projected
with a fixed three-quarter view and drawn back to front (painter's
algorithm), flat-shaded; holes marked (mated: green, free: red)."""
from __future__ import annotations

import numpy as np
import trimesh
from PIL import Image, ImageDraw

from ..geometry.transforms import apply_points, axis_angle

PALETTE = [(196, 160, 110), (150, 170, 200), (190, 140, 150), (160, 190, 140),
           (200, 180, 120), (170, 150, 200), (140, 190, 190), (210, 150, 110)]


def render_assembly(kit, asm, path, rest_transform=None, size=(900, 700)):
    W, H = size
    T_world = np.eye(4) if rest_transform is None else np.asarray(rest_transform)
    view = axis_angle([1, 0, 0], np.radians(-60)) @ axis_angle([0, 0, 1], np.radians(-35))
    light = np.array([0.3, -0.5, 0.8])
    light = light / np.linalg.norm(light)
    tris, colors, depths = [], [], []
    type_color = {p.name: PALETTE[i % len(PALETTE)] for i, p in enumerate(kit.parts)}
    hole_pts = []
    extent = max(float(np.linalg.norm(kit.part(p.type).geometry.bounds[1] - kit.part(p.type).geometry.bounds[0]))
                 for p in asm.placed)
    mated = {m.a for m in asm.matings} | {m.b for m in asm.matings}
    for p in asm.placed:
        part = kit.part(p.type)
        T = T_world @ p.pose
        mesh = part.geometry.mesh
        verts, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        try:  # small triangles make back-to-front ordering reliable
            verts, f = trimesh.remesh.subdivide_to_size(verts, f, max_edge=max(extent / 25, 1e-4), max_iter=6)
        except ValueError:
            pass
        v = apply_points(T, verts) @ view.T
        tri = v[f]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.linalg.norm(n, axis=1)
        ok = norm > 1e-15
        n[ok] /= norm[ok][:, None]
        shade = 0.35 + 0.65 * np.abs(n @ (view @ light))
        base = np.array(type_color[p.type], float)
        for t, s in zip(tri[ok], shade[ok]):
            tris.append(t)
            colors.append(tuple(int(c) for c in np.clip(base * s, 0, 255)))
            depths.append(float(t[:, 2].mean()))
        for h in part.holes:
            q = apply_points(T, h.position[None])[0] @ view.T
            hole_pts.append((q, (p.instance, h.index) in mated))
    if not tris:
        Image.new("RGB", size, "white").save(path)
        return
    allv = np.concatenate(tris)
    lo, hi = allv[:, :2].min(0), allv[:, :2].max(0)
    scale = 0.85 * min(W / max(hi[0] - lo[0], 1e-9), H / max(hi[1] - lo[1], 1e-9))
    mid = (lo + hi) / 2

    def px(p):
        return (W / 2 + (p[0] - mid[0]) * scale, H / 2 - (p[1] - mid[1]) * scale)

    img = Image.new("RGB", size, (250, 250, 250))
    d = ImageDraw.Draw(img)
    for i in np.argsort(depths, kind="stable"):
        d.polygon([px(p) for p in tris[i]], fill=colors[i], outline=colors[i])
    r = max(3, int(0.006 * scale))
    for q, is_mated in sorted(hole_pts, key=lambda x: x[0][2]):
        x, y = px(q)
        d.ellipse([x - r, y - r, x + r, y + r], outline=(0, 0, 0),
                  fill=(40, 170, 60) if is_mated else (220, 40, 40))
    d.text((10, 10), f"{len(asm.placed)} parts, {len(asm.matings)} matings (green: mated hole, red: free)",
           fill=(0, 0, 0))
    img.save(path)
