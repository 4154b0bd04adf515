"""The interface every planner honours (ours and the baselines), checked for each one by
the shared contract test (``tests/planner_contract.py``).

A planner has a ``name``, ``reset(scenario)`` (forget everything of a previous run) and
``plan(state, rng)``: one displacement per robot, ``(N, 2)``, or ``(displacements,
headings)`` for planners that also turn robots in place, decided from the one snapshot in
``state`` (``fahpnav.sim.engine.State``). Displacements are zero for inactive robots and
at most one step (``max_speed * dt``) long. The simulator caps, applies and checks the
moves; planners never move robots. ``stats`` (a dict) is copied into the run's result.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = ["Planner"]


@runtime_checkable
class Planner(Protocol):
    name: str
    stats: dict

    def reset(self, scenario: Any) -> None: ...

    def plan(self, state: Any, rng: np.random.Generator
             ) -> np.ndarray | tuple[np.ndarray, np.ndarray]: ...
