"""Planners behind one small interface (``fahpnav.planners.base.Planner``), registered by
name, each with its config class (``fahpnav.planners.config``).

* ``fahp``     -- FAHP alone (section 4.1): other robots are static disks for the
  feasibility test. Shows what the game prevents (and how it jams).
* ``fahp-cgt`` -- FAHP plus the cooperative game (section 4.2): robots within interaction
  range settle a joint move (see ``fahpnav.core.game``).
* ``orca``     -- the ORCA baseline through pyrvo (RVO2), see ``fahpnav.planners.orca``.
* ``hrvo``, ``hl``, ``social-force``, ``navground-orca`` -- navground's behaviours
  (``fahpnav.planners.navground``, docs/baselines.md).

Parameters across planners (``planner_for``): a scenario's ``planner:`` parameters belong
to its planner; another planner run on the same scenario (``compare``, ``reproduce``) takes
those of them that it has too (``d_min``, ``profile``, ...) and its defaults for the rest.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..core.errors import did_you_mean
from .base import Planner
from .config import ConfigError
from .fahp import FahpPlanner
from .fahp_cgt import FahpCgtPlanner
from .navground import NAVGROUND_PLANNERS
from .orca import OrcaPlanner

__all__ = ["PLANNERS", "SUMMARY", "make_planner", "planner_names", "planner_for",
           "check_scenario", "planner_keys", "key_owners"]

#: Name -> a planner class (or factory); ``.Config`` is its config class.
PLANNERS: dict[str, Callable[..., Planner]] = {
    "fahp": FahpPlanner,
    "fahp-cgt": FahpCgtPlanner,
    "orca": OrcaPlanner,
    **NAVGROUND_PLANNERS,  # hrvo, hl, social-force, navground-orca (extra [navground])
}

#: One line per planner (``fahpnav planners``).
SUMMARY = {
    "fahp": "FAHP alone (section 4.1): other robots are static disks; it jams swaps",
    "fahp-cgt": "FAHP plus the cooperative game (section 4.2): the method, with our fixes",
    "orca": "ORCA (RVO2 through pyrvo), tuned in docs/orca.md",
    "hrvo": "navground's HRVO (hybrid reciprocal velocity obstacles)",
    "hl": "navground's Human-like behaviour (Guzzi et al. 2013)",
    "social-force": "navground's SocialForce (Helbing and Molnar 1995)",
    "navground-orca": "navground's ORCA (a second ORCA, other obstacle model)",
}


def planner_names() -> tuple[str, ...]:
    return tuple(PLANNERS)


def planner_keys(name: str) -> tuple[str, ...]:
    """The parameters planner ``name`` takes."""
    cfg = getattr(PLANNERS[name], "Config", None)
    return cfg.keys() if cfg is not None else ()


def key_owners(key: str) -> list[str]:
    """The planners that take parameter ``key``, in registry order."""
    return [n for n in PLANNERS if key in planner_keys(n)]


def make_planner(name: str, params: Mapping[str, Any] | None = None,
                 where: str = "planner", sections: Mapping[str, str] | None = None
                 ) -> Planner:
    """A fresh planner by registered name, its config built from ``params`` (unknown keys
    and bad values raise ``ConfigError`` naming ``where``.key); an unknown name raises
    ``ValueError`` naming the registered ones."""
    if name not in PLANNERS:
        raise ValueError(f"unknown planner {name!r}; {did_you_mean(name, PLANNERS)}choose one "
                         f"of {', '.join(PLANNERS)}")
    factory = PLANNERS[name]
    cfg = getattr(factory, "Config", None)
    mine = planner_keys(name)
    for k in params or {}:  # another planner's key: say whose, not only that it is unknown
        owners = key_owners(k)
        if k not in mine and owners:
            raise ConfigError(f"{(sections or {}).get(k, where)}: planner {name!r} takes no "
                              f"{k!r} (a parameter of {', '.join(owners)})")
    if cfg is None:  # a planner without parameters
        if params:
            raise ConfigError(f"{where}: planner {name!r} takes no parameters")
        return factory()
    return factory(cfg.from_params(params, where, sections))


def planner_for(scenario, name: str | None = None, **params) -> Planner:
    """The planner ``name`` (default: the scenario's) with the scenario's parameters that it
    takes (module docstring) and ``params`` on top."""
    name = scenario.planner if name is None else name
    given = scenario.params
    if name != scenario.planner:
        keys = planner_keys(name) if name in PLANNERS else ()
        given = {k: v for k, v in given.items() if k in keys}
    return make_planner(name, {**given, **params})


def check_scenario(scenario, source: str = "scenario") -> None:
    """Raise ``ConfigError`` if the scenario's planner or its parameters cannot be used
    (including what depends on the scenario: d_min against the radii, the interaction
    range against the steps)."""
    if scenario.planner not in PLANNERS:
        raise ConfigError(f"{source}: planner.name: unknown planner {scenario.planner!r}; "
                          f"{did_you_mean(scenario.planner, PLANNERS)}choose one of "
                          f"{', '.join(PLANNERS)}")
    fahp = {k: f"{source}: fahp" for k in scenario.fahp_params
            if k not in scenario.planner_params}
    p = make_planner(scenario.planner, scenario.params, f"{source}: planner", fahp)
    base = getattr(p, "base", None)
    if base is not None:
        try:
            base.resolve(scenario)
        except ConfigError as exc:
            raise ConfigError(f"{source}: {exc}") from None
