"""The compiled conflict tables (``fahpnav.core.game.conflicts``) against the numpy formulas
they replaced, bit for bit: the same booleans on random pairs, on grazing contacts and on
the degenerate cases (no relative motion, zero continuation, equal horizons)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from fahpnav.core import game


def _numpy():
    """benchmarks/numpy_conflicts.py: the numpy formulas the compiled loops replaced."""
    spec = importlib.util.spec_from_file_location(
        "numpy_conflicts", Path(__file__).parents[1] / "benchmarks" / "numpy_conflicts.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


REF = _numpy()
numpy_pair, numpy_clipped = REF.numpy_pair, REF.numpy_clipped


def _case(rng, p=300, a=9, b=7):
    r0 = rng.normal(0, 3, (p, 2))
    di, dj = rng.normal(0, 0.6, (p, a, 2)), rng.normal(0, 0.6, (p, b, 2))
    di[:, 0] = 0.0  # hold: no motion of its own
    dj[:, :2] = di[:, :2]  # the same moves: no relative motion for some pairs
    hi = rng.integers(0, 8, (p, a)).astype(float)
    hj = rng.integers(0, 8, (p, b)).astype(float)
    d = np.abs(rng.normal(2.2, 0.5, p))
    # grazing: the closest approach of the first strategies exactly at d (up to rounding)
    d[:50] = np.hypot(*(r0[:50] + 0.5 * (di[:50, 1] - dj[:50, 2])).T)
    return r0, di, dj, hi, hj, d


@pytest.mark.parametrize("seed", range(6))
def test_compiled_tables_equal_the_numpy_formulas_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    r0, di, dj, hi, hj, d = _case(rng)
    np.testing.assert_array_equal(game.pair_conflicts(r0, di, dj, d), numpy_pair(r0, di, dj, d))
    np.testing.assert_array_equal(game.clipped_conflicts(r0, di, dj, hi, hj, d),
                                  numpy_clipped(r0, di, dj, hi, hj, d))
    scalar = float(d[0])  # one d_min for every pair, as the callers may give it
    np.testing.assert_array_equal(game.clipped_conflicts(r0, di, dj, hi, hj, scalar),
                                  numpy_clipped(r0, di, dj, hi, hj, scalar))
    got = game.clipped_conflicts(r0, di, dj, hi, hj, d)
    assert 0.05 < got.mean() < 0.95  # both answers occur: the comparison means something


def test_empty_inputs_give_empty_tables():
    z = np.zeros((0, 2))
    assert game.pair_conflicts(z, np.zeros((0, 3, 2)), np.zeros((0, 4, 2)), 1.0).shape == \
        (0, 3, 4)
    assert game.clipped_conflicts(z, np.zeros((0, 3, 2)), np.zeros((0, 4, 2)),
                                  np.zeros((0, 3)), np.zeros((0, 4)), 1.0).shape == (0, 3, 4)
