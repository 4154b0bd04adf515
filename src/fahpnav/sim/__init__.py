"""The simulated world: scenarios, the static map, sensing, the decide-then-move loop and its
continuous safety record, and the scene generators."""

from typing import TYPE_CHECKING

from .._lazy import exports

if TYPE_CHECKING:
    from .engine import Simulation, State, Timing, simulate
    from .result import SimResult
    from .scenario import Lidar, RobotSpec, Scenario, ScenarioError

__all__ = ["Simulation", "State", "Timing", "simulate", "SimResult", "Scenario", "RobotSpec",
           "Lidar", "ScenarioError"]

#: Imported on first use (``fahpnav._lazy``): ``fahpnav.sim.parsing`` and the CLI's option
#: checks need none of the simulator's imports.
__getattr__, __dir__ = exports(__name__, {
    "Simulation": ".engine", "State": ".engine", "Timing": ".engine", "simulate": ".engine",
    "SimResult": ".result", "Lidar": ".scenario", "RobotSpec": ".scenario",
    "Scenario": ".scenario", "ScenarioError": ".scenario"})
