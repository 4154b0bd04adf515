"""The simulated world: scenarios, the static map, sensing, the decide-then-move loop and its
continuous safety record, and the scene generators."""

from .engine import Simulation, State, Timing, simulate
from .result import SimResult
from .scenario import Lidar, RobotSpec, Scenario, ScenarioError

__all__ = ["Simulation", "State", "Timing", "simulate", "SimResult", "Scenario", "RobotSpec",
           "Lidar", "ScenarioError"]
