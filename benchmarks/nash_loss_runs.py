"""The nash-loss column's runs (eq. 21 as printed) of reproduce: six paper scenarios, the exact
run and three noise seeds each; one hash of all their trajectories and the wall time. Run
it at two commits (``PYTHONPATH=<worktree>/src``) to check a change keeps every trajectory
and to time it (docs/benchmarks.md, "Figures in one draw, and the rest").

    python benchmarks/nash_loss_runs.py
"""

from __future__ import annotations

import hashlib
import time

from fahpnav.experiments import reproduce

SCENES = ("sim2-4", "sim2-8", "sim2-12", "sim3-1", "sim3-2", "sim3-3")


def main() -> int:
    digest, t = hashlib.sha256(), time.perf_counter()
    for name in SCENES:
        for k in range(4):  # the exact run, then noise seeds 0-2
            _, res, err = reproduce._one_run(("run", name, "nash-loss (eq. 21)", k, None,
                                              "holonomic"))
            if err:
                raise SystemExit(f"{name} run {k}: {err}")
            digest.update(res.trajectories.tobytes())
    print(f"trajectories {digest.hexdigest()[:16]}, {time.perf_counter() - t:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
