"""Scenario generators of any size: circle swaps, random trips among obstacles, warehouses.

Pure: each function returns a scenario mapping in the layout of the bundled YAML files (what
``fahpnav.scenario.from_dict`` reads); ``fahpnav.io.scenario_yaml`` formats it and
``fahpnav generate`` is the command. Every length is a multiple of the robot radius R, so a
scene keeps its shape in pixels or metres, and the scenario defaults (step R/2, LiDAR 10 R,
``d_min`` 2.1 R, time limit from the longest straight run) fit it. Randomness only through
``numpy.random.default_rng(seed)``: the same arguments give the same scene, to the bit.
Nothing here is O(N^2): placement is rejection sampling against ``scipy.spatial.cKDTree``.

Design rules (lengths in R):

``circle``
    N robots evenly on a ring (the first at the top), each driving to the antipode. Ring
    radius ``max(RING_MIN, N * RING_ARC / (2 pi))``: at least the paper's Sim II ring (620 px
    across at R = 20 px), and an arc of at least 3 robot diameters from each robot to the
    next, so the robots fit with room to pass. Walls ``RING_WALL`` beyond the ring.
``random-swap``
    A square box with area ``N * AREA_PER_ROBOT + M * AREA_PER_OBSTACLE`` (at least
    ``MIN_SIDE`` across), so the density is the same for every N. M obstacles, circles and
    rects half and half, sizes uniform in [1, 3] R (radius, half-sides), with their bounding
    circles ``PASSAGE`` apart and from the walls (two robots pass between any two). Starts,
    and separately goals: uniform, pairwise at least ``d_min + SEPARATION_MARGIN`` apart,
    ``OBSTACLE_CLEARANCE`` from every obstacle and wall (goals: N plus a quarter to spare,
    the unused ones dropped). Each robot's goal at least ``MIN_TRIP`` x side from its
    start.
``warehouse``
    A grid of shelves (``SHELF_LENGTH`` x ``SHELF_DEPTH`` rects) with aisles ``AISLE`` wide
    between them and along the walls: two robots pass each other beside a robot waiting at a
    shelf. Each long face of a shelf has ``SLOTS_PER_FACE`` pick slots ``SLOT_PITCH`` apart,
    ``SLOT_OFFSET`` from the face. Shelves: at least ``2 N / (4 SLOT_USE)`` = N, so that
    at most half the slots get a start or a goal; the grid is about square. A task: start
    at a random slot, goal at a random slot of another shelf; no slot holds two starts, two
    goals, or a start and a goal.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.spatial import cKDTree

from ..core.errors import InputError
from .scenario import D_MIN_R

__all__ = ["circle", "random_swap", "warehouse", "GenerateError", "KINDS"]

#: Default robot radius: the Sim II robots (20 px, ``sim2-*``) for circle and random-swap,
#: the Sim III robots (1.1 m, ``sim3-*``) for the warehouse.
RADIUS_PX, RADIUS_M = 20.0, 1.1
#: The scenario default of ``planner.d_min`` (2 R + 0.1 R), in R.
D_MIN = D_MIN_R
#: Starts (goals) keep ``d_min`` plus this much apart: robots can turn before they meet.
SEPARATION_MARGIN = 0.5
#: A start or goal keeps this far from every obstacle surface and wall (centre distance): the
#: robot's edge is R/2 clear, well over the planner's swept-disk margin of 0.1 R.
OBSTACLE_CLEARANCE = 1.5

RING_MIN = 15.5     # ring radius floor: Sim II's 620 px diameter at R = 20 px
RING_ARC = 6.0      # arc from a robot to the next on the ring: 3 robot diameters
RING_WALL = 4.0     # free space between the ring and the walls

AREA_PER_ROBOT = 144.0      # (12 R)^2: on average ~2 other robots within the 10 R LiDAR range
AREA_PER_OBSTACLE = 400.0   # (20 R)^2: obstacle placement stays far from jamming, any N, M
MIN_SIDE = 30.0             # the smallest box: as wide as the Sim II swaps
OBSTACLE_SIZE = (1.0, 3.0)  # circle radius / rect half-side, uniform
PASSAGE = 6.0               # gap between obstacle bounding circles: two robots pass abreast
MIN_TRIP = 1.0 / 3.0        # start-goal distance floor, as a fraction of the box side

#: Short shelves (pallet racks): a robot whose goal lies behind one must side-step at most
#: 4 R to get round it. Measured, 30 robots, fahp-cgt: shelves 20 R long left 14-19 robots
#: stuck against a face (local minima of a local planner; ORCA: 20-24), 12 R 9-13, 8 R 0-1.
SHELF_LENGTH, SHELF_DEPTH = 8.0, 4.0
#: Robots wait 1.5 R from a face; two robots at facing slots leave 5 R between centres, so a
#: third passes (needs 2 x 2.1 R), and in the empty part two pass abreast (needs 4.3 R).
AISLE = 8.0
SLOT_OFFSET = 1.5
SLOT_PITCH = 3.0            # >= d_min + SEPARATION_MARGIN
SLOTS_PER_FACE = 2          # at +-1.5 R from the face's middle: 2.5 R to spare at each end
SLOT_USE = 0.5              # at most this fraction of the slots hold a start or a goal

#: Rounds of rejection sampling (and of trip repair) before a placement is declared impossible.
MAX_ROUNDS = 500


class GenerateError(InputError):
    """Arguments that cannot give a scene (one line, naming the argument)."""


#: The most robots (and obstacles) a generated scene has: ten times the largest fleet
#: measured (5,000, docs/benchmarks.md); 10^8 robots ran for minutes with no word (a new
#: user's trial), and its file would pass the scenario reader's 50 MB.
MAX_GENERATED = 50_000


def _check(robots, radius, obstacles=0):
    if isinstance(robots, bool) or not isinstance(robots, int | np.integer) or robots < 1:
        raise GenerateError(f"--robots must be an integer >= 1, got {robots!r}")
    if not (isinstance(radius, int | float) and math.isfinite(radius) and radius > 0):
        raise GenerateError(f"--radius must be a finite number > 0, got {radius!r}")
    if isinstance(obstacles, bool) or not isinstance(obstacles, int | np.integer) \
            or obstacles < 0:
        raise GenerateError(f"--obstacles must be an integer >= 0, got {obstacles!r}")
    for what, v in (("--robots", robots), ("--obstacles", obstacles)):
        if v > MAX_GENERATED:
            raise GenerateError(f"{what} must be at most {MAX_GENERATED:,} (ten times the "
                                f"largest scene measured), got {v:,}")


def _rounder(radius):
    """Coordinates rounded to 1e-4 R or finer (short YAML; far below every margin)."""
    nd = max(0, 4 - math.floor(math.log10(radius)))
    return lambda v: [round(float(x), nd) for x in v]


def _scenario(name, description, bounds, obstacles, starts, goals, radius):
    r = _rounder(radius)
    return {
        "name": name,
        "description": description,
        "world": {"bounds": r(bounds), "obstacles": obstacles},
        "robot": {"radius": float(radius)},
        "robots": [{"start": r(s), "goal": r(g)} for s, g in zip(starts, goals, strict=True)],
        "planner": {"name": "fahp-cgt"},
        "noise": {"sigma": 0.03},
    }


# --------------------------------------------------------------------------- circle


def ring_radius(robots: int) -> float:
    """The ring radius in R: the Sim II ring, or wider so neighbours are RING_ARC apart."""
    return max(RING_MIN, robots * RING_ARC / (2 * math.pi))


def circle(robots: int, radius: float = RADIUS_PX) -> dict:
    """N robots evenly on a ring, each to the antipodal point (module docstring)."""
    _check(robots, radius)
    rho = ring_radius(robots) * radius
    c = math.ceil(rho + RING_WALL * radius)  # centre and half-width: a round number
    th = math.pi / 2 + 2 * math.pi * np.arange(robots) / robots
    starts = c + rho * np.column_stack([np.cos(th), np.sin(th)])
    starts = np.array([_rounder(radius)(p) for p in starts])
    goals = 2.0 * c - starts  # exactly antipodal after rounding
    arc = (f"; arc {2 * math.pi * rho / robots / (2 * radius):.2f} robot diameters between "
           f"neighbours" if robots > 1 else "")
    desc = (f"Generated: {robots} robot{'s' * (robots > 1)} on a ring of radius {rho:g} "
            f"(centre ({c}, {c})) swap{'s' * (robots == 1)} with the antipode{arc} "
            f"(fahpnav generate circle).")
    return _scenario(f"circle-{robots}", desc, [0, 0, 2 * c, 2 * c], [], starts, goals, radius)


# --------------------------------------------------------------------------- sampling


def scatter(rng, rho, lo, hi, free=None, what="points") -> np.ndarray:
    """Points uniform in the boxes ``lo[i] <= p_i <= hi[i]`` (each (n, 2)) with
    ``|p_i - p_j| >= rho[i] + rho[j]`` for every pair, and ``free(points) -> bool`` True.

    Random sequential placement in rounds: every unplaced item draws one candidate, which is
    kept when it is free, clear of every placed point (cKDTree of those) and clear of every
    lower-numbered candidate of the round. O(n log n) a round; ``GenerateError`` after
    ``MAX_ROUNDS`` rounds (the box is too full)."""
    rho = np.asarray(rho, float)
    n = len(rho)
    if n and (lo > hi).any():
        raise GenerateError(f"the box is too small for the {what}")
    pts = np.full((n, 2), np.nan)
    todo = np.arange(n)
    reach = 2.0 * float(rho.max()) if n else 0.0
    for _ in range(MAX_ROUNDS):
        if not len(todo):
            return pts
        cand = rng.uniform(lo[todo], hi[todo])
        ok = np.ones(len(todo), dtype=bool) if free is None else np.asarray(free(cand))
        done = np.flatnonzero(~np.isnan(pts[:, 0]))
        ctree = cKDTree(cand)
        if len(done):
            a, b, d = _pairs_within(ctree, cKDTree(pts[done]), reach)
            hit = d < rho[todo[a]] + rho[done[b]]
            ok[a[hit]] = False
        pairs = ctree.query_pairs(reach, output_type="ndarray")
        if len(pairs):
            a, b = pairs.min(axis=1), pairs.max(axis=1)
            d = np.linalg.norm(cand[a] - cand[b], axis=1)
            ok[b[d < rho[todo[a]] + rho[todo[b]]]] = False  # the later one waits
        pts[todo[ok]] = cand[ok]
        todo = todo[~ok]
    raise GenerateError(f"could not place {len(todo)} of {n} {what} after {MAX_ROUNDS} "
                        f"rounds: the box is too full")


def _pairs_within(tree_a, tree_b, r):
    """(i in a, j in b, distance) for every pair within r, as arrays."""
    m = tree_a.sparse_distance_matrix(tree_b, r, output_type="ndarray")
    return m["i"].astype(np.intp), m["j"].astype(np.intp), m["v"]


def assign_goals(rng, n, ok, pool=None, what="goals") -> np.ndarray:
    """Goal ids ``g`` (robot i gets goal g[i], distinct, from ``range(pool)``, default n)
    with ``ok(robots, goal_ids)`` True for all: a random draw, then each bad robot trades
    with a random place of the pool (another robot's goal, or an unused one) when the trade
    suits everyone it concerns."""
    pool = n if pool is None else pool
    order = rng.permutation(pool)  # robot i holds order[i]; order[n:] are unused
    for _ in range(MAX_ROUNDS):
        bad = np.flatnonzero(~ok(np.arange(n), order[:n]))
        if not len(bad):
            return order[:n]
        for i, j in zip(bad, rng.integers(0, pool, len(bad)), strict=True):
            who = np.array([i, j] if j < n else [i])
            if ok(who, order[[j, i][:len(who)]]).all():
                order[i], order[j] = order[j], order[i]
    raise GenerateError(f"could not give every robot suitable {what} after {MAX_ROUNDS} "
                        f"rounds")


# --------------------------------------------------------------------------- random-swap


def _obstacle_gap(points, centers, half, is_circle, reach):
    """Per point, the distance to the nearest obstacle surface within ``reach`` (else inf).

    Circles: ``|p - c| - r`` (r = half[:, 0]); rects: distance to the box of half-sides
    ``half`` around c (0 inside)."""
    gap = np.full(len(points), np.inf)
    if not len(centers):
        return gap
    a, b, d = _pairs_within(cKDTree(points), cKDTree(centers), reach)
    off = np.abs(points[a] - centers[b]) - half[b]
    box = np.hypot(*np.maximum(off, 0.0).T)
    np.minimum.at(gap, a, np.where(is_circle[b], d - half[b, 0], box))
    return gap


def random_swap(robots: int, obstacles: int = 0, seed: int = 0,
                radius: float = RADIUS_PX) -> dict:
    """Random feasible starts and goals in a box with random obstacles (module docstring)."""
    _check(robots, radius, obstacles)
    rng = np.random.default_rng(seed)
    R = float(radius)
    side = max(MIN_SIDE, math.sqrt(robots * AREA_PER_ROBOT + obstacles * AREA_PER_OBSTACLE))
    side = math.ceil(side) * R

    is_circle = rng.random(obstacles) < 0.5
    half = rng.uniform(*OBSTACLE_SIZE, (obstacles, 2)) * R
    half[is_circle, 1] = half[is_circle, 0]
    bound = np.where(is_circle, half[:, 0], np.hypot(half[:, 0], half[:, 1]))
    keep = bound + PASSAGE * R  # centre to wall
    centers = scatter(rng, bound + PASSAGE * R / 2, np.column_stack([keep, keep]),
                      side - np.column_stack([keep, keep]), what="obstacles")

    clear = OBSTACLE_CLEARANCE * R
    reach = clear + (float(bound.max()) if obstacles else 0.0)

    def free(p):
        return _obstacle_gap(p, centers, half, is_circle, reach) >= clear

    sep = np.full(robots, (D_MIN + SEPARATION_MARGIN) * R / 2)
    lo, hi = np.full((robots, 2), clear), np.full((robots, 2), side - clear)
    starts = scatter(rng, sep, lo, hi, free, "starts")
    spare = robots // 4 + 4  # goals to spare: a robot whose goal is too near trades for one
    goals = scatter(rng, np.full(robots + spare, sep[0]), np.full((robots + spare, 2), clear),
                    np.full((robots + spare, 2), side - clear), free, "goals")
    trip = MIN_TRIP * side
    perm = assign_goals(rng, robots, lambda i, g: np.linalg.norm(goals[g] - starts[i], axis=1)
                        >= trip, robots + spare, "goals (trips too short)")

    r = _rounder(R)
    obs = [{"circle": {"center": r(c), "radius": r(h[:1])[0]}} if circ else
           {"rect": {"min": r(c - h), "max": r(c + h)}}
           for c, h, circ in zip(centers, half, is_circle, strict=True)]
    desc = (f"Generated: {robots} robots, {obstacles} obstacles, seed {seed}; box "
            f"{side:g} across ({AREA_PER_ROBOT:g} R^2 a robot, {AREA_PER_OBSTACLE:g} R^2 an "
            f"obstacle), trips >= {trip:g} (fahpnav generate random-swap).")
    return _scenario(f"random-swap-{robots}-m{obstacles}-s{seed}", desc, [0, 0, side, side],
                     obs, starts, goals[perm], R)


# --------------------------------------------------------------------------- warehouse


def warehouse_grid(robots: int) -> tuple[int, int]:
    """(columns, rows) of shelves: enough that starts and goals fill at most SLOT_USE of the
    slots, with the world about square."""
    shelves = max(2, math.ceil(2 * robots / (2 * SLOTS_PER_FACE * SLOT_USE)))
    cell_w, cell_h = SHELF_LENGTH + AISLE, SHELF_DEPTH + AISLE
    cols = max(1, round(math.sqrt(shelves * cell_h / cell_w)))
    return cols, math.ceil(shelves / cols)


def warehouse(robots: int, seed: int = 0, radius: float = RADIUS_M) -> dict:
    """Shelves in a grid with aisles, random shelf-to-shelf tasks (module docstring)."""
    _check(robots, radius)
    rng = np.random.default_rng(seed)
    R = float(radius)
    cols, rows = warehouse_grid(robots)
    cell = np.array([SHELF_LENGTH + AISLE, SHELF_DEPTH + AISLE]) * R
    size = np.array([SHELF_LENGTH, SHELF_DEPTH]) * R
    c, k = np.meshgrid(np.arange(cols), np.arange(rows), indexing="xy")
    lo = AISLE * R + np.column_stack([c.ravel(), k.ravel()]) * cell  # shelf min corners
    shelves = len(lo)
    # slots: per shelf, SLOTS_PER_FACE along the south face then along the north face
    along = (np.arange(SLOTS_PER_FACE) - (SLOTS_PER_FACE - 1) / 2) * SLOT_PITCH * R
    sx = lo[:, :1] + size[0] / 2 + along[None, :]
    south = np.stack([sx, np.broadcast_to(lo[:, 1:] - SLOT_OFFSET * R, sx.shape)], axis=-1)
    north = south + np.array([0.0, size[1] + 2 * SLOT_OFFSET * R])
    slots = np.concatenate([south, north], axis=1).reshape(-1, 2)
    shelf_of = np.repeat(np.arange(shelves), 2 * SLOTS_PER_FACE)
    order = rng.permutation(len(slots))
    start_ids, free_ids = order[:robots], order[robots:]
    goal_ids = free_ids[assign_goals(rng, robots, lambda i, g: shelf_of[start_ids[i]]
                                     != shelf_of[free_ids[g]], len(free_ids),
                                     "goals (on another shelf)")]
    bounds = [0, 0, *(AISLE * R + np.array([cols, rows]) * cell)]
    r = _rounder(R)
    obs = [{"rect": {"min": r(a), "max": r(a + size)}} for a in lo]
    desc = (f"Generated: warehouse of {cols} x {rows} shelves ({SHELF_LENGTH:g} R x "
            f"{SHELF_DEPTH:g} R, aisles {AISLE:g} R), {robots} shelf-to-shelf tasks, seed "
            f"{seed} (fahpnav generate warehouse).")
    return _scenario(f"warehouse-{robots}-s{seed}", desc, bounds, obs, slots[start_ids],
                     slots[goal_ids], R)


#: The generators by the name ``fahpnav generate`` knows them.
KINDS: dict[str, Callable[..., dict]] = {"circle": circle, "random-swap": random_swap,
                                         "warehouse": warehouse}
