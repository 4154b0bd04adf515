"""Planner configuration: one frozen, validated dataclass per planner, every tunable in it.

A config is built from the scenario's ``planner:`` section (and, for the FAHP planners,
its ``fahp:`` section) by ``from_params``: unknown keys are refused with the closest valid
one, every value is checked against its field's kind and range, and a ``profile`` picks a
set of defaults (``PROFILES``) before the values given on top. Lengths that scale with the
robots are ``AUTO`` until ``resolve(scenario)`` fills them. ``to_dict()`` is what a run's
result.json echoes under ``parameters.planner``.

Each field's metadata holds its ``doc`` (with the measurement behind a tuned default, or
where the paper's reading comes from), its ``kind`` and its bounds; ``describe()`` lists
them (``fahpnav planners`` prints it).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, TypeVar

from ..core.errors import did_you_mean
from ..sim.scenario import ScenarioError

__all__ = ["AUTO", "Config", "param", "ConfigError"]

#: "Derive from the scenario" (a NaN, so that the field keeps its type).
AUTO = math.nan

C = TypeVar("C", bound="Config")


class ConfigError(ScenarioError):
    """A planner parameter that cannot be used; the message names the key."""


def param(default: Any, doc: str, kind: str, *, lo: float | None = None,
          hi: float | None = None, choices: tuple = (), unit: str = "") -> Any:
    """A config field: ``kind`` one of ``float``, ``int``, ``bool``, ``choice``,
    ``fractions`` (a list of numbers in (0, 1)), ``any`` (checked by the planner);
    ``lo``/``hi`` inclusive bounds; ``unit`` as the docs print it."""
    return field(default=default, metadata={"doc": doc, "kind": kind, "lo": lo, "hi": hi,
                                            "choices": choices, "unit": unit})


def _is_auto(v) -> bool:
    return isinstance(v, float) and math.isnan(v)


def _check(f: dataclasses.Field, v, where: str):
    """``v`` as the field's kind, or ``ConfigError`` naming ``where``."""
    m, kind = f.metadata, f.metadata["kind"]
    if kind == "any" or (kind == "float" and _is_auto(v) and _is_auto(f.default)):
        return v  # AUTO (a NaN) only where the field has one: elsewhere a NaN is refused
    if kind == "float" and _is_auto(v):  # (it passed every bound test, and a rule with a
        # NaN never fired: retreat_width, review)
        raise ConfigError(f"{where}: expected a number, got nan (this field has no AUTO)")
    if kind == "bool":
        if not isinstance(v, bool):
            raise ConfigError(f"{where}: expected true or false, got {v!r}")
        return v
    if kind == "choice":
        if v not in m["choices"]:
            raise ConfigError(f"{where}: unknown value {v!r}; {did_you_mean(v, m['choices'])}"
                              f"choose one of {', '.join(map(str, m['choices']))}")
        return v
    if kind == "fractions":
        if not isinstance(v, list | tuple) or not all(
                isinstance(x, int | float) and not isinstance(x, bool) and 0 < x < 1 for x in v):
            raise ConfigError(f"{where}: expected a list of numbers in (0, 1), got {v!r}")
        return tuple(float(x) for x in v)
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ConfigError(f"{where}: expected a number, got {v!r}")
    if kind == "int":
        if not float(v).is_integer():
            raise ConfigError(f"{where}: expected an integer, got {v!r}")
        v = int(v)
    else:
        v = float(v)
        if not math.isfinite(v):
            raise ConfigError(f"{where}: must be finite, got {v!r}")
    lo, hi = m["lo"], m["hi"]
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        rng = (f">= {lo:g}" if hi is None else f"<= {hi:g}" if lo is None
               else f"in [{lo:g}, {hi:g}]")
        raise ConfigError(f"{where}: must be {rng}, got {v:g}")
    return v


@dataclass(frozen=True)
class Config:
    """Base of every planner's config: a ``profile`` and the machinery (module docstring).

    Subclasses list their fields with ``param`` and may give ``PROFILES`` (profile ->
    field values that differ from the field defaults)."""

    PROFILES: ClassVar[dict[str, dict[str, Any]]] = {"fahpnav": {}}
    #: Fields that only matter when robots meet (the game's rule and its solver): a robot
    #: driving alone never plays a game, so its path cannot depend on them. ``reproduce``
    #: runs Sim III's alone paths once for columns that differ only in these (tested).
    GAME_ONLY: ClassVar[frozenset[str]] = frozenset()

    profile: str = param("fahpnav", "a set of defaults: 'fahpnav' (ours, every addition on) "
                         "or 'paper' (the method as printed, docs/paper-profile.md)", "any")

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def units(cls) -> dict[str, str]:
        """The unit each field is read in ('' for none), as ``describe`` prints it."""
        return {f.name: str(f.metadata.get("unit", "")) for f in dataclasses.fields(cls)}

    @classmethod
    def from_params(cls: type[C], params: Mapping[str, Any] | None = None,
                    where: str = "planner", sections: Mapping[str, str] | None = None) -> C:
        """Validate ``params`` (a mapping of field names) into a config (module docstring).
        Messages name ``where``.key, or ``sections[key]``.key for a key given elsewhere (the
        scenario's ``fahp:`` section)."""
        params = dict(params or {})
        names = cls.keys()
        sections = sections or {}
        for k in params:
            if k not in names:
                raise ConfigError(f"{sections.get(k, where)}: unknown key {k!r}; "
                                  f"{did_you_mean(k, names)}valid keys: {', '.join(names)}")
        profile = params.get("profile", "fahpnav")
        if profile not in cls.PROFILES:
            raise ConfigError(f"{where}.profile: unknown profile {profile!r}; "
                              f"{did_you_mean(profile, cls.PROFILES)}choose one of "
                              f"{', '.join(cls.PROFILES)}")
        values = {**cls.PROFILES[profile], **params}
        fields = {f.name: f for f in dataclasses.fields(cls)}
        checked = {k: _check(fields[k], v, f"{sections.get(k, where)}.{k}")
                   for k, v in values.items()}
        cfg = cls(**checked)
        cfg.validate(where if "preference" not in sections else sections["preference"])
        return cfg

    def validate(self, where: str) -> None:
        """Checks across fields (subclasses); raise ``ConfigError``."""

    def replace(self: C, **changes) -> C:
        return dataclasses.replace(self, **changes)

    def resolve(self: C, scenario) -> C:
        """This config with every AUTO field filled from ``scenario`` (subclasses)."""
        return self

    def solo_key(self) -> tuple:
        """What a robot driving alone depends on in this config: every field but the
        ``GAME_ONLY`` ones, as (name, repr(value)) pairs (repr: AUTO is a NaN, which equals
        nothing, not even itself). Equal keys of one planner drive a lone robot alike."""
        return tuple((k, repr(v)) for k, v in self.to_dict().items()
                     if k not in self.GAME_ONLY)

    def to_dict(self) -> dict:
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v)
                for f in dataclasses.fields(self)}

    @classmethod
    def describe(cls) -> list[tuple[str, str, str, str]]:
        """(key, default, paper profile's value, doc) per field."""
        paper = cls.PROFILES.get("paper", {})
        out = []
        for f in dataclasses.fields(cls):
            d = "AUTO" if _is_auto(f.default) else repr(f.default)
            p = repr(paper[f.name]) if f.name in paper else "same"
            unit = f" [{u}]" if (u := cls.units()[f.name]) else ""
            doc = f.metadata["doc"]
            if f.name == "profile" and not any(cls.PROFILES.values()):  # ORCA, HRVO, ...
                doc = ("'fahpnav' or 'paper': the same defaults for this planner (a baseline: "
                       "no addition of ours, no paper's reading to choose); accepted so that "
                       "one --profile runs every column")
            out.append((f.name, d, p, doc + unit))
        return out
