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

import numpy as np

from .assembly import Assembly, Mating, Placed, SearchResult  # noqa: F401  (Mating: re-exported)
from .candidates import Candidate, Candidates, Reason
from .errors import InfeasibleError
from .feasibility import infeasibility_report, precheck, unfillable_lower_bound, without_holes
from .mating import KitModel
from .score import DEFAULT_PARAMS, ScoringParams
from .spec import Kit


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
        self.candidates = Candidates(kit, self.model, params)
        self.by_type = self.candidates.by_type

    def apply(self, asm: Assembly, cand: Candidate) -> Assembly:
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
            key = asm.key(self.model)
            if key in seen:
                return
            seen.add(key)
            if not asm.free:
                if len(asm.placed) == n_total:
                    state["plausible"] += 1
                    if best is None or asm.cost < best.cost - 1e-12:
                        state["best"] = asm
                else:
                    state["dead"].setdefault(("unattached", ""), Counter())[Reason.NO_FREE_HOLE] += 1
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
            cands = self.candidates.candidates(asm, pos, reasons)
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
        if result is None:  # the strict search was skipped (problems) and no time was left for a relaxed one
            raise InfeasibleError(problems + [f"{kit.path}: no relaxed search ran: the time limit "
                                              f"({params.time_limit_s:g} s) was used up before it"])
        if result.best is None and incumbent is not None:
            result = dataclasses.replace(result, best=incumbent, plausible=1)
    result = dataclasses.replace(result, time_s=time.perf_counter() - started)
    if result.best is None:
        raise InfeasibleError(infeasibility_report(kit, result), result)
    return result
