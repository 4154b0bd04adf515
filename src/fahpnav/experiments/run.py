"""Running one scenario end to end (a thin layer over ``fahpnav.sim``) and writing a run's
files: result.json, trajectories.csv, trajectory.png and, on request, an animation."""

from __future__ import annotations

import csv
import io as _io
from pathlib import Path

import numpy as np

from ..core.errors import InputError, did_you_mean
from ..io.files import atomic_write, write_json
from ..planners.registry import planner_for
from ..sim.engine import Simulation, Timing
from ..sim.result import SimResult
from ..sim.scenario import Scenario

__all__ = ["run", "run_scenario", "timed_run", "write_run", "write_animation", "alone_paths",
           "result_dict", "trajectories_csv"]


def run(scenario: Scenario | str, planner=None, seed: int | None = 0,
        **overrides) -> SimResult:
    """Simulate a scenario once and return its ``SimResult``.

    ``scenario``: a ``Scenario``, a bundled name (``"sim2-8"``) or a scenario file's path.
    ``planner``: a registered name (``"fahp-cgt"``, ``"fahp"``, ``"orca"``) or a planner
    object; default: the scenario's own (``fahp-cgt`` unless the scenario says otherwise).
    ``seed``: the noise seed (default 0: the same run every time; ``None`` draws fresh
    entropy). ``overrides``: scenario fields (``noise=0.0`` for the exact run,
    ``time_limit``, ...) or the planner's parameters (``horizon=6``, ``profile="paper"``,
    ``rule="nash-loss"``); an unknown name raises ``InputError`` (a ``ValueError``) naming
    the closest one.
    """
    import dataclasses

    from ..io.scenarios import load_scenario
    from ..planners.registry import planner_keys

    s = load_scenario(scenario) if isinstance(scenario, str) else scenario
    if isinstance(planner, str) or planner is None:
        name = s.planner if planner is None else planner
        fields = {f.name for f in dataclasses.fields(s)} - {"planner", "planner_params",
                                                           "fahp_params"}
        keys = set(planner_keys(name)) if name in _names() else set()
        for k in overrides:
            if k not in fields | keys:
                valid = sorted(fields | keys)  # the hint, else (about 50 of) them all
                hint = did_you_mean(k, valid).removesuffix(" ") or \
                    f"valid keys: {', '.join(valid)}"
                raise InputError(f"run: unknown override {k!r}; {hint}")
        s = s.with_(**{k: v for k, v in overrides.items() if k in fields})
        planner = planner_for(s, name, **{k: v for k, v in overrides.items() if k in keys})
    elif overrides:
        s = s.with_(**overrides)
    return run_scenario(s, seed=seed, planner=planner)


def _names() -> tuple[str, ...]:
    from ..planners.registry import planner_names

    return planner_names()


def alone_paths(scenario: Scenario, seed: int | None = 0, planner: str | None = None,
                params: dict | None = None) -> np.ndarray:
    """Each robot's path length when it drives alone (the others absent), with the planner
    ``planner`` (default: the scenario's) and ``params`` on the scenario's: Table 8's
    'original travel distance', the same method's path with nobody to meet. NaN where the
    robot does not arrive alone."""
    out = np.empty(scenario.n)
    for i, r in enumerate(scenario.robots):
        solo = scenario.with_(robots=(r,), name=f"{scenario.name}-robot{i}-alone")
        res = Simulation(solo, planner_for(solo, planner, **(params or {}))).run(seed)
        out[i] = res.path_length[0] if res.arrived[0] else np.nan
    return out


#: A run shows its progress (cycles of the time limit, ETA) once it has taken this long,
#: seconds: a small scene finishes quietly, a big one says where it is.
RUN_PROGRESS_DELAY = 2.0


def timed_run(scenario: Scenario, *, seed: int | None = 0, noise: float | None = None,
              alone: bool = False, planner=None,
              progress: bool = False) -> tuple[SimResult, Timing]:
    """One run and its timing. ``planner``: a planner object (default: a fresh one of the
    scenario's planner); ``noise`` overrides the scenario's sigma; ``alone`` also runs each
    robot alone with the same planner and parameters (``alone_paths``) and puts its paths
    in the result's extras. ``progress``:
    cycles done of the time limit's and the robots home so far, on stderr (``progress.Bar``)
    once the run has taken ``RUN_PROGRESS_DELAY`` s; the run usually ends before the
    limit."""
    from .progress import Bar

    sim = Simulation(scenario, planner or planner_for(scenario), noise=noise)
    limit = int(np.ceil(scenario.time_limit / scenario.dt))
    n = scenario.n
    # the count runs to the time limit, which a run seldom reaches (it ends at the last
    # arrival): the label says so, and the robots home so far show how far it really is
    # (the bar alone read "20%" of a run about to end: a new user's trial)
    with Bar(limit, f"run {scenario.name} (time limit {limit} cycles)", progress,
             unit="cycles", delay=RUN_PROGRESS_DELAY) as bar:
        res = sim.run(seed, progress=lambda k, total: bar.update(
            k, f"{int(sim.arrived.sum())}/{n} home"))
        bar.finish(f"{int(sim.arrived.sum())}/{n} home, done")
    if alone:  # the same planner, the same parameters, each robot on its own
        base = getattr(sim.planner, "base", None)
        res.extras["alone_path_length"] = alone_paths(
            scenario.with_(noise=res.noise), seed, getattr(sim.planner, "name", None),
            base.to_dict() if base is not None else None)
    return res, sim.timing


def run_scenario(scenario: Scenario, *, seed: int | None = 0, noise: float | None = None,
                 alone: bool = False, planner=None) -> SimResult:
    """``timed_run`` without the timing."""
    return timed_run(scenario, seed=seed, noise=noise, alone=alone, planner=planner)[0]


def result_dict(res: SimResult, timing: Timing | None = None) -> dict:
    """The run's result.json: ``SimResult.to_dict()``, the increase over driving alone where
    it was measured, and the timings (if given) in the summary."""
    d = res.to_dict()
    if timing is not None:
        d["summary"].update(timing.to_dict())
    solo = res.extras.get("alone_path_length")
    if solo is not None:
        for r, a in zip(d["robots"], solo, strict=True):
            ok = bool(np.isfinite(a))
            r["alone_path_length"] = float(a) if ok else None
            r["increase_over_alone_pct"] = (100.0 * (r["path_length"] - a) / a) if ok else None
        vals = [r["increase_over_alone_pct"] for r in d["robots"]
                if r["increase_over_alone_pct"] is not None]
        d["summary"]["mean_increase_over_alone_pct"] = float(np.mean(vals)) if vals else None
        d["stats"] = {k: v for k, v in d["stats"].items() if k != "alone_path_length"}
    return d


def trajectories_csv(res: SimResult) -> str:
    """One row per robot and step: the true position and, where the run kept them, the
    true heading (radians, counter-clockwise from +x: a unicycle turning in place shows
    only there)."""
    buf = _io.StringIO()
    w = csv.writer(buf)
    heads = res.headings
    w.writerow(["step", "t", "robot", "x", "y"] + (["heading"] if heads is not None else []))
    for k, frame in enumerate(res.trajectories):
        t = f"{k * res.scenario.dt:.6g}"
        for i, (x, y) in enumerate(frame):
            w.writerow([k, t, i, f"{x:.6f}", f"{y:.6f}"]
                       + ([f"{heads[k, i]:.6f}"] if heads is not None else []))
    return buf.getvalue()


#: What a panel's "path +x%" is, for a figure's title: Table 8's Sim III figure in the
#: report is over each robot driving alone, and Sim I's in metres (a new user read the
#: figure's +1.17% against the table's 0.48%).
PATH_NOTE = "path: the mean increase over the straight line of the robots that arrived"


def _path(res) -> str:
    sm = res.summary()
    inc = sm["mean_increase_pct"]
    arrived = f"{sm['arrived']}/{sm['robots']} arrived"
    return arrived if inc is None else f"path {inc:+.2f}% ({arrived})"


def _outcome(res) -> str:
    """'success', or what failed ('FAIL: 18 colliding pairs'): a title said only 'FAIL'."""
    if res.success:
        return "success"
    sm = res.summary()
    pairs, hits = sm["collisions"], sm["obstacle_collisions"]
    late, stuck = len(sm["timed_out"] or ()), len(sm["stuck"] or ())
    # what kept robots from home too: "FAIL, 0/8 arrived" did not say the time ran out
    why = [f"{pairs} colliding pair{'s' * (pairs != 1)}" if pairs else "",
           f"{hits} obstacle hit{'s' * (hits != 1)}" if hits else "",
           f"{stuck} stuck" if stuck else "", f"{late} timed out" if late else ""]
    return "FAIL: " + ", ".join(w for w in why if w) if any(why) else "FAIL"  # (k/n arrived)


def panel_title(res) -> str:
    """A run's outcome for a figure's panel: 'success, path +5.63% (12/12 arrived)', or
    what failed."""
    return f"{_outcome(res)}, {_path(res)}"


def write_run(res: SimResult, out, gif: bool = False, timing: Timing | None = None, *,
              video: str | None = None, progress: bool = False) -> list[str]:
    """result.json, trajectories.csv, trajectory.png (and run.mp4 or run.gif: ``video``
    ``"mp4"`` or ``"gif"``; ``gif=True`` is ``video="gif"``), each written atomically;
    returns the names written. ``progress``: the animation's frames on stderr."""
    from ..viz.trajectories import plot_results, save_figure

    out = Path(out)
    write_json(out / "result.json", result_dict(res, timing))
    with atomic_write(out / "trajectories.csv") as fh:
        fh.write(trajectories_csv(res))
    # how the run ended in its title, and large enough to read the robots' numbers (a new
    # user's trial: 647 x 551 px and no outcome, where compare's panels say it)
    title = (f"{res.scenario.name} - {res.planner}, seed {res.seed}, noise {res.noise:g}\n"
             f"{panel_title(res)}")
    note = PATH_NOTE if res.arrived.any() else None  # no path figure without an arrival
    save_figure(plot_results([res], ncols=1, size=8, titles=[title], suptitle=note),
                out / "trajectory.png")
    names = ["result.json", "trajectories.csv", "trajectory.png"]
    video = video or ("gif" if gif else None)
    if video:
        names.append(write_animation(res, out / f"run.{video}", progress=progress).name)
    return names


def write_animation(res: SimResult, path, *, progress: bool = False) -> Path:
    """An animation of ``res`` (``viz.animation.save_animation``, format by the suffix),
    its frames counted on stderr when ``progress``."""
    from ..viz.animation import save_animation
    from .progress import Bar

    path = Path(path)
    frames = min(200, len(res.trajectories))
    with Bar(frames, f"writing {path.name}", progress, unit="frames", delay=0.5) as bar:
        return save_animation(res, path, progress=lambda done, total: bar.update(done))
