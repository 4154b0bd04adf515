"""Route layer: the distance to a goal measured along free space, as steer-at waypoints.

numpy/scipy; the world is a ``fahpnav.sim.world.World`` (``bounds``, ``obstacles``,
``clearance``, ``segment_clearance``); lengths in the scene's units. Measured against an
occupancy grid with csgraph or scikit-fmm per goal (186-423 s and 3.3-3.6 GB for 1,000
goals) and networkx (13x slower than csgraph): docs/crowds.md.

``Roadmap.build(world, radius, margin)``: visibility roadmap of the obstacles inflated by
``rho = radius (1 + margin)``: vertices just outside convex corners (circumscribed, so a
route is never shorter than the true one), edges the bitangent pairs a disk of rho sweeps.
``Routes(roadmap, goals, starts)``: per robot one csgraph Dijkstra over the vertices in an
ellipse around start and goal (exact), kept as a polyline. ``waypoints(positions) ->
(waypoint, remaining)`` per cycle: geodesic(c, goal) ~= |c - waypoint| + remaining near
the robot; waypoint = goal, remaining = 0 when the straight line was free at planning.
Waypoints stay reachable by a swept disk of ``need``: a few flops while in the *tube* of
the route edge (distance to a segment is convex), else raster and tube, else an exact test,
else a re-plan (appended: storage grows with re-plans, ~0.1 % of robot-cycles).
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from .route_blockers import Blockers
from .route_geometry import inflated_corners, ramp, tangent
from .route_kernels import pending, query
from .route_kernels import slack as slack_kernel

#: A sweep is free when its clearance is >= need (1 - VIS_RTOL): an edge along an inflated
#: face lies exactly rho from it and rounding must not drop it (1e-9 >> float64 ulps).
VIS_RTOL = 1e-9
BLOCK = 1 << 14  # segments per exact ``segment_clearance`` call (~10s of MB temporaries)
SMALL = 256  # up to this many segments ``_free`` skips the raster (per-round overhead)
COARSE = 8  # ``_slack`` samples COARSE cells apart, finer only where those cannot vouch
#: Raster cell and cap in rho (bounds within h / sqrt(2) = 0.35 rho of the truth); float32
#: storage rounds by 6e-8 relative, so its bounds widen by F32_RTOL of the cap.
RASTER_H, RASTER_CAP, F32_RTOL = 0.5, 3.0, 1e-6
#: ``_free``: where the raster cannot vouch, the next PIECE x need go to the exact test.
#: ``_seg_clear`` cuts segments into CLEAR_PIECE x cap (its cost grows with cap + piece/2).
PIECE, CLEAR_PIECE = 8.0, 4.0
#: Up to ALL_PAIRS vertices every pair is a candidate edge; beyond, each vertex with its
#: NEAREST nearest (long edges in dense maps are occluded; README). Links likewise.
ALL_PAIRS, NEAREST = 3000, 200
QUERY_MARGIN = 0.1  # waypoints reachable by a disk of (1 + it) R (policy.SWEEP_MARGIN)
#: Every PERIOD cycles (staggered) a robot checks if its next vertex is in reach already
#: (string pulling; certificate only). A robot without a route retries every RETRY cycles.
PERIOD, RETRY = 8, 64
#: ADVANCE vertices passed a cycle at most; a robot that lost its waypoint takes the best
#: vertex of its route in reach, else re-plans through its REPLAN_NEAREST nearest.
ADVANCE, REPLAN_NEAREST = 4, 32
TUBE_CAP = 2.0  # tubes measured by exact tests: at most this many radii of slack
#: Route search budget |s - g| + L, L = DETOUR0 |s - g| + DETOUR_MIN R at first (warehouse
#: detours average ~5 %), x DETOUR_GROW until found or the ellipse holds all.
DETOUR0, DETOUR_MIN, DETOUR_GROW = 0.1, 10.0, 3.0
SHARED = 4  # roadmaps ``Roadmap.shared`` keeps (worlds x radii x margins in use)
#: First plans a roadmap keeps for later runs of the same robots (``Routes``), what they keep.
FIRST_PLANS = 32
FIRST_STATE = ("glinks", "P", "A", "rem", "tube", "beg", "end", "cur", "blind", "cycle", "stats")


class Raster:
    """Clearance bounds on cells of side ``h``: c = ``world.clearance`` at each centre up to
    ``cap``; every point of a cell is within r = h / sqrt(2) of it (clearance 1-Lipschitz):
    lb = c - r, ub = c + r (inf past the cap). Past the cap lb = EDT distance to the nearest
    centre < r clear (each obstacle point lies in such a cell) - 2 r. Unbounded worlds are
    rasterised over ``extent`` (lo, hi) (the inflated corners) plus the cap."""

    def __init__(self, world, h: float, cap: float, extent):
        lo, hi = np.array(world.bounds[:2], float), np.array(world.bounds[2:], float)
        lo, hi = (np.where(np.isfinite(v), v, e) for v, e in ((lo, extent[0] - cap - h),
                                                               (hi, extent[1] + cap + h)))
        self.h, self.origin = float(h), lo
        self.shape = np.maximum(np.ceil((hi - lo) / h).astype(np.intp), 1)
        centre = lo + (np.indices(tuple(self.shape)).reshape(2, -1).T + 0.5) * h
        c = np.concatenate([world.clearance(centre[k:k + 4 * BLOCK], cap) for k in
                            range(0, len(centre), 4 * BLOCK)]).reshape(tuple(self.shape))
        r, eps = h / math.sqrt(2), F32_RTOL * (cap + h)
        touched = c < r
        far = distance_transform_edt(~touched) * h - r if touched.any() else np.inf
        self.lb = (np.maximum(np.minimum(c, cap), far) - r - eps).astype(np.float32)
        self.ub = np.where(c < cap, c + r + eps, np.inf).astype(np.float32)

    def bound(self, x):
        """(lower, upper) bounds of the clearance at points x (M, 2)."""
        q = np.clip(np.floor((x - self.origin) / self.h).astype(np.intp), 0, self.shape - 1)
        return self.lb[q[:, 0], q[:, 1]], self.ub[q[:, 0], q[:, 1]]


def _free(raster, p0, p1, need, world):
    """(M,) bool: a disk of radius ``need`` ((M,) or scalar) sweeps p0 -> p1 free. Walked
    from p0: at x the next lb(x) - need are free (1-Lipschitz); ub(x) < need proves it
    blocked; where lb(x) - need < h / 2 the next PIECE x need go to one batched exact
    ``world.segment_clearance``. Cost ~ raster look-ups, not obstacles."""
    p0, p1 = np.asarray(p0, float).reshape(-1, 2), np.asarray(p1, float).reshape(-1, 2)
    need = np.broadcast_to(np.asarray(need, float), (len(p0),))
    if len(p0) <= SMALL:  # tracing rounds cost more than they save
        return _seg_clear(world, p0, p1, float(need.max(initial=0))) >= need * (1 - VIS_RTOL)
    length = np.hypot(*(d := p1 - p0).T)
    u = d / np.where(length > 0, length, 1.0)[:, None]
    t, out, act = np.zeros(len(p0)), np.ones(len(p0), dtype=bool), np.arange(len(p0))
    rows, t0, t1 = [act[:0]], [t[:0]], [t[:0]]  # the pieces for the exact test
    while len(act):
        lb, ub = raster.bound(p0[act] + t[act, None] * u[act])
        nd = need[act]
        jump = lb - nd
        slow = jump < raster.h / 2
        dead = ub < nd
        out[act[dead]] = False
        slow &= ~dead
        s = act[slow]
        jump[slow] = PIECE * nd[slow]
        rows, t0, t1 = rows + [s], t0 + [t[s]], t1 + [np.minimum(t[s] + jump[slow], length[s])]
        t[act] += jump
        act = act[~dead & (t[act] < length[act])]
    rows, t0, t1 = (np.concatenate(x) for x in (rows, t0, t1))
    keep = out[rows]
    rows, t0, t1 = rows[keep], t0[keep], t1[keep]
    for lo in range(0, len(rows), BLOCK):
        r = rows[lo:lo + BLOCK]
        a, b = (p0[r] + tt[lo:lo + BLOCK, None] * u[r] for tt in (t0, t1))
        c = world.segment_clearance(a, b, float(need[r].max()))
        out[r[c < need[r] * (1 - VIS_RTOL)]] = False
    return out


def _seg_clear(world, p0, p1, cap):
    """(M,) ``world.segment_clearance`` of p0 -> p1 capped at ``cap``, on pieces of at
    most CLEAR_PIECE x cap (one long segment would look at every obstacle along it)."""
    d = p1 - p0
    if not len(p0):
        return np.zeros(0)
    k = np.maximum(np.ceil(np.hypot(*d.T) / (CLEAR_PIECE * cap)).astype(np.intp), 1) + 1
    row, first, t = ramp(k)  # k - 1 pieces between k points per segment
    x = p0[row] + t[:, None] * d[row]
    last = np.r_[first[1:], len(row)] - 1
    a, b = np.delete(x, last, axis=0), np.delete(x, first, axis=0)
    first = first - np.arange(len(first))
    c = np.concatenate([world.segment_clearance(a[s:s + BLOCK], b[s:s + BLOCK], cap)
                        for s in range(0, len(a), BLOCK)] or [np.zeros(0)])
    return np.minimum.reduceat(c, first) if len(c) else c


def _slack(raster, p, w, need, a, b, slack):
    """(M,) slack' >= 0 such that every point of p -> w is need + slack' clear, or -inf if
    not shown. A sample x vouches for the points within s / 2 of it by the raster
    (clearance >= lb) or by the tube (within ``slack`` of a -> b, a segment need + slack
    clear). Samples COARSE h apart first; only where one cannot vouch for its stretch is
    that stretch resampled min(h, slack) apart (so open space costs few look-ups).
    Compiled (``route_kernels.slack``; ``need`` a float, as numpy's float32 raster
    arithmetic of a Python float): the numpy formulas cost 7-18 times as much a call,
    asked every PERIOD cycles by each robot with a vertex ahead (bench_route_glue.py;
    docs/benchmarks.md, "The route layer's and the candidates' glue compiled")."""
    if not len(p):
        return np.zeros(0)
    p, w, a, b = (np.ascontiguousarray(x, float).reshape(-1, 2) for x in (p, w, a, b))
    return slack_kernel(raster.lb, np.asarray(raster.origin, float), float(raster.h), p, w,
                        float(need), a, b, np.ascontiguousarray(slack, float),
                        COARSE * raster.h)


def _pairs(points, tree, k):
    """Candidate vertex pairs (P, 2), i < j: all when at most ALL_PAIRS vertices, else each
    vertex with its ``k`` nearest."""
    n = len(points)
    if n <= ALL_PAIRS:
        return np.column_stack(np.triu_indices(n, 1)).astype(np.intp)
    nb = tree.query(points, min(k + 1, n))[1]
    i, j = np.repeat(np.arange(n), nb.shape[1]), nb.ravel()
    key = np.sort(np.minimum(i, j).astype(np.int64) * n + np.maximum(i, j))
    key = key[np.r_[True, key[1:] != key[:-1]] & (key // n != key % n)]
    return np.column_stack([key // n, key % n]).astype(np.intp)


@dataclass
class Roadmap:
    """Visibility roadmap for robots of one radius: ``points`` (V, 2) at least rho clear,
    ``dirs`` (V, 2, 2) boundary directions, ``graph`` (V, V) CSR of bitangent rho-free
    pairs weighted by length, ``raster`` clearance bounds. Make with ``Roadmap.build``."""

    world: object
    radius: float
    rho: float
    points: np.ndarray
    dirs: np.ndarray
    graph: csr_matrix
    tree: cKDTree = field(repr=False)
    raster: Raster = field(repr=False)
    stats: dict = field(default_factory=dict)
    #: ``Routes``' first plans on it, by (goals, need, starts): ``Routes.__init__``
    first: dict = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def build(cls, world, radius: float, margin: float = 1.0, nearest: int = NEAREST):
        """Roadmap for robots of ``radius`` whose routes keep ``radius * margin`` more than
        their radius from the world (the default: measured, README)."""
        rho = float(radius) * (1.0 + float(margin))
        pts, dirs = inflated_corners(world.obstacles, rho)
        keep = world.clearance(pts, rho) >= rho * (1 - VIS_RTOL) if len(pts) else []
        pts, dirs = pts[keep], dirs[keep]
        n = len(pts)
        tree = cKDTree(pts if n else np.zeros((1, 2)))
        ext = (pts.min(0), pts.max(0)) if n else (np.zeros(2), np.ones(2))
        raster = Raster(world, rho * RASTER_H, rho * RASTER_CAP, ext)
        pairs = _pairs(pts, tree, nearest)
        stats = {"vertices": n, "candidates": len(pairs), "nearest": nearest}
        def bitangent(p):  # tangent at both ends
            d = pts[p[:, 1]] - pts[p[:, 0]]
            return p[tangent(dirs[p[:, 0]], d) & tangent(dirs[p[:, 1]], d)]
        pairs = np.concatenate([bitangent(pairs[lo:lo + (1 << 20)])
                                for lo in range(0, len(pairs), 1 << 20)] or [pairs])
        stats["bitangent"] = len(pairs)
        pairs = pairs[_free(raster, pts[pairs[:, 0]], pts[pairs[:, 1]], rho, world)]
        w = np.hypot(*(pts[pairs[:, 1]] - pts[pairs[:, 0]]).T)
        graph = csr_matrix((np.r_[w, w], (np.r_[pairs[:, 0], pairs[:, 1]],
                                          np.r_[pairs[:, 1], pairs[:, 0]])), shape=(n, n))
        stats["edges"] = len(pairs)
        for a in (pts, dirs, graph.data, graph.indices, graph.indptr, raster.lb, raster.ub):
            a.flags.writeable = False  # shared between runs (``shared``): read-only
        return cls(world, float(radius), rho, pts, dirs, graph, tree, raster, stats)

    @staticmethod
    @functools.lru_cache(maxsize=SHARED)
    def shared(world, radius: float, margin: float = 1.0, nearest: int = NEAREST):
        """``build``, kept for the next run on an equal world (``World`` compares by
        value): every reset of a planner built one, and ``reproduce`` resets hundreds of
        times on Sim III's one warehouse (each robot alone, every column and seed)."""
        return Roadmap.build(world, radius, margin, nearest)

    def connect(self, points, need, k=NEAREST):
        """(row, vertex, length), sorted by row: the vertices among the nearest a disk of
        ``need`` (M,) sweeps to from ``points`` (M, 2), on lines tangent at the vertex."""
        p, k = np.asarray(points, float).reshape(-1, 2), min(len(self.points), k)
        if not len(p) or not k:
            return np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros(0)
        rows = np.repeat(np.arange(len(p)), k)
        verts = self.tree.query(p, k)[1].reshape(len(p), k).ravel()
        ok = tangent(self.dirs[verts], self.points[verts] - p[rows])
        rows, verts = rows[ok], verts[ok]
        ok = _free(self.raster, p[rows], self.points[verts], need[rows], self.world)
        rows, verts = rows[ok], verts[ok]
        return rows, verts, np.hypot(*(self.points[verts] - p[rows]).T)


def _group(rows, n, *cols):
    """Split ``cols`` (arrays aligned with sorted ``rows``) into n per-row tuples."""
    cut = np.searchsorted(rows, np.arange(1, n))
    return list(zip(*(np.split(c, cut) for c in cols), strict=True)) if n else []


def _subgraph(graph, cand, gv, gw):
    """CSR over ``cand`` (local 0..m-1) plus goal node m -> gv (gw); global -> local map."""
    m, local = len(cand), np.full(graph.shape[0], -1, np.intp)
    local[cand] = np.arange(m)
    cnt = graph.indptr[cand + 1] - graph.indptr[cand]
    e = np.arange(int(cnt.sum())) + np.repeat(graph.indptr[cand] - np.cumsum(cnt) + cnt, cnt)
    col = local[graph.indices[e]]
    inside, lg = col >= 0, local[gv]
    ok = lg >= 0
    indptr = np.r_[0, np.cumsum(np.bincount(np.repeat(np.arange(m), cnt)[inside],
                                            minlength=m)), 0]
    indptr[-1] = indptr[-2] + int(ok.sum())
    return csr_matrix((np.r_[graph.data[e][inside], gw[ok]], np.r_[col[inside], lg[ok]],
                       indptr), shape=(m + 1, m + 1)), local


class Routes:
    """Each robot's route over ``roadmap`` to its goal, and the per-cycle query. ``goals``
    (N, 2); ``starts`` (N, 2) where the first routes are planned from (else the first
    ``waypoints`` call's positions). ``need``: swept-disk radius of a reachable waypoint
    (default R (1 + QUERY_MARGIN), at most rho), lowered to a point's own clearance when
    below (a robot or goal hugging a wall still connects). ``stats`` counts the work."""

    def __init__(self, roadmap: Roadmap, goals, starts=None, need: float | None = None):
        self.rm = rm = roadmap
        self.goals = np.asarray(goals, float).reshape(-1, 2)
        n = len(self.goals)
        self.need = float(min(rm.rho, rm.radius * (1 + QUERY_MARGIN) if need is None else need))
        self.slack = rm.rho - self.need  # the tube around roadmap edges
        self.span = float(np.hypot(*np.ptp(rm.points, axis=0))) if len(rm.points) else 0.0
        self.ugoal, self.gid = np.unique(self.goals, axis=0, return_inverse=True)
        key = None if starts is None else (self.goals.tobytes(), self.need,
                                           np.asarray(starts, float).tobytes())
        if key in rm.first:  # planned before on this roadmap (no blockers yet): a copy
            self.__dict__.update({k: copy.copy(v) for k, v in rm.first[key].items()})
            self.blockers = Blockers(self.need, n, self.__dict__["stats"])
            return
        r, v, w = rm.connect(self.ugoal, self._need_at(self.ugoal))
        v.flags.writeable = w.flags.writeable = False  # views of them are shared by first plans
        self.glinks = _group(r, len(self.ugoal), v, w)
        # per route entry: point, geodesic left, anchor (point before), tube slack
        self.P, self.A = np.zeros((0, 2)), np.zeros((0, 2))
        self.rem: np.ndarray | list = []
        self.tube: np.ndarray | list = []
        self.beg, self.end = np.zeros(n, np.intp), np.zeros(n, np.intp)
        self.cur, self.blind = np.full(n, -1, np.intp), np.zeros(n, dtype=bool)
        self.cycle = 0
        self.stats = dict.fromkeys(("searches", "searched_vertices", "plans", "rechecks",
                                    "pulls", "exact_tests", "replans", "queries",
                                    "unreachable"), 0)
        self.blockers = Blockers(self.need, n, self.stats)
        if starts is not None:
            self._plan(np.arange(n), np.asarray(starts, float).reshape(-1, 2))
            if len(rm.first) >= FIRST_PLANS:  # the oldest goes
                del rm.first[next(iter(rm.first))]
            rm.first[key] = {k: copy.copy(getattr(self, k)) for k in FIRST_STATE}

    def set_blockers(self, centers, radii, aware) -> None:
        """Robots parked at their goals (or as stuck) that the routes of the ``aware``
        robots (N,) bool go round besides the map (``route_blockers.Blockers``)."""
        self.blockers.set(centers, radii, aware)

    def _need_at(self, points):
        c = self.rm.world.clearance(points, self.need)
        return np.clip(c * (1 - 1e-6), 1e-9 * self.rm.radius, self.need)

    def _search(self, s, gi, sv, sw, who):
        """(vertices, geodesic left at each) from s (linked to ``sv`` at ``sw``) to goal
        ``gi``, or None. A route of length <= |s - g| + L lies in the ellipse |x - s| +
        |x - g| <= |s - g| + L: Dijkstra over its vertices is exact if it finds one."""
        (rm, g), (gv, gw) = (self.rm, self.ugoal[gi]), self.glinks[gi]
        if not len(sv) or not len(gv):
            return None
        d = float(np.hypot(*(s - g)))
        budget = DETOUR0 * d + DETOUR_MIN * rm.radius
        while True:
            lim = d + budget
            cand = np.asarray(rm.tree.query_ball_point((s + g) / 2, lim / 2), np.intp)
            cand = cand[np.hypot(*(rm.points[cand] - s).T)
                        + np.hypot(*(rm.points[cand] - g).T) <= lim]
            self.stats["searches"], self.stats["searched_vertices"] = (
                self.stats["searches"] + 1, self.stats["searched_vertices"] + len(cand))
            sub, local = _subgraph(rm.graph, cand, gv, gw)
            if self.blockers.any_for(who) and self.blockers.near((s + g) / 2, lim / 2):
                sub = self.blockers.unblocked(
                    sub, np.concatenate([rm.points[cand], g[None]]), who, len(cand))
            dist, pred = dijkstra(sub, indices=len(cand), limit=lim, return_predecessors=True)
            ls = local[sv]
            cost = np.where(ls >= 0, dist[np.maximum(ls, 0)] + sw, np.inf)
            j = int(np.argmin(cost))
            if cost[j] <= lim:
                seq = [int(ls[j])]
                while seq[-1] != len(cand):
                    seq.append(int(pred[seq[-1]]))
                return cand[seq[:-1]], dist[seq[:-1]]
            if lim > d + 2 * self.span + 4 * rm.rho:  # the ellipse held everything
                return None
            budget *= DETOUR_GROW

    def _plan(self, robots, pos, k=NEAREST):
        """(Re)plan ``robots`` from ``pos``: straight if free, else over the roadmap (linked
        through the ``k`` nearest vertices, all NEAREST if none of those is in reach)."""
        rm, g, nd = self.rm, self.goals[robots], self._need_at(pos)
        self.stats["plans"] += len(robots)
        direct = _free(rm.raster, pos, g, nd, rm.world) & ~self.blockers.blocked(
            pos, g, robots, goal=True)
        paths = [(g[i:i + 1], np.zeros(1)) if direct[i] else None for i in range(len(pos))]
        rest = np.flatnonzero(~direct)
        r, v, w = rm.connect(pos[rest], nd[rest], k)
        for q, (sv, sw) in zip(rest, _group(r, len(rest), v, w), strict=True):
            sv, sw = self._unblocked_links(pos[q], robots[q], sv, sw)
            if not len(sv) and k < NEAREST:
                _, sv, sw = rm.connect(pos[q:q + 1], nd[q:q + 1], NEAREST)
                sv, sw = self._unblocked_links(pos[q], robots[q], sv, sw)
            found = self._search(pos[q], int(self.gid.ravel()[robots[q]]), sv, sw, robots[q])
            if found is not None:
                paths[q] = (np.concatenate([rm.points[found[0]], g[q][None]]),
                            np.r_[found[1], 0.0])
        self._store(robots, pos, paths)

    def _unblocked_links(self, p, who, sv, sw):
        """The links p -> roadmap vertices ``sv`` (lengths ``sw``) no blocker closes."""
        if not self.blockers.any_for(who) or not len(sv):
            return sv, sw
        free = ~self.blockers.blocked(np.repeat(p[None], len(sv), 0), self.rm.points[sv], who)
        return sv[free], sw[free]

    def _store(self, robots, pos, paths):
        """Append routes; one with none steers at its goal (no layer), retries later."""
        m, links = len(self.P), []
        P, A, rem, tube = [self.P], [self.A], [self.rem], [self.tube]
        for k, i in enumerate(robots):
            self.blind[i] = paths[k] is None
            self.stats["unreachable"] += int(self.blind[i])
            pts, rr = paths[k] or (self.goals[i][None], np.zeros(1))
            P, rem, A = P + [pts], rem + [rr], A + [np.r_[pos[k][None], pts[:-1]]]
            tube.append(np.full(len(pts), self.slack))  # roadmap edges: rho clear
            links += [m, m + len(pts) - 1]
            self.beg[i], self.end[i], self.cur[i] = m, m + len(pts), m
            m += len(pts)
        self.P, self.A, self.rem, self.tube = map(np.concatenate, (P, A, rem, tube))
        ends = np.unique(np.asarray(links, np.intp))  # the links off the roadmap: measure
        c = _seg_clear(self.rm.world, self.A[ends], self.P[ends],
                       self.need + TUBE_CAP * self.rm.radius)
        self.tube[ends] = np.maximum(c - self.need, 0.0)

    def waypoints(self, positions, active=None):
        """(waypoint (N, 2), remaining (N,)) at ``positions`` (N, 2): a point reachable by a
        swept disk of ``need`` and the geodesic from it to the goal; ``active`` (N,) bool:
        only those are updated."""
        p, self.cycle = np.asarray(positions, float).reshape(-1, 2), self.cycle + 1
        act = np.ones(len(p), bool) if active is None else np.asarray(active, bool)
        new = pending(act, self.cur, self.blind, self.cycle, RETRY)
        if len(new):
            self._plan(new, p[new])
        # into the tube of the next edge (its end is in reach), ADVANCE vertices at most;
        # then off the tube of the edge it is on; due its check every PERIOD cycles:
        # compiled (route_kernels), for the robots with a route
        idx, off, due, ahead = query(p, act, self.blind, self.cur, self.end, self.P,
                                     self.A, self.tube, ADVANCE, self.cycle, PERIOD)
        self.stats["queries"] += len(idx)
        if self.blockers.present and due.any():  # a robot parked across the way since
            c = self.cur[idx[due]]
            off[due] = self.blockers.blocked(p[idx[due]], self.P[c], idx[due],
                                             goal=c == self.end[idx[due]] - 1)
        pull = ahead & ~off
        self._recheck(idx[off], p, optional=False)
        self._recheck(idx[pull], p, optional=True)
        return self.P[self.cur], self.rem[self.cur]

    def remaining(self, positions, straight=None) -> np.ndarray:
        """(N,) the geodesic still to go from ``positions``: to the current waypoint, then
        along the route; the straight line (``straight``, if the caller has it) for a robot
        without one. A pure query: what the simulator's stuck rule measures progress by."""
        p = np.asarray(positions, float).reshape(-1, 2)
        straight = np.hypot(*(self.goals - p).T) if straight is None else straight
        c = self.cur
        has = (c >= 0) & ~self.blind
        cc = np.maximum(c, 0)
        rem = np.asarray(self.rem, float)[cc] if len(self.rem) else np.zeros(len(p))
        via = np.hypot(*(self.P[cc] - p).T) + rem if len(self.P) else straight
        return np.where(has, via, straight)

    def _recheck(self, robots, p, optional):
        """Out of tube: keep the current vertex if reachable, else take the reachable vertex
        of the route ahead with the least |p - v| + remaining, else re-plan; ``optional`` (string
        pulling): take the next vertex if certified. Reachable: certified by raster and
        tube (``_slack``), else an exact test (one batched call a round). The vertex taken
        gets the robot as anchor and that slack as tube (the robot drives straight at it)."""
        if not len(robots):  # nothing to do (most cycles): skip the array calls
            return
        e = self.cur[robots] + int(optional)
        sl = _slack(self.rm.raster, p[robots], self.P[e], self.need, self.A[e], self.P[e],
                    self.tube[e])
        self.stats["pulls" if optional else "rechecks"] += len(robots)
        x = ~np.isfinite(sl)
        if not optional and x.any():
            nd = self._need_at(p[robots[x]])
            self.stats["exact_tests"] += int(x.sum())
            clear = _seg_clear(self.rm.world, p[robots[x]], self.P[e[x]],
                               self.need + TUBE_CAP * self.rm.radius)
            sl[x] = np.where(clear >= nd * (1 - VIS_RTOL), np.maximum(clear - self.need, 0),
                             -np.inf)
        ok = np.isfinite(sl)
        if self.blockers.present and ok.any():
            ok[ok] = ~self.blockers.blocked(p[robots[ok]], self.P[e[ok]], robots[ok],
                                            goal=e[ok] == self.end[robots[ok]] - 1)
        self.cur[robots[ok]], self.A[e[ok]] = e[ok], p[robots[ok]]
        self.tube[e[ok]] = np.minimum(sl[ok], TUBE_CAP * self.rm.radius)
        if optional or ok.all():
            return
        rr = robots[~ok]
        # only the entries ahead (the current one and after): a robot pushed past a vertex
        # must not be sent back to it (it drove 1,000 px back in a 100-robot crowd); with
        # none of them in reach it is re-planned from where it is
        ahead = self.cur[rr]
        ln = self.end[rr] - ahead
        row, first, _ = ramp(ln)
        e = np.repeat(ahead - first, ln) + np.arange(ln.sum())
        free = _free(self.rm.raster, p[rr][row], self.P[e], self._need_at(p[rr])[row],
                     self.rm.world) & ~self.blockers.blocked(
            p[rr][row], self.P[e], rr[row], goal=e == self.end[rr][row] - 1)
        cost = np.where(free, np.hypot(*(p[rr][row] - self.P[e]).T) + self.rem[e], np.inf)
        pick = np.lexsort((cost, row))[first]  # the cheapest entry of each robot
        hit, j = np.isfinite(cost[pick]), e[pick]
        self.cur[rr[hit]], self.A[j[hit]], self.tube[j[hit]] = j[hit], p[rr[hit]], 0.0
        self.stats["replans"] += int((~hit).sum())
        self._plan(rr[~hit], p[rr[~hit]], REPLAN_NEAREST)
