"""Scenes of narrow places, the hard cases of docs/crowds.md: a doorway, a corridor one robot
wide, a U-shaped pocket in front of the goal. Pure, like ``fahpnav.sim.generate``: each
returns a scenario mapping; every length is a multiple of the robot radius R.

``doorway``
    Two rooms joined by a door ``DOOR`` R wide in a wall ``WALL`` R thick: two robots wide
    would need 4.2 R, so they pass one at a time. Half the robots start on each side, each
    driving to the mirror place on the other side (a swap through the door).
``corridor``
    Two rooms joined by a corridor ``CORRIDOR_WIDTH`` R wide (one robot and a margin; two
    cannot pass) and ``CORRIDOR_LENGTH`` R long; robots arrive from both ends: one side must
    wait its turn.
``pocket``
    One robot whose goal lies behind a U-shaped obstacle that opens toward it: the straight
    line leads into the pocket (the local minimum of a straight-line distance objective).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .generate import RADIUS_PX, GenerateError, _check, _rounder, _scenario

__all__ = ["doorway", "corridor", "pocket", "DOOR", "CORRIDOR_WIDTH", "CORRIDOR_LENGTH",
           "KINDS", "MAX_ROBOTS"]

ROOM = (18.0, 24.0)        # each room: width (along the passage) and height
WALL = 2.0                 # the wall between the doorway's rooms
DOOR = 4.0                 # the door: one robot with 1 R to spare, not two abreast (4.2 R)
CORRIDOR_WIDTH = 3.0       # one robot (2 R) and 0.5 R each side: two cannot pass
CORRIDOR_LENGTH = 12.0
PLACES = 3.0               # robots start and end this far apart (> d_min + margin)
MAX_ROBOTS = 2 * int(ROOM[1] / PLACES - 1)  # the two rooms' columns of places


def _rect(r, x0, y0, x1, y1):
    return {"rect": {"min": r([x0, y0]), "max": r([x1, y1])}}


def _rooms(robots: int, radius: float, gap: float):
    """Starts and goals of a swap between two rooms ``gap`` apart: half the robots on the
    left, in a column ``PLACES`` R apart at 6 R from the passage, each driving to the mirror
    place on the right (and the other half back)."""
    w, h = ROOM
    left = robots - robots // 2
    xs_l, xs_r = w - 6.0, w + gap + 6.0
    ys = lambda k: h / 2 + (np.arange(k) - (k - 1) / 2) * PLACES  # noqa: E731
    starts = [(xs_l, y) for y in ys(left)] + [(xs_r, y) for y in ys(robots // 2)]
    goals = [(xs_r, y) for y in ys(left)[::-1]] + [(xs_l, y) for y in ys(robots // 2)[::-1]]
    return np.array(starts) * radius, np.array(goals) * radius


def _two_rooms(name, robots, radius, gap, opening, what):
    """Two rooms ``gap`` R apart joined by a passage ``opening`` R wide (the walls above and
    below it are the obstacles); a swap of ``robots`` between them (``_rooms``)."""
    _check(robots, radius)
    if robots > MAX_ROBOTS:
        raise GenerateError(f"--robots must be at most {MAX_ROBOTS} (what fits the two "
                            f"rooms), got {robots}")
    R, (w, h) = float(radius), ROOM
    r = _rounder(R)
    x0, x1 = w * R, (w + gap) * R
    y0, y1 = (h - opening) / 2 * R, (h + opening) / 2 * R
    obs = [_rect(r, x0, 0, x1, y0), _rect(r, x0, y1, x1, h * R)]
    starts, goals = _rooms(robots, R, gap)
    desc = f"Generated: {robots} robots {what} (fahpnav.sim.passages.{name})."
    return _scenario(f"{name}-{robots}", desc, [0, 0, (2 * w + gap) * R, h * R], obs,
                     starts, goals, R)


def doorway(robots: int = 4, radius: float = RADIUS_PX) -> dict:
    """Robots swap between two rooms through a door one robot wide (module docstring)."""
    return _two_rooms("doorway", robots, radius, WALL, DOOR,
                      f"swap between two rooms through a door {DOOR:g} R wide in a wall "
                      f"{WALL:g} R thick")


def corridor(robots: int = 4, radius: float = RADIUS_PX) -> dict:
    """Robots from both ends of a corridor one robot wide (module docstring)."""
    return _two_rooms("corridor", robots, radius, CORRIDOR_LENGTH, CORRIDOR_WIDTH,
                      f"meet in a corridor {CORRIDOR_WIDTH:g} R wide and {CORRIDOR_LENGTH:g} "
                      f"R long, from both ends")


def pocket(radius: float = RADIUS_PX) -> dict:
    """One robot, its goal behind a U-shaped obstacle open toward it (module docstring)."""
    _check(1, radius)
    R = float(radius)
    r = _rounder(R)
    # the U: inside 6 R x 6 R, walls 1 R thick, open to the left (-x); world 36 R x 24 R
    ux0, ux1, uy0, uy1 = 14.0, 21.0, 8.0, 16.0
    obs = [_rect(r, ux0 * R, uy0 * R, ux1 * R, (uy0 + 1) * R),      # bottom arm
           _rect(r, ux0 * R, (uy1 - 1) * R, ux1 * R, uy1 * R),      # top arm
           _rect(r, (ux1 - 1) * R, uy0 * R, ux1 * R, uy1 * R)]      # the back
    start, goal = np.array([[6.0 * R, 12.0 * R]]), np.array([[27.0 * R, 12.0 * R]])
    desc = ("Generated: one robot whose goal lies behind a U-shaped pocket that opens toward "
            "it (fahpnav.sim.passages.pocket).")
    return _scenario("pocket", desc, [0, 0, 36 * R, 24 * R], obs, start, goal, R)


#: ``fahpnav generate`` kinds of this module (``pocket`` takes no ``robots``).
KINDS: dict[str, Callable[..., dict]] = {"doorway": doorway, "corridor": corridor,
                                         "pocket": pocket}
