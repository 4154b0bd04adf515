"""Cooperative move selection: one strategy per robot, jointly, with no colliding pair.

Robot ``i`` has ``k_i`` strategies (candidate moves; the LAST one is always "hold position")
with payoffs ``u_i`` (its FAHP scores). ``d_i = max_k u_i[k]`` is its best non-cooperative
payoff, ``loss_i = d_i - u_i`` and ``gain_i = u_i - u0_i`` with ``u0_i`` the hold payoff.

Paper (Sensors 2020, 20(10), 2827), eq. 21-22: Nash arbitration, the joint choice minimising
the product of payoff losses ``prod |d_i - u_i|``; eq. 23-24: pairs of solution points closer
than ``d_min`` are excluded. Rules (``RULES``):

* ``"nash-loss"`` -- eq. 21-22 literally: minimise ``prod loss_i``. Any feasible choice in
  which one robot keeps its best has product 0, so ties are broken by the smallest
  ``sum loss_i``.
* ``"nash-bargaining"`` (ours) -- the textbook Nash bargaining solution with "everyone holds"
  as disagreement point: over individually rational choices (``gain_i >= 0``), maximise
  ``prod gain_i``, ties broken by the smallest ``sum loss_i``.
* ``"utilitarian"`` (ours) -- minimise ``sum loss_i``.

Final tie-break for every rule: lexicographically smallest loss vector (robot 0 first), then
lexicographically smallest strategy-index tuple.

Ties and exactness. "Equal within a tolerance" is not transitive, so we quantise instead:
every loss is rounded to an integer multiple of ``tol = TIE_TOL * scale`` (``scale`` = largest
|payoff| in the game, 1 for normalised payoffs) and all rule keys (sums, products, vectors)
are computed exactly on those integers. A loss within ``tol`` of zero is a zero loss; IR and
positive gain are judged on the quantised losses too. The result is a total order, so the
optimum is unique and ``solve`` and ``solve_brute_force`` agree exactly.

Deviation from the paper: compatibility uses the continuous closest approach of simultaneous
straight-line motions (``motion_conflicts``), not the end points only (eq. 23), which misses
robots that swap places through each other.

Method (chosen by measurement, docs/benchmarks.md): every rule reduces to one or a few
searches for the key-smallest compatible choice, the key being (sum of losses, loss vector,
index tuple), or (product of losses / gains, then that) on the strategies where they are
non-zero, the product-0 cases being split off exactly. The whole key is exact integer
arithmetic: ``_Quantised.code`` folds the tie-breaks into one integer per robot and
strategy whose sum orders choices exactly like the key, so the optimum is unique and ties
need no enumeration. Each search: arc consistency and neighbourhood dominance
(a strategy compatible with a subset of what a better one allows is never optimal), then

* if bucket elimination along a min-fill order is exact within ``Limits.bucket_limit`` (the
  sparse graphs of most crowds; sum rules): a depth-first search whose bound at every depth
  is the exact best completion value, so it walks straight to an optimal sum; the
  tie-break then visits only optimal-valued choices, and only if the walk met a tie;
* otherwise (dense games, e.g. 12 robots meeting in the middle: every pair constrained):
  a depth-first branch and bound along a static order with forward checking on bit masks,
  a bound from the remaining domains' best values (best compatible pairs), and a cache of
  every sub-problem met, keyed by the remaining domains (they determine it), holding its
  exact optimum or a proven lower bound.

The sum searches without a bound (the utilitarian rule's one search, nash-bargaining's
fallback, nash-loss's first) run that branch and bound compiled instead (``dfs``, numba),
on int64 sums with the tie-breaks compared as vectors: the same optimum, several times
faster, within ``Limits.dfs_node_limit`` nodes (past them: its best choice so far,
``exact=False``; if it met none, a second run within ``Limits.dfs_retry_limit`` if that is
larger, then the Python searches above).

Small games skip the searches: up to ``Limits.enumerate_limit`` joint choices ``solve`` compares
them all at once in numpy (``_enumerate``, the same keys), and ``solve_batch`` does so for
many utilitarian games of equal size together (the planner's two- and three-robot games).
Games of more than ``Limits.max_exact_robots`` robots go to ``anytime`` (``parallel_greedy``):
feasible by construction, not optimal, reported ``exact=False``.
"""

from .conflicts import (
    clipped_conflicts,
    components,
    endpoint_conflicts,
    motion_conflicts,
    pair_conflicts,
    pair_sides_ok,
    pass_side_ok,
)
from .model import LIMITS, RULES, TIE_TOL, Game, GameSolution, InfeasibleGame, Limits
from .solve import anytime, greedy, parallel_greedy, solve, solve_batch, solve_brute_force

__all__ = [
    "RULES", "TIE_TOL", "LIMITS", "Limits", "Game", "GameSolution", "InfeasibleGame",
    "clipped_conflicts", "components", "endpoint_conflicts", "motion_conflicts",
    "pair_conflicts", "pass_side_ok",
    "pair_sides_ok",
    "solve", "solve_brute_force", "solve_batch", "anytime", "greedy", "parallel_greedy",
]
