"""The public Python API (`import fahpnav`): names, determinism, defaults, the README."""

import importlib.metadata
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fahpnav
from fahpnav.io.scenarios import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_version_matches_the_installed_distribution():
    assert fahpnav.__version__ == importlib.metadata.version("fahpnav")


def _imported(code: str, modules: list[str]) -> list[str]:
    """Of ``modules``, those a fresh interpreter has imported after running ``code``."""
    probe = f"{code}; import sys; print([m for m in {modules!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return eval(out.stdout)  # noqa: S307 - our own probe's list of names


def test_import_fahpnav_does_not_import_matplotlib():
    assert _imported("import fahpnav", ["matplotlib"]) == []


def test_light_imports_leave_the_simulators_dependencies_for_first_use():
    # `fahpnav --help`, `weights` and a mistyped option answer without numba and
    # scipy.spatial (1.2 s of imports, docs/benchmarks.md "Start-up"); the lazy names of
    # the package still resolve, and then they are imported
    heavy = ["numba", "scipy.spatial", "fahpnav.sim.engine"]
    assert _imported("import fahpnav, fahpnav.sim, fahpnav.cli", heavy) == []
    assert _imported("import fahpnav.cli; fahpnav.cli.build_parser()", heavy) == []
    assert _imported("from fahpnav import Simulation", heavy) == heavy
    assert _imported("from fahpnav.sim import Scenario", heavy[:2]) == heavy[:2]


def test_the_package_docstring_example_runs_as_written():
    # it printed 2.52 for a long time after the planner's sim2-4 had become 0.91 (nothing
    # ran it; a review found it)
    import doctest

    assert doctest.testmod(fahpnav).failed == 0


def test_lazy_names_are_the_modules_own_and_unknown_ones_raise():
    from fahpnav.experiments.run import run
    from fahpnav.sim import engine

    assert fahpnav.run is run and fahpnav.sim.Simulation is engine.Simulation
    assert set(fahpnav.__all__) | {"__version__", "__name__", "core"} <= set(dir(fahpnav))
    with pytest.raises(AttributeError, match="has no attribute 'nope'"):
        _ = fahpnav.nope


def test_every_public_name_has_a_docstring():
    for name in fahpnav.__all__:
        obj = getattr(fahpnav, name)
        if callable(obj) or isinstance(obj, type):
            assert (obj.__doc__ or "").strip(), name


def test_weights_accepts_a_preset_a_text_matrix_and_an_array():
    # SPEC section 1: crisp AHP of RM_dist -> [0.5842, 0.2318, 0.1840], CR 0.0462
    a = fahpnav.weights("dist")
    b = fahpnav.weights("1,2,4;1/2,1,1;1/4,1,1")
    c = fahpnav.weights(np.array(fahpnav.PRESETS["dist"]))
    for w in (a, b, c):
        np.testing.assert_allclose(w.weights, [0.5842, 0.2318, 0.1840], atol=5e-5)
        assert w.cr == pytest.approx(0.0462, abs=5e-5)
    # SPEC: Buckley with d = 1 -> [0.5654, 0.2656, 0.1690]
    np.testing.assert_allclose(fahpnav.weights("dist", method="buckley").weights,
                               [0.5654, 0.2656, 0.1690], atol=5e-5)
    with pytest.raises(ValueError, match="unknown preset 'distance'"):
        fahpnav.weights("distance")


def test_run_is_deterministic_by_default():
    a, b = fahpnav.run("sim2-4"), fahpnav.run("sim2-4")
    np.testing.assert_array_equal(a.trajectories, b.trajectories)
    assert a.seed == 0 and a.noise == 0.03  # the scenario's noise, seed 0


def test_run_overrides_and_their_errors():
    exact = fahpnav.run("sim2-4", noise=0.0)
    assert exact.noise == 0.0 and exact.success
    with pytest.raises(ValueError, match="did you mean 'noise'"):
        fahpnav.run("sim2-4", nois=0.0)
    # the noise a file, --noise and --set refuse is refused from Python too (it ran -1 as
    # the exact run, and recorded noise -1)
    for bad in (-1.0, 0.6):
        with pytest.raises(ValueError, match=r"noise: expected a number in \[0, 0.5\]"):
            fahpnav.run("sim2-4", noise=bad)
    with pytest.raises(ValueError, match="noise: must be finite, got nan"):
        fahpnav.run("sim2-4", noise=float("nan"))


def test_a_scenario_made_in_python_runs_like_the_same_one_from_yaml():
    s = fahpnav.Scenario(
        name="sim2-2", world=fahpnav.World((0, 0, 760, 620)), noise=0.03,
        robots=(fahpnav.RobotSpec((70, 140), (690, 140), 20),
                fahpnav.RobotSpec((690, 140), (70, 140), 20)))
    y = load_scenario("sim2-2")
    assert s.to_dict() == y.to_dict() | {"description": ""}  # every default filled
    a, b = fahpnav.run(s, seed=4), fahpnav.run(y, seed=4)
    np.testing.assert_array_equal(a.trajectories, b.trajectories)
    assert a.steps > 0 and a.arrived.all()


def test_every_planner_at_the_same_seed_sees_the_same_noise():
    """Common random numbers: the position and range noise of cycle k is the same for every
    planner at seed s, whatever the planner does (and whatever it draws itself)."""
    seen = {}

    class Spy:
        def __init__(self, inner):
            self.inner, self.name, self.stats, self.noise = inner, inner.name, {}, []

        def reset(self, scenario):
            self.inner.reset(scenario)

        def plan(self, state, rng):
            self.noise.append((state.est - state.true, state.range_noise.copy()))
            return self.inner.plan(state, rng)

    for name in ("fahp-cgt", "orca", "fahp"):
        spy = Spy(fahpnav.make_planner(name))
        fahpnav.Simulation(load_scenario("sim2-8"), spy).run(seed=7)
        seen[name] = spy.noise
    k = min(len(v) for v in seen.values())
    assert k > 20
    for name in ("orca", "fahp"):
        for (pa, ra), (pb, rb) in zip(seen["fahp-cgt"][:k], seen[name][:k], strict=True):
            np.testing.assert_allclose(pa, pb, rtol=0, atol=1e-9)  # (p + e) - p: rounding
            np.testing.assert_array_equal(ra, rb)


def _readme_python_blocks():
    text = (ROOT / "README.md").read_text()
    section = text.split("## From Python", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


@pytest.mark.parametrize("k", range(2))
def test_the_readme_from_python_examples_run(k, capsys):
    blocks = _readme_python_blocks()
    assert len(blocks) == 2
    if k == 1:
        pytest.importorskip("pettingzoo")
    namespace: dict = {}
    exec(compile(blocks[k], f"README.md block {k}", "exec"), namespace)
    if k == 0:
        assert namespace["res"].success and namespace["sim"].result().arrived.all()
        np.testing.assert_allclose(namespace["w"].weights, [0.5654, 0.2656, 0.1690],
                                   atol=5e-5)
    else:
        assert namespace["frame"].ndim == 3
