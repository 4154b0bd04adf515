"""A sweep's metric against a parameter (``fahpnav plot-sweep``), axes labelled with units."""

from __future__ import annotations

from matplotlib.figure import Figure

__all__ = ["plot_sweep", "axis_label", "METRIC_UNITS", "PARAM_UNITS"]

#: "L": the scenario's length unit (px or m, ``style.units``), filled in when known.
_L = "L"
#: The unit of each metric (``fahpnav.experiments.metrics.METRICS``; ``SimResult.summary``).
METRIC_UNITS = {
    "robots": "robots", "arrived": "robots", "success": "0 or 1", "success_rate": "fraction",
    "collision_rate": "fraction of robots", "timeout_rate": "fraction of robots",
    "stuck_rate": "fraction of robots", "stuck": "robots", "timed_out": "robots",
    "collisions": "robot pairs", "collision_events": "events",
    "obstacle_collisions": "robots", "deepest_overlap": _L, "min_separation": _L,
    "min_clearance": _L, "min_time_to_collision": "s", "mean_increase_pct": "%",
    "mean_path_length": _L, "mean_safety_score": "0-100", "spl": "0-1",
    "extra_time_mean": "s", "extra_time_p90": "s", "jerk": f"({_L}/s^3)^2",
    "total_rotation": "rad", "makespan": "s", "makespan_ratio": "x straight-line time",
    "steps": "cycles", "games": "games", "largest_game": "robots",
    "infeasible_games": "games", "inexact_games": "games",
    "inexact_solves": "games", "wall_s": "s",
    "us_per_robot_step": "us",
}
#: The unit of the parameters a sweep commonly varies (others are shown without one).
PARAM_UNITS = {
    "noise.sigma": "fraction", "sim.dt": "s", "sim.time_limit": "s",
    "sim.goal_tolerance": _L, "robot.radius": _L, "robot.max_speed": f"{_L}/s",
    "robot.lidar.range": _L, "robot.lidar.fov": "rad", "planner.d_min": _L,
    "planner.interaction_range": _L, "planner.horizon": "cycles", "seed": "",
    "robots": "robots",
}


def axis_label(name: str, length: str | None, units: dict) -> str:
    """``name (unit)``, the length unit ``L`` replaced by ``length`` (px or m) when known
    and by 'scenario units' when not."""
    u = units.get(name, "")
    u = u.replace(_L, length or "scenario units")
    return f"{name} ({u})" if u and u != name else name  # not "robots (robots)"


#: One marker and line style per hue value, the markers smaller line by line: lines that
#: coincide (every planner at 0 collisions) stay visible as nested markers, not only the
#: last one drawn (a new user's trial).
_MARKERS, _DASHES = "osD^v<>p", ("-", "--", "-.", ":")
#: The units of counts and rates: their axis starts at 0 (a length or a time is zoomed).
_COUNTS = {"robots", "robot pairs", "events", "games", "fraction", "fraction of robots",
           "0 or 1", "0-1"}


def plot_sweep(series, x: str, y: str, hue: str | None = None, pooled=(),
               length: str | None = None, note: str | None = None):
    """A sweep's ``y`` against ``x``: the mean with std error bars, one line per ``hue``
    value (``metrics.series`` gives the points). Non-numeric x values are categories, their
    points not joined by lines.
    ``length``: the scenarios' length unit (px or m), for the labels of lengths; ``note``:
    a line under the title (what is not shown). A count or a rate that no point takes below
    0 has its axis from 0."""
    fig = Figure(figsize=(7, 4.5), layout="constrained")
    ax = fig.subplots()
    values = list(dict.fromkeys(v for _, xs, *_ in series for v in xs))
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
    for k, (h, xs, means, stds, _) in enumerate(series):
        pos = xs if numeric else [values.index(v) for v in xs]
        # categories are not in an order a line could follow: markers only for them
        style = _DASHES[k % len(_DASHES)] if numeric else "none"
        ax.errorbar(pos, means, yerr=stds, marker=_MARKERS[k % len(_MARKERS)],
                    ms=max(9 - 1.5 * k, 3), ls=style, capsize=4, lw=1.5,
                    mfc="none" if k else None, clip_on=False,  # markers on the 0 line whole
                    label=None if hue is None else f"{hue} = {h}")
    bars = [(m - (sd or 0), m + (sd or 0)) for _, _, means, stds, _ in series
            for m, sd in zip(means, stds, strict=True)]
    if METRIC_UNITS.get(y) in _COUNTS and bars and min(lo for lo, _ in bars) >= 0:
        ax.set_ylim(0, None if max(hi for _, hi in bars) > 0 else 1)  # not -0.04 robots
    if not numeric:
        ax.set_xticks(range(len(values)), [str(v) for v in values])
    elif len(values) <= 12:
        ax.set_xticks(values, [f"{v:g}" for v in values])
    ax.set_xlabel(axis_label(x, length, PARAM_UNITS))
    ax.set_ylabel(axis_label(y, length, METRIC_UNITS) + ", mean +- std")
    ax.set_title(f"{y} vs {x}" + (f" (pooled over {', '.join(pooled)})" if pooled else "")
                 + (f"\n{note}" if note else ""), fontsize=10)
    if hue is not None:
        ax.legend(fontsize=8, title=hue, title_fontsize=8)
    ax.grid(alpha=0.3)
    return fig
