"""The checks a scenario mapping's values go through: mappings with known keys, numbers,
points; each refusal names where the value sits. Shared by ``scenario`` and
``kinematics``."""

from __future__ import annotations

import math

from ..core.errors import InputError, did_you_mean

__all__ = ["ScenarioError", "MAX_NOISE", "AUTO", "is_auto", "keys", "num", "point"]

#: "Derive this default" (a NaN, so that the field keeps its type): a ``Scenario`` or
#: ``RobotSpec`` built in Python fills it as ``from_dict`` does.
AUTO = math.nan

#: The largest noise sigma a run takes (a file's ``noise.sigma``, ``--noise``, ``--set``, a
#: Python ``noise=``): 0.5 is already a range error of 50% per ray and a position error of
#: half a step per axis; beyond it the "noise" is the whole signal (and at 2 a run of
#: sim2-8 asked for 24 GB before the out-of-memory killer stopped it: a new user's trial).
MAX_NOISE = 0.5


class ScenarioError(InputError):
    """A scenario that cannot be used; the message names the key and the problem."""


def is_auto(v) -> bool:
    return isinstance(v, float) and math.isnan(v)


def keys(d, allowed, where):
    """``d`` itself, if it is a mapping whose keys are all in ``allowed``."""
    if not isinstance(d, dict):
        raise ScenarioError(f"{where}: expected a mapping, got {type(d).__name__}")
    for k in d:
        if k not in allowed:
            raise ScenarioError(f"{where}: unknown key {k!r}; {did_you_mean(k, sorted(allowed))}"
                                f"valid keys: {', '.join(sorted(allowed))}")
    return d


def num(v, where, *, positive=False, nonneg=False, integer=False):
    """``v`` as a finite float (or int), within the bounds asked for."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ScenarioError(f"{where}: expected a number, got {v!r}")
    v = int(v) if integer else float(v)
    if integer and not float(v).is_integer():
        raise ScenarioError(f"{where}: expected an integer, got {v!r}")
    if not math.isfinite(v):
        raise ScenarioError(f"{where}: must be finite, got {v!r}")
    if positive and v <= 0:
        raise ScenarioError(f"{where}: must be > 0, got {v:g}")
    if nonneg and v < 0:
        raise ScenarioError(f"{where}: must be >= 0, got {v:g}")
    return v


def point(v, where):
    """``v`` as a point (x, y)."""
    if not isinstance(v, list | tuple) or len(v) != 2:
        raise ScenarioError(f"{where}: expected a point [x, y], got {v!r}")
    return (num(v[0], f"{where}[0]"), num(v[1], f"{where}[1]"))
