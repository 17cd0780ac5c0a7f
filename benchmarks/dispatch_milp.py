"""The exact optimal makespan of the dispatcher benchmark's kits as a mixed-integer program (HiGHS).

    .venv/bin/python benchmarks/dispatch_milp.py [--tables 3] [--sizes 3] [--limit 600] [--show]

The kit is benchmarks/dispatch_optimum.py's (and the dispatcher's rules on benchmarks/dispatch.py's
recipes): every leg is picked up by a delivery robot (20 s), handed off by it to an assembly robot
(6 s, both robots) and attached by that assembly robot (58 s); each table is flipped (50 s) by any two
robots with empty arms once its four legs are attached; a robot holds one leg at a time.

Model. Two reductions that keep the optimum: a delivery robot picks a leg up just before it hands it
off (a pick-up earlier only holds the leg longer), and an assembly robot attaches a leg just after it
takes it (later only delays the flip). So leg i is one variable, its hand-off start h_i, and two
blocks: [h_i − 20, h_i + 6] on its delivery robot and [h_i, h_i + 64] on its assembly robot; table t
is its flip start f_t, a block [f_t, f_t + 50] on two robots of any role. Binaries choose each
leg's delivery and assembly robot and each flip's two robots, and order every pair of blocks that
may share a robot (big-M disjunctions, M = an upper bound from a schedule); the makespan C is at
least every flip's end. Symmetry: the legs of a table are handed off in index order, the tables
flipped in index order, leg 0 goes to the first robot of each role. scipy.optimize.milp (HiGHS,
branch and cut) returns the optimum with a proof (its dual bound meets it), or at the time limit the
best schedule and the proven lower bound (the dual bound, which may be far stronger than the
combinatorial bounds of benchmarks/dispatch.py).
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp
from scipy.sparse import coo_matrix

PICK, HAND, ATTACH, FLIP = 20.0, 6.0, 58.0, 50.0
DBLOCK, ABLOCK = PICK + HAND, HAND + ATTACH  # 26 s on the delivery robot, 64 s on the assembly robot


class Model:
    """Variables by name, rows as (coefficients, lower, upper)."""

    def __init__(self):
        self.names: list[str] = []
        self.lo: list[float] = []
        self.hi: list[float] = []
        self.integer: list[int] = []
        self.rows: list[tuple[dict, float, float]] = []

    def var(self, name: str, lo: float = 0.0, hi: float = np.inf, integer: bool = False) -> int:
        self.names.append(name)
        self.lo.append(lo)
        self.hi.append(hi)
        self.integer.append(1 if integer else 0)
        return len(self.names) - 1

    def row(self, coef: dict, lo: float = -np.inf, hi: float = np.inf) -> None:
        self.rows.append((coef, lo, hi))

    def solve(self, objective: dict, limit_s: float):
        c = np.zeros(len(self.names))
        for k, v in objective.items():
            c[k] = v
        r, cidx, vals, lo, hi = [], [], [], [], []
        for n, (coef, a, b) in enumerate(self.rows):
            for k, v in coef.items():
                r.append(n)
                cidx.append(k)
                vals.append(v)
            lo.append(a)
            hi.append(b)
        A = coo_matrix((vals, (r, cidx)), shape=(len(self.rows), len(self.names))).tocsr()
        return milp(c, constraints=LinearConstraint(A, lo, hi), integrality=np.array(self.integer),
                    bounds=Bounds(self.lo, self.hi), options={"time_limit": limit_s, "disp": False})


def build(tables: int, nd: int, na: int, upper: float) -> tuple[Model, dict]:
    """The model for `tables` tables, nd delivery and na assembly robots; `upper`: a makespan some
    schedule reaches (the big M and the variables' upper bound)."""
    m = Model()
    legs = 4 * tables
    M = upper
    robots = [("d", k) for k in range(nd)] + [("a", k) for k in range(na)]
    h = [m.var(f"h{i}", PICK, upper) for i in range(legs)]
    f = [m.var(f"f{t}", 0.0, upper) for t in range(tables)]
    C = m.var("C", 0.0, upper)
    x = [[m.var(f"x{i},{d}", 0, 1, True) for d in range(nd)] for i in range(legs)]
    y = [[m.var(f"y{i},{a}", 0, 1, True) for a in range(na)] for i in range(legs)]
    z = [[m.var(f"z{t},{r}", 0, 1, True) for r in range(len(robots))] for t in range(tables)]
    for i in range(legs):
        m.row({v: 1.0 for v in x[i]}, 1, 1)
        m.row({v: 1.0 for v in y[i]}, 1, 1)
    for t in range(tables):
        m.row({v: 1.0 for v in z[t]}, 2, 2)
        m.row({C: 1.0, f[t]: -1.0}, FLIP)  # C >= f_t + 50
        for i in range(4 * t, 4 * t + 4):
            m.row({f[t]: 1.0, h[i]: -1.0}, ABLOCK)  # the flip after the table's attachments
            if i > 4 * t:
                m.row({h[i]: 1.0, h[i - 1]: -1.0}, 0.0)  # symmetry: a table's legs in index order
        if t:
            m.row({f[t]: 1.0, f[t - 1]: -1.0}, 0.0)  # symmetry: tables flipped in index order
    m.lo[x[0][0]] = m.lo[y[0][0]] = 1.0  # symmetry: leg 0 to the first robot of each role

    def disjoint(s1: dict, len1: float, s2: dict, len2: float, same: list[tuple[int, int]], fixed=None):
        """Blocks [s1, s1 + len1] and [s2, s2 + len2] (start = a dict of coefficients plus a constant
        under key None) do not overlap when both are on one robot (`same`: its two assignment
        variables, for each robot they could share): one order binary o (1: block 1 first)."""
        o = None
        if fixed is None:
            o = m.var(f"o{len(m.names)}", 0, 1, True)
        for u, v in same:
            # block 1 first: s2 >= s1 + len1 - M (1 - o) - M (2 - u - v)
            if fixed is None or fixed == 1:
                coef = _sub(s2, s1)
                const = coef.pop(None, 0.0)
                if o is not None:
                    coef[o] = coef.get(o, 0.0) - M
                coef[u] = coef.get(u, 0.0) - M
                coef[v] = coef.get(v, 0.0) - M
                m.row(coef, len1 - const - (M if o is not None else 0.0) - 2 * M)
            if fixed is None or fixed == 0:
                coef = _sub(s1, s2)
                const = coef.pop(None, 0.0)
                if o is not None:
                    coef[o] = coef.get(o, 0.0) + M
                coef[u] = coef.get(u, 0.0) - M
                coef[v] = coef.get(v, 0.0) - M
                m.row(coef, len2 - const - 2 * M)

    dstart = [{h[i]: 1.0, None: -PICK} for i in range(legs)]
    astart = [{h[i]: 1.0} for i in range(legs)]
    fstart = [{f[t]: 1.0} for t in range(tables)]
    for i in range(legs):
        for j in range(i + 1, legs):
            same_table = i // 4 == j // 4
            disjoint(dstart[i], DBLOCK, dstart[j], DBLOCK, [(x[i][d], x[j][d]) for d in range(nd)],
                     1 if same_table else None)
            disjoint(astart[i], ABLOCK, astart[j], ABLOCK, [(y[i][a], y[j][a]) for a in range(na)],
                     1 if same_table else None)
    for i in range(legs):
        for t in range(tables):
            dz = [(x[i][d], z[t][robots.index(("d", d))]) for d in range(nd)]
            az = [(y[i][a], z[t][robots.index(("a", a))]) for a in range(na)]
            own = i // 4 == t
            disjoint(dstart[i], DBLOCK, fstart[t], FLIP, dz, 1 if own else None)
            disjoint(astart[i], ABLOCK, fstart[t], FLIP, az, 1 if own else None)
    for t in range(tables):
        for s in range(t + 1, tables):
            disjoint(fstart[t], FLIP, fstart[s], FLIP, [(z[t][r], z[s][r]) for r in range(len(robots))], 1)
    return m, {"h": h, "f": f, "C": C, "x": x, "y": y, "z": z, "robots": robots}


def _sub(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = out.get(k, 0.0) - v
    return out


def optimum(tables: int, nd: int, na: int, upper: float, limit_s: float = 600.0):
    """(status text, best makespan or None, proven lower bound, solution vector, index maps)."""
    if nd < 1 or na < 1:
        return "infeasible", None, None, None, None
    m, ix = build(tables, nd, na, upper)
    res = m.solve({ix["C"]: 1.0}, limit_s)
    bound = getattr(res, "mip_dual_bound", None)
    best = float(res.fun) if res.x is not None else None
    if res.status == 0:
        return "optimal", best, best, res.x, ix
    return res.message, best, bound, res.x, ix


def schedule_lines(x, ix, tables: int) -> list[str]:
    out = []
    robots = ix["robots"]
    for i, hv in enumerate(ix["h"]):
        d = next(k for k, v in enumerate(ix["x"][i]) if x[v] > 0.5)
        a = next(k for k, v in enumerate(ix["y"][i]) if x[v] > 0.5)
        h = x[hv]
        out.append((h - PICK, f"leg {i:2}: pick {h - PICK:5.0f}-{h:5.0f} by d{d}, hand-off {h:5.0f}-{h + HAND:5.0f} "
                              f"to a{a}, attach {h + HAND:5.0f}-{h + ABLOCK:5.0f}"))
    for t, fv in enumerate(ix["f"]):
        who = [f"{robots[r][0]}{robots[r][1]}" for r, v in enumerate(ix["z"][t]) if x[v] > 0.5]
        out.append((x[fv], f"table {t}: flip {x[fv]:5.0f}-{x[fv] + FLIP:5.0f} by {' and '.join(who)}"))
    return [s for _, s in sorted(out)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tables", default="3")
    ap.add_argument("--sizes", default="3")
    ap.add_argument("--limit", type=float, default=600.0, help="seconds of HiGHS per case")
    ap.add_argument("--upper", type=float, default=None,
                    help="a makespan some schedule reaches (default: the sequential sum of the kit)")
    ap.add_argument("--show", action="store_true", help="print the optimal schedule")
    args = ap.parse_args()
    a, b = (int(v) for v in args.sizes.split("-")) if "-" in args.sizes else (int(args.sizes),) * 2
    import os
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    print("| kit | robots (d+a) | optimum | proven lower bound | HiGHS | CPU s | wall s |")
    print("|---|---|---|---|---|---|---|")
    for tables in (int(v) for v in args.tables.split(",")):
        for n in range(a, b + 1):
            nd, na = n // 2, n - n // 2
            upper = args.upper or tables * (4 * (PICK + 2 * HAND + ATTACH) + 2 * FLIP)
            c0, w0 = time.process_time(), time.perf_counter()
            status, best, bound, x, ix = optimum(tables, nd, na, upper, args.limit)
            cpu, wall = time.process_time() - c0, time.perf_counter() - w0
            name = "Lack" if tables == 1 else f"{tables} Lack tables"
            fmt = lambda v: "–" if v is None else f"{v:.1f}"  # noqa: E731
            print(f"| {name} | {n} ({nd}+{na}) | {fmt(best)} | {fmt(bound)} | {status} | {cpu:.1f} | {wall:.0f} |")
            if args.show and x is not None:
                for line in schedule_lines(x, ix, tables):
                    print("    " + line)
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
