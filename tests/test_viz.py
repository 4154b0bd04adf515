"""What a figure shows: units, a legend of its markers, robots told apart (palette, start and
goal markers, numbers), robots that did not arrive marked, the world's aspect ratio; the
animation's frames."""

import itertools
from dataclasses import replace

import numpy as np
import pytest
from matplotlib.colors import to_rgb

import fahpnav
from fahpnav.viz import style
from fahpnav.viz.animation import _Frames, save_animation
from fahpnav.viz.sweep import axis_label, plot_sweep
from fahpnav.viz.trajectories import plot_results, sim1_figure

#: No two robot colours closer than this in CIELAB (CIE76 Delta E): ~2.3 is the least
#: difference one sees side by side, 10+ is told apart at a glance on thin lines.
MIN_DELTA_E = 15.0


def _lab(color):
    c = np.array(to_rgb(color))
    c = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)  # sRGB -> linear
    m = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722],
                  [0.0193, 0.1192, 0.9505]])
    xyz = m @ c / np.array([0.95047, 1.0, 1.08883])  # D65 white
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def test_lab_reference_values():
    assert np.allclose(_lab("#FFFFFF"), [100, 0, 0], atol=0.05)
    assert np.allclose(_lab("#FF0000"), [53.24, 80.09, 67.20], atol=0.1)


@pytest.mark.parametrize("n", range(2, 13))
def test_no_two_robot_colours_are_near_identical(n):
    colors = style.robot_colors(n)
    assert len(colors) == n
    worst = min(np.linalg.norm(_lab(a) - _lab(b)) for a, b in itertools.combinations(colors, 2))
    assert worst >= MIN_DELTA_E, (n, worst)


def test_palettes_are_okabe_ito_then_tol_then_a_colormap():
    assert style.robot_colors(7) == list(style.OKABE_ITO[:7])
    # not Okabe-Ito's black at 8: the "did not arrive" mark is black
    assert "#000000" not in style.robot_colors(8) and style.MARK["not_arrived"]["color"] in \
        ("black", "k", "#000000")
    assert style.robot_colors(8) == style.robot_colors(9)[:8]  # Tol's n = 8 scheme
    assert style.robot_colors(12)[0] == "#D1BBD7" and len(set(style.robot_colors(23))) == 23
    many = style.robot_colors(60)
    assert len(many) == 60 and len({tuple(c) for c in many}) == 60


def test_units_rule():
    assert style.units(fahpnav.load_scenario("sim2-8")) == "px"   # 20 px robots
    assert style.units(fahpnav.load_scenario("sim3-1")) == "m"    # 1.1 m robots
    assert style.units(fahpnav.load_scenario("sim1-dist")) == "m"
    s = fahpnav.load_scenario("sim2-2")
    robots = tuple(r.__class__(r.start, r.goal, style.PX_RADIUS_MIN) for r in s.robots)
    assert style.units(s.with_(robots=robots)) == "px"


def _texts(fig):
    return [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))]


def _legend_labels(fig):
    return [t.get_text() for lg in fig.legends + [ax.get_legend() for ax in fig.axes
                                                  if ax.get_legend()] for t in lg.get_texts()]


@pytest.fixture(scope="module")
def swap():
    return fahpnav.run("sim2-4", noise=0.0)


@pytest.fixture(scope="module")
def jam():
    """FAHP alone on the 4-robot crossing: robots that never arrive."""
    return fahpnav.run("sim2-4", planner="fahp", noise=0.0, time_limit=8.0)


def test_figure_has_units_legend_and_marks_who_did_not_arrive(swap, jam):
    assert not jam.arrived.all()
    fig = plot_results([swap, jam], titles=["ours", "fahp"], ncols=2)
    # the same world in each panel: x labelled under both, y on the left one only
    assert [(ax.get_xlabel(), ax.get_ylabel()) for ax in fig.axes] == \
        [("x (px)", "y (px)"), ("x (px)", "")]
    labels = _legend_labels(fig)
    assert {"path", "start", "goal", "did not arrive (stuck or timed out)"} <= set(labels)
    assert any("to scale" in t for t in labels)
    # the black x sits at the final position of each robot that did not arrive
    ax = fig.axes[1]
    xs = [ln for ln in ax.get_lines() if ln.get_marker() == "x"]
    assert len(xs) == 1
    pts = np.column_stack(xs[0].get_data())
    late = np.flatnonzero(~jam.arrived)
    assert np.allclose(pts, jam.trajectories[-1, late])
    assert not [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "x"]


def test_starts_and_goals_in_the_robots_colours_and_numbered(swap):
    fig = plot_results([swap], ncols=1)
    ax = fig.axes[0]
    colors = style.robot_colors(swap.scenario.n)
    starts, goals = [c for c in ax.collections if c.get_offsets().size][:2]  # not the map
    assert starts.get_offsets().tolist() == swap.scenario.starts().tolist()
    assert goals.get_offsets().tolist() == swap.scenario.goals().tolist()
    assert np.allclose(starts.get_facecolors()[:, :3], [to_rgb(c) for c in colors])
    assert np.allclose(goals.get_edgecolors()[:, :3], [to_rgb(c) for c in colors])
    assert len(goals.get_facecolors()) == 0  # hollow goals, filled starts
    assert starts.get_sizes()[0] < goals.get_sizes()[0]  # starts smaller than goals
    numbers = [t for t in _texts(fig) if t.isdigit()]
    # the ids of the tables, trajectories.csv and result.json: 0, 1, ...
    assert sorted(numbers) == sorted([str(i) for i in range(swap.scenario.n)] * 2)


def test_collisions_are_in_the_legend_when_there_are_some(swap):
    fake = swap.__class__(**{**swap.__dict__,
                             "collisions": [{"t": 1.0, "robots": [0, 1], "depth": 0.1}]})
    labels = _legend_labels(plot_results([fake], ncols=1))
    assert "overlap (collision)" in labels
    assert "overlap (collision)" not in _legend_labels(plot_results([swap], ncols=1))


@pytest.mark.parametrize("name", ["sim2-2", "sim2-4", "sim3-1", "sim1-dist"])
def test_figure_keeps_the_worlds_aspect_ratio(tmp_path, name):
    from PIL import Image

    from fahpnav.viz.trajectories import save_figure

    res = fahpnav.run(name, noise=0.0)
    fig = plot_results([res], ncols=1, size=6)
    save_figure(fig, tmp_path / "f.png")
    ax = fig.axes[0]
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()  # the map, or the part zoomed to
    bbox = ax.get_window_extent()
    assert bbox.height / bbox.width == pytest.approx((y1 - y0) / (x1 - x0), rel=0.02)
    # the saved picture is cropped to what is drawn: no band of blank rows or columns
    img = np.asarray(Image.open(tmp_path / "f.png").convert("L"))
    for blank in ((img > 250).all(axis=1), (img > 250).all(axis=0)):
        runs = np.diff(np.flatnonzero(np.diff(np.r_[0, blank.astype(int), 0])))[::2]
        # a band from a wrong aspect is hundreds of px; the layout's own gaps (a title's
        # line, 0.3 in = 33 px) are a larger share of a short, zoomed figure (sim2-2's strip)
        assert runs.max(initial=0) < max(0.06 * len(blank), 33), (name, runs)


def test_only_the_outer_panels_carry_tick_labels(swap):
    """Seven panels in rows of four (the report's): y tick labels on the left column, x
    tick labels under each panel with none below it (the fourth column's top one too)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = plot_results([swap] * 7, ncols=4)
    FigureCanvasAgg(fig).draw()
    shown = [(any(t.get_visible() and t.get_text() for t in ax.get_xticklabels()),
              any(t.get_visible() and t.get_text() for t in ax.get_yticklabels()))
             for ax in fig.axes[:7]]
    assert shown == [(False, True), (False, False), (False, False), (True, False),
                     (True, True), (True, False), (True, False)]


def test_titles_never_overlap_the_panel_above():
    res = [fahpnav.run("sim2-2", noise=0.0)] * 4
    fig = plot_results(res, titles=[f"panel {k}" for k in range(4)], ncols=2,
                       suptitle="a long figure title")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    top, bottom = fig.axes[0], fig.axes[2]
    title = bottom.title.get_window_extent(renderer)
    assert title.y1 < top.get_tightbbox(renderer).y0  # the lower title below the upper panel
    assert fig._suptitle.get_window_extent(renderer).y0 > \
        top.title.get_window_extent(renderer).y1


@pytest.mark.parametrize("name,count,ncols,title,suptitle", [
    ("sim2-12", 7, 4, None, None),  # reproduce's figure: x labels under the top right panel
    ("sim3-3", 7, 4, None, None),  # tick labels at both ends of x: "120" beside "0"
    ("sim3-1", 1, 1, None, None),  # `fahpnav run`'s, a wide world
    ("sim1-dist", 3, 3, "a title\non two lines", "a figure title"),  # `compare`'s, in m
])
def test_panels_titles_and_legend_never_overlap_nor_leave_the_figure(name, count, ncols,
                                                                     title, suptitle):
    """The fixed layout (``trajectories._layout``) leaves room for everything: no two
    panels' extents (ticks, labels, title) meet, the legend meets none, and all of it lies
    within the figure (so ``figure_png`` crops in one draw, never by its fallback)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    res = [fahpnav.run(name, noise=0.0)] * count
    fig = plot_results(res, ncols=ncols, titles=[title or f"panel {k}" for k in range(count)],
                       suptitle=suptitle)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    r = canvas.get_renderer()
    boxes = [ax.get_tightbbox(r) for ax in fig.axes if ax.axison]
    assert len(boxes) == count
    boxes.append(fig.legends[0].get_window_extent(r))
    if suptitle:
        boxes.append(fig._suptitle.get_window_extent(r))
    for a in range(len(boxes)):
        for b in range(a + 1, len(boxes)):
            assert not boxes[a].overlaps(boxes[b]), (a, b, boxes[a], boxes[b])
    w, h = canvas.get_width_height()
    for box in boxes:
        assert box.x0 >= 0 and box.y0 >= 0 and box.x1 <= w and box.y1 <= h, box


def test_sim1_figure_units_and_legend():
    a = fahpnav.run("sim1-dist", noise=0.0)
    fig = sim1_figure([("RM_dist", a), ("RM_safety", fahpnav.run("sim1-safety", noise=0.0))])
    ax = fig.axes[0]
    assert ax.get_xlabel() == "x (m)"
    labels = _legend_labels(fig)
    assert any(t.startswith("RM_dist: ") and " m, safety" in t for t in labels)
    assert {"start", "goal"} <= set(labels)


def test_sweep_plot_labels_units():
    series = [(None, [0.0, 0.03], [1.0, 2.0], [0.1, 0.2], [3, 3])]
    fig = plot_sweep(series, "noise.sigma", "mean_path_length", length="px")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "noise.sigma (fraction)"
    assert ax.get_ylabel().startswith("mean_path_length (px)")
    assert axis_label("makespan", None, {"makespan": "s"}) == "makespan (s)"
    assert axis_label("min_separation", None, {"min_separation": "L"}) == \
        "min_separation (scenario units)"
    assert axis_label("robots", None, {"robots": "robots"}) == "robots"  # not "robots (robots)"


def test_sweep_plot_shows_coinciding_lines_and_counts_from_zero():
    # three planners all at 0 collisions: only the last line drawn showed, on an axis
    # from -0.04 robot pairs (a new user's trial); now each has its marker, the markers
    # smaller line by line, and a count's axis starts at 0 (a length's is not forced)
    zeros = [(h, [2, 4], [0.0, 0.0], [0.0, 0.0], [1, 1]) for h in ("a", "b", "c")]
    fig = plot_sweep(zeros, "robots", "collisions", hue="planner", note="not shown: x")
    ax = fig.axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_marker() in "osD^v<>p"]  # not the caps
    assert len({ln.get_marker() for ln in lines}) == 3
    assert sorted((ln.get_markersize() for ln in lines), reverse=True) == \
        [ln.get_markersize() for ln in lines] and lines[0].get_markersize() > \
        lines[-1].get_markersize()
    assert ax.get_ylim() == (0.0, 1.0) and ax.get_title().endswith("\nnot shown: x")
    spans = [(None, [1, 2], [15.5, 16.0], [0.1, 0.1], [3, 3])]
    assert plot_sweep(spans, "robots", "makespan").axes[0].get_ylim()[0] > 10


def test_animation_frames_and_formats(jam, tmp_path):
    frames = _Frames(jam, max_frames=200, dpi=60)
    w, h = frames.size
    assert w % 2 == 0 and h % 2 == 0  # H.264 wants even sizes
    first, last = frames.render(0), None
    for f in range(1, len(frames.idx)):
        last = frames.render(f)
    assert first.shape == (h, w, 3) and not np.array_equal(first, last)
    assert frames.ax.get_xlabel() == "x (px)"
    # each robot numbered where it is at the last frame, and the legend names the disks
    # and the dotted LiDAR rings (a new user's trial: neither did)
    ends = [tuple(t.get_position()) for t in frames.ids]
    assert [t.get_text() for t in frames.ids] == [str(i) for i in range(jam.scenario.n)]
    assert ends == [tuple(p) for p in jam.trajectories[frames.idx[-1]]]
    labels = [t.get_text() for t in frames.fig.legends[0].get_texts()]
    assert "robot now" in labels and "its LiDAR range (dotted ring)" in labels
    calls = []
    path = save_animation(jam, tmp_path / "a.gif", progress=lambda d, t: calls.append((d, t)),
                          dpi=60)
    assert path.stat().st_size > 0 and calls[-1] == (len(frames.idx), len(frames.idx))
    mp4 = save_animation(jam, tmp_path / "a.mp4", dpi=60)
    assert mp4.read_bytes()[4:8] == b"ftyp"


def test_animation_draws_each_robots_heading(jam):
    """Each robot's heading line runs from half its radius to its rim in the direction the
    run recorded (``SimResult.headings``), and turning the headings changes the frame; a
    result without headings draws none and its legend does not name them."""
    frames = _Frames(jam, max_frames=5, dpi=60)
    first = frames.render(0)
    k = frames.idx[0]
    seg = np.asarray(frames.noses.get_segments())
    u = np.stack([np.cos(jam.headings[k]), np.sin(jam.headings[k])], axis=1)
    r = jam.scenario.radii()[:, None]
    np.testing.assert_allclose(seg[:, 1] - jam.trajectories[k], r * u, atol=1e-9)
    np.testing.assert_allclose(seg[:, 0] - jam.trajectories[k], 0.45 * r * u, atol=1e-9)
    labels = [t.get_text() for t in frames.fig.legends[0].get_texts()]
    assert "its heading (the line in it)" in labels
    turned = _Frames(replace(jam, headings=jam.headings + np.pi / 2), max_frames=5, dpi=60)
    assert not np.array_equal(turned.render(0), first)
    bare = _Frames(replace(jam, headings=None), max_frames=5, dpi=60)
    bare.render(0)
    assert not len(bare.noses.get_segments())
    assert "its heading (the line in it)" not in \
        [t.get_text() for t in bare.fig.legends[0].get_texts()]


def test_a_robot_number_at_the_worlds_edge_is_drawn_whole(swap):
    # a start on the right wall puts its number outside the panel: the layout makes room
    # for it and the saved picture holds it (not clipped to the panel)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    s = swap.scenario
    x1 = s.world.bounds[2]
    r0 = s.robots[0]
    edge = replace(r0, start=(x1 - r0.radius, r0.start[1]))
    moved = replace(swap, scenario=s.with_(robots=(edge, *s.robots[1:])))
    fig = plot_results([moved], ncols=1)
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    label = next(t for t in fig.axes[0].texts if t.get_text() == "0"
                 and t.xy[0] == x1 - r0.radius)
    box, panel = label.get_window_extent(), fig.axes[0].get_window_extent()
    assert box.x1 > panel.x1  # it sticks out of the panel ...
    assert box.x1 <= fig.bbox.x1 and label.get_in_layout()  # ... inside the figure
    assert label.get_clip_box() is None and label.get_clip_path() is None  # and whole


@pytest.mark.parametrize("face", ["white", "0.3", "#eeeeee", (0.9, 0.8, 0.7, 0.3)])
@pytest.mark.parametrize("agg", [False, True], ids=["bare", "agg-canvas"])
def test_figure_png_crops_to_the_ink_with_its_margin_and_leaves_the_figure_as_it_was(
        face, agg):
    """A black square in the middle of a figure of any background colour (a half-clear
    one too): the PNG is the square plus PAD_INCHES of background on each side, at DPI;
    the figure keeps its canvas (a bare one, or an Agg canvas it already had) and dpi."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle
    from PIL import Image

    from fahpnav.viz.trajectories import DPI, PAD_INCHES, figure_png

    fig = Figure(figsize=(4, 3), dpi=50, facecolor=face)
    if agg:
        FigureCanvasAgg(fig)
    fig.patches.append(Rectangle((0.25, 0.25), 0.5, 0.5, transform=fig.transFigure,
                                 facecolor="black", edgecolor="none", figure=fig))
    canvas = fig.canvas
    img = np.asarray(Image.open(io.BytesIO(figure_png(fig))).convert("RGBA"))
    pad = round(PAD_INCHES * DPI)
    black = (img[..., :3] < 40).all(axis=2) & (img[..., 3] > 250)
    ink_rows = np.flatnonzero(black.any(axis=1))
    ink_cols = np.flatnonzero(black.any(axis=0))
    assert (ink_rows[0], ink_cols[0]) == (pad, pad)
    assert (img.shape[0] - 1 - ink_rows[-1], img.shape[1] - 1 - ink_cols[-1]) == (pad, pad)
    # the square is half the figure each way at DPI (antialiased edges: within a pixel)
    assert abs(len(ink_cols) - 0.5 * 4 * DPI) <= 1 and abs(len(ink_rows) - 0.5 * 3 * DPI) <= 1
    assert fig.canvas is canvas and fig.dpi == 50


@pytest.mark.parametrize("face, mode", [("white", "RGB"), ((0.9, 0.8, 0.7, 0.3), "RGBA")])
def test_figure_png_is_rgb_when_opaque_and_keeps_the_alpha_otherwise(face, mode):
    """An opaque figure is saved without its alpha channel (a quarter less to encode), a
    half-clear one with it; the pixels are the canvas's either way (at DPI)."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    from fahpnav.viz.trajectories import DPI, figure_png

    fig = Figure(figsize=(3, 2), facecolor=face)
    fig.text(0.5, 0.5, "x", color="red", fontsize=30)
    png = Image.open(io.BytesIO(figure_png(fig)))
    # (the PNG stores pixels per metre: 110 dpi reads back as 110.0074)
    assert png.mode == mode and png.info["dpi"] == pytest.approx((DPI, DPI), abs=0.01)
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(DPI)
    canvas.draw()
    whole = np.asarray(canvas.buffer_rgba())[..., :len(mode)]
    got = np.asarray(png)
    # the PNG is a window of the canvas: find its top-left corner by the red ink
    red = lambda a: (a[..., 0] > 200) & (a[..., 1] < 60)  # noqa: E731
    (r0, c0), (r1, c1) = (np.argwhere(red(x))[0] for x in (whole, got))
    assert np.array_equal(got, whole[r0 - r1:r0 - r1 + got.shape[0],
                                     c0 - c1:c0 - c1 + got.shape[1]])


def test_figure_png_keeps_ink_that_runs_past_the_figure():
    """A line of text whose top lies past the figure's top edge (what constrained layout
    did to a top-row title): the PNG holds all of it, with the margin above, as
    ``bbox_inches="tight"`` gave it; a crop of the canvas would cut its top off."""
    import io

    from matplotlib.figure import Figure
    from PIL import Image

    from fahpnav.viz.trajectories import DPI, PAD_INCHES, figure_png

    fig = Figure(figsize=(4, 3))
    fig.text(0.5, 0.97, "Title", va="bottom", ha="center", fontsize=20)
    img = np.asarray(Image.open(io.BytesIO(figure_png(fig))).convert("L"))
    ink_rows = np.flatnonzero((img < 128).any(axis=1))
    assert ink_rows[0] >= round(PAD_INCHES * DPI) - 1


def test_robot_numbers_have_a_dark_rim_for_the_pale_colours(swap):
    """Okabe-Ito's yellow and Tol's lilac numbers were hard to read on white (a new user's
    trial): every number is drawn with a dark stroke under its colour."""
    from matplotlib import patheffects

    fig = plot_results([swap], ncols=1)
    numbers = [t for t in fig.axes[0].texts if t.get_text().isdigit()]
    assert numbers
    for t in numbers:
        effects = t.get_path_effects()
        assert any(isinstance(e, patheffects.withStroke) for e in effects)


def test_the_map_is_drawn_as_one_collection_of_every_obstacle_in_place():
    """Every obstacle (circles, rectangles, polygons) is in the map's one collection, in
    its place: each drawn outline's extent is the obstacle's bounding box (the scenario's
    own geometry), in the world's grey."""
    from matplotlib.collections import PatchCollection
    from matplotlib.figure import Figure

    from fahpnav.sim.obstacles import Circle, Polygon, Rect
    from fahpnav.viz.trajectories import WORLD_FACE, draw_world

    s = fahpnav.load_scenario("sim3-3")
    obstacles = (*s.world.obstacles, Circle((3.0, 4.0), 1.5),
                 Polygon(((10.0, 1.0), (12.0, 1.0), (11.0, 3.0))))
    world = s.world.__class__(s.world.bounds, obstacles)
    assert {type(o) for o in world.obstacles} >= {Circle, Rect, Polygon}
    ax = Figure().add_subplot()
    draw_world(ax, world)
    (coll,) = [c for c in ax.collections if isinstance(c, PatchCollection)]
    paths = coll.get_paths()
    assert len(paths) == len(world.obstacles)
    for path, o in zip(paths, world.obstacles, strict=True):
        ext = path.get_extents(coll.get_transform() - ax.transData)  # in data units
        assert np.allclose([ext.x0, ext.y0, ext.x1, ext.y1], o.bbox, atol=1e-6), o
    assert np.allclose(coll.get_facecolor()[0, :3], to_rgb(WORLD_FACE))
    assert coll.get_zorder() < 2  # under the paths (lines: 2) and the markers


def test_ablation_axis_is_not_set_by_one_wide_interval():
    # two seeds give Student's t 12.7: one +-178 interval squeezed every other bar to a
    # sliver (a new user's trial); the axis now follows the effects, the cut interval
    # marked by an arrow head
    from fahpnav.viz.ablation import axis_limit, plot_effects

    rows = [("s", "fahpnav - a", 1.0, 0.5), ("s", "paper + b", 30.0, 178.0),
            ("s", "paper + c", -4.0, None)]
    assert axis_limit(rows) == pytest.approx(1.15 * 30.0)
    assert axis_limit([("s", "x", 0.0, 2.0), ("s", "y", 0.0, None)]) == pytest.approx(2.3)
    fig = plot_effects({"mean_increase_pct": rows, "collisions": [("s", "paper + b", -2.0,
                                                                   1.0)]})
    path, coll = fig.axes[:2]
    assert path.get_xlim() == pytest.approx((-34.5, 34.5))
    heads = [ln.get_marker() for ln in path.get_lines() if ln.get_marker() in "<>"]
    assert sorted(heads) == ["<", ">"]  # 30 +- 178 leaves the axis on both sides
    assert "colliding pairs" in coll.get_xlabel()
    assert [t.get_text() for t in path.get_yticklabels()] == ["fahpnav - a", "paper + b",
                                                              "paper + c"]


def test_a_robot_number_is_black_on_pale_disks_and_white_on_dark_ones():
    from fahpnav.viz.animation import _ink

    assert _ink("#F0E442") == "black" and _ink("#000000") == "white"  # Okabe-Ito yellow
    assert _ink("white") == "black" and _ink("#0072B2") == "white"    # and blue


def test_a_figure_zooms_to_where_the_robots_drive_and_says_so():
    """Sim III's robots use a corner of the paper's map: the panels show that corner,
    every path, start and goal inside it with ZOOM_PAD radii to spare (or the map's edge),
    at most ZOOM_AREA of the map, and the title names the part shown. A scene whose
    robots cross the whole map (sim2-12's circle) is drawn whole, with no such note."""
    from fahpnav.viz.trajectories import ZOOM_AREA, ZOOM_PAD, view_bounds

    res = fahpnav.run("sim3-3", noise=0.0)
    fig = plot_results([res], ncols=1, suptitle="sim3-3")
    ax = fig.axes[0]
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert (x0, y0, x1, y1) == pytest.approx(view_bounds([res]))
    bx0, by0, bx1, by1 = res.scenario.world.bounds
    assert (x1 - x0) * (y1 - y0) <= ZOOM_AREA * (bx1 - bx0) * (by1 - by0)
    assert bx0 <= x0 and by0 <= y0 and x1 <= bx1 and y1 <= by1
    pad = ZOOM_PAD * res.scenario.radii().max()
    pts = np.concatenate([res.trajectories.reshape(-1, 2), res.scenario.starts(),
                          res.scenario.goals()])
    assert (pts[:, 0] - pad >= x0 - 1e-9).all() or x0 == bx0
    assert (pts[:, 0] + pad <= x1 + 1e-9).all() or x1 == bx1
    assert (pts[:, 1] - pad >= y0 - 1e-9).all() or y0 == by0
    assert (pts[:, 1] + pad <= y1 + 1e-9).all() or y1 == by1
    title = fig._suptitle.get_text()
    assert title.startswith("sim3-3\nzoomed to where the robots drive") and " m " in title
    whole = fahpnav.run("sim2-12", noise=0.0)
    fig = plot_results([whole], ncols=1, suptitle="sim2-12")
    assert view_bounds([whole]) == tuple(whole.scenario.world.bounds)
    assert fig.axes[0].get_xlim() == pytest.approx(whole.scenario.world.bounds[::2])
    assert fig._suptitle.get_text() == "sim2-12"


def _fake(bounds, points, radius=1.0):
    """A result-like object for ``view_bounds``: one robot along ``points``."""
    from types import SimpleNamespace

    pts = np.asarray(points, float)
    sc = SimpleNamespace(world=SimpleNamespace(bounds=bounds), starts=lambda: pts[:1],
                         goals=lambda: pts[-1:], radii=lambda: np.array([radius]))
    return SimpleNamespace(scenario=sc, trajectories=pts[:, None, :])


def test_a_zoomed_view_keeps_its_minimum_size_and_a_sane_aspect_inside_the_map():
    """The view's sides are at least ZOOM_SIDE of the map's, moved inside the map at its
    edge rather than cut (a robot in a corner); its height over width stays within
    ZOOM_ASPECT of the map's (a robot driving along one axis of a tall map made a 43-inch
    strip: review); robots off the map on an axis give the whole map (it was an inverted
    view, and an error)."""
    from fahpnav.viz.trajectories import ZOOM_ASPECT, ZOOM_SIDE, view_bounds

    x0, y0, x1, y1 = view_bounds([_fake((0, 0, 100, 100), [(2, 2), (3, 3)])])
    assert (x0, y0) == (0, 0) and x1 - x0 >= ZOOM_SIDE * 100 and y1 - y0 >= ZOOM_SIDE * 100
    x0, y0, x1, y1 = view_bounds([_fake((0, 0, 100, 200), [(50, 20), (50, 180)])])
    assert (y1 - y0) / (x1 - x0) <= ZOOM_ASPECT * 2 + 1e-12  # the map's aspect is 2
    assert 0 <= x0 < 50 - 4 < 50 + 4 < x1 <= 100 and 0 <= y0 <= 16 and 184 <= y1 <= 200
    x0, y0, x1, y1 = view_bounds([_fake((0, 0, 400, 100), [(10, 50), (390, 50)])])
    assert (y1 - y0) / (x1 - x0) >= 0.25 / ZOOM_ASPECT - 1e-12  # a wide strip too
    assert view_bounds([_fake((0, 0, 100, 100), [(200, 50), (210, 50)])]) == (0, 0, 100, 100)


def test_the_zoom_note_of_a_one_panel_figure_stays_inside_it():
    """A one-panel figure is 4-6 inches wide: its zoom note goes on two lines, and the
    title fits the figure (one line overhung it by 75 px each side: review)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    res = fahpnav.run("sim3-1", noise=0.0)
    for size, title in ((4.0, "sim3-1"), (6.0, None)):
        fig = plot_results([res], ncols=1, size=size, suptitle=title)
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        text = fig._suptitle.get_text()
        assert text.count("\n") == (2 if title else 1) and "zoomed to where" in text
        box = fig._suptitle.get_window_extent(canvas.get_renderer())
        assert box.x0 >= 0 and box.x1 <= fig.bbox.width


def test_sweep_plot_joins_numbers_but_not_categories():
    # fahp.method's crisp, buckley and chang were joined by a line as if ordered (a new
    # user's trial); numbers stay joined
    cats = [(None, ["crisp", "buckley", "chang"], [1.0, 2.0, 1.5], [0.1, 0.1, 0.1], [3] * 3)]
    nums = [(None, [1, 2, 4], [1.0, 2.0, 1.5], [0.1, 0.1, 0.1], [3] * 3)]
    styles = [{ln.get_linestyle() for ln in plot_sweep(s, "x", "makespan").axes[0].get_lines()
               if ln.get_marker() == "o"} for s in (cats, nums)]
    assert styles == [{"None"}, {"-"}]
