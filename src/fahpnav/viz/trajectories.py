"""Trajectory figures in the paper's style (matplotlib's object-oriented ``Figure``: no
pyplot state, no backend chosen on import, so a notebook keeps its own).

Every figure: axes in the scenario's unit (``style.units``: px or m) at the world's aspect
ratio, the figure sized from the world's bounds (no white bands), a legend of the markers
present (``style``: start, goal, poses, overlap, did not arrive), and room for the labels
and titles laid out in inches (``_layout``) so that they never crowd the panel above.

Kept at the edge: ``import fahpnav`` never imports matplotlib; this module does.
"""

from __future__ import annotations

import io

import numpy as np
from matplotlib import patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle as CirclePatch
from matplotlib.patches import Patch, Rectangle
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.ticker import MaxNLocator
from PIL import Image

from ..io.files import atomic_write
from ..sim.obstacles import Circle, Rect
from .style import LABEL_MAX, MARK, legend_handles, robot_colors, units

__all__ = ["draw_world", "plot_result", "plot_results", "save_figure", "figure_png",
           "view_bounds", "zoom_note",
           "blank_figure",
           "sim1_figure", "robot_colors", "units", "label_axes", "draw_markers",
           "draw_collisions"]

#: Beyond this many robots lines get thinner and the poses are left out (they would
#: cover the map); see ``style.robot_colors`` for the colours.
CROWD = 40


#: A thin dark rim round each robot number: the palettes' pale colours (Okabe-Ito's yellow,
#: Tol's lilac) were hard to read on white (a new user's trial); the colours stay the
#: colour-blind-safe ones.
LABEL_OUTLINE = [patheffects.withStroke(linewidth=1.6, foreground="0.15")]


#: Intervals between ticks per axis at most (``MaxNLocator``'s bins, round steps: so at
#: most 6 ticks, 4-5 on our panels): matplotlib's default put 7-8 on a 3-inch panel, each
#: tick three lines and two texts to make and draw, a third of a 7-panel figure's time
#: (docs/benchmarks.md, "Fewer ticks").
TICK_BINS = 5


def label_axes(ax, scenario) -> None:
    u = units(scenario)
    ax.set_xlabel(f"x ({u})", fontsize=9)
    ax.set_ylabel(f"y ({u})", fontsize=9)
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MaxNLocator(TICK_BINS, steps=[1, 2, 2.5, 5, 10]))
    ax.tick_params(labelsize=8)


#: Obstacles: grey, darker rims.
WORLD_FACE, WORLD_EDGE = "0.55", "0.25"


def draw_world(ax, world) -> None:
    x0, y0, x1, y1 = world.bounds
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.5, color="0.2"))
    fc, ec = WORLD_FACE, WORLD_EDGE
    patches: list[Patch] = []
    for o in world.obstacles:
        # colours given to the constructor by name: a patch made without resolves
        # matplotlib's default face colour "C0" through the property cycle, uncached (60 us
        # each; 540 patches in sim2-12's figure), even though the collection recolours it
        if isinstance(o, Circle):
            patches.append(CirclePatch(o.center, o.radius, facecolor=fc, edgecolor=ec))
        elif isinstance(o, Rect):
            patches.append(Rectangle(o.min, o.max[0] - o.min[0], o.max[1] - o.min[1],
                                     facecolor=fc, edgecolor=ec))
        else:
            patches.append(PolygonPatch(np.array(o.vertices), closed=True, facecolor=fc,
                                        edgecolor=ec))
    if patches:  # one artist for the map: a Sim III figure drew 20% faster than patch by
        # patch; mitred corners as the patches had (the same pixels, but for a rim here and
        # there a sub-pixel apart: 651 of reproduce's 1.0 M in a Sim III figure)
        ax.add_collection(PatchCollection(patches, facecolor=fc, edgecolor=ec,
                                          joinstyle="miter"), autolim=False)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")


def draw_markers(ax, scenario, colors) -> None:
    """Every robot's start (small filled dot) and goal (larger hollow triangle) in its
    colour, numbered for up to ``LABEL_MAX`` robots; many robots: smaller markers."""
    n = scenario.n
    starts, goals = scenario.starts(), scenario.goals()
    few = n <= LABEL_MAX
    scale = 1.0 if n < CROWD else 0.5
    ax.scatter(starts[:, 0], starts[:, 1], s=(MARK["start"]["ms"] * scale) ** 2, c=colors,
               marker="o", zorder=4, linewidths=0)
    ax.scatter(goals[:, 0], goals[:, 1], s=(MARK["goal"]["ms"] * scale) ** 2,
               facecolors="none", edgecolors=colors, marker="^", zorder=4,
               linewidths=MARK["goal"]["mew"] * scale)
    if few:
        # in the layout: a robot at the world's edge has its number outside the panel, and
        # the layout makes room for it (left out, and clipped, it was cut off: review of
        # 947b53e)
        for i in range(n):
            for (x, y), dy in ((starts[i], -1.0), (goals[i], 1.0)):
                # the robot's id as the tables, trajectories.csv and result.json give it (it
                # was i + 1: a new user could not match a path to its table row)
                ax.annotate(str(i), (x, y), xytext=(5, 5 * dy), textcoords="offset points",
                            fontsize=7, color=colors[i], ha="left", va="center", zorder=5,
                            fontweight="bold", path_effects=LABEL_OUTLINE)


def draw_collisions(ax, result) -> bool:
    """Every overlap event as a red X where each robot of it was at that cycle, in one
    artist (a run of the paper's method as printed can have thousands of events: one line
    per marker took seconds to draw). Returns whether there was any."""
    traj, dt = result.trajectories, result.scenario.dt
    points = [traj[min(int(round(ev["t"] / dt)), len(traj) - 1), i]
              for ev in result.collisions + result.obstacle_collisions
              for i in ev.get("robots", [ev.get("robot")])]
    if points:
        xy = np.asarray(points)
        ax.plot(xy[:, 0], xy[:, 1], zorder=6, **MARK["collision"])
    return bool(points)


def _not_arrived(result) -> np.ndarray:
    return np.flatnonzero(~np.asarray(result.arrived, dtype=bool))


#: A figure zooms to where its robots drive (their paths, starts and goals, ``ZOOM_PAD``
#: robot radii round them; each side at least ``ZOOM_SIDE`` of the map's, and the view's
#: height over width within ``ZOOM_ASPECT`` times the map's either way, so that a robot
#: driving along one axis does not make a figure a strip metres long) when that is at most
#: ``ZOOM_AREA`` of the map: Sim III's four robots use a fifth to a third of the paper's
#: map, and drawn whole their paths were a thumbnail's (a new user's trial). The title
#: says so.
ZOOM_AREA, ZOOM_PAD, ZOOM_SIDE, ZOOM_ASPECT = 0.5, 4.0, 0.25, 2.0


def view_bounds(results) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1): the part of the (common) map a figure of ``results`` shows, the
    map's bounds unless the robots use a small part of it (``ZOOM_AREA``)."""
    s = results[0].scenario
    bounds = np.asarray(s.world.bounds, float)
    b0, b1 = bounds[:2], bounds[2:]
    whole = tuple(bounds.tolist())
    pts = np.concatenate([s.starts(), s.goals()] + [r.trajectories.reshape(-1, 2)
                                                    for r in results])
    pts = pts[np.isfinite(pts).all(axis=1)]
    if not len(pts) or not np.isfinite(bounds).all():
        return whole
    pad = ZOOM_PAD * float(s.radii().max(initial=0.0))
    lo, hi = np.maximum(pts.min(axis=0) - pad, b0), np.minimum(pts.max(axis=0) + pad, b1)
    if (hi <= lo).any():  # the robots lie off the map on an axis: nothing to zoom to
        return whole
    span = np.maximum(hi - lo, ZOOM_SIDE * (b1 - b0))
    aspect = (b1[1] - b0[1]) / (b1[0] - b0[0])  # the map's height over width
    span[0] = max(span[0], span[1] / (ZOOM_ASPECT * aspect))
    span[1] = max(span[1], span[0] * aspect / ZOOM_ASPECT)
    span = np.minimum(span, b1 - b0)
    # widened about its centre, then moved inside the map (not cut by its edge)
    lo = np.clip((lo + hi) / 2 - span / 2, b0, b1 - span)
    if np.prod(span) > ZOOM_AREA * np.prod(b1 - b0):
        return whole
    return (*lo.tolist(), *(lo + span).tolist())


def zoom_note(results, view, narrow: bool = False) -> str:
    """The line a zoomed figure's title gets ('' when it shows the whole map), its numbers
    to three significant digits of the map's size; ``narrow`` (a figure of one panel): in
    two lines."""
    s = results[0].scenario
    bounds = tuple(float(b) for b in s.world.bounds)
    if tuple(view) == bounds:
        return ""
    size = max(bounds[2] - bounds[0], bounds[3] - bounds[1])
    dec = max(0, 2 - int(np.floor(np.log10(size))))
    x0, y0, x1, y1 = (f"{v:.{dec}f}" for v in view)
    m0, n0, m1, n1 = (f"{v:.{dec}f}" for v in bounds)
    u = units(s)
    return (f"zoomed to where the robots drive:{chr(10) if narrow else ' '}x {x0}-{x1}, "
            f"y {y0}-{y1} {u} of the map's {m0}-{m1} x {n0}-{n1} {u}")


def plot_result(ax, result, *, snapshots: int = 4, label: str | None = None,
                colors=None, title: str | None = None, title_y: float | None = None,
                view=None) -> set[str]:
    """One run on ``ax``: paths, starts and goals, robots to scale at ``snapshots``
    instants, an overlap as a red X, a robot that did not arrive as a black x at its final
    position; ``view``: the (x0, y0, x1, y1) shown (default: the map). Returns the marker
    kinds drawn (for ``style.legend_handles``)."""
    s = result.scenario
    draw_world(ax, s.world)
    if view is not None:
        ax.set_xlim(view[0], view[2])
        ax.set_ylim(view[1], view[3])
    label_axes(ax, s)
    traj = result.trajectories
    colors = colors or robot_colors(s.n)
    crowd = s.n >= CROWD
    kinds = {"path", "start", "goal"}
    times: list[int] = [] if crowd else \
        np.linspace(0, len(traj) - 1, snapshots + 2).astype(int)[1:-1].tolist()
    poses = []
    for i, r in enumerate(s.robots):
        c = colors[i]
        ax.plot(traj[:, i, 0], traj[:, i, 1], "-", color=c, lw=0.6 if crowd else 1.4,
                label=label if (label and i == 0) else None)
        poses += [CirclePatch(traj[k, i], r.radius, fill=False, facecolor="none",
                              edgecolor=c, lw=0.8, alpha=0.6)
                  for k in times]
    draw_markers(ax, s, colors)
    if poses:  # one collection: a patch each cost a third of a 12-robot figure's time
        ax.add_collection(PatchCollection(poses, match_original=True, zorder=1))
        kinds.add("pose")
    if draw_collisions(ax, result):
        kinds.add("collision")
    late = _not_arrived(result)
    if len(late):
        ax.plot(traj[-1, late, 0], traj[-1, late, 1], zorder=6, **MARK["not_arrived"])
        kinds.add("not_arrived")
    # title_y given (plot_results: 1.0, where matplotlib would put it with no ticks on
    # top), the draw does not measure the x axis to place the title
    ax.set_title(title or f"{s.name} - {result.planner}", fontsize=9, y=title_y)
    return kinds


def _outer_labels(ax, left: bool, bottom: bool) -> None:
    """Tick labels and axis labels on the outer panels only (every panel shows the same
    world): the left column's y, the x of a panel with none below it. Half the text of a
    7-panel figure: a tenth less drawing time (farm-bench, 4 draws of sim2-12's figure)."""
    if not left:
        ax.set_ylabel("")
        ax.tick_params(labelleft=False)
    if not bottom:
        ax.set_xlabel("")
        ax.tick_params(labelbottom=False)


def _legend(fig, kinds, ncol: int = 6) -> int:
    """The legend below the panels, centred; returns its number of rows."""
    handles = legend_handles(kinds)
    ncol = min(ncol, len(handles))
    fig.legend(*zip(*handles, strict=True), loc="lower center", bbox_to_anchor=(0.5, 0.0),
               ncol=ncol, fontsize=8, frameon=False, borderaxespad=0.2)
    return -(-len(handles) // ncol)


#: ``plot_results``' layout, inches: the left column's y tick labels and label, the x tick
#: labels and label, a line of a panel's title (9 pt and its pad), one of the figure's
#: title, a legend row (8 pt), the gap between rows of panels that carry no labels, and
#: between columns (half an x tick label each side: "120" of one panel beside "0" of the
#: next, sim3-3's). Fixed, not measured: constrained layout measured every artist's extent
#: twice a draw, half of a 7-panel figure's time (``python benchmarks/bench_figures.py``);
#: ``figure_png`` cuts the blank margin off the outside, so room to spare there costs
#: nothing.
Y_LABELS, X_LABELS, TITLE_LINE, SUPTITLE_LINE, LEGEND_ROW = 0.75, 0.5, 0.3, 0.32, 0.2
GAP, COLUMN_GAP = 0.15, 0.35
#: Each further line of a panel's title (9 pt) and of the figure's (10 pt: a zoomed
#: figure's note), the margin under the legend, and how far the figure's title hangs from
#: the top edge (inches).
MORE_TITLE_LINE, MORE_SUPTITLE_LINE, BELOW_LEGEND, SUPTITLE_DROP = 0.17, 0.19, 0.1, 0.08


def _layout(fig, bounds, size, nrows, ncols, n, titles_lines, suptitle_lines, legend_rows):
    """Size ``fig`` and place its grid of panels: each panel ``size - Y_LABELS`` inches
    wide at the world's aspect ratio (no white band beside an equal-aspect axes), with
    room for the labels, titles and legend (the constants above)."""
    x0, y0, x1, y1 = bounds
    aw = max(size - Y_LABELS, 1.0)
    ah = aw * (y1 - y0) / (x1 - x0)
    title = TITLE_LINE + MORE_TITLE_LINE * (titles_lines - 1)
    # x labels under a panel of a row above the last: one with none below it
    upper_x = any(k + ncols >= n for k in range(min(n, (nrows - 1) * ncols)))
    hgap = title + (X_LABELS if upper_x else GAP)
    top = title + (SUPTITLE_LINE + MORE_SUPTITLE_LINE * (suptitle_lines - 1)
                   if suptitle_lines else 0.0)
    bottom = X_LABELS + LEGEND_ROW * legend_rows + BELOW_LEGEND
    w = Y_LABELS + ncols * aw + (ncols - 1) * COLUMN_GAP + GAP
    h = top + nrows * ah + (nrows - 1) * hgap + bottom
    fig.set_size_inches(w, h)
    fig.subplots_adjust(left=Y_LABELS / w, right=1 - GAP / w, top=1 - top / h,
                        bottom=bottom / h, wspace=COLUMN_GAP / aw, hspace=hgap / ah)


def _lines(text) -> int:
    return 1 + str(text).count("\n") if text else 0


def plot_results(results, titles=None, ncols=None, size=4.5, suptitle: str | None = None):
    """Side-by-side panels, one per result (the same world: the part of it ``view_bounds``
    gives sizes the figure, and the title says when that is not the whole map), one
    legend for all; returns the figure."""
    n = len(results)
    ncols = ncols or min(n, 3)
    view = view_bounds(results)
    note = zoom_note(results, view, narrow=ncols == 1)
    suptitle = "\n".join(t for t in (suptitle, note) if t) or None
    nrows = int(np.ceil(n / ncols))
    fig = Figure()
    axes = fig.subplots(nrows, ncols, squeeze=False)
    kinds: set[str] = set()
    for k, ax in enumerate(axes.flat):
        if k < n:
            kinds |= plot_result(ax, results[k], title=titles[k] if titles else None,
                                 title_y=1.0, view=view)
            _outer_labels(ax, k % ncols == 0, k + ncols >= n)
        else:
            ax.axis("off")
    rows = _legend(fig, kinds, ncol=3 if ncols == 1 else 6)
    _layout(fig, view, size, nrows, ncols, n,
            max((_lines(ax.get_title()) for ax in axes.flat[:n]), default=1),
            _lines(suptitle), rows)
    if suptitle:  # in the room _layout left above the panels' titles
        fig.suptitle(suptitle, fontsize=10, y=1 - SUPTITLE_DROP / fig.get_figheight(),
                     va="top")
    return fig


#: PNG resolution and the margin kept around what is drawn.
DPI, PAD_INCHES = 110, 0.08


def figure_png(fig) -> bytes:
    """The figure as PNG bytes, cropped to what is drawn (no white bands whatever the
    figure size) with a margin of ``PAD_INCHES``.

    One draw, then the rows and columns of background colour are cut off the image:
    ``savefig(bbox_inches="tight")`` draws the figure twice (a layout pass, then the
    extent of every artist, then the image); one draw takes x0.67-0.74 the time for
    reproduce's 7-panel figures (``benchmarks/bench_figures.py``; docs/benchmarks.md,
    "Figures in one draw"). Cropping the pixels keeps all the ink drawn inside the figure
    (a label at the world's edge is never cut). Ink that reaches the canvas's edge may
    run past it (constrained layout, before ``_layout``, left a top-row title 1 px outside
    sim2-12's 7-panel figure at its default pad): then the figure is saved as before, with
    ``bbox_inches="tight"``, which takes in what lies outside (an artist wholly outside
    the figure leaves no ink to tell, and is left out; none of ours is). The background is the
    colour the four corners share; if they differ, the same. Drawn on a canvas of its
    own, so a figure shown in a window or a notebook keeps its canvas, size and dpi."""
    old, dpi = fig.canvas, fig.dpi
    try:
        canvas = FigureCanvasAgg(fig)  # no manager: a shown window is never resized
        fig.set_dpi(DPI)
        canvas.draw()
        img = np.asarray(canvas.buffer_rgba()).copy()
    finally:
        if fig.dpi != dpi:
            fig.set_dpi(dpi)  # still on the canvas of its own
        fig.set_canvas(old)
    corners = img[[0, 0, -1, -1], [0, -1, 0, -1]]
    ink = (img != corners[0]).any(axis=2)
    edge = ink[0].any() or ink[-1].any() or ink[:, 0].any() or ink[:, -1].any()
    buf = io.BytesIO()
    if edge or not (corners == corners[0]).all():
        fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight", pad_inches=PAD_INCHES)
        return buf.getvalue()
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    if len(rows):
        pad = round(PAD_INCHES * DPI)
        img = img[max(rows[0] - pad, 0):rows[-1] + pad + 1,
                  max(cols[0] - pad, 0):cols[-1] + pad + 1]
    if (img[..., 3] == 255).all():  # opaque: RGB, a quarter less to compress (sim3-3's
        img = img[..., :3]  # 7-panel figure 49 -> 36 ms to encode, 84 -> 75 KiB; Pillow
        # itself, as matplotlib's imsave makes every image RGBA)
    Image.fromarray(np.ascontiguousarray(img)).save(buf, format="png", dpi=(DPI, DPI))
    return buf.getvalue()


def save_figure(fig, path) -> None:
    """Save as PNG (``figure_png``) atomically: temporary file, then rename."""
    with atomic_write(path, "wb") as fh:
        fh.write(figure_png(fig))


def blank_figure(text: str) -> Figure:
    """A small figure that only says ``text`` (where there is nothing to draw)."""
    fig = Figure(figsize=(5, 2))
    ax = fig.subplots()
    ax.axis("off")
    ax.text(0.5, 0.5, text, ha="center", va="center")
    return fig


def sim1_figure(results) -> Figure:
    """The paper's Figure 5: both preferences' exact paths on one map; ``results``:
    (label, SimResult) pairs."""
    s = results[0][1].scenario
    fig = Figure()
    ax = fig.subplots()
    _layout(fig, s.world.bounds, 7.0, 1, 1, 1, 1, 0, 0)  # the legend inside the axes
    draw_world(ax, s.world)
    label_axes(ax, s)
    u = units(s)
    handles = []
    for (label, res), color in zip(results, ("#0072B2", "#D55E00"), strict=False):
        tr = res.trajectories[:, 0]
        line, = ax.plot(tr[:, 0], tr[:, 1], "-", color=color, lw=2,
                        label=f"{label}: {res.path_length[0]:.2f} {u}, safety "
                        f"{res.safety[0]:.1f}")
        handles.append(line)
        if not res.arrived[0]:
            ax.plot(*tr[-1], zorder=6, **MARK["not_arrived"])
    r = s.robots[0]
    ax.plot(*r.start, color="black", zorder=5, **MARK["start"])
    ax.plot(*r.goal, mec="black", zorder=5, **MARK["goal"])
    kinds = {"start", "goal"} | ({"not_arrived"} if not all(res.arrived[0]
                                                             for _, res in results) else set())
    extra = legend_handles(kinds)
    labels = [str(h.get_label()) for h in handles] + [text for _, text in extra]
    ax.legend(handles + [h for h, _ in extra], labels, loc="lower right", fontsize=8)
    ax.set_title("Simulation I: FAHP paths under the two preferences (exact run)",
                 fontsize=10, y=1.0)
    return fig
