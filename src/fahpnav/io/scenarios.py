"""Scenario files: YAML read safely, bundled scenarios by name, and the scenario YAML layout
that ``fahpnav generate`` writes."""

from __future__ import annotations

import copy
import os
import sys
from importlib import resources
from pathlib import Path

import yaml

from ..core.errors import did_you_mean
from ..planners.registry import check_scenario
from ..sim.scenario import Scenario, ScenarioError, from_dict

__all__ = ["load_scenario", "parse_scenario", "scenario_mapping", "is_stream", "bundled",
           "read_yaml", "scenario_yaml", "apply_override"]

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


#: Scenario files larger than this are refused before parsing (the 5,000-robot warehouse
#: that ``fahpnav generate`` writes is 0.5 MB).
MAX_YAML_BYTES = 50 * 1024 * 1024


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """``safe_load``, stricter: a duplicate key in a mapping is an error (YAML says keys
    are unique; PyYAML would keep the last one), and so is any alias (``*name``): a
    scenario has no use for them, and refusing them makes a 'billion laughs' file fail at
    its first alias, in microseconds (an anchor that nothing refers to is harmless, and
    passes: libyaml's nodes do not keep anchor names). libyaml's parser when built in (only the
    construction of values, where both checks sit, is Python): the generated 5,000-robot
    warehouse (0.5 MB) parses in 0.9-1.0 s, against 0.8 s with the plain C loader and
    3.7 s with the pure-Python one (measured on the project's 2-core machine)."""

    def construct_object(self, node, deep=False):
        if node in self.constructed_objects:  # a node met twice: only an alias does that
            m = node.start_mark
            raise _Refused(f"an alias (*name) of the node anchored at line {m.line + 1}, "
                           f"column {m.column + 1}: anchors and aliases are not allowed in "
                           "a scenario file", None)
        return super().construct_object(node, deep)

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    raise _Refused("a merge key (<<): anchors and aliases are not allowed "
                                   "in a scenario file", key_node.start_mark)
                key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
                if key is not None and key in seen:
                    raise _Refused(f"duplicate key {key!r} (first at line "
                                   f"{seen[key].line + 1})", key_node.start_mark)
                if key is not None:
                    seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep)


class _Refused(yaml.YAMLError):
    def __init__(self, problem: str, mark):
        super().__init__(problem)
        self.problem, self.problem_mark = problem, mark


def read_yaml(text: str, source: str):
    """The YAML document in ``text`` (``_Loader``: safe, no duplicate keys, no aliases);
    every problem is one ``ScenarioError`` naming ``source``, the line and column."""
    if len(text) > MAX_YAML_BYTES:
        raise ScenarioError(f"{source}: {len(text) / 2**20:.0f} MB is over the "
                            f"{MAX_YAML_BYTES // 2**20} MB limit for a scenario file")
    try:
        return yaml.load(text, Loader=_Loader)
    except _Refused as exc:
        mark = exc.problem_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        raise ScenarioError(f"{source}: {where}{exc.problem}") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"{source}: YAML syntax error{where}: {exc.problem}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: YAML error: {exc}") from None
    except RecursionError:
        raise ScenarioError(f"{source}: nested too deeply") from None


def is_stream(ref: str) -> bool:
    """Whether ``ref`` names a stream, readable once: ``-`` (standard input: `fahpnav
    generate ... | fahpnav run -`) or a path that is neither a regular file nor a directory
    (/dev/stdin, a named pipe)."""
    path = Path(ref)
    return ref == "-" or (path.exists() and not path.is_file() and not path.is_dir())


def _read_text(ref: str, path: Path) -> str:
    """A scenario file's text (``-``: standard input), refused past ``MAX_YAML_BYTES``
    before it is parsed (a regular file before it is read)."""
    limit = f"over the {MAX_YAML_BYTES // 2**20} MB limit for a scenario file"
    try:
        if path.is_file() and (size := path.stat().st_size) > MAX_YAML_BYTES:
            raise ScenarioError(f"{ref}: {size / 2**20:.0f} MB is {limit}")
        if ref == "-":
            if sys.stdin is None:  # closed (`<&-`)
                raise ScenarioError("-: cannot read: standard input is closed")
            data = sys.stdin.buffer.read(MAX_YAML_BYTES + 1)
        else:
            with path.open("rb") as fh:
                data = fh.read(MAX_YAML_BYTES + 1)
        if len(data) > MAX_YAML_BYTES:
            raise ScenarioError(f"{ref}: {limit}")
        return data.decode("utf-8")
    except OSError as exc:
        raise ScenarioError(f"{ref}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{ref}: not a text file (UTF-8)") from None


def scenario_mapping(ref: str | os.PathLike) -> tuple[dict, str]:
    """The scenario mapping as written (bundled name or file path) and its source label, not
    yet validated: ``sweep`` applies ``--set`` overrides to it before ``from_dict``."""
    ref = str(ref)
    path = Path(ref)
    if path.is_file() or is_stream(ref):
        text = _read_text(ref, path)
    else:
        f = resources.files(_PKG) / f"{ref}.yaml"
        if not f.is_file():
            if path.is_dir():  # it said "no such file" of a directory (a new user's trial)
                raise ScenarioError(f"{ref}: is a directory, not a scenario file")
            if ref.endswith((".yaml", ".yml")) or os.sep in ref:
                raise ScenarioError(f"{ref}: no such file")
            raise ScenarioError(f"unknown scenario {ref!r}: not a file nor a bundled "
                                f"scenario; {did_you_mean(ref, bundled())}choose one of "
                                f"{', '.join(bundled())}")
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
