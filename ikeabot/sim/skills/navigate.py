"""Navigate: drive a base to a goal (x, y, yaw) around parts and robots (Section VI).

    Navigate(robot, goal=(x, y, yaw), obstacles=[part body ids], others=[other RobotHandles])

Planning (once at the start; again, with the robots that stand still as obstacles, when there is
no progress for half of `stall`): an occupancy grid (`RES` m cells) over the floor, a cell blocked
when the robot's disc (`RADIUS`, the base's half diagonal) around its centre would touch an
obstacle's footprint (the convex hull of its geoms' projected boxes); a shortest 8-connected
path on the free cells (Dijkstra on a sparse graph, scipy.sparse.csgraph), then the path
shortened by line of sight. When the goal itself is closer to a part than
the disc allows (a pick-up pose beside a leg), the final stretch is a straight line from the
nearest free cell along which the base RECTANGLE at the goal heading stays clear.

Following: pure pursuit (a carrot 0.12 m along the path past the robot's projection on its
segment; 0.4 m with another robot within 1.5 m, to leave room to swerve), the lookahead halved
until the straight line to the carrot stays on free cells (a carrot past a corner would take the
base across it, inside the clearance the planner kept), gives the preferred velocity (≤ 0.8 m/s·speed, slowing down
near the goal); reciprocal avoidance between moving robots picks, among sampled velocities, the
one closest to the preferred that keeps out of the other robots' reciprocal velocity obstacles
(a moving robot is assumed to take half of the avoidance, as in RVO, with a bias to pass on the
right; a robot standing still is a plain velocity obstacle; one standing beside the goal, as when
two robots meet to carry something, is kept at the base's width), and that stays on free cells; yaw turns to the goal heading on the way.
The pursuit and the avoidance are updated every `UPDATE_S` (0.04 s: every second 50 Hz tick) and
their command is held in between, except within `NEAR_GOAL` (0.15 m) of the goal, where they run
every tick; the checks below read the state every tick.

Done within `tol` m and 1° of the goal. Failed: 'blocked' (no path; no progress for `stall` s;
within 5 cm of the goal, no progress of 2 mm (the heading counted at 0.3 m/rad) for `stall` s, or
another robot standing still nearer the goal than the avoidance lets this base come to it, for
1 s: the caller can choose another stance), 'timeout'.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from ..robot import youbot
from ..robot.handle import RobotHandle
from .status import DONE, RUNNING, Skill, failed

RES = 0.05
RADIUS = 0.34  # half diagonal of the 0.570 × 0.360 base (0.337)
MARGIN = 0.03
UPDATE_S = 0.04  # s between pursuit and avoidance updates (25 Hz); the command is held in between
NEAR_GOAL = 0.15  # m: within this of the goal they update every control tick
YAW_M = 0.3  # m per rad: the heading's share of the pose error by which progress near the goal is judged
KEPT_OUT_S = 1.0  # s that a robot standing by keeps the goal out of reach before that fails as 'blocked'


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise) of 2-D points, monotone chain."""
    pts = sorted(set(map(tuple, np.round(points, 9))))
    if len(pts) <= 2:
        return np.asarray(pts)

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.asarray(lower[:-1] + upper[:-1])


def footprint(model, data, body: int) -> np.ndarray:
    """The convex hull of the floor projection of a body's colliding geoms' bounding boxes (N×2): each
    geom's box in its own frame (`model.geom_aabb`: a box's, a cylinder's or capsule's, a mesh's)."""
    pts = []
    for g in range(model.ngeom):
        if model.geom_bodyid[g] != body or (model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0):
            continue
        R = data.geom_xmat[g].reshape(3, 3)
        c = data.geom_xpos[g] + R @ model.geom_aabb[g, :3]
        h = model.geom_aabb[g, 3:]
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    pts.append((c + R @ (h * [sx, sy, sz]))[:2])
    return _hull(np.asarray(pts)) if pts else np.zeros((0, 2))


def poly_distance(poly: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance from each point (M×2) to a convex polygon (0 inside)."""
    n = len(poly)
    if n == 0:
        return np.full(len(pts), np.inf)
    inside = np.ones(len(pts), bool)
    best = np.full(len(pts), np.inf)
    for k in range(n):
        a, b = poly[k], poly[(k + 1) % n]
        e = b - a
        w = pts - a
        wx, wy = w[:, 0], w[:, 1]
        cr = e[0] * wy - e[1] * wx
        inside &= cr >= 0
        u = np.clip((w @ e) / max(e @ e, 1e-12), 0, 1)
        # the distance to the edge, |w - u e|, as sqrt(dx^2 + dy^2): the operations np.linalg.norm makes
        # along a row of two, in the same order (the same bits), without its reduction over rows of two
        dx, dy = wx - u * e[0], wy - u * e[1]
        np.minimum(best, np.sqrt(dx * dx + dy * dy), out=best)
    return np.where(inside, 0.0, best)


def base_rect(x: float, y: float, yaw: float, grow: float = 0.0) -> np.ndarray:
    hx, hy = youbot.BASE_SIZE[0] / 2 + grow, youbot.BASE_SIZE[1] / 2 + grow
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    return corners @ np.array([[c, s], [-s, c]]) + [x, y]


def polys_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test for two convex polygons."""
    for poly in (a, b):
        for k in range(len(poly)):
            e = poly[(k + 1) % len(poly)] - poly[k]
            axis = np.array([-e[1], e[0]])
            pa, pb = a @ axis, b @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


class Grid:
    """Occupancy of the floor for one robot's disc."""

    def __init__(self, polys, lo, hi, radius=RADIUS + MARGIN):
        self.polys = polys
        self.lo = np.asarray(lo, float)
        self.n = np.maximum(1, np.ceil((np.asarray(hi) - self.lo) / RES).astype(int) + 1)
        xs = self.lo[0] + RES * np.arange(self.n[0])
        ys = self.lo[1] + RES * np.arange(self.n[1])
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        pts = np.column_stack([X.ravel(), Y.ravel()])
        d = np.full(len(pts), np.inf)
        for p in polys:
            d = np.minimum(d, poly_distance(p, pts))
        self.clear = d.reshape(self.n)  # distance to the nearest obstacle
        self.radius = radius
        self.free = self.clear > radius
        self._lo = (float(self.lo[0]), float(self.lo[1]))  # plain floats for the per-tick look-ups
        self._n = (int(self.n[0]), int(self.n[1]))
        self._top = self.n - 1
        self._rows = None  # self.free and self.clear as nested lists, for segment_free (built on first use)
        self._clear_rows = None

    def cell(self, p) -> tuple[int, int]:
        i = min(max(int(round((float(p[0]) - self._lo[0]) / RES)), 0), self._n[0] - 1)
        j = min(max(int(round((float(p[1]) - self._lo[1]) / RES)), 0), self._n[1] - 1)
        return i, j

    def point(self, c) -> np.ndarray:
        return self.lo + RES * np.asarray(c, float)

    def is_free(self, p) -> bool:
        return bool(self.free[self.cell(p)])

    def line_free(self, a, b) -> bool:
        a, b = np.asarray(a[:2], float), np.asarray(b[:2], float)
        n = max(2, int(np.linalg.norm(b - a) / (RES / 2)) + 1)
        pts = a + np.outer(np.linspace(0, 1, n), b - a)
        cells = np.clip(np.round((pts - self.lo) / RES).astype(int), 0, self.n - 1)
        return bool(self.free[cells[:, 0], cells[:, 1]].all())

    def lines_free(self, a, bs) -> np.ndarray:
        """`line_free(a, b)` for every b of `bs` at once: the same samples by the same arithmetic (np.linspace's
        `arange(n) * (1 / (n - 1))` with its last sample 1, np.outer's products, the same rounding to
        cells), so the same answers (tests/sim/skills/test_navigate_lines.py); one numpy pass over all
        the segments' samples instead of a dozen array operations per segment."""
        a = np.asarray(a[:2], float)
        D = np.array([np.asarray(b[:2], float) for b in bs]).reshape(-1, 2) - a
        if len(D) == 0:
            return np.zeros(0, bool)
        n = np.array([max(2, int(np.linalg.norm(d) / (RES / 2)) + 1) for d in D])
        start = np.concatenate([[0], np.cumsum(n)[:-1]])
        i = np.arange(int(n.sum())) - np.repeat(start, n)
        t = i * np.repeat(1.0 / (n - 1), n)
        t[start + n - 1] = 1.0
        pts = a + t[:, None] * np.repeat(D, n, axis=0)
        cells = np.clip(np.round((pts - self.lo) / RES).astype(int), 0, self.n - 1)
        return np.logical_and.reduceat(self.free[cells[:, 0], cells[:, 1]], start)

    def segment_free(self, ax: float, ay: float, bx: float, by: float) -> bool:
        """`line_free` for a short segment in plain floats (the per-tick form: no arrays built): the
        same samples, RES/2 apart, each rounded to its cell, and the same answer; but a sample whose
        cell is clear by `c` vouches for every sample closer to it than c - radius - 1.5 cells (the
        clearance is 1-Lipschitz, a sample is at most 0.71 cells from its cell's centre), and those
        are skipped: on open floor one look-up answers, beside a part a few."""
        length = math.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
        n = max(2, int(length / (RES / 2)) + 1)
        (lx, ly), (nx_, ny_) = self._lo, self._n
        if self._rows is None:
            self._rows, self._clear_rows = self.free.tolist(), self.clear.tolist()
        rows, clear, r = self._rows, self._clear_rows, self.radius + 1.5 * RES
        step = length / (n - 1)  # m between samples
        x0, y0, sx, sy = (ax - lx) / RES, (ay - ly) / RES, (bx - ax) / RES / (n - 1), (by - ay) / RES / (n - 1)
        k = 0
        while k < n:
            i = min(max(round(x0 + sx * k), 0), nx_ - 1)
            j = min(max(round(y0 + sy * k), 0), ny_ - 1)
            if not rows[i][j]:
                return False
            safe = clear[i][j] - r  # samples closer than this to sample k are on free cells
            if safe > length - k * step:  # (also: no obstacle at all, an infinite clearance)
                return True
            k += math.ceil(safe / step) if safe > 0 else 1
        return True

    def shortest(self, start, goal):
        """Cells of a shortest 8-connected path over the free cells (Dijkstra on a sparse grid graph,
        scipy.sparse.csgraph: built with array operations, so a plan costs milliseconds), or None."""
        nx_, ny_ = (int(v) for v in self.n)
        free = self.free
        ids = np.arange(nx_ * ny_).reshape(nx_, ny_)
        rows, cols, wts = [], [], []
        for di, dj, w in ((1, 0, 1.0), (0, 1, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))):
            a = free[max(0, -di):nx_ - max(0, di), max(0, -dj):ny_ - max(0, dj)]
            b = free[max(0, di):nx_ - max(0, -di) or None, max(0, dj):ny_ - max(0, -dj) or None]
            ia = ids[max(0, -di):nx_ - max(0, di), max(0, -dj):ny_ - max(0, dj)]
            ib = ids[max(0, di):nx_ - max(0, -di) or None, max(0, dj):ny_ - max(0, -dj) or None]
            ok = a & b
            rows.append(ia[ok])
            cols.append(ib[ok])
            wts.append(np.full(int(ok.sum()), w))
        r, c, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(wts)
        G = coo_matrix((w, (r, c)), shape=(nx_ * ny_, nx_ * ny_)).tocsr()
        s, g = int(ids[start]), int(ids[goal])
        if not (free[start] and free[goal]):
            return None
        dist, pred = dijkstra(G, directed=False, indices=s, return_predecessors=True)
        if not np.isfinite(dist[g]):
            return None
        path = [g]
        while path[-1] != s:
            path.append(int(pred[path[-1]]))
        return [self.point(divmod(k, ny_)) for k in reversed(path)]


def plan(grid: Grid, start: np.ndarray, goal: np.ndarray, goal_yaw: float, polys) -> list[np.ndarray] | None:
    """Waypoints (x, y) from start to goal, or None."""
    s = grid.cell(start)
    if not grid.free[s]:  # starting next to a part (after a pick-up): leave by the nearest free cell
        s = _nearest_free(grid, start, lambda c: True)
        if s is None:
            return None
    pre = None
    g = grid.cell(goal)
    if not grid.free[g]:
        rect = base_rect(goal[0], goal[1], goal_yaw, MARGIN / 2)
        if any(polys_overlap(rect, p) for p in polys):
            return None

        def reach_goal(c):
            a = grid.point(c)
            for u in np.linspace(0, 1, max(2, int(np.linalg.norm(goal[:2] - a) / 0.04) + 1)):
                q = a + (goal[:2] - a) * u
                r = base_rect(q[0], q[1], goal_yaw, MARGIN / 2)
                if any(polys_overlap(r, p) for p in polys):
                    return False
            return True

        g = _nearest_free(grid, goal, reach_goal)
        if g is None:
            return None
        pre = grid.point(g)
    cells = grid.shortest(s, g)
    if cells is None:
        return None
    pts = [np.asarray(start[:2], float)] + cells[1:]
    if pre is not None:
        pts.append(np.asarray(goal[:2], float))
    else:
        pts[-1] = np.asarray(goal[:2], float)
    # shorten by line of sight (the final straight stretch to a goal beside a part is kept)
    out = [pts[0]]
    k = 0
    last_free = len(pts) - (2 if pre is not None else 1)
    while k < last_free:  # the farthest point in sight (the next one if none is)
        seen = np.flatnonzero(grid.lines_free(pts[k], pts[k + 2:last_free + 1]))
        j = k + 2 + int(seen[-1]) if len(seen) else k + 1
        out.append(pts[j])
        k = j
    if pre is not None:
        out.append(pts[-1])
    return out


def _nearest_free(grid: Grid, p, ok, max_dist: float = 1.0):
    """The free cell nearest to p (within max_dist) for which ok(cell) holds, or None."""
    c0 = np.array(grid.cell(p))
    r = int(max_dist / RES)
    lo, hi = np.maximum(c0 - r, 0), np.minimum(c0 + r + 1, grid.n)
    window = grid.free[lo[0]:hi[0], lo[1]:hi[1]]
    cells = np.argwhere(window) + lo
    order = np.argsort(((cells - c0) ** 2).sum(axis=1), kind="stable")
    for c in cells[order]:
        c = (int(c[0]), int(c[1]))
        if ok(c):
            return c
    return None


class Navigate(Skill):
    def __init__(self, robot: RobotHandle, goal, obstacles=(), others=(), speed: float = 1.0,
                 tol: float = 0.01, tol_deg: float = 1.0, timeout: float = 60.0, stall: float = 8.0,
                 ignore=()):
        super().__init__()
        self.robot = robot
        self.goal = np.asarray(goal, float)
        self.obstacles = list(obstacles)
        self.others = list(others)
        self.vmax = youbot.BASE_SPEED * 0.5 * speed
        self.tol, self.tol_yaw = tol, math.radians(tol_deg)
        self.timeout, self.stall = timeout, stall
        self.ignore = set(ignore)
        self._goal = (float(self.goal[0]), float(self.goal[1]))
        self.path = None
        self.k = 1
        self.best = (math.inf, 0.0)
        self.grid = None
        self.replanned = False
        self._into_part = False
        self._next_update = -math.inf  # simulated time of the next pursuit and avoidance update
        self._near = None  # (pose error, time) of the last progress within 5 cm of the goal
        self._kept_since = None  # since when a robot standing by has kept the goal out of reach

    def _plan(self, t, with_robots: bool = False):
        m, d = self.robot.model, self.robot.data
        polys = [footprint(m, d, b) for b in self.obstacles if b not in self.ignore]
        goal_rect = base_rect(*self.goal)
        for o in self.others if with_robots else ():
            if np.linalg.norm(o.base_velocity()[:2]) < 0.02:
                x, y, yaw = o.base_pose()
                rect = base_rect(x, y, yaw)
                if not polys_overlap(rect, goal_rect):
                    polys.append(rect)
        polys = [p for p in polys if len(p)]
        here = self.robot.base_pose()
        pts = np.vstack([here[:2], self.goal[:2]] + [p for p in polys])
        self.grid = Grid(polys, pts.min(axis=0) - 1.0, pts.max(axis=0) + 1.0)
        self.polys = polys
        self.path = plan(self.grid, here, self.goal, self.goal[2], polys)
        self._into_part = not self.grid.is_free(self.goal[:2])  # the goal beside a part (its last stretch exempt)
        if self.path is not None and len(self.path) < 2:  # start and goal in one cell: a one-segment path
            self.path = [np.asarray(here[:2], float), np.asarray(self.goal[:2], float)]
        self.k = 1
        self.replanned = with_robots

    def step(self, t, dt):
        r = self.robot
        if self.path is None:
            self._plan(t)
            if self.path is None:
                r.stop_base()
                return failed("blocked", f"{r.names.prefix.rstrip('/')}: no collision-free path to "
                                         f"({self.goal[0]:.2f}, {self.goal[1]:.2f})")
        x, y, yaw = r.base_pose()
        p = np.array([x, y])
        gx, gy = self._goal
        dist = math.sqrt((gx - x) ** 2 + (gy - y) ** 2)
        eyaw = wrap(self.goal[2] - yaw)
        if dist < self.best[0] - 0.02:
            self.best = (dist, t)
        if dist < self.tol and abs(eyaw) < self.tol_yaw:
            r.stop_base()
            return DONE
        if self.elapsed(t) > self.timeout:
            r.stop_base()
            return failed("timeout", f"{r.names.prefix.rstrip('/')}: {dist:.2f} m from the goal after {self.timeout:g} s")
        if dist > 0.05 and t - self.best[1] > self.stall / 2 and not self.replanned:
            self._plan(t, with_robots=True)  # around robots that stand in the way
            self.best = (dist, t)
            if self.path is None:
                r.stop_base()
                return failed("blocked", f"{r.names.prefix.rstrip('/')}: robots stand in every way to the goal")
        if dist > 0.05 and t - self.best[1] > self.stall:
            r.stop_base()
            return failed("blocked", f"{r.names.prefix.rstrip('/')}: no progress for {self.stall:g} s, "
                                     f"{dist:.2f} m from the goal")
        if dist <= 0.05:  # the last centimetres (and the heading)
            where = f"{dist * 1000:.0f} mm and {math.degrees(abs(eyaw)):.1f} deg from the goal"
            keep = self._kept_out()  # robots standing so near the goal that the avoidance keeps it out of reach
            self._kept_since = (self._kept_since if self._kept_since is not None else t) if keep else None
            if keep and t - self._kept_since >= KEPT_OUT_S:
                r.stop_base()
                return failed("blocked", f"{r.names.prefix.rstrip('/')}: {where}, which "
                                         + " and ".join(f"{n} standing {g:.2f} m from it" for n, g in keep)
                                         + " keeps out of reach")
            err = dist + YAW_M * abs(eyaw)  # progress in millimetres
            if self._near is None or err < self._near[0] - 0.002:
                self._near = (err, t)
            elif t - self._near[1] > self.stall:
                r.stop_base()
                return failed("blocked", f"{r.names.prefix.rstrip('/')}: no progress for {self.stall:g} s, {where}")
        if dist > NEAR_GOAL and t < self._next_update:
            return RUNNING  # the command of the last update is held (the checks above run every tick)
        self._next_update = t + UPDATE_S - 1e-9
        others = [o.base_pose() for o in self.others]
        crowded = any(math.sqrt((q[0] - x) ** 2 + (q[1] - y) ** 2) < 1.5 for q in others)
        look = 0.4 if crowded else 0.12  # room to swerve round a robot
        target, remaining = self._carrot(p, look)
        grid = self.grid
        on_free = bool(grid.free[grid.cell(p)])
        if on_free:
            # the pursuit clamped to the free corridor: a carrot past a corner of the path would take the
            # base straight across the corner, inside the clearance the planner kept (a carrot on the
            # last stretch into a goal beside a part is exempt: that stretch was checked with the base
            # rectangle, the disc's cells forbid it)
            last = len(self.path) - 1
            while look > RES and not (self._into_part and self.carrot_segment == last) and \
                    not grid.segment_free(x, y, float(target[0]), float(target[1])):
                look /= 2
                target, remaining = self._carrot(p, look)
        to = target - p
        n = math.sqrt(float(to[0]) ** 2 + float(to[1]) ** 2)
        speed = min(self.vmax, math.sqrt(2 * 0.5 * remaining), 2.0 * remaining + 0.01)
        v_pref = to / n * speed if n > 1e-9 else np.zeros(2)
        v = self._avoid(p, v_pref, others, on_free)
        wz = max(-1.0, min(1.0, 2.5 * eyaw))
        r.set_base_velocity(v[0], v[1], wz)
        return RUNNING

    def _kept_out(self) -> list[tuple[str, float]]:
        """(name, distance from the goal) of each other robot standing still so near the goal that the
        avoidance keeps this base out of reach of it: a robot beside the goal is kept at the base's
        width and 4 cm (`_avoid`), so one nearer to the goal than that less `tol` never lets it arrive."""
        gx, gy = self._goal
        keep = youbot.BASE_SIZE[1] + 0.04
        out = []
        for o in self.others:
            q, v = o.base_pose(), o.base_velocity()
            gap = math.sqrt((float(q[0]) - gx) ** 2 + (float(q[1]) - gy) ** 2)
            if gap < keep - self.tol and math.sqrt(float(v[0]) ** 2 + float(v[1]) ** 2) < 0.02:
                out.append((o.names.prefix.rstrip("/"), gap))
        return out

    def _carrot(self, p, lookahead: float = 0.12):
        """Pure pursuit: the point `lookahead` m along the path past p's projection on the current
        segment (the robot stays on the checked segments), and the path length left."""
        path = self.path
        if getattr(self, "_lengths_of", None) is not path:  # per plan: segment lengths, suffix sums
            self._lengths_of = path
            self._seg = [float(np.linalg.norm(path[i + 1] - path[i])) for i in range(len(path) - 1)]
            self._after = [sum(self._seg[i:]) for i in range(len(self._seg) + 1)]
        px, py = float(p[0]), float(p[1])
        while True:
            a, b = path[self.k - 1], path[self.k]
            ax, ay = float(a[0]), float(a[1])
            ex, ey = float(b[0]) - ax, float(b[1]) - ay
            L = math.sqrt(ex * ex + ey * ey)
            u = 0.0 if L < 1e-9 else min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / (L * L)))
            if u >= 1.0 - 1e-9 and self.k < len(path) - 1:
                self.k += 1
                continue
            break
        left = (1.0 - u) * L + self._after[self.k]
        s, k = lookahead, self.k
        cx, cy = ax + u * ex, ay + u * ey
        while True:
            sx, sy = float(path[k][0]) - cx, float(path[k][1]) - cy
            n = math.sqrt(sx * sx + sy * sy)
            if n >= s or k == len(path) - 1:
                f = min(s, n) / n if n > 1e-9 else 0.0
                cx, cy = cx + sx * f, cy + sy * f
                break
            s -= n
            cx, cy = float(path[k][0]), float(path[k][1])
            k += 1
        self.carrot_segment = k  # the carrot lies on the segment into path[k]
        end = path[-1]
        return np.array([cx, cy]), (max(left, math.sqrt((float(end[0]) - px) ** 2 + (float(end[1]) - py) ** 2))
                                    if self.k == len(path) - 1 else left)

    def _avoid(self, p, v_pref, others=None, on_free=None, exhaustive: bool = False):
        """Reciprocal velocity obstacles against the other robots that are near (candidates vectorised).
        `others`: the other robots' base poses, `on_free`: whether p is on a free cell, when the caller
        has them already. The preferred velocity is candidate 0; when its cost is below every other
        candidate's distance from it (a lower bound of their costs) it wins, and the other candidates
        are not evaluated (`exhaustive`: they are, for tests; the answer is the same)."""
        px, py = float(p[0]), float(p[1])
        near = []
        for k, o in enumerate(self.others):
            q = others[k] if others is not None else o.base_pose()
            rx, ry = float(q[0]) - px, float(q[1]) - py
            if math.sqrt(rx * rx + ry * ry) < 2.0:
                near.append((rx, ry, o.base_velocity()[:2]))
        if not near:
            return v_pref
        v_self = self.robot.base_velocity()[:2]
        vx, vy = float(v_pref[0]), float(v_pref[1])
        n = math.sqrt(vx * vx + vy * vy)
        speed = max(n, 0.05)
        ch, sh = (vx / n, vy / n) if n > 1e-9 else (1.0, 0.0)  # the heading's cos and sin
        Vx = (ch * _CX - sh * _SY) * speed  # the candidates (heading + angle, scaled), angle-major as _BIAS
        Vy = (sh * _CX + ch * _SY) * speed
        grid = self.grid
        final = grid is not None and self.k == len(self.path) - 1 and self._into_part
        if on_free is None and grid is not None:
            on_free = grid.is_free(p)
        check_cells = grid is not None and on_free and not final  # (the last stretch into a
        # goal beside a part was checked with the base rectangle; the disc grid would forbid it)
        R0 = 2 * RADIUS + MARGIN
        gx, gy = self._goal
        sx, sy = float(v_self[0]), float(v_self[1])
        vos = []  # per near robot: (rx, ry, R, its velocity or None when it stands still)
        for rx, ry, vq in near:
            # a robot beside my goal (robots meeting side by side to carry something together) is kept
            # at the base's width, not at the disc's: else the last one could never arrive
            gap = math.sqrt((gx - (px + rx)) ** 2 + (gy - (py + ry)) ** 2)
            R = R0 if gap >= R0 else max(youbot.BASE_SIZE[1] + 0.04, gap - 0.02)
            # reciprocal with a moving robot (each takes half), plain VO with one standing still
            qx, qy = float(vq[0]), float(vq[1])
            vos.append((rx, ry, R, (qx, qy) if math.sqrt(qx * qx + qy * qy) > 0.02 else None))
        if n >= 0.05 and not exhaustive:  # candidate 0 alone, in the same arithmetic as the arrays below
            x0, y0 = (ch * 1.0 - sh * 0.0) * speed, (sh * 1.0 + ch * 0.0) * speed
            dx0, dy0 = x0 - vx, y0 - vy
            c0 = math.sqrt(dx0 * dx0 + dy0 * dy0) + 0.0
            if check_cells:
                i = min(max(int(round((px + x0 * 0.6 - grid._lo[0]) / RES)), 0), int(grid._top[0]))
                j = min(max(int(round((py + y0 * 0.6 - grid._lo[1]) / RES)), 0), int(grid._top[1]))
                if not grid.free[i, j]:
                    c0 = math.inf
            for rx, ry, R, vq in vos:
                ux, uy = (x0, y0) if vq is None else (2 * x0 - sx - vq[0], 2 * y0 - sy - vq[1])
                tc = _time_to_collision_scalar(rx, ry, ux, uy, R)
                c0 += 2.0 / max(tc, 1e-9) if tc > 0 else 1e3
            if c0 < _WINS * speed:
                return np.array([x0, y0])
        dx, dy = Vx - vx, Vy - vy
        cost = np.sqrt(dx * dx + dy * dy) + _BIAS
        if check_cells:
            ci = np.clip(np.rint((px + Vx * 0.6 - grid._lo[0]) / RES).astype(int), 0, grid._top[0])
            cj = np.clip(np.rint((py + Vy * 0.6 - grid._lo[1]) / RES).astype(int), 0, grid._top[1])
            cost[~grid.free[ci, cj]] = np.inf
        for rx, ry, R, vq in vos:
            if vq is not None:
                Ux, Uy = 2 * Vx - sx - vq[0], 2 * Vy - sy - vq[1]
            else:
                Ux, Uy = Vx, Vy
            tc = _time_to_collision_xy(rx, ry, Ux, Uy, R)
            cost += np.where(tc > 0, 2.0 / np.maximum(tc, 1e-9), 1e3)
        k = int(np.argmin(cost))
        return np.array([Vx[k], Vy[k]]) if np.isfinite(cost[k]) else np.zeros(2)


_ANGLES = np.radians([0, -20, 20, -45, 45, -70, 70, -100, 100, 180])
_SCALES = np.array([1.0, 0.6, 0.3])
_BIAS = np.repeat(np.where(_ANGLES > 0, 0.05, 0.0), len(_SCALES))  # pass on the right
_CX = np.multiply.outer(np.cos(_ANGLES), _SCALES).ravel()  # each candidate's turn from the heading, scaled
_SY = np.multiply.outer(np.sin(_ANGLES), _SCALES).ravel()
# a candidate k >= 1 costs at least its distance from candidate 0 (the preferred velocity) plus its bias:
# speed * _WINS bounds them all from below (a hundredth less, for rounding)
_WINS = 0.99 * float(np.min(np.hypot(_CX[1:] - 1.0, _SY[1:]) + _BIAS[1:]))


def _time_to_collision(rel: np.ndarray, U: np.ndarray, R: float) -> np.ndarray:
    """For each velocity (rows of U) of a point leaving the origin: when it comes within R of `rel`
    (0 if already overlapping and not moving apart, inf if never)."""
    c = float(rel @ rel) - R * R
    b = U @ rel
    if c <= 0:
        return np.where(b < 0, np.inf, 0.0)
    a = np.einsum("ij,ij->i", U, U)
    disc = b * b - a * c
    ok = (a > 1e-12) & (b > 0) & (disc > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (b - np.sqrt(np.where(ok, disc, 0.0))) / np.where(ok, a, 1.0)
    return np.where(ok, t, np.inf)


def _time_to_collision_scalar(rx: float, ry: float, ux: float, uy: float, R: float) -> float:
    """`_time_to_collision_xy` for one velocity, in the same arithmetic."""
    c = rx * rx + ry * ry - R * R
    b = ux * rx + uy * ry
    if c <= 0:
        return math.inf if b < 0 else 0.0
    a = ux * ux + uy * uy
    disc = b * b - a * c
    if a > 1e-12 and b > 0 and disc > 0:
        return (b - math.sqrt(disc)) / a
    return math.inf


def _time_to_collision_xy(rx: float, ry: float, Ux: np.ndarray, Uy: np.ndarray, R: float) -> np.ndarray:
    """`_time_to_collision` with the velocities as two coordinate arrays (the per-tick form)."""
    c = rx * rx + ry * ry - R * R
    b = Ux * rx + Uy * ry
    if c <= 0:
        return np.where(b < 0, np.inf, 0.0)
    a = Ux * Ux + Uy * Uy
    disc = b * b - a * c
    ok = (a > 1e-12) & (b > 0) & (disc > 0)
    t = (b - np.sqrt(np.where(ok, disc, 0.0))) / np.where(ok, a, 1.0)
    return np.where(ok, t, np.inf)
