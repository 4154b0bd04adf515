"""Giving way in a narrow passage: a robot held head-on where neither can swerve backs out.

Two robots that meet head-on in a corridor one robot wide wait for ever: holding is worth
more than any move that backs away (its distance benefit), the game keeps them apart, and
the stuck rule at last parks them inside (docs/crowds.md: 28 of 40 robots home in the
generated 4-robot corridor over noise seeds 0-9; ORCA and HRVO none). ``Retreats``
(fahp-cgt's ``retreat_after``) breaks the standstill by an order of way:

* a robot that has not come R/4 closer to its goal for ``retreat_after`` cycles, in a
  narrow passage (the shortest chord through it below ``retreat_width`` R: two robots
  cannot pass there; running ``PASSAGE`` R along its way at least: a door is none),
  head-on with a robot just ahead in the narrow place too (each within 4 R of the other
  and in the other's direction of travel, their goals on opposite sides), gives way if
  its way back (below) is the shorter of the two (the lower index keeps the way on a tie);
* so does a robot in a narrow place held by the game with one that gives way just ahead
  of it, backing toward it: the queue behind it backs out too;
* a robot that gives way steers back along its own path: to the last place on it that
  is not narrow (across the same way), and ``retreat_extra`` R of path beyond (its path
  was free when it came; the goal-ward candidate drives it straight there, the game keeps
  it clear of the others), for ``retreat_cycles`` cycles, waiting there for the rest;
  then it steers at its goal again.

Of two robots head-on the one with the longer way back (deeper in the passage) keeps the
way, so the two never give way to each other, and a robot that has just come in backs out
for one deep inside. In open space nothing changes: the paper's scenes, the doorways and
the crowds of 50-200 robots give the same runs bit for bit (docs/crowds.md, "Giving way
in a corridor", where the readings tried and dropped are measured too).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.geometry import norms, unit_vectors
from ..core.kernels import entry

__all__ = ["Retreats", "AHEAD_R", "AHEAD_COS", "ONCOMING_COS", "TRAIL", "CRUMB", "CHORDS",
           "PASSAGE"]

#: "Just ahead": within this many radii (centre to centre) of the held robot, within 60
#: degrees of its direction of travel (the cosine), and it within 60 degrees of the
#: other's; "bound the other way": the straight lines to their goals more than 120 degrees
#: apart. Geometry of the rule, not tuning.
AHEAD_R, AHEAD_COS, ONCOMING_COS = 4.0, 0.5, -0.5
#: Points of each robot's path kept for its way back: one each time it has moved
#: ``CRUMB`` R from the last (a stalled robot's noise and rocking neither fill the ring
#: nor lengthen its way back: they did, and the deeper robot of a pair gave way, review).
#: 300 points: 75 R of path; a robot deeper in a passage than that stays where it is.
TRAIL, CRUMB = 300, 0.25
#: A narrow place is a passage when it runs at least this many R along the robot's way
#: (both sides together): a door 2 R deep is none, and the game lets its robot through
#: (14 robots through a doorway: 14 -> 5 home when a robot in the door gave way).
PASSAGE = 4
#: The width of a place: the shortest of this many chords through it, 180 / CHORDS degrees
#: apart (a 3 R corridor met at 11 degrees off its axis reads 3.06 R).
CHORDS = 8


class Retreats:
    """The give-way state of a run's robots (``FahpCgtPlanner``): each robot's recent path
    (``TRAIL`` cycles), its cycles without progress, and, for those giving way, where to
    and for how many more cycles."""

    def __init__(self, goals, radii, after: int, cycles: int, width: float,
                 extra: float, able=None):
        self.after, self.cycles = int(after), int(cycles)
        # who may give way (default all; FahpCgtPlanner lets every robot)
        self.able = np.ones(len(goals), bool) if able is None else np.asarray(able, bool)
        self.goals, self.radii = np.asarray(goals, float), np.asarray(radii, float)
        n = len(self.goals)
        self.width, self.extra = width * self.radii, extra * self.radii
        self.reach = AHEAD_R * float(np.max(radii))
        self.path = np.full((TRAIL, n, 2), np.nan)  # a ring per robot of its crumbs
        self.k = np.zeros(n, dtype=int)  # crumbs laid so far, per robot
        self.closest = np.full(n, np.inf)
        self.since = np.zeros(n, dtype=int)
        self.to = np.full((n, 2), np.nan)
        self.left = np.zeros(n, dtype=int)
        self.stats = {"retreats": 0}

    @property
    def on(self) -> bool:
        return self.after > 0 and bool(self.able.any())

    def aims(self, world, est, active, held, aims) -> np.ndarray:
        """This cycle's aims: ``aims`` (each robot's waypoint or goal), the retreat point
        of those giving way. ``held``: cycles each robot has been held in a row so far."""
        est, active = np.asarray(est, float), np.asarray(active, bool)
        # the crumbs, the stall counts and the retreats' countdown (``_tick``); who could
        # give way: the stalled, and the held near one giving way (a handful in a crowd;
        # every held robot each cycle cost (held x robots) arrays)
        back, maybe = _tick(self.path, self.k, est, self.radii, self.goals, self.closest,
                            self.since, self.left, self.to, CRUMB, active, self.able,
                            self.after)
        if back.any():
            held_ = np.flatnonzero(active & ~back & self.able & (held >= 1))
            d = norms(est[held_, None, :] - est[None, back, :])
            maybe[held_[(d < self.reach).any(axis=1)]] = True
        maybe = np.flatnonzero(maybe)
        if len(maybe):
            self._start(world, est, active, held, aims, back, maybe)
            back = np.isfinite(self.to[:, 0])
        return np.where(back[:, None], self.to, aims) if back.any() else aims

    def _start(self, world, est, active, held, aims, back, maybe) -> None:
        """Robots of ``maybe`` (stalled or held, not giving way yet) that now give way."""
        aim = _units(aims - est)  # where each robot steers (waypoint or goal)
        # in a narrow place only: out of it (the room at the passage's mouth) a robot
        # backed toward moves aside as the game has it; made to back out there too, the
        # robots waiting in the rooms backed in turn, for ever (19 of 40 corridor robots
        # home over 10 seeds, against 40 of 40)
        narrow = self._width(world, est[maybe]) < self.width[maybe]
        maybe = maybe[narrow]
        if len(maybe):  # a passage, not a door: two robots long at least
            maybe = maybe[self._length(world, est[maybe], aim[maybe]) >= PASSAGE *
                          self.radii[maybe]]
        if not len(maybe):
            return
        side = _units(self.goals - est)  # which way each robot is bound
        gap = est[None, :, :] - est[maybe, None, :]  # (m, n): to every other robot
        d = norms(gap)
        near = active[None, :] & (d > 0) & (d < self.reach)
        ahead = np.einsum("mnk,mk->mn", gap, aim[maybe]) > AHEAD_COS * d
        facing = np.einsum("mnk,nk->mn", gap, aim) < -AHEAD_COS * d  # i ahead of j too
        # a partner already giving way is none: it waits for this one, or backs away;
        # and both must be in the narrow place (a robot facing it from the room is not
        # stuck behind it)
        head_on = near & ahead & facing & ~back[None, :] & \
            (side[maybe] @ side.T < ONCOMING_COS) & (self.since[maybe] >= self.after)[:, None]
        partners = np.flatnonzero(head_on.any(axis=0))
        if len(partners):
            inside = np.zeros(len(est), bool)
            inside[partners] = self._width(world, est[partners]) < self.width[partners]
            head_on &= inside[None, :]
        # one giving way backs toward this robot: still driving back (more than R from
        # its retreat point: at it, its noise would point anywhere), this one on its way
        way_back = self.to - est
        driving = back & ~(norms(way_back) <= self.radii)
        backing = near & ahead & driving[None, :] & (held[maybe] >= 1)[:, None] & \
            (np.einsum("mnk,nk->mn", gap, _units(way_back)) < 0)
        ways: dict = {}

        def way(r):
            if r not in ways:
                ways[r] = self._way_back(world, r, est[r], side[r])
            return ways[r]

        for a, i in enumerate(maybe.tolist()):
            give = bool(backing[a].any())
            if not give and head_on[a].any():  # the shorter way back gives way
                mine = way(i)
                give = mine is not None and any(
                    (w := way(j)) is None or (mine[1], -i) < (w[1], -j)
                    for j in np.flatnonzero(head_on[a]).tolist())
            if give and way(i) is not None:
                self.to[i], self.left[i] = way(i)[0], self.cycles
                self.stats["retreats"] += 1

    def _crumbs(self, i: int) -> np.ndarray:
        """Robot i's crumbs, newest first."""
        k = int(self.k[i])
        return self.path[(k - 1 - np.arange(min(k, TRAIL))) % TRAIL, i]

    def _width(self, world, pts) -> np.ndarray:
        """The free width at ``pts``: the shortest of ``CHORDS`` chords through each (a
        ray each way), the passage's cross-section in a corridor, large in a room even
        beside its wall. Not across the robot's way: a waypoint round a bend, or a
        stalled robot's rocking, read a 3 R corridor as wider than 4.5 R (review)."""
        a = np.arange(CHORDS) * (np.pi / CHORDS)
        rays = world.raycast(pts, np.broadcast_to(np.r_[a, a + np.pi], (len(pts), 2 * CHORDS)),
                             float(self.width.max()))
        return (rays[:, :CHORDS] + rays[:, CHORDS:]).min(axis=1)  # inf past the cap: wide

    def _length(self, world, pts, axis) -> np.ndarray:
        """How long the narrow place at ``pts`` runs along ``axis``, both ways: to the
        first wide point (``_width``) on each side, sampled every R/2 up to PASSAGE R."""
        r = float(self.radii.max())
        t = np.arange(1, 2 * PASSAGE + 1) * (r / 2)  # R/2 .. PASSAGE R
        out = np.zeros(len(pts))
        for sign in (1.0, -1.0):
            q = pts[:, None, :] + sign * t[None, :, None] * axis[:, None, :]
            wide = (self._width(world, q.reshape(-1, 2)) >= self.width.max()).reshape(
                len(pts), len(t))
            out += np.where(wide.any(axis=1), t[np.argmax(wide, axis=1)], t[-1])
        return out

    def _way_back(self, world, i: int, here, bound):
        """Robot i's retreat point and the path back to it: back along its crumbs to the
        first wide place behind it (away from its goal: a point ahead, where it had poked
        out of the far mouth, took it deeper in), then ``extra`` of path beyond; None if
        its crumbs never left the narrow place."""
        pts = np.concatenate([here[None], self._crumbs(i)])
        if len(pts) < 2:
            return None
        wide = self._width(world, pts[1:]) >= self.width[i]
        behind = (pts[1:] - here) @ bound < -float(self.radii[i])  # away from its goal
        ok = wide & behind
        if not ok.any():
            return None
        run = np.concatenate([[0.0], np.cumsum(norms(np.diff(pts, axis=0)))])
        first = 1 + int(np.argmax(ok))
        end = min(int(np.searchsorted(run, run[first] + self.extra[i])), len(run) - 1)
        return pts[end], float(run[end])


def _units(v):
    return unit_vectors(v, norms(v))


@entry
def _tick(path, k, est, radii, goals, closest, since, left, to, crumb, active, able,
          after):  # pragma: no cover - compiled
    """One cycle of ``Retreats``' bookkeeping, in place, robot by robot: lay a crumb
    where a robot is if it has none or is ``crumb`` R from its last; count its cycles
    without coming R/4 closer to its goal (``fahp._stall_tick``'s rule); count down a
    retreat, and at its end clear the retreat point and start a fresh count from where
    it is. Returns (N,) the robots giving way and (N,) the active others that may start
    to (stalled ``after`` cycles; ``able``). The expressions and their order are the
    numpy ones it replaced (``norms``: sqrt(x * x + y * y)), so the values are the same
    bit for bit (tests/test_retreat.py checks them against that numpy code, kept in
    benchmarks/numpy_route.py); one call for what was two dozen array calls a cycle,
    x5-12 cheaper a call (benchmarks/bench_route_glue.py; docs/benchmarks.md)."""
    trail, n = path.shape[0], len(est)
    back = np.empty(n, dtype=np.bool_)
    maybe = np.empty(n, dtype=np.bool_)
    for i in range(n):
        x, y = est[i, 0], est[i, 1]
        j = (k[i] - 1) % trail
        dx, dy = x - path[j, i, 0], y - path[j, i, 1]
        if k[i] == 0 or not math.sqrt(dx * dx + dy * dy) < crumb * radii[i]:
            path[k[i] % trail, i, 0], path[k[i] % trail, i, 1] = x, y
            k[i] += 1
        gx, gy = goals[i, 0] - x, goals[i, 1] - y
        d = math.sqrt(gx * gx + gy * gy)
        if d < closest[i] - radii[i] / 4:
            closest[i], since[i] = d, 0
        else:
            since[i] += 1
        if left[i] > 0:
            left[i] -= 1
            if left[i] <= 0:
                to[i, 0], to[i, 1] = np.nan, np.nan
                since[i], closest[i] = 0, d
        back[i] = math.isfinite(to[i, 0])
        maybe[i] = active[i] and not back[i] and able[i] and since[i] >= after
    return back, maybe
