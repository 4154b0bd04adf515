"""The ablation's figure: each switch's effect on a metric, with its 95% interval."""

from __future__ import annotations

from matplotlib.figure import Figure

__all__ = ["plot_effects"]


def plot_effects(rows, metric_label: str = "effect on path increase (percentage points)"):
    """``rows``: (scenario, variant, effect, CI half-width or None), from
    ``fahpnav.experiments.ablate.effects``. One panel per scenario, one bar per variant:
    remove-one variants (from fahpnav) in blue, add-one (to the paper) in orange; an
    interval that crosses 0 is drawn hollow (not significant)."""
    scenes = list(dict.fromkeys(r[0] for r in rows)) or ["(no run)"]
    height = max(2.5, 0.28 * max((sum(r[0] == s for r in rows) for s in scenes), default=1))
    fig = Figure(figsize=(5.2 * len(scenes), height + 1.2), layout="constrained")
    axes = fig.subplots(1, len(scenes), squeeze=False)[0]
    for ax, scen in zip(axes, scenes, strict=True):
        mine = [r for r in rows if r[0] == scen]
        for y, (_, label, eff, ci) in enumerate(mine):
            color = "tab:blue" if label.startswith("fahpnav") else "tab:orange"
            sig = ci is not None and abs(eff) > ci
            ax.barh(y, eff, xerr=ci if ci is not None else 0.0, color=color if sig else "none",
                    edgecolor=color, capsize=3)
        ax.set_yticks(range(len(mine)), [r[1] for r in mine], fontsize=8)
        ax.axvline(0.0, color="0.3", lw=0.8)
        ax.invert_yaxis()
        ax.set_title(scen, fontsize=10)
        ax.set_xlabel(metric_label, fontsize=9)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle("Each switch alone: blue = ours minus one (vs fahpnav), orange = the paper "
                 "plus one (vs paper); hollow = 95% CI crosses 0", fontsize=9)
    return fig
