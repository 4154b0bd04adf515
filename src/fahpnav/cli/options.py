"""Options shared by the commands: argument types that name their option when they refuse a
value, the scenario a command runs (its file with the options applied), and the start-up
check that ``validate`` and ``run`` share."""

from __future__ import annotations

import argparse
import math
import sys

from ..core.errors import did_you_mean
from ..sim.parsing import MAX_NOISE
from .errors import UsageError

__all__ = ["non_negative_int", "positive_int", "noise_sigma", "positive_float",
           "non_negative_float", "scenario_from_args", "check_startup", "PLANNER_OPTIONS",
           "kinematics_model", "kinematics_models",
           "MAX_NOISE"]



def _number(text: str, conv):
    try:
        v = conv(text)
    except ValueError:
        return None
    return v if conv is int or math.isfinite(v) else None


def non_negative_int(text: str) -> int:
    v = _number(text, int)
    if v is None or v < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}")
    return v


def positive_int(text: str) -> int:
    v = _number(text, int)
    if v is None or v < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return v


def positive_float(text: str) -> float:
    v = _number(text, float)
    if v is None or v <= 0:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return v


def non_negative_float(text: str) -> float:
    v = _number(text, float)
    if v is None or v < 0:
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return v


def noise_sigma(text: str) -> float:
    v = _number(text, float)
    if v is None or not 0 <= v <= MAX_NOISE:
        raise argparse.ArgumentTypeError(f"expected a number in [0, {MAX_NOISE:g}] (0: the "
                                         f"exact run; 0.03: the paper's 3%), got {text!r}")
    return v


#: Options that set a planner parameter: option -> key under planner:.
PLANNER_OPTIONS = {"rule": "rule", "preference": "preference", "method": "method",
                   "profile": "profile"}


def scenario_from_args(args, elsewhere: dict | None = None):
    """The scenario of ``args.scenario`` with the command's options applied: ``--planner``
    (the file's planner parameters that the new planner takes carry over), ``--rule``,
    ``--preference``, ``--method``, ``--profile``, ``--noise``, ``--kinematics`` (every robot's
    model, its limits kept) and each ``--set KEY=VALUE`` (any scenario key by its dotted
    name). An option that sets a parameter the planner does
    not take is refused naming the option: ``--rule: planner orca has no parameter 'rule'``;
    with ``elsewhere`` (a dict, ``compare``'s), a ``--set planner.K`` or ``fahp.K`` the
    scenario's planner does not take goes into it instead (K -> value), for the other
    planners that take it.
    """
    from ..experiments.sweep import parse_set
    from ..io.scenarios import apply_override, load_scenario, parse_scenario
    from ..planners.registry import PLANNERS, key_owners, planner_keys
    from ..sim.scenario import FAHP_SECTION  # here: the CLI's light import stays light

    s = load_scenario(args.scenario)
    d = s.to_dict()
    name = getattr(args, "planner", None) or s.planner
    if name != s.planner:
        if name not in PLANNERS:
            raise UsageError(f"--planner: unknown planner {name!r}; {did_you_mean(name, PLANNERS)}"
                             f"choose one of {', '.join(PLANNERS)}")
        keys = planner_keys(name)
        d["planner"] = {"name": name, **{k: v for k, v in d["planner"].items() if k in keys}}
        if "fahp" in d:  # so too the file's fahp: section (orca takes no preference)
            d["fahp"] = {k: v for k, v in d["fahp"].items() if k in keys}
    keys = planner_keys(name)
    given = []

    def takes(option: str, key: str) -> None:
        if key not in keys:
            owners = key_owners(key)
            hint = (f" (a parameter of {', '.join(owners)})" if owners else
                    "; " + (did_you_mean(key, keys).rstrip() or f"it takes {', '.join(keys)}")
                    if keys else "")
            raise UsageError(f"{option}: planner {name} has no parameter {key!r}{hint}")

    set_by: dict[str, str] = {}  # scenario key -> the option that set it

    def once(option: str, key: str) -> None:
        """Two options setting one value: refused, not the last silently winning."""
        if key in set_by:
            raise UsageError(f"{option} is given twice; give it once" if option == set_by[key]
                             else f"{option} and {set_by[key]} both set {key}; give one")
        set_by[key] = option

    for opt, key in PLANNER_OPTIONS.items():
        value = getattr(args, opt, None)
        if value is not None:
            takes(f"--{opt}", key)
            once(f"--{opt}", f"planner.{key}")
            d.get("fahp", {}).pop(key, None)  # the option replaces the file's fahp: key
            d = apply_override(d, f"planner.{key}", value)
            given.append(f"--{opt}")
    if getattr(args, "noise", None) is not None:
        once("--noise", "noise.sigma")
        d["noise"]["sigma"] = args.noise
    for text in getattr(args, "set", None) or []:
        try:
            key, values = parse_set(text)
        except ValueError as exc:
            raise UsageError(str(exc).replace("give planners with --planners",
                                              "give the planner with --planner")) from None
        if len(values) != 1:
            raise UsageError(f"--set {key}: one value here, got {len(values)} (a sweep takes "
                             f"several; write a point as [x, y])")
        k = key.split(".", 1)[1] if key.startswith(("planner.", "fahp.")) else None
        if key.startswith("fahp.") and k not in FAHP_SECTION:
            k = None  # not a fahp: key anywhere: refused below as by run (a review)
        if elsewhere is not None and k is not None and "." not in k and k not in keys:
            once(f"--set {key}", f"planner.{k}")  # fahp.K and planner.K are one value
            elsewhere[k] = values[0]
            given.append(f"--set {key}")
            continue
        if key.startswith("planner."):
            takes(f"--set {key}", key.split(".")[1])
            d.get("fahp", {}).pop(key.split(".", 1)[1], None)
        # fahp.K and planner.K are one value (the scenario's planner: wins a key both give)
        once(f"--set {key}", "planner." + key[5:] if key.startswith("fahp.") else key)
        d = apply_override(d, key, values[0])
        given.append(f"--set {key}")
    kin = getattr(args, "kinematics", None)
    if kin is not None:
        given.append(f"--kinematics {kin}")
    s = parse_scenario(d, s.name + (f" with {', '.join(given)}" if given else ""))
    return s if kin is None else s.with_kinematics(kin)


def kinematics_model(text: str) -> str:
    from ..sim.kinematics import MODELS

    if text not in MODELS:
        raise argparse.ArgumentTypeError(f"expected {' or '.join(MODELS)}, got {text!r}")
    return text


def kinematics_models(text: str) -> tuple[str, ...]:
    """``kinematics_model``'s models, or ``both``: every model, one table each."""
    from ..sim.kinematics import MODELS

    if text == "both":
        return MODELS
    if text not in MODELS:
        raise argparse.ArgumentTypeError(f"expected {', '.join(MODELS)} or both, got "
                                         f"{text!r}")
    return (text,)


def check_startup(scenario, source: str) -> None:
    """Build the scenario's planner and start it on the scenario, as a run does first:
    anything the planner refuses at start-up (LiDARs of different ray counts, a missing
    optional dependency, ...) is refused here, as one line naming ``source``."""
    from ..planners.registry import planner_for

    try:
        planner_for(scenario).reset(scenario)
    except UsageError:
        raise
    except Exception as exc:  # noqa: BLE001 - whatever the planner refuses, said as input
        text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise UsageError(f"{source}: planner {scenario.planner} cannot start on this "
                         f"scenario: {text}") from None


def note_units(names, keys) -> None:
    """A note on stderr for each planner key (``planner.K`` or ``fahp.K``) that planners
    ``names`` read in different units: one number, two meanings (``--set
    planner.horizon=6`` is 6 cycles to fahp-cgt and 6 R to HRVO: a new user's trial)."""
    from ..planners.registry import PLANNERS

    read_in: dict[str, dict[str, str]] = {}  # planner -> its keys' units
    for n in dict.fromkeys(names):
        cfg = getattr(PLANNERS[n], "Config", None)
        read_in[n] = cfg.units() if cfg is not None else {}
    for key in dict.fromkeys(keys):
        section, _, k = key.partition(".")
        if section not in ("planner", "fahp") or not k or "." in k:
            continue
        units = {n: u[k] for n, u in read_in.items() if k in u}
        if len(set(units.values())) > 1:
            read = ", ".join(f"{n} in {u or 'its own terms'}" for n, u in units.items())
            print(f"fahpnav: note: --set {key}: the planners read it differently: {read}",
                  file=sys.stderr)
