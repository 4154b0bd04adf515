"""The planner interface every registered planner must honour (``check_planner``).

A planner has ``name``, ``reset(scenario)`` and ``plan(state, rng)`` returning ``(N, 2)``
displacements or ``(displacements, headings)``: finite, zero for inactive robots, at most
one step (``max_speed * dt``) long (the simulator caps longer ones, but a planner that relies
on the cap is not planning what it executes), and the same for the same seed.
"""

from __future__ import annotations

import numpy as np

from fahpnav.sim import State
from fahpnav.sim.sensing import noisy_positions

#: Slack on the step length: float32 planners (RVO2) round velocities.
STEP_SLACK = 1e-5


def contract_states(scenario, seed: int = 0):
    """States a planner must handle: at the starts, and robots part way (0.45) to their
    goals with noisy estimates and the last robot parked (inactive)."""
    s = scenario
    starts, goals = s.starts(), s.goals()
    heads = np.arctan2(goals[:, 1] - starts[:, 1], goals[:, 0] - starts[:, 0])
    yield State(0.0, 0, starts.copy(), heads.copy(), np.ones(s.n, bool), starts.copy(), 0.0)
    mid = starts + 0.45 * (goals - starts)
    est = noisy_positions(mid, s.steps(), s.noise, np.random.default_rng(seed))
    active = np.ones(s.n, bool)
    active[-1] = False
    yield State(4.0, 16, est, heads.copy(), active, mid, s.noise)


def _disp(out, n):
    disp = out[0] if isinstance(out, tuple) else out
    disp = np.asarray(disp, dtype=float)
    assert disp.shape == (n, 2), f"plan returned shape {disp.shape}, expected {(n, 2)}"
    return disp


def check_planner(make, scenario, seed: int = 0) -> None:
    """Assert the interface on ``scenario``; ``make()`` builds a fresh planner."""
    planner = make()
    assert isinstance(planner.name, str) and planner.name
    steps = scenario.steps()
    for k, state in enumerate(contract_states(scenario, seed)):
        planner.reset(scenario)
        a = _disp(planner.plan(state, np.random.default_rng(seed)), scenario.n)
        assert np.isfinite(a).all(), f"state {k}: non-finite displacement"
        assert (a[~state.active] == 0).all(), f"state {k}: an inactive robot moves"
        length = np.linalg.norm(a, axis=1)
        assert (length <= steps * (1 + STEP_SLACK) + 1e-12).all(), \
            f"state {k}: displacement {length.max():.6g} longer than a step {steps.max():.6g}"
        again = make()
        again.reset(scenario)
        b = _disp(again.plan(state, np.random.default_rng(seed)), scenario.n)
        assert np.array_equal(a, b), f"state {k}: not deterministic for the same seed"
        planner.reset(scenario)  # reset must forget the previous run
        c = _disp(planner.plan(state, np.random.default_rng(seed)), scenario.n)
        assert np.array_equal(a, c), f"state {k}: reset does not restore the planner"
