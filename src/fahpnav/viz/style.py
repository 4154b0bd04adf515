"""What every figure shares: the unit of the axes, the robots' colours, the markers and
their legend, and a figure size that keeps the world's aspect ratio.

Markers (every trajectory figure and animation): a robot's **start** is a small filled dot
and its **goal** a larger hollow triangle, both in the robot's own colour, so that on a
swap (one robot's goal is another's start) the two read apart; for up to ``LABEL_MAX``
robots each start and goal also carries the robot's number. Robots to scale at a few
instants are thin hollow circles (**poses**); an overlap is a red **X** with a black edge;
a robot that did not arrive (stuck or timed out) gets a black **x** at its final position.
"""

from __future__ import annotations

from typing import Any

import matplotlib
from matplotlib.lines import Line2D

__all__ = ["units", "PX_RADIUS_MIN", "robot_colors", "OKABE_ITO", "TOL_RAINBOW",
           "LABEL_MAX", "figure_size", "legend_handles", "MARK"]

#: A robot this large or larger (radius, in scenario units) is drawn in pixels, a smaller
#: one in metres: the bundled scenes' robots are 20 px (Sim I-II style, ``sim2-*``) or
#: 1.1 m (``sim1-*``, ``sim3-*``, the warehouse generator), and no mobile robot is 5 m in
#: radius nor a sprite under 5 px.
PX_RADIUS_MIN = 5.0


def units(scenario) -> str:
    """The unit of a scenario's lengths, for axis labels and tables: ``"px"`` if its
    largest robot radius is at least ``PX_RADIUS_MIN``, else ``"m"`` (the one rule; the
    scenario format itself has no unit field)."""
    return "px" if max(r.radius for r in scenario.robots) >= PX_RADIUS_MIN else "m"


#: Okabe & Ito (2008), "Color Universal Design": eight colours told apart with every
#: common colour-vision deficiency. Ordered so that a few robots get the strongest ones
#: (blue, vermillion, bluish green, ...), yellow and black last.
OKABE_ITO = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
             "#000000")
#: Paul Tol (2021), "Colour schemes", SRON/EPS/TN/09-002, fig. 22: the discrete rainbow,
#: 29 colours, of which the scheme for n colours (n = 1..23) takes those at ``_TOL_N[n]``
#: (his table), chosen so that the n stay distinct for colour-blind readers.
TOL_RAINBOW = (
    "#E8ECFB", "#D9CCE3", "#D1BBD7", "#CAACCB", "#BA8DB4", "#AE76A3", "#AA6F9E", "#994F88",
    "#882E72", "#1965B0", "#437DBF", "#5289C7", "#6195CF", "#7BAFDE", "#4EB265", "#90C987",
    "#CAE0AB", "#F7F056", "#F7CB45", "#F6C141", "#F4A736", "#F1932D", "#EE8026", "#E8601C",
    "#E65518", "#DC050C", "#A5170E", "#72190E", "#42150A")
_TOL_N = {
    8: (8, 9, 13, 14, 16, 17, 22, 25),
    9: (8, 9, 13, 14, 16, 17, 22, 25, 27),
    10: (8, 9, 13, 14, 16, 17, 20, 23, 25, 27),
    11: (8, 9, 11, 13, 14, 16, 17, 20, 23, 25, 27),
    12: (2, 5, 8, 9, 11, 13, 14, 16, 17, 20, 23, 25),
    13: (2, 5, 8, 9, 11, 13, 14, 15, 16, 17, 20, 23, 25),
    14: (2, 5, 8, 9, 11, 13, 14, 15, 16, 17, 19, 21, 23, 25),
    15: (2, 5, 8, 9, 11, 13, 14, 15, 16, 17, 19, 21, 23, 25, 27),
    16: (2, 4, 6, 8, 9, 11, 13, 14, 15, 16, 17, 19, 21, 23, 25, 27),
    17: (2, 4, 6, 7, 8, 9, 11, 13, 14, 15, 16, 17, 19, 21, 23, 25, 27),
    18: (2, 4, 6, 7, 8, 9, 11, 13, 14, 15, 16, 17, 19, 21, 23, 25, 26, 27),
    19: (1, 3, 4, 6, 7, 8, 9, 11, 13, 14, 15, 16, 17, 19, 21, 23, 25, 26, 27),
    20: (1, 3, 4, 6, 7, 8, 9, 10, 12, 13, 14, 15, 16, 17, 19, 21, 23, 25, 26, 27),
    21: (1, 3, 4, 6, 7, 8, 9, 10, 12, 13, 14, 15, 16, 17, 18, 20, 22, 24, 25, 26, 27),
    22: (1, 3, 4, 6, 7, 8, 9, 10, 12, 13, 14, 15, 16, 17, 18, 20, 22, 24, 25, 26, 27, 28),
    23: (0, 1, 3, 4, 6, 7, 8, 9, 10, 12, 13, 14, 15, 16, 17, 18, 20, 22, 24, 25, 26, 27, 28),
}
#: Robots numbered at their start and goal up to this many (beyond, the labels crowd).
LABEL_MAX = 12


def robot_colors(n: int) -> list:
    """One colour per robot, no two alike: Okabe-Ito for n <= 7 (its eighth, black, is the
    mark of a robot that did not arrive: a new user read robot 7's path as one), Tol's
    discrete rainbow scheme of exactly n colours for 8 <= n <= 23; for more robots no
    palette keeps them
    apart, so the rule is a continuous colour-blind-safe map by robot index (cividis,
    Nunez et al. 2018), with thin lines and no labels (``plot_result``)."""
    if n < len(OKABE_ITO):
        return list(OKABE_ITO[:n])
    if n in _TOL_N:
        return [TOL_RAINBOW[i] for i in _TOL_N[n]]
    cmap = matplotlib.colormaps["cividis"]
    return [cmap(0.92 * i / (n - 1)) for i in range(n)]  # its last 8%: yellow, faint on white


#: Marker styles (matplotlib ``plot`` keywords) by kind; colour added per robot.
MARK: dict[str, dict[str, Any]] = {
    "start": {"marker": "o", "ms": 4.5, "ls": "none"},
    "goal": {"marker": "^", "ms": 10, "mfc": "none", "mew": 1.4, "ls": "none"},
    "collision": {"marker": "X", "ms": 11, "color": "#FF0000", "mec": "black", "mew": 0.8,
                  "ls": "none"},
    "not_arrived": {"marker": "x", "ms": 10, "color": "black", "mew": 2.2, "ls": "none"},
}


def legend_handles(kinds, *, poses: str = "robot to scale at a few instants") -> list:
    """Proxy artists (in grey, the robot colours vary) for the marker kinds present:
    ``path``, ``start``, ``goal``, ``pose``, ``collision``, ``not_arrived``, ``game``; the
    animation's ``robot``, ``lidar`` and ``heading``."""
    grey = "0.35"
    proto = {
        "path": (Line2D([], [], color=grey, lw=1.4), "path"),
        "start": (Line2D([], [], color=grey, **MARK["start"]), "start"),
        "goal": (Line2D([], [], mec=grey, **MARK["goal"]), "goal"),
        "pose": (Line2D([], [], marker="o", ms=9, mfc="none", mec=grey, ls="none"), poses),
        "collision": (Line2D([], [], **MARK["collision"]), "overlap (collision)"),
        "not_arrived": (Line2D([], [], **MARK["not_arrived"]),
                        "did not arrive (stuck or timed out)"),
        "game": (Line2D([], [], color="black", lw=0.8), "robots in one game (rim, link)"),
        # the animation's: a robot now (numbered up to LABEL_MAX), its LiDAR's reach
        "robot": (Line2D([], [], marker="o", ms=8, mfc=grey, mec="none", alpha=0.8,
                         ls="none"), "robot now"),
        "lidar": (Line2D([], [], marker="o", ms=11, mfc="none", mec=grey, mew=0.6,
                         ls="none"), "its LiDAR range (dotted ring)"),
        "heading": (Line2D([], [], color=grey, lw=1.6), "its heading (the line in it)"),
    }
    return [proto[k] for k in proto if k in set(kinds)]


def figure_size(bounds, panel_width: float, ncols: int = 1, nrows: int = 1,
                extra_height: float = 0.9) -> tuple[float, float]:
    """(width, height) in inches for ``nrows`` x ``ncols`` panels of the world ``bounds``
    at its aspect ratio (no white bands beside an equal-aspect axes), plus room for the
    axis labels, titles and a legend row (``extra_height``, inches)."""
    x0, y0, x1, y1 = bounds
    aspect = (y1 - y0) / (x1 - x0)
    margin = 0.75  # the y axis' label and tick labels, inches per panel
    panel_h = (panel_width - margin) * aspect + 0.55  # + the x label and a title
    return ncols * panel_width, nrows * panel_h + extra_height
