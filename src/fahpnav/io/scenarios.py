"""Scenario files: YAML read safely, bundled scenarios by name, and the scenario YAML layout
that ``fahpnav generate`` writes."""

from __future__ import annotations

import copy
import os
from importlib import resources
from pathlib import Path

import yaml

from ..planners.registry import check_scenario
from ..sim.scenario import Scenario, ScenarioError, from_dict

__all__ = ["load_scenario", "parse_scenario", "scenario_mapping", "bundled", "read_yaml",
           "scenario_yaml", "apply_override"]

_PKG = "fahpnav.scenarios"


def bundled() -> dict[str, str]:
    """Bundled scenario names and their one-line descriptions."""
    out = {}
    for f in sorted(resources.files(_PKG).iterdir(), key=lambda p: p.name):
        if f.name.endswith(".yaml"):
            d = yaml.safe_load(f.read_text()) or {}
            desc = str(d.get("description", "")).strip()
            out[f.name[:-5]] = desc.splitlines()[0] if desc else ""
    return out


def read_yaml(text: str, source: str):
    try:  # libyaml's loader when built in: a 5,000-robot file in a fraction of a second
        return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"{source}: YAML syntax error{where}: {exc.problem}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: YAML error: {exc}") from None


def scenario_mapping(ref: str | os.PathLike) -> tuple[dict, str]:
    """The scenario mapping as written (bundled name or file path) and its source label, not
    yet validated: ``sweep`` applies ``--set`` overrides to it before ``from_dict``."""
    ref = str(ref)
    path = Path(ref)
    if path.is_file():
        try:
            text = path.read_text()
        except OSError as exc:
            raise ScenarioError(f"{ref}: cannot read: {exc.strerror}") from None
    else:
        f = resources.files(_PKG) / f"{ref}.yaml"
        if not f.is_file():
            if ref.endswith((".yaml", ".yml")) or os.sep in ref:
                raise ScenarioError(f"{ref}: no such file")
            names = ", ".join(bundled())
            raise ScenarioError(f"unknown scenario {ref!r}: not a file nor a bundled "
                                f"scenario ({names})")
        text = f.read_text()
    d = read_yaml(text, ref)
    if not isinstance(d, dict):
        raise ScenarioError(f"{ref}: expected a mapping at the top level")
    return d, ref


def parse_scenario(d: dict, source: str = "scenario") -> Scenario:
    """Validate a scenario mapping (``fahpnav.sim.scenario.from_dict``), then its planner
    and the planner's parameters (``fahpnav.planners.registry.check_scenario``)."""
    s = from_dict(d, source)
    check_scenario(s, source)
    return s


def load_scenario(ref: str | os.PathLike) -> Scenario:
    """A scenario by bundled name (``sim1-dist``) or by file path."""
    return parse_scenario(*scenario_mapping(ref))


class _Flow(dict):
    """A mapping written on one line (``{start: [x, y], goal: [x, y]}``)."""


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Flow, lambda d, v: d.represent_mapping("tag:yaml.org,2002:map",
                                                                 v.items(), flow_style=True))


def scenario_yaml(d: dict, header: str = "") -> str:
    """A scenario mapping as YAML in the bundled files' layout: one line per robot and per
    obstacle, keys in the given order; ``header`` lines become leading comments."""
    d = dict(d)
    if "world" in d:
        d["world"] = {**d["world"], "obstacles": [
            {k: _Flow(v) if isinstance(v, dict) else v for k, v in o.items()}
            for o in d["world"].get("obstacles", [])]}
    if "robots" in d:
        d["robots"] = [_Flow(r) for r in d["robots"]]
    body = yaml.dump(d, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=1 << 20)
    lead = "".join(f"# {line}\n".replace("# \n", "#\n") for line in header.splitlines())
    return lead + body


def _put(node, parts, value, key):
    for i, p in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(node, list):
            if not p.isdigit() or int(p) >= len(node):
                raise ScenarioError(f"--set {key}: {p!r} is not an index of a list of "
                                    f"{len(node)}")
            p = int(p)
        elif not isinstance(node, dict):
            raise ScenarioError(f"--set {key}: {'.'.join(parts[:i])} is not a section")
        if last:
            node[p] = value
        else:
            if isinstance(node, dict) and node.get(p) is None:
                node[p] = {}
            node = node[p]


def apply_override(mapping: dict, key: str, value) -> dict:
    """A copy of the scenario mapping with ``key`` (dotted; list items by index,
    ``robots.0.goal``) set to ``value``. ``robot.K`` is every robot's ``K``: it is set under
    ``robot:`` and in each robot item that gives its own ``K``. Names are checked later, by
    ``from_dict``, which names an unknown key and the closest valid one."""
    d = copy.deepcopy(mapping)
    parts = key.split(".")
    _put(d, parts, value, key)
    if parts[0] == "robot" and len(parts) > 1:
        for item in d.get("robots") or []:
            if isinstance(item, dict) and parts[1] in item:
                _put(item, parts[1:], value, key)
    return d
