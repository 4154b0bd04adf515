"""The ablation's figure: each switch's effect on the path and on the collisions, with its
95% interval."""

from __future__ import annotations

from matplotlib.figure import Figure

__all__ = ["plot_effects", "axis_limit", "EFFECT_LABELS"]

#: The panels of each scenario: the metric (``ablate.ABLATE_METRICS``) and its axis label.
EFFECT_LABELS = (("mean_increase_pct", "effect on path increase (percentage points)"),
                 ("collisions", "effect on colliding pairs per run"))


def axis_limit(rows) -> float:
    """The half-width of a panel's x axis: the largest effect and every interval within
    three times it, 15% more. An interval wider than that (two seeds give Student's t of
    12.7: one such interval squeezed every other bar to a sliver, a new user's trial) is
    cut at the edge, marked by an arrow head."""
    span = max((abs(e) for _, _, e, _ in rows), default=0.0)
    reach = [abs(e) + c for _, _, e, c in rows if c is not None and abs(e) + c <= 3 * span]
    lim = 1.15 * max([span, *reach])
    if lim > 0:
        return lim
    return 1.15 * max((c for *_, c in rows if c), default=1.0)  # every effect 0


def plot_effects(panels):
    """``panels``: {metric: rows} with rows (scenario, variant, effect, CI half-width or
    None) from ``fahpnav.experiments.ablate.effects``, for the metrics of ``EFFECT_LABELS``.
    Per scenario a panel per metric, one bar per variant: remove-one variants (from
    fahpnav) in blue, add-one (to the paper) in orange; an interval that crosses 0 is drawn
    hollow (not significant)."""
    metrics = [(m, lab) for m, lab in EFFECT_LABELS if m in panels]
    scenes = list(dict.fromkeys(r[0] for rows in panels.values() for r in rows)) \
        or ["(no run)"]
    variants = list(dict.fromkeys(r[1] for rows in panels.values() for r in rows))
    height = max(2.5, 0.28 * len(variants))
    ncols = len(scenes) * max(1, len(metrics))
    fig = Figure(figsize=(3.4 * ncols + 1.6, height + 1.2), layout="constrained")
    axes = fig.subplots(1, ncols, squeeze=False, sharey=True)[0]
    k = 0
    for scen in scenes:
        for metric, label in metrics or [("", "effect")]:
            ax = axes[k]
            mine = [r for r in panels.get(metric, []) if r[0] == scen]
            _bars(ax, mine, {v: y for y, v in enumerate(variants)})
            ax.set_title(scen, fontsize=10)
            ax.set_xlabel(label, fontsize=9)
            k += 1
    axes[0].set_yticks(range(len(variants)), variants, fontsize=8)
    axes[0].invert_yaxis()
    fig.suptitle("Each switch alone: blue = ours minus one (vs fahpnav), orange = the paper "
                 "plus one (vs paper); hollow = 95% CI crosses 0; an arrow head: the "
                 "interval goes on beyond the axis", fontsize=9)
    return fig


def _bars(ax, rows, at) -> None:
    lim = axis_limit(rows)
    for _, variant, eff, ci in rows:
        y = at[variant]
        color = "tab:blue" if variant.startswith("fahpnav") else "tab:orange"
        sig = ci is not None and abs(eff) > ci
        ax.barh(y, eff, xerr=ci if ci is not None else 0.0, color=color if sig else "none",
                edgecolor=color, capsize=3)
        for side in (-1.0, 1.0):  # an interval cut by the axis: an arrow head at the edge
            if ci is not None and side * (eff + side * ci) > lim:
                ax.plot(side * lim, y, marker=">" if side > 0 else "<", color="0.1",
                        ms=5, clip_on=False)
    ax.set_xlim(-lim, lim)
    ax.axvline(0.0, color="0.3", lw=0.8)
    ax.grid(axis="x", alpha=0.3)
