"""Planners behind one small interface (``fahpnav.planners.base.Planner``), registered by
name.

* ``fahp``     -- FAHP alone (section 4.1): other robots are static disks for the
  feasibility test. Shows what the game prevents (and how it jams).
* ``fahp-cgt`` -- FAHP plus the cooperative game (section 4.2): robots within interaction
  range settle a joint move (see ``fahpnav.core.game``).
* ``orca``     -- the ORCA baseline through pyrvo (RVO2), see ``fahpnav.planners.orca``.
"""

from __future__ import annotations

from collections.abc import Callable

from .base import Planner
from .fahp import FahpPlanner
from .fahp_cgt import FahpCgtPlanner
from .orca import OrcaPlanner

__all__ = ["PLANNERS", "make_planner", "planner_names"]

#: Name -> a factory of fresh planners.
PLANNERS: dict[str, Callable[[], Planner]] = {
    "fahp": FahpPlanner,
    "fahp-cgt": FahpCgtPlanner,
    "orca": OrcaPlanner,
}


def planner_names() -> tuple[str, ...]:
    return tuple(PLANNERS)


def make_planner(name: str) -> Planner:
    """A fresh planner by registered name; an unknown name raises ``ValueError`` naming
    the registered ones."""
    if name not in PLANNERS:
        raise ValueError(f"unknown planner {name!r}; choose one of {', '.join(PLANNERS)}")
    return PLANNERS[name]()
