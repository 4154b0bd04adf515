"""The compiled conflict tables (``fahpnav.core.game.conflicts``) against the numpy formulas
they replaced, bit for bit: the same booleans on random pairs, on grazing contacts and on
the degenerate cases (no relative motion, zero continuation, equal horizons)."""

import numpy as np
import pytest
from benchmark_module import load

from fahpnav.core import game

REF = load("numpy_conflicts")  # the numpy formulas the compiled loops replaced
numpy_pair, numpy_clipped = REF.numpy_pair, REF.numpy_clipped


def _closest(r0, di, dj):
    """Each pair's closest approach for its strategies (1, 2), by the numpy formula."""
    vx, vy = di[:, 1, 0] - dj[:, 2, 0], di[:, 1, 1] - dj[:, 2, 1]
    vv = vx * vx + vy * vy
    t = np.clip(np.where(vv > 0, -(vx * r0[:, 0] + vy * r0[:, 1]) / vv, 0.0), 0.0, 1.0)
    return np.sqrt((r0[:, 0] + t * vx) ** 2 + (r0[:, 1] + t * vy) ** 2)


def _case(rng, p=300, a=9, b=7):
    r0 = rng.normal(0, 3, (p, 2))
    di, dj = rng.normal(0, 0.6, (p, a, 2)), rng.normal(0, 0.6, (p, b, 2))
    di[:, 0] = 0.0  # hold: no motion of its own
    dj[:, :2] = di[:, :2]  # the same moves: no relative motion for some pairs
    hi = rng.integers(0, 8, (p, a)).astype(float)
    hj = rng.integers(0, 8, (p, b)).astype(float)
    d = np.abs(rng.normal(2.2, 0.5, p))
    # grazing: d at the closest approach of strategies (1, 2), and the floats either side
    c = _closest(r0, di, dj)
    d[:50], d[50:100], d[100:150] = c[:50], np.nextafter(c[50:100], np.inf), \
        np.nextafter(c[100:150], -np.inf)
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


def test_special_values_give_numpys_answers():
    """NaN (propagated as np.minimum does, never read as clear), infinities and signed
    zeros in every input."""
    rng = np.random.default_rng(7)
    special = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 1e-300, 2.0])
    for _ in range(200):
        r0, di, dj, hi, hj, d = _case(rng, p=20, a=4, b=3)
        for x in (r0, di, dj, hi, hj, d):
            flat = x.reshape(-1)
            k = rng.integers(0, len(flat), 3)
            flat[k] = rng.choice(special, 3)
        with np.errstate(invalid="ignore", over="ignore"):
            ref_pair, ref_clip = numpy_pair(r0, di, dj, d), numpy_clipped(r0, di, dj, hi, hj, d)
        np.testing.assert_array_equal(game.pair_conflicts(r0, di, dj, d), ref_pair)
        np.testing.assert_array_equal(game.clipped_conflicts(r0, di, dj, hi, hj, d), ref_clip)


def test_shapes_broadcast_as_numpy_does_or_raise():
    rng = np.random.default_rng(3)
    r0, di, dj, hi, hj, d = _case(rng, p=5, a=4, b=3)
    # one pair's offset for all, one robot's moves for all, horizons (P, 1)
    args = (r0[:1], di, dj[:1], hi[:, :1], hj, d)
    np.testing.assert_array_equal(game.clipped_conflicts(*args), numpy_clipped(*args))
    np.testing.assert_array_equal(game.pair_conflicts(r0[:1], di, dj[:1], d),
                                  numpy_pair(r0[:1], di, dj[:1], d))
    with pytest.raises(ValueError):  # 5 pairs against 3: no table from memory past the end
        game.clipped_conflicts(r0, di, dj[:3], hi, hj[:3], d)
    with pytest.raises(ValueError):
        game.pair_conflicts(r0, di, dj[:3], d)
