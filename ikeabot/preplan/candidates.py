"""Candidate placements: every plausible way an unplaced part can fill one free hole.

A placement is aligned on the hole pair, refined by ICP over the other holes, and
checked: each rejection is counted under its `Reason` (the infeasibility report
names the most frequent ones per unfilled hole).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from ..geometry.collision import penetration_depth, point_clearance
from ..geometry.transforms import apply_dirs, apply_points, rotation_about_line
from .assembly import Assembly, Placed, world_holes
from .icp import icp
from .mating import KitModel, angle_ok, join_transform, second_pair_angles
from .score import ScoringParams
from .spec import Kit


class Reason:
    """Why a candidate placement was rejected, as the infeasibility report words it."""

    NO_COMPATIBLE_HOLE = "no unplaced part has a compatible hole"
    BOTH_THROUGH_ENDS = "both ends of a pass-through hole"
    MISALIGNED = "holes do not line up"
    ANGLE_NOT_ALLOWED = "rotation not among the holes' allowed angles"
    NO_FREE_HOLE = "the assembly has no free hole left"

    @staticmethod
    def no_fastener_left(fastener: str) -> str:
        return f"no {fastener} left"

    @staticmethod
    def collides_with(instance: str) -> str:
        return f"collides with {instance}"

    @staticmethod
    def covers_hole(instance: str, hole: int) -> str:
        return f"covers hole {instance}.{hole}"

    @staticmethod
    def own_hole_covered(hole: int, instance: str) -> str:
        return f"its hole {hole} would be covered by {instance}"


@dataclass
class Candidate:
    """A placement of an unplaced part that fills a free hole, with its matings and cost."""

    placed: Placed
    pairs: list            # [(free index, moving hole index)]
    pos_err: np.ndarray
    dir_err: np.ndarray
    cost: float
    fasteners: Counter


class Candidates:
    """The candidate placements of a kit's parts into the free holes of an assembly."""

    def __init__(self, kit: Kit, model: KitModel, params: ScoringParams):
        self.kit, self.model, self.params = kit, model, params
        self.by_type: dict[str, list[str]] = {}
        for inst, t in kit.instances:
            self.by_type.setdefault(t, []).append(inst)

    def _free_instance(self, asm: Assembly, t: str):
        used = {p.instance for p in asm.placed}
        for inst in self.by_type[t]:
            if inst not in used:
                return inst
        return None

    def candidates(self, asm: Assembly, hole_pos: int, reasons: Counter) -> list[Candidate]:
        params = self.params
        free = asm.free
        P, D, X = world_holes(self.model, asm, free)
        inst_a, ia = free[hole_pos]
        ta = asm.type_of(inst_a)
        hole_a = self.model.parts[ta].part.holes[ia]
        p, d = P[hole_pos], D[hole_pos]
        free_types = [asm.type_of(i) for i, _ in free]
        out: dict[bytes, Candidate] = {}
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
                    c = self.check(asm, free, P, D, X, allowed, hole_pos, part, inst_b, j, T, reasons)
                    if c is None:
                        continue
                    prev = out.get(c.placed.signature)
                    if prev is None or c.cost < prev.cost - 1e-12:
                        out[c.placed.signature] = c
                    if single and not constrained and params.first_valid_orientation:
                        break
        if not tried:
            reasons[Reason.NO_COMPATIBLE_HOLE] += 1
        return sorted(out.values(), key=lambda c: (c.cost, c.placed.signature))

    def check(self, asm, free, P, D, X, allowed, hole_pos, part, inst_b, j, T, reasons):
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
            reasons[Reason.BOTH_THROUGH_ENDS] += 1
            return None
        if np.any(match.position_errors > params.position_tolerance) or np.any(
                match.direction_errors > np.radians(params.direction_tolerance_deg)):
            reasons[Reason.MISALIGNED] += 1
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
                reasons[Reason.ANGLE_NOT_ALLOWED] += 1
                return None
            tag_cost += params.w_tag_mismatch * (ha.tag is not None and hb.tag is not None and ha.tag != hb.tag)
            f = self.model.compat(ta, free[k][1], part.name, jj)[1]
            if f is not None:
                fasteners[f] += 1
                if f in self.model.fastener_counts and fasteners[f] > self.model.fastener_counts[f]:
                    reasons[Reason.no_fastener_left(f)] += 1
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
                reasons[Reason.collides_with(pl.instance)] += 1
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
                reasons[Reason.covers_hole(*fh)] += 1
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
                    reasons[Reason.own_hole_covered(jj, pl.instance)] += 1
                    return None
                if cl < r:
                    cost += params.w_proximity * (1 - cl / r)
        placed = Placed(inst_b, part.name, T, pm.signature(T))
        return Candidate(placed, pairs, match.position_errors, match.direction_errors, cost, fasteners)
