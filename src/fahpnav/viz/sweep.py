"""A sweep's metric against a parameter (``fahpnav plot-sweep``)."""

from __future__ import annotations

from matplotlib.figure import Figure

__all__ = ["plot_sweep"]


def plot_sweep(series, x: str, y: str, hue: str | None = None, pooled=()):
    """A sweep's ``y`` against ``x``: the mean with std error bars, one line per ``hue``
    value (``sweep_store.series`` gives the points). Non-numeric x values are categories."""
    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots()
    values = list(dict.fromkeys(v for _, xs, *_ in series for v in xs))
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
    for h, xs, means, stds, _ in series:
        pos = xs if numeric else [values.index(v) for v in xs]
        ax.errorbar(pos, means, yerr=stds, marker="o", capsize=4, lw=1.5,
                    label=None if hue is None else f"{hue} = {h}")
    if not numeric:
        ax.set_xticks(range(len(values)), [str(v) for v in values])
    elif len(values) <= 12:
        ax.set_xticks(values, [f"{v:g}" for v in values])
    ax.set_xlabel(x)
    ax.set_ylabel(f"{y} (mean +- std)")
    ax.set_title(f"{y} vs {x}" + (f" (pooled over {', '.join(pooled)})" if pooled else ""),
                 fontsize=10)
    if hue is not None:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
