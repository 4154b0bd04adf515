"""A report figure's PNG three ways, in the same run: sim2-12's and sim3-3's figures as
``reproduce`` draws them (seven panels, exact runs), medians of five.

* now: ``plot_results``' fixed layout (``trajectories._layout``, inches) and
  ``figure_png`` (one draw, the blank margin cut off the pixels);
* constrained: the same figure under constrained layout (``h_pad`` 0.08 in, as from
  c6adb56 to the fixed layout), which measures every artist's extent twice a draw, and
  ``figure_png``;
* tight: constrained layout and ``savefig(bbox_inches="tight")`` (a layout pass, the
  extent of every artist, then the draw), the way of 07d24b2 and before.

    python benchmarks/bench_figures.py
"""

from __future__ import annotations

import io
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from common import markdown_table  # noqa: E402
from matplotlib.layout_engine import ConstrainedLayoutEngine  # noqa: E402

from fahpnav.io.scenarios import load_scenario  # noqa: E402
from fahpnav.planners import planner_for  # noqa: E402
from fahpnav.sim import simulate  # noqa: E402
from fahpnav.viz.trajectories import DPI, PAD_INCHES, figure_png, plot_results  # noqa: E402

PLANNERS = ("fahp-cgt", "orca", "fahp", "hrvo")


def tight_png(fig) -> bytes:
    """The way of 07d24b2 and before."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight", pad_inches=PAD_INCHES)
    return buf.getvalue()


def _median_s(make, save, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        fig = make()  # a new figure each time: nothing drawn is cached between the two ways
        t = time.perf_counter()
        save(fig)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> int:
    rows = []
    for name in ("sim2-12", "sim3-3"):
        s = load_scenario(name)
        res = [simulate(s, planner_for(s, p), noise=0.0) for p in PLANNERS]
        res = (res * 2)[:7]

        def make(res=res):
            return plot_results(res, ncols=4, titles=[f"panel {i}" for i in range(7)], size=4.0)

        def constrained(res=res):
            fig = make(res)
            fig.set_layout_engine(ConstrainedLayoutEngine(h_pad=0.08))
            return fig
        now, cons = _median_s(make, figure_png), _median_s(constrained, figure_png)
        tight = _median_s(constrained, tight_png)
        rows.append({"figure": name, "tight s": tight, "constrained s": cons, "now s": now,
                     "now / constrained": now / cons, "now / tight": now / tight})
    print(markdown_table(list(rows[0]), rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
