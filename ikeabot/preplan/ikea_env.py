"""Import a model of the IKEA Furniture Assembly Environment (MuJoCo XML)
as a part specification.

- each top-level body is a part, expressed in its own body frame: the
  body's ``pos``/``quat`` in ``<worldbody>`` (the assembled layout) are never
  read;
- colliders (``noviz_collision_*`` geoms; else colliding geoms; else the
  mesh geoms) become the part's ``shapes`` (meshes are written as STL files
  beside the specification);
- connection sites ``A-B,ANGLES,conn_siteN`` become holes: ``kind: A-B``,
  ``mates_with: [B-A]``, ``angles`` the allowed relative rotations about the
  site's z axis, ``x_axis`` the site's x axis. In the models the two sites of
  a mated pair have parallel z axes, so one label of a pair gets the inward
  direction +z and the other -z, choosing the sign that points into the
  part (towards the body's centre of mass) for most sites of the pair;
- ``center`` is the centre of mass MuJoCo computes for the body;
- bodies with the same geometry and sites (within 5 mm) become one part
  type with a count;
- sites lying far outside their body's colliders (data slips) are left out,
  with a note in the written specification.
"""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import trimesh
import yaml

from ..geometry.transforms import quat_wxyz_to_matrix
from .output import OutputError, write_all
from .spec import HOLE_MARGIN, HOLE_MARGIN_FRACTION   # sites farther outside their body than a spec allows are left out

SITE_RE = re.compile(r"^(?P<a>[^,]+?)-(?P<b>[^,]+),(?P<angles>[-0-9.,]*?),?conn_site(?P<n>.*)$")
HOLE_DIAMETER = 0.01
SAME_TOL = 0.005
SCORING = {
    # mated sites of the models are up to ~17 mm apart in their own layouts
    "position_tolerance": 0.02,
    # connection sites sit inside the parts, so colliders overlap at joints
    "penetration_reject_fraction": 0.6,
    # some models carry connection sites that are not used in the assembly
    "relax_unfilled_holes": True,
    # sites inside the parts: a free site may lie inside a neighbour
    "reject_covered_holes": False,
    # a site's conn_siteN number usually names its partner (A-B,..,conn_site2
    # mates with B-A,..,conn_site2): among parts the colliders cannot tell
    # apart (left/right panels) prefer the numbering's pairing
    "w_tag_mismatch": 0.5,
}


class IkeaEnvError(Exception):
    def __init__(self, problems):
        super().__init__("\n".join(problems))
        self.problems = list(problems)


@dataclass
class BodyInfo:
    name: str
    body_id: int
    shapes: list            # dicts for the spec
    shape_sig: list         # (kind, size..., pos..., R...) for identity tests
    sites: list             # dicts: label, partner, angles, pos, z, x
    center: np.ndarray
    mass: float
    mesh_data: list = field(default_factory=list)   # (name, vertices, faces)


@dataclass
class ImportedModel:
    """What the benchmark needs besides the spec: which body became which
    part instance."""
    spec: dict
    instances: dict          # instance name -> body name
    types: dict              # instance name -> part type
    bodies: dict             # body name -> BodyInfo
    frames: dict = field(default_factory=dict)
    """body name -> M: the body's geometry is M applied to its part type's
    geometry (identity for the body the type was taken from)."""
    notes: list = field(default_factory=list)   # what was left out, and why


def _load_mujoco(path: Path):
    try:
        tree = ET.parse(path)
    except (ET.ParseError, OSError) as exc:
        raise IkeaEnvError([f"{path}: not a readable MuJoCo XML file: {exc}"]) from None
    root = tree.getroot()
    if root.tag != "mujoco":
        raise IkeaEnvError([f"{path}: expected a <mujoco> model, found <{root.tag}>"])
    # The IKEA environment compiles these models inside its scene, whose
    # <compiler angle="radian"> makes euler="1.57 0 0" a quarter turn;
    # MuJoCo's standalone default is degrees.
    compiler = root.find("compiler")
    if compiler is None:
        compiler = ET.Element("compiler")
        root.insert(0, compiler)
    if compiler.get("angle") is None:
        compiler.set("angle", "radian")
    base = path.parent.resolve()
    asset = root.find("asset")
    missing = set()
    if asset is not None:
        for m in list(asset.findall("mesh")):
            f = base / m.get("file", "")
            if not f.is_file():
                missing.add(m.get("name"))
                asset.remove(m)
            else:
                m.set("file", str(f))
        for t in list(asset.findall("texture")) + list(asset.findall("hfield")):
            if t.get("file"):
                f = base / t.get("file")
                if f.is_file():
                    t.set("file", str(f))
                else:
                    asset.remove(t)
    if missing:
        for parent in root.iter():
            for g in list(parent.findall("geom")):
                if g.get("mesh") in missing:
                    parent.remove(g)
    try:
        model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    except Exception as exc:  # mujoco.FatalError / ValueError
        raise IkeaEnvError([f"{path}: MuJoCo cannot compile the model: {exc}"]) from None
    return model, sorted(missing)


def _geom_shape(model, g, mesh_dir_name, body_name, n):
    typ = int(model.geom_type[g])
    pos = model.geom_pos[g].copy()
    quat = model.geom_quat[g].copy()
    size = model.geom_size[g]
    base = {"pos": [float(x) for x in pos], "quat": [float(x) for x in quat]}
    R = quat_wxyz_to_matrix(quat)
    if typ == int(mujoco.mjtGeom.mjGEOM_BOX):
        d = dict(type="box", size=[float(2 * s) for s in size[:3]], **base)
        return d, ("box", *np.round(2 * size[:3], 4)), None
    if typ in (int(mujoco.mjtGeom.mjGEOM_CYLINDER), int(mujoco.mjtGeom.mjGEOM_CAPSULE)):
        length = 2 * size[1] + (2 * size[0] if typ == int(mujoco.mjtGeom.mjGEOM_CAPSULE) else 0)
        d = dict(type="cylinder", radius=float(size[0]), length=float(length), **base)
        return d, ("cylinder", round(float(size[0]), 4), round(float(length), 4)), None
    if typ in (int(mujoco.mjtGeom.mjGEOM_SPHERE), int(mujoco.mjtGeom.mjGEOM_ELLIPSOID)):
        r = float(size[0])
        d = dict(type="box", size=[2 * r] * 3, **base)     # conservative stand-in
        return d, ("sphere", round(r, 4)), None
    if typ == int(mujoco.mjtGeom.mjGEOM_MESH):
        mid = model.geom_dataid[g]
        va, vn = model.mesh_vertadr[mid], model.mesh_vertnum[mid]
        fa, fn = model.mesh_faceadr[mid], model.mesh_facenum[mid]
        verts = model.mesh_vert[va:va + vn].astype(float)
        faces = model.mesh_face[fa:fa + fn].astype(np.int64)
        fname = f"{mesh_dir_name}/{body_name}_{n}.stl"
        d = dict(type="mesh", file=fname, **base)
        ext = verts.max(0) - verts.min(0)
        return d, ("mesh", *np.round(np.sort(ext), 3)), (fname, verts, faces)
    return None, None, None


def _identifier(s: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_]", "_", s).strip("_").lower() or "part"
    return ("p_" + s) if s[0].isdigit() else s


def read_model(path, mesh_dir_name="meshes") -> tuple[list[BodyInfo], list[str], object]:
    path = Path(path)
    model, missing = _load_mujoco(path)
    notes = [f"mesh {m!r} is missing from the model's files and was left out" for m in missing]
    bodies = []
    for b in range(1, model.nbody):
        if model.body_parentid[b] != 0:
            continue
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == b]
        gname = lambda g: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
        coll = [g for g in geoms if gname(g).startswith("noviz_collision")]
        if not coll:
            coll = [g for g in geoms if model.geom_contype[g] or model.geom_conaffinity[g]]
        if not coll:
            coll = [g for g in geoms if model.geom_type[g] == int(mujoco.mjtGeom.mjGEOM_MESH)]
        shapes, sig, meshes = [], [], []
        for n, g in enumerate(coll):
            d, s, mesh = _geom_shape(model, g, mesh_dir_name, _identifier(name), n)
            if d is None:
                continue
            shapes.append(d)
            sig.append((s, np.round(model.geom_pos[g], 3), quat_wxyz_to_matrix(model.geom_quat[g])))
            if mesh:
                meshes.append(mesh)
        sites = []
        for s in range(model.nsite):
            if model.site_bodyid[s] != b:
                continue
            sname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SITE, s) or ""
            m = SITE_RE.match(sname)
            if not m:
                continue
            R = quat_wxyz_to_matrix(model.site_quat[s])
            angles = [float(a) for a in m.group("angles").split(",") if a.strip()]
            sites.append(dict(name=sname, label=f"{m.group('a')}-{m.group('b')}",
                              partner=f"{m.group('b')}-{m.group('a')}", angles=angles or None,
                              number=m.group("n").strip(),
                              pos=model.site_pos[s].astype(float), z=R[:, 2].copy(), x=R[:, 0].copy()))
        sites.sort(key=lambda d: d["name"])
        if not shapes:
            notes.append(f"body {name!r} has no collision geometry; it was left out")
            continue
        bodies.append(BodyInfo(name, b, shapes, sig, sites, model.body_ipos[b].astype(float),
                               float(model.body_mass[b]), meshes))
    return bodies, notes, model


def _shape_points(body: BodyInfo) -> np.ndarray:
    """Points pinning down a body's colliders in its frame."""
    pts = []
    meshes = {f: v for f, v, _ in body.mesh_data}
    for sh in body.shapes:
        T = np.eye(4)
        T[:3, :3] = quat_wxyz_to_matrix(sh["quat"])
        T[:3, 3] = sh["pos"]
        if sh["type"] == "box":
            h = np.array(sh["size"]) / 2
            local = np.array([[x, y, z] for x in (-h[0], h[0]) for y in (-h[1], h[1]) for z in (-h[2], h[2])])
        elif sh["type"] == "cylinder":
            a = np.linspace(0, 2 * np.pi, 8, endpoint=False)
            r, l = sh["radius"], sh["length"] / 2
            ring = np.stack([r * np.cos(a), r * np.sin(a), np.zeros_like(a)], 1)
            local = np.concatenate([ring + [0, 0, -l], ring + [0, 0, l]])
        else:
            v = meshes[sh["file"]]
            local = v[np.linspace(0, len(v) - 1, min(len(v), 200)).astype(int)]
        pts.append(local @ T[:3, :3].T + T[:3, 3])
    return np.concatenate(pts) if pts else np.zeros((0, 3))


def _site_frame(site) -> np.ndarray:
    T = np.eye(4)
    T[:3, 0], T[:3, 2] = site["x"], site["z"]
    T[:3, 1] = np.cross(site["z"], site["x"])
    T[:3, 3] = site["pos"]
    return T


def _set_distance(A, B) -> float:
    if len(A) != len(B):
        return np.inf
    if len(A) == 0:
        return 0.0
    d = np.linalg.norm(A[:, None] - B[None], axis=2)
    return float(max(d.min(0).max(), d.min(1).max()))


def congruence(a: BodyInfo, b: BodyInfo):
    """The rigid transform M with b's geometry = M (a's geometry), both in
    their body frames, if the two bodies are identical parts (same colliders
    and same labelled sites within 5 mm); else None. Candidate transforms
    come from pairing a's first site with each same-label site of b (and
    the site's allowed rotations about its axis)."""
    if len(a.shapes) != len(b.shapes) or len(a.sites) != len(b.sites) or not a.sites:
        return None
    if sorted(s["label"] for s in a.sites) != sorted(s["label"] for s in b.sites):
        return None
    if sorted(sh["type"] for sh in a.shapes) != sorted(sh["type"] for sh in b.shapes):
        return None
    pa, pb = _shape_points(a), _shape_points(b)
    s0 = a.sites[0]
    F0 = _site_frame(s0)
    spins = [0.0] + [np.radians(x) for x in (s0["angles"] or [90, 180, 270]) if abs(x) > 1e-9]
    for sb in b.sites:
        if sb["label"] != s0["label"]:
            continue
        for spin in spins:
            Rz = np.eye(4)
            Rz[:3, :3] = quat_wxyz_to_matrix([np.cos(spin / 2), 0, 0, np.sin(spin / 2)])
            M = _site_frame(sb) @ Rz @ np.linalg.inv(F0)
            if _set_distance(pa @ M[:3, :3].T + M[:3, 3], pb) > SAME_TOL:
                continue
            ok = True
            for sa in a.sites:
                q = M[:3, :3] @ sa["pos"] + M[:3, 3]
                z = M[:3, :3] @ sa["z"]
                if not any(t["label"] == sa["label"] and np.linalg.norm(t["pos"] - q) <= SAME_TOL
                           and np.dot(t["z"], z) > 0.99 for t in b.sites):
                    ok = False
                    break
            if ok:
                return M
    return None


def _direction_signs(bodies) -> dict:
    """+1/-1 per site label: which way along the site z axis is inward."""
    vote: dict[str, float] = {}
    for b in bodies:
        for s in b.sites:
            v = float(np.dot(s["z"], b.center - s["pos"]))
            vote[s["label"]] = vote.get(s["label"], 0.0) + np.sign(v) if abs(v) > 1e-6 else vote.get(s["label"], 0.0)
    signs = {}
    for label in sorted(vote):
        if label in signs:
            continue
        a, _, bpart = label.partition("-")
        partner = f"{bpart}-{a}"
        if partner == label:
            continue          # decided per site
        v = vote[label] - vote.get(partner, 0.0)
        s = 1.0 if v >= 0 else -1.0
        signs[label], signs[partner] = s, -s
    return signs


def numbered_labels(groups) -> set:
    """Site labels whose ``conn_siteN`` numbers pair them one to one with
    their partner label's sites: every site of the label and of its partner
    has a number, each number occurs once per label, both labels use the
    same numbers, and no site of either sits on a part with identical
    siblings (one part type's holes cannot carry each instance's numbers).
    For these the number becomes the hole's ``tag`` (a preferred partner)."""
    numbers: dict[str, list] = {}
    multi = set()
    for g in groups:
        for b in g:
            for s in b.sites:
                numbers.setdefault(s["label"], []).append(s["number"])
                if len(g) > 1:
                    multi.add(s["label"])
    out = set()
    for label, ns in numbers.items():
        partner = next((s["partner"] for g in groups for b in g for s in b.sites if s["label"] == label))
        ps = numbers.get(partner, [])
        if label in multi or partner in multi or partner == label:
            continue
        if all(ns) and all(ps) and len(set(ns)) == len(ns) and len(set(ps)) == len(ps) and set(ns) == set(ps):
            out.add(label)
    return out


def build_spec(bodies, mesh_dir_name="meshes", notes=None) -> tuple[dict, dict, dict, dict]:
    notes = [] if notes is None else notes
    signs = _direction_signs(bodies)
    groups: list[list[BodyInfo]] = []
    frames = {}
    for b in bodies:
        for g in groups:
            M = congruence(g[0], b)
            if M is not None:
                g.append(b)
                frames[b.name] = M
                break
        else:
            groups.append([b])
            frames[b.name] = np.eye(4)
    names, used = [], set()
    for g in groups:
        firsts = {s["label"].split("-")[0] for s in g[0].sites}
        cand = _identifier(next(iter(firsts))) if len(firsts) == 1 else _identifier(g[0].name)
        if cand in ("parts", "attach_parts", "hole_diameters", "attach_diameters", "base_part", "scoring") or not cand:
            cand = "part_" + cand
        name, k = cand, 2
        while name in used:
            name, k = f"{cand}{k}", k + 1
        used.add(name)
        names.append(name)
    spec = {"parts": {n: len(g) for n, g in zip(names, groups)}}
    tagged = numbered_labels(groups)
    instances, types = {}, {}
    for name, g in zip(names, groups):
        rep = g[0]
        holes = []
        pts = _shape_points(rep)
        lo, hi = pts.min(0), pts.max(0)
        margin = max(HOLE_MARGIN, HOLE_MARGIN_FRACTION * float(np.linalg.norm(hi - lo)))
        for s in rep.sites:
            if float(np.max(np.maximum(lo - s["pos"], s["pos"] - hi))) > margin:
                notes.append(f"site {s['name']!r} of body {rep.name!r} lies outside the body's colliders; left out")
                continue
            sign = signs.get(s["label"])
            if sign is None:
                v = float(np.dot(s["z"], rep.center - s["pos"]))
                sign = 1.0 if v >= 0 else -1.0
            h = {"diameter": HOLE_DIAMETER, "position": [round(float(x), 6) for x in s["pos"]],
                 "direction": [round(float(x), 6) + 0.0 for x in sign * s["z"]],
                 "name": s["name"].replace(",", "_"), "kind": s["label"], "mates_with": [s["partner"]]}
            if s["label"] in tagged:
                h["tag"] = s["number"]
            if s["angles"] is not None:
                h["angles"] = s["angles"]
                h["x_axis"] = [round(float(x), 6) + 0.0 for x in s["x"]]
            holes.append(h)
        spec[name] = {"shapes": rep.shapes, "center": [round(float(x), 6) for x in rep.center], "holes": holes}
        for i, b in enumerate(g):
            inst = name if len(g) == 1 else f"{name}_{i}"
            instances[inst] = b.name
            types[inst] = name
    spec["hole_diameters"] = [HOLE_DIAMETER]
    spec["scoring"] = dict(SCORING)
    return spec, instances, types, frames


def import_model(path, mesh_dir_name="meshes") -> ImportedModel:
    bodies, notes, _ = read_model(path, mesh_dir_name)
    if not bodies:
        raise IkeaEnvError([f"{path}: no parts with collision geometry"])
    spec, instances, types, frames = build_spec(bodies, mesh_dir_name, notes)
    return ImportedModel(spec, instances, types, {b.name: b for b in bodies}, frames, notes)


def convert_model(model_path, out_path) -> ImportedModel:
    model_path, out_path = Path(model_path), Path(out_path)
    mesh_dir_name = out_path.stem + "_meshes"
    imp = import_model(model_path, mesh_dir_name)
    header = (f"# Part specification imported by `ikeabot import-ikea-env` from {model_path.name}.\n"
              f"# Parts in their own body frames; the assembled layout is not used.\n"
              + "".join(f"# instance {i}: body {b}\n" for i, b in imp.instances.items())
              + "".join(f"# note: {n}\n" for n in imp.notes))
    text = header + yaml.safe_dump(imp.spec, sort_keys=False, default_flow_style=None, width=100)
    # every file in its folder, all or nothing (preplan.output.write_all): the meshes first, the spec last
    folders: dict[Path, dict] = {}
    for b in imp.bodies.values():
        for fname, verts, faces in b.mesh_data:
            f = out_path.parent / fname
            folders.setdefault(f.parent, {})[f.name] = (
                lambda p, v=verts, fc=faces: trimesh.Trimesh(v, fc, process=False).export(p, file_type=Path(fname).suffix[1:]))
    folders.setdefault(out_path.parent, {})[out_path.name] = lambda p: p.write_text(text, encoding="utf-8")
    try:
        for folder, writers in folders.items():
            write_all(folder, writers)
    except OutputError as exc:
        raise IkeaEnvError([f"{out_path}: {exc}"]) from None
    return imp
