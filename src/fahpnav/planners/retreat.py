"""Giving way in a narrow passage: a robot held head-on where neither can swerve backs out.

Two robots that meet head-on in a corridor one robot wide wait for ever: holding is worth
more than any move that backs away (its distance benefit), the game keeps them apart, and
the stuck rule at last parks them inside (docs/crowds.md: 28 of 40 robots home in the
generated 4-robot corridor over noise seeds 0-9; ORCA and HRVO none). ``Retreats``
(fahp-cgt's ``retreat_after``) breaks the standstill by an order of way:

* a robot that has not come R/4 closer to its goal for ``retreat_after`` cycles, in a
  narrow place (the free width across its way, a ray each side, below ``retreat_width``
  R: two robots cannot pass there), head-on with a robot just ahead (each within 4 R of
  the other and in the other's direction of travel, their goals on opposite sides),
  gives way if its way back (below) is the shorter of the two (the lower index keeps
  the way on a tie);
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

import numpy as np

from ..core.geometry import norms
from .fahp import _stall_tick

__all__ = ["Retreats", "AHEAD_R", "AHEAD_COS", "ONCOMING_COS", "TRAIL"]

#: "Just ahead": within this many radii (centre to centre) of the held robot, within 60
#: degrees of its direction of travel (the cosine), and it within 60 degrees of the
#: other's; "bound the other way": the straight lines to their goals more than 120 degrees
#: apart. Geometry of the rule, not tuning.
AHEAD_R, AHEAD_COS, ONCOMING_COS = 4.0, 0.5, -0.5
#: Cycles of each robot's path kept for its way back (300: 75 s at dt 0.25, 150 R of
#: half-radius steps; a robot deeper in a passage than that stays where it is).
TRAIL = 300


class Retreats:
    """The give-way state of a run's robots (``FahpCgtPlanner``): each robot's recent path
    (``TRAIL`` cycles), its cycles without progress, and, for those giving way, where to
    and for how many more cycles."""

    def __init__(self, goals, radii, after: int, cycles: int, width: float,
                 extra: float):
        self.after, self.cycles = int(after), int(cycles)
        self.goals, self.radii = np.asarray(goals, float), np.asarray(radii, float)
        n = len(self.goals)
        self.width, self.extra = width * self.radii, extra * self.radii
        self.reach = AHEAD_R * float(np.max(radii))
        self.path = np.full((TRAIL, n, 2), np.nan)  # a ring of the last positions
        self.k = 0
        self.closest = np.full(n, np.inf)
        self.since = np.zeros(n, dtype=int)
        self.to = np.full((n, 2), np.nan)
        self.left = np.zeros(n, dtype=int)
        self.stats = {"retreats": 0}

    @property
    def on(self) -> bool:
        return self.after > 0

    def aims(self, world, est, active, held, aims) -> np.ndarray:
        """This cycle's aims: ``aims`` (each robot's waypoint or goal), the retreat point
        of those giving way. ``held``: cycles each robot has been held in a row so far."""
        est = np.asarray(est, float)
        self.path[self.k % TRAIL] = est
        self.k += 1
        _stall_tick(self.closest, self.since, norms(self.goals - est), self.radii / 4)
        going = self.left > 0
        if going.any():
            self.left[going] -= 1
            done = going & (self.left <= 0)
            self.to[done] = np.nan
            self.since[done] = 0  # a fresh count after giving way
        active = np.asarray(active, bool)
        back = np.isfinite(self.to[:, 0])
        # who could give way: the stalled, and the held near one giving way (a handful in
        # a crowd; every held robot each cycle cost (held x robots) arrays)
        free = active & ~back
        maybe = free & (self.since >= self.after)
        if back.any():
            held_ = np.flatnonzero(free & (held >= 1))
            d = norms(est[held_, None, :] - est[None, back, :])
            maybe[held_[(d < self.reach).any(axis=1)]] = True
        maybe = np.flatnonzero(maybe)
        if len(maybe):
            self._start(world, est, active, held, aims, back, maybe)
            back = np.isfinite(self.to[:, 0])
        return np.where(back[:, None], self.to, aims) if back.any() else aims

    def _start(self, world, est, active, held, aims, back, maybe) -> None:
        """Robots of ``maybe`` (stalled or held, not giving way yet) that now give way."""
        unit = _units(aims - est)  # the direction of travel (waypoint or goal)
        # in a narrow place only: out of it (the room at the passage's mouth) a robot
        # backed toward moves aside as the game has it; made to back out there too, the
        # robots waiting in the rooms backed in turn, for ever (19 of 40 corridor robots
        # home over 10 seeds, against 40 of 40)
        narrow = self._width(world, est[maybe], unit[maybe]) < self.width[maybe]
        maybe = maybe[narrow]
        if not len(maybe):
            return
        side = _units(self.goals - est)  # which way each robot is bound
        gap = est[None, :, :] - est[maybe, None, :]  # (m, n): to every other robot
        d = norms(gap)
        near = active[None, :] & (d > 0) & (d < self.reach)
        ahead = np.einsum("mnk,mk->mn", gap, unit[maybe]) > AHEAD_COS * d
        facing = np.einsum("mnk,nk->mn", gap, unit) < -AHEAD_COS * d  # i ahead of j too
        head_on = near & ahead & facing & (side[maybe] @ side.T < ONCOMING_COS) & \
            (self.since[maybe] >= self.after)[:, None]
        # one giving way backs toward this robot: its way back is (to - est)
        backing = near & ahead & back[None, :] & (held[maybe] >= 1)[:, None] & \
            (np.einsum("mnk,nk->mn", gap, _units(self.to - est)) < 0)
        ways: dict = {}

        def way(r):
            if r not in ways:
                ways[r] = self._way_back(world, r, unit[r])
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

    def _width(self, world, pts, unit) -> np.ndarray:
        """The free width across the way ``unit`` at ``pts``: a ray to each side."""
        a = np.arctan2(unit[:, 1], unit[:, 0])[:, None] + np.array([np.pi / 2, -np.pi / 2])
        cap = float(self.width.max())
        return world.raycast(pts, a, cap).sum(axis=1)  # inf past the cap: wide

    def _way_back(self, world, i: int, unit):
        """Robot i's retreat point and the path back to it: back along its recorded path
        (newest first) to the last place not narrow across its way ``unit``, then
        ``extra`` of path beyond; None if its recorded path never left the narrow
        place."""
        order = (self.k - 1 - np.arange(min(self.k, TRAIL))) % TRAIL
        pts = self.path[order, i]
        wide = self._width(world, pts, np.broadcast_to(unit, pts.shape)) >= self.width[i]
        if not wide.any():
            return None
        run = np.concatenate([[0.0], np.cumsum(norms(np.diff(pts, axis=0)))])
        first = int(np.argmax(wide))
        end = min(int(np.searchsorted(run, run[first] + self.extra[i])), len(run) - 1)
        return pts[end], float(run[end])


def _units(v):
    n = norms(v)
    return np.divide(v, n[:, None], out=np.zeros_like(v), where=n[:, None] > 0)
