"""fahpnav: collision-free navigation of many mobile robots with a fuzzy Analytic Hierarchy
Process (FAHP) and cooperative game theory, after Kim et al., *Sensors* 2020, 20(10), 2827.

    >>> import fahpnav
    >>> res = fahpnav.run("sim2-4", noise=0.0)      # a bundled scenario, the exact run
    >>> bool(res.success), round(float(res.increase_pct.mean()), 2)
    (True, 0.91)

The layers, each importing only those below it: ``core`` (AHP, the game, geometry: pure
numpy/scipy), ``sim`` (world, sensing, scenarios, the simulator), ``planners``, ``io``
(files), ``viz`` (figures), ``experiments`` (run, compare, reproduce, sweep) and ``env``
(a PettingZoo environment), ``cli``. ``import fahpnav`` does not import matplotlib.
"""

from typing import TYPE_CHECKING

from ._lazy import exports
from ._version import __version__
from .core.ahp import PRESETS, WeightResult
from .core.ahp import weights as _weights

if TYPE_CHECKING:
    from .experiments.run import run
    from .io.scenarios import load_scenario
    from .planners.registry import PLANNERS, make_planner
    from .sim.engine import Simulation, State
    from .sim.obstacles import Circle, Polygon, Rect
    from .sim.result import SimResult
    from .sim.scenario import Lidar, RobotSpec, Scenario, ScenarioError
    from .sim.world import World

__all__ = [
    "__version__", "run", "Simulation", "State", "SimResult", "load_scenario", "Scenario",
    "RobotSpec", "Lidar", "World", "Circle", "Rect", "Polygon", "ScenarioError", "weights",
    "WeightResult", "PRESETS", "make_planner", "PLANNERS",
]

#: Imported on first use (``fahpnav._lazy``): the simulator's imports (numba, scipy.spatial)
#: are paid by what simulates, not by ``import fahpnav`` or ``fahpnav --help``.
__getattr__, __dir__ = exports(__name__, {
    "run": ".experiments.run", "load_scenario": ".io.scenarios",
    "PLANNERS": ".planners.registry", "make_planner": ".planners.registry",
    "Simulation": ".sim.engine", "State": ".sim.engine", "Circle": ".sim.obstacles",
    "Polygon": ".sim.obstacles", "Rect": ".sim.obstacles", "SimResult": ".sim.result",
    "Lidar": ".sim.scenario", "RobotSpec": ".sim.scenario", "Scenario": ".sim.scenario",
    "ScenarioError": ".sim.scenario", "World": ".sim.world",
})


def weights(matrix, method: str = "crisp", spread: float = 1.0) -> WeightResult:
    """Objective weights (distance, safety, rotation) of a preference matrix, with its
    consistency figures (``WeightResult``: weights, lambda_max, CI, CR, warnings).

    ``matrix``: a preset name (``"dist"``, ``"safety"``: the paper's), rows as text
    (``"1,2,4;1/2,1,1;1/4,1,1"``) or an array-like. ``method``: ``"crisp"`` (Saaty's
    eigenvector, the default), ``"buckley"`` (geometric-mean fuzzy AHP) or ``"chang"``
    (the paper's extent analysis, eqs. 6-15; warns when a weight is exactly 0). ``spread``:
    the fuzzy spread d of Table 1. A matrix that is not reciprocal or whose CR is not below
    0.1 raises ``ValueError`` naming the problem.
    """
    return _weights(matrix, method, spread)
