"""Search (Section IV-C): depth first over plausible matings of
subassemblies until every part is attached and no hole is unfilled.

The search grows one subassembly from the base part. At each node it takes
the first free hole (every hole must be filled in a plausible assembly, and
holes that two placed parts could share were already matched by ICP when the
later part arrived) and branches over every plausible way an unplaced part
can fill it. Identical instances are interchangeable: a branch always uses
the lowest-numbered unplaced instance of a type, candidates that place a
part identically (its symmetries) are merged, and states already explored
(the same multiset of typed placements) are skipped. Costs are non-negative,
so branches costing at least the best plausible assembly are cut.
"""
from __future__ import annotations

import dataclasses
import sys
import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ..geometry.collision import penetration_depth, point_clearance
from ..geometry.transforms import apply_dirs, apply_points, rotation_about_line
from .errors import InfeasibleError
from .icp import icp
from .mating import KitModel, angle_ok, join_transform, second_pair_angles
from .score import DEFAULT_PARAMS, ScoringParams
from .spec import Kit


@dataclass(frozen=True)
class Mating:
    a: tuple[str, int]          # (instance, hole index) already in the assembly
    b: tuple[str, int]          # (instance, hole index) of the part that joined
    fastener: str | None
    position_error: float
    direction_error: float


@dataclass(frozen=True, eq=False)
class Placed:
    instance: str
    type: str
    pose: np.ndarray
    signature: bytes


@dataclass(frozen=True, eq=False)
class Assembly:
    placed: tuple[Placed, ...]
    matings: tuple[Mating, ...]
    free: tuple[tuple[str, int], ...]     # unfilled, available hole ends in order
    fasteners_used: tuple[tuple[str, int], ...]
    cost: float
    bounds: tuple = (np.zeros(3), np.zeros(3))   # world AABB of the placed parts
    unfilled: int = 0                            # holes given up (relaxed search)

    def pose(self, instance):
        return next(p.pose for p in self.placed if p.instance == instance)

    def type_of(self, instance):
        return next(p.type for p in self.placed if p.instance == instance)

    def key(self, search) -> tuple:
        """Placements and free holes up to a permutation of identical parts."""
        P, _, _ = search._world_holes(self, self.free)
        q = np.round(P / 0.003 + 0.1234).astype(np.int64)
        free = sorted((self.type_of(i), h) + tuple(x) for (i, h), x in zip(self.free, q.tolist()))
        return tuple(sorted(p.signature for p in self.placed)) + tuple(map(tuple, free)) + (self.unfilled,)


@dataclass(frozen=True, eq=False)
class SearchResult:
    best: Assembly | None
    partial: Assembly
    plausible: int
    nodes: int
    complete: bool
    time_s: float
    unplaced: tuple[str, ...]
    dead_ends: dict = field(default_factory=dict)   # (instance, hole) -> Counter of reasons
    all_attached: "Assembly | None" = None   # best state with every part attached but holes unfilled


@dataclass
class _Candidate:
    placed: Placed
    pairs: list            # [(free index, moving hole index)]
    pos_err: np.ndarray
    dir_err: np.ndarray
    cost: float
    fasteners: Counter


def choose_base(kit: Kit) -> str:
    if kit.base:
        return kit.base
    return sorted(kit.parts, key=lambda p: (-p.volume, -len(p.holes), p.name))[0].name


class Search:
    def __init__(self, kit: Kit, params: ScoringParams = DEFAULT_PARAMS, progress=None, all_optional=False,
                 max_unfilled: int | None = None):
        self.all_optional = all_optional
        self.max_unfilled = max_unfilled
        self.kit = kit
        self.params = params
        self.model = KitModel(kit)
        self.progress = progress
        self.instances = kit.instances
        self.by_type = {}
        for inst, t in self.instances:
            self.by_type.setdefault(t, []).append(inst)

    # -- world views of a state -------------------------------------------
    def _world_holes(self, asm: Assembly, holes):
        P, D, X = [], [], []
        poses = {p.instance: (p.pose, p.type) for p in asm.placed}
        for inst, i in holes:
            T, t = poses[inst]
            pm = self.model.parts[t]
            P.append(apply_points(T, pm.Q[i:i + 1])[0])
            D.append(apply_dirs(T, pm.E[i:i + 1])[0])
            X.append(apply_dirs(T, pm.X[i:i + 1])[0])
        return np.array(P).reshape(-1, 3), np.array(D).reshape(-1, 3), np.array(X).reshape(-1, 3)

    def _free_instance(self, asm: Assembly, t: str):
        used = {p.instance for p in asm.placed}
        for inst in self.by_type[t]:
            if inst not in used:
                return inst
        return None

    # -- candidate generation ----------------------------------------------
    def candidates(self, asm: Assembly, hole_pos: int, reasons: Counter) -> list[_Candidate]:
        params = self.params
        free = asm.free
        P, D, X = self._world_holes(asm, free)
        inst_a, ia = free[hole_pos]
        ta = asm.type_of(inst_a)
        hole_a = self.model.parts[ta].part.holes[ia]
        p, d = P[hole_pos], D[hole_pos]
        free_types = [asm.type_of(i) for i, _ in free]
        out: dict[bytes, _Candidate] = {}
        ang_tol = np.radians(params.angle_tolerance_deg)
        tried = False
        for part in self.kit.parts:
            inst_b = self._free_instance(asm, part.name)
            if inst_b is None:
                continue
            pm = self.model.parts[part.name]
            allowed = np.array([[self.model.compat(free_types[k], free[k][1], part.name, j)[0]
                                 for j in range(len(part.holes))] for k in range(len(free))],
                               bool).reshape(len(free), len(part.holes))
            for j, hole_b in enumerate(part.holes):
                if not allowed[hole_pos, j]:
                    continue
                tried = True
                T0 = join_transform(p, d, pm.Q[j], pm.E[j])
                Qw, Ew = apply_points(T0, pm.Q), apply_dirs(T0, pm.E)
                others = [(k, jj) for k in range(len(free)) for jj in range(len(part.holes))
                          if k != hole_pos and jj != j and allowed[k, jj]
                          and hole_b.through != jj]
                phis = second_pair_angles(p, d, Qw, Ew, P, D, others, params)
                constrained = hole_a.angles is not None and hole_b.angles is not None
                xb0 = apply_dirs(T0, pm.X[j:j + 1])[0]
                if constrained:
                    base = -np.arctan2(np.dot(np.cross(X[hole_pos], xb0), d), np.dot(X[hole_pos], xb0))
                    discrete = [base + a for a in hole_a.angles]
                    phis = [f for f in phis if angle_ok(X[hole_pos], rotation_about_line(p, d, f)[:3, :3] @ xb0,
                                                         d, hole_a.angles, ang_tol)]
                else:
                    n = max(1, params.default_orientations)
                    discrete = [2 * np.pi * i / n for i in range(n)]
                single = not phis
                for phi in (phis or discrete):
                    T = rotation_about_line(p, d, phi) @ T0
                    c = self._validate(asm, free, P, D, X, allowed, hole_pos, part, inst_b, j, T, reasons)
                    if c is None:
                        continue
                    prev = out.get(c.placed.signature)
                    if prev is None or c.cost < prev.cost - 1e-12:
                        out[c.placed.signature] = c
                    if single and not constrained and params.first_valid_orientation:
                        break
        if not tried:
            reasons["no unplaced part has a compatible hole"] += 1
        return sorted(out.values(), key=lambda c: (c.cost, c.placed.signature))

    def _validate(self, asm, free, P, D, X, allowed, hole_pos, part, inst_b, j, T, reasons):
        params = self.params
        pm = self.model.parts[part.name]
        match = icp(P, D, pm.Q, pm.E, allowed, T, params, forced=[(hole_pos, j)])
        T = match.transform
        pairs = list(match.pairs)
        # a pass-through hole's two ends cannot both be used
        used_b = {jj for _, jj in pairs}
        used_a = {free[k] for k, _ in pairs}
        holes_b = part.holes
        if any(holes_b[jj].through in used_b for jj in used_b):
            reasons["both ends of a pass-through hole"] += 1
            return None
        if np.any(match.position_errors > params.position_tolerance) or np.any(
                match.direction_errors > np.radians(params.direction_tolerance_deg)):
            reasons["holes do not line up"] += 1
            return None
        Xw = apply_dirs(T, pm.X)
        Ew = apply_dirs(T, pm.E)
        fasteners = Counter(dict(asm.fasteners_used))
        tag_cost = 0.0
        for k, jj in pairs:
            ta = asm.type_of(free[k][0])
            ha = self.model.parts[ta].part.holes[free[k][1]]
            hb = holes_b[jj]
            if ha.angles is not None and hb.angles is not None and not angle_ok(
                    X[k], Xw[jj], D[k], ha.angles, np.radians(params.angle_tolerance_deg)):
                reasons["rotation not among the holes' allowed angles"] += 1
                return None
            tag_cost += params.w_tag_mismatch * (ha.tag is not None and hb.tag is not None and ha.tag != hb.tag)
            f = self.model.compat(ta, free[k][1], part.name, jj)[1]
            if f is not None:
                fasteners[f] += 1
                if f in self.model.fastener_counts and fasteners[f] > self.model.fastener_counts[f]:
                    reasons[f"no {f} left"] += 1
                    return None
        cost = params.w_mating + tag_cost
        cost += params.w_position * float(np.sum(match.position_errors)) / params.position_tolerance
        cost += params.w_direction * float(np.sum(match.direction_errors)) / np.radians(params.direction_tolerance_deg)
        # collisions with every placed part
        col = pm.collider
        for pl in asm.placed:
            other = self.model.parts[pl.type]
            if not (part.collides and other.part.collides):
                continue
            depth = penetration_depth(col, T, other.collider, pl.pose)
            reject = params.penetration_reject + params.penetration_reject_fraction * min(
                pm.thickness, other.thickness)
            if depth > reject:
                reasons[f"collides with {pl.instance}"] += 1
                return None
            if depth > params.penetration_allowance:
                cost += params.w_penetration * (depth - params.penetration_allowance) / max(
                    reject - params.penetration_allowance, 1e-9)
        # holes left free: covered (unusable) or crowded
        retired_a = set()
        for k, _ in pairs:
            inst, i = free[k]
            th = self.model.parts[asm.type_of(inst)].part.holes[i].through
            if th is not None:
                retired_a.add((inst, th))
        aabb = col.world_aabb(T)
        r = params.proximity_radius
        for k, fh in enumerate(free):
            if fh in used_a or fh in retired_a or not part.collides:
                continue
            probe = P[k] - D[k] * params.hole_probe_offset
            if not (np.all(probe >= aabb[0] - r) and np.all(probe <= aabb[1] + r)):
                continue
            cl = point_clearance(col, T, probe)
            if cl < 0 and params.reject_covered_holes:
                reasons[f"covers hole {fh[0]}.{fh[1]}"] += 1
                return None
            if cl < r:
                cost += params.w_proximity * (1 - cl / r)
        Qw = apply_points(T, pm.Q)
        retired_b = {holes_b[jj].through for jj in used_b if holes_b[jj].through is not None}
        for jj in range(len(holes_b)):
            if jj in used_b or jj in retired_b:
                continue
            probe = Qw[jj] - Ew[jj] * params.hole_probe_offset
            for pl in asm.placed:
                if not self.model.parts[pl.type].part.collides:
                    continue
                c2 = self.model.parts[pl.type].collider
                a2 = c2.world_aabb(pl.pose)
                if not (np.all(probe >= a2[0] - r) and np.all(probe <= a2[1] + r)):
                    continue
                cl = point_clearance(c2, pl.pose, probe)
                if cl < 0 and params.reject_covered_holes:
                    reasons[f"its hole {jj} would be covered by {pl.instance}"] += 1
                    return None
                if cl < r:
                    cost += params.w_proximity * (1 - cl / r)
        placed = Placed(inst_b, part.name, T, pm.signature(T))
        return _Candidate(placed, pairs, match.position_errors, match.direction_errors, cost, fasteners)

    def apply(self, asm: Assembly, cand: _Candidate) -> Assembly:
        free = asm.free
        inst_b = cand.placed.instance
        part = self.model.parts[cand.placed.type].part
        matings = list(asm.matings)
        used_a, used_b, retired = set(), set(), set()
        for n, (k, jj) in enumerate(cand.pairs):
            inst, i = free[k]
            ha = self.model.parts[asm.type_of(inst)].part.holes[i]
            f = self.model.compat(asm.type_of(inst), i, part.name, jj)[1]
            matings.append(Mating((inst, i), (inst_b, jj), f, float(cand.pos_err[n]), float(cand.dir_err[n])))
            used_a.add((inst, i))
            used_b.add(jj)
            if ha.through is not None:
                retired.add((inst, ha.through))
            if part.holes[jj].through is not None:
                retired.add((inst_b, part.holes[jj].through))
        new_free = [h for h in free if h not in used_a and h not in retired]
        new_free += [(inst_b, jj) for jj in range(len(part.holes))
                     if jj not in used_b and (inst_b, jj) not in retired]
        lo, hi = self.model.parts[part.name].collider.world_aabb(cand.placed.pose)
        lo, hi = np.minimum(lo, asm.bounds[0]), np.maximum(hi, asm.bounds[1])
        grow = float(np.linalg.norm(hi - lo) - np.linalg.norm(asm.bounds[1] - asm.bounds[0]))
        return Assembly(asm.placed + (cand.placed,), tuple(matings), tuple(new_free),
                        tuple(sorted(cand.fasteners.items())),
                        asm.cost + cand.cost + self.params.w_extent * max(grow, 0.0), (lo, hi))

    def _optional(self, asm: Assembly, hole) -> bool:
        return self.all_optional or self.model.parts[asm.type_of(hole[0])].part.holes[hole[1]].optional

    def abandon(self, asm: Assembly, pos: int) -> Assembly:
        return Assembly(asm.placed, asm.matings, asm.free[:pos] + asm.free[pos + 1:], asm.fasteners_used,
                        asm.cost + self.params.w_unused_optional, asm.bounds, asm.unfilled + 1)

    def abandon_all(self, asm: Assembly) -> Assembly:
        return Assembly(asm.placed, asm.matings, (), asm.fasteners_used,
                        asm.cost + self.params.w_unused_optional * len(asm.free), asm.bounds,
                        asm.unfilled + len(asm.free))

    # -- the search ------------------------------------------------------------
    def run(self) -> SearchResult:
        t_start = time.perf_counter()
        params = self.params
        base = choose_base(self.kit)
        inst = self.by_type[base][0]
        pm = self.model.parts[base]
        root = Assembly((Placed(inst, base, np.eye(4), pm.signature(np.eye(4))),), (),
                        tuple((inst, j) for j in range(len(pm.part.holes))), (), 0.0,
                        pm.collider.world_aabb(np.eye(4)))
        n_total = len(self.instances)
        state = dict(best=None, partial=root, plausible=0, nodes=0, complete=True,
                     last_progress=t_start, dead={}, all_attached=None)
        seen = set()

        def partial_key(a: Assembly):
            return (len(a.placed), -len(a.free), -a.cost)

        def dfs(asm: Assembly):
            state["nodes"] += 1
            now = time.perf_counter()
            if state["nodes"] > params.max_nodes or now - t_start > params.time_limit_s:
                state["complete"] = False
                return
            if self.progress and now - state["last_progress"] >= params.progress_interval_s:
                state["last_progress"] = now
                best = state["best"]
                self.progress(f"preplan: {state['nodes']} nodes, {state['plausible']} plausible, "
                              f"best score {(-best.cost if best else float('nan')):.4f}, "
                              f"{now - t_start:.1f} s")
            if partial_key(asm) > partial_key(state["partial"]):
                state["partial"] = asm
            if len(asm.placed) == n_total and asm.free:
                aa = state["all_attached"]
                if aa is None or (len(asm.free), asm.cost) < (len(aa.free), aa.cost):
                    state["all_attached"] = asm
            best = state["best"]
            # admissible bound: every unplaced part costs at least one mating
            if best is not None and asm.cost + params.w_mating * (n_total - len(asm.placed)) >= best.cost - 1e-12:
                return
            key = asm.key(self)
            if key in seen:
                return
            seen.add(key)
            if not asm.free:
                if len(asm.placed) == n_total:
                    state["plausible"] += 1
                    if best is None or asm.cost < best.cost - 1e-12:
                        state["best"] = asm
                else:
                    state["dead"].setdefault(("unattached", ""), Counter())["the assembly has no free hole left"] += 1
                return
            pos = next((k for k, h in enumerate(asm.free) if not self._optional(asm, h)), None)
            if pos is None and len(asm.placed) == n_total:
                # only optional holes left: the assembly is plausible as it stands
                done = self.abandon_all(asm)
                if self.max_unfilled is not None and done.unfilled > self.max_unfilled:
                    return
                if best is None or done.cost < best.cost - 1e-12:
                    state["best"] = done
                state["plausible"] += 1
                return
            optional = pos is None
            pos = 0 if optional else pos
            reasons = Counter()
            cands = self.candidates(asm, pos, reasons)
            if not cands and not optional:
                state["dead"].setdefault(asm.free[pos], Counter()).update(reasons)
                return
            for c in cands:
                dfs(self.apply(asm, c))
                if not state["complete"]:
                    return
            if optional and (self.max_unfilled is None or asm.unfilled < self.max_unfilled):
                dfs(self.abandon(asm, pos))   # or leave this optional hole unfilled for good

        limit = sys.getrecursionlimit()
        sys.setrecursionlimit(max(limit, 10 * n_total + 1000))
        try:
            dfs(root)
        finally:
            sys.setrecursionlimit(limit)
        partial = state["partial"]
        placed = {p.instance for p in partial.placed}
        return SearchResult(state["best"], partial, state["plausible"], state["nodes"],
                            state["complete"], time.perf_counter() - t_start,
                            tuple(i for i, _ in self.instances if i not in placed), state["dead"],
                            state["all_attached"])


def without_holes(kit: Kit) -> list[str]:
    """Parts with no holes in a kit of several parts: they can never be attached, however
    the search is relaxed."""
    if sum(p.count for p in kit.parts) < 2:
        return []
    return [f"{kit.path}: part {p.name!r}, field 'holes': no holes: a part is attached through its holes, "
            "so one without any can never be assembled; expected a list of {diameter, position, direction}"
            for p in kit.parts if not p.holes]


def precheck(kit: Kit, model: KitModel | None = None) -> list[str]:
    """Problems that make every assembly implausible, found without search."""
    model = model or KitModel(kit)
    problems = []
    for part in kit.parts:
        for h in part.holes:
            if not h.optional and not model.has_partner(part.name, h.index) and not (
                    h.through is not None and model.has_partner(part.name, h.through)):
                what = f"fastener {h.fastener}" if h.fastener else f"diameter {h.diameter:g}"
                problems.append(f"{kit.path}: part {part.name!r}, hole {h.index} ({h.label}): no hole on "
                                f"another part can mate with it ({what}); it would stay unfilled")
    need = Counter()
    for part in kit.parts:
        for h in part.holes:
            if h.fastener and (h.through is None or h.through > h.index):
                need[h.fastener] += part.count
    for f, n in sorted(need.items()):
        have = kit.fasteners.get(f, (0, None))[0]
        if have * 2 < n:
            problems.append(f"{kit.path}: attach_parts.{f}: {have} fasteners cannot fill {n} holes "
                            f"(each joins two holes; expected at least {(n + 1) // 2})")
    return problems


def unfillable_lower_bound(kit: Kit, model: KitModel) -> int:
    """Holes that must stay unfilled however the parts go together: for each
    group of mutually compatible hole kinds, the surplus on one side."""
    count = Counter()
    for part in kit.parts:
        for h in part.holes:
            if h.kind is not None and h.mates_with:
                count[(h.kind, tuple(sorted(h.mates_with)))] += part.count
    surplus = 0
    for (kind, mates), n in count.items():
        partners = sum(m for (k2, m2), m in count.items() if k2 in mates and kind in m2)
        surplus += max(0, n - partners)
    return surplus


def plan_assembly(kit: Kit, params: ScoringParams = DEFAULT_PARAMS, progress=None) -> SearchResult:
    """Run the preplanner; raises :class:`InfeasibleError` with a report
    naming the unfilled holes and the best partial assembly when no
    plausible assembly exists."""
    started = time.perf_counter()
    holeless = without_holes(kit)
    if holeless:
        raise InfeasibleError(holeless)
    s = Search(kit, params, progress)
    problems = precheck(kit, s.model)
    if problems and not params.relax_unfilled_holes:
        raise InfeasibleError(problems)
    result = s.run() if not problems else None
    if (result is None or result.best is None) and params.relax_unfilled_holes:
        # give up as few holes as possible: from a counting lower bound up
        # (iterative deepening), then without a limit
        deadline = started + params.time_limit_s   # one budget for the whole run
        rparams = params.with_(w_unused_optional=params.w_unfilled_relaxed)
        incumbent = None
        if result is not None and result.all_attached is not None:
            # the strict search already attached every part: that, with its
            # unfilled holes given up, is a relaxed plausible assembly
            incumbent = Search(kit, rparams, all_optional=True).abandon_all(result.all_attached)
        k0 = max(1, unfillable_lower_bound(kit, s.model))
        ks = [k0, k0 + 1, k0 + 2, None]
        if incumbent is not None:
            ks = [k for k in range(k0, incumbent.unfilled)][:3]
        for k in ks:
            left = deadline - time.perf_counter()
            if left <= 0:
                break
            relaxed = Search(kit, rparams.with_(time_limit_s=left), progress, all_optional=True, max_unfilled=k)
            r2 = relaxed.run()
            if r2.best is not None or result is None:
                result = r2
            if r2.best is not None:
                break
        if result.best is None and incumbent is not None:
            result = dataclasses.replace(result, best=incumbent, plausible=1)
    result = dataclasses.replace(result, time_s=time.perf_counter() - started)
    if result.best is None:
        raise InfeasibleError(infeasibility_report(kit, result), result)
    return result


def infeasibility_report(kit: Kit, result: SearchResult) -> list[str]:
    part = result.partial
    lines = [f"{kit.path}: no plausible assembly found "
             f"({'searched exhaustively' if result.complete else 'search budget exhausted'}, "
             f"{result.nodes} nodes)"]
    lines.append(f"{kit.path}: best partial assembly attaches {len(part.placed)} of "
                 f"{len(part.placed) + len(result.unplaced)} parts: "
                 + ", ".join(p.instance for p in part.placed))
    if result.unplaced:
        lines.append(f"{kit.path}: unattached parts: {', '.join(result.unplaced)}")
    for inst, i in part.free:
        t = part.type_of(inst)
        h = kit.part(t).holes[i]
        why = result.dead_ends.get((inst, i))
        reason = ("; ".join(f"{r} ({n}x)" for r, n in sorted(why.items(), key=lambda x: (-x[1], x[0]))[:3])
                  if why else "no candidate reached")
        lines.append(f"{kit.path}: unfilled hole: part {t!r} ({inst}), hole {i} ({h.label}) at "
                     f"{np.round(h.position, 4).tolist()}: {reason}")
    return lines
