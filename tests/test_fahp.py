"""FAHP engine: reference values (paper, SPEC), hand computations, and properties."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fahpnav.core import ahp as fahp

DIST = fahp.PRESETS["dist"]
SAFETY = fahp.PRESETS["safety"]


def _w(matrix, method, spread=1.0):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fahp.ZeroWeightWarning)
        return fahp.weights(matrix, method, spread)


# ----------------------------------------------------------------- SPEC section 1 references


@pytest.mark.parametrize("matrix, cr", [(DIST, 0.0462), (SAFETY, 0.0930)])
def test_consistency_ratio_of_presets(matrix, cr):
    # SPEC section 1: CR(dist) = 0.0462, CR(safety) = 0.0930 (RC = 0.58 for n = 3, Table 2)
    lam, ci, got = fahp.consistency(fahp.validate_matrix(matrix))
    assert got == pytest.approx(cr, abs=5e-5)
    assert ci == pytest.approx(got * 0.58)
    assert lam > 3


@pytest.mark.parametrize(
    "matrix, method, expected",
    [
        (DIST, "chang", [0.8107, 0.1893, 0.0]),      # SPEC: Chang, d = 1
        (SAFETY, "chang", [0.1614, 0.8386, 0.0]),    # SPEC: Chang, d = 1
        (DIST, "buckley", [0.5654, 0.2656, 0.1690]),  # SPEC: Buckley, d = 1
        (DIST, "crisp", [0.5842, 0.2318, 0.1840]),    # SPEC: principal eigenvector
    ],
)
def test_spec_reference_weights(matrix, method, expected):
    assert np.round(_w(matrix, method).weights, 4).tolist() == pytest.approx(expected, abs=1e-4)


@pytest.mark.parametrize("matrix, hot", [(DIST, 0), (SAFETY, 1)])
def test_chang_is_one_hot_at_half_spread(matrix, hot):
    # SPEC section 1: "with d = 0.5 they are one-hot"
    w = _w(matrix, "chang", 0.5).weights
    assert w[hot] == 1.0 and np.count_nonzero(w) == 1


def test_chang_all_positive_only_for_large_spread():
    # SPEC section 1: all three weights positive only for d > ~1.4
    assert np.all(_w(DIST, "chang", 1.5).weights > 0)
    assert np.any(_w(DIST, "chang", 1.3).weights == 0)


def test_zero_weight_warns_with_own_category():
    with pytest.warns(fahp.ZeroWeightWarning, match="weight of exactly 0"):
        r = fahp.weights(DIST, "chang", 1.0)
    # named, not numbered (it read "objective(s) [3]": a new user's trial)
    assert r.warnings and "give rotation a weight of exactly 0, so it is ignored" in r.warnings[0]


def test_no_warning_when_all_positive():
    with warnings.catch_warnings():
        warnings.simplefilter("error", fahp.ZeroWeightWarning)
        assert fahp.weights(DIST, "buckley", 1.0).warnings == ()


# ----------------------------------------------------------------- hand-worked examples


def test_chang_hand_worked_two_objectives():
    # Hand computation (independent of the code): a 2x2 fuzzy matrix
    #   [[(1,1,1), (1,2,3)], [(1/3,1/2,1), (1,1,1)]]
    # row sums: (2,3,4) and (4/3,3/2,2); totals (l,m,u) = (10/3, 9/2, 6)
    # S1 = (2/6, 3/4.5, 4/(10/3)) = (1/3, 2/3, 6/5)
    # S2 = ((4/3)/6, 1.5/4.5, 2/(10/3)) = (2/9, 1/3, 3/5)
    # V(S1 >= S2) = 1 (m1 > m2);  V(S2 >= S1) = (l1 - u2)/((m2 - u2) - (m1 - l1))
    #            = (1/3 - 3/5)/((1/3 - 3/5) - (2/3 - 1/3)) = (-4/15)/(-4/15 - 5/15) = 4/9
    # W = (1, 4/9)/(13/9) = (9/13, 4/13)
    f = np.array([[[1, 1, 1], [1, 2, 3]], [[1 / 3, 1 / 2, 1], [1, 1, 1]]], dtype=float)
    s = fahp.extent_synthesis(f)
    np.testing.assert_allclose(s, [[1 / 3, 2 / 3, 6 / 5], [2 / 9, 1 / 3, 3 / 5]])
    assert fahp.possibility(s[1], s[0]) == pytest.approx(4 / 9)
    np.testing.assert_allclose(fahp.chang_weights(f), [9 / 13, 4 / 13])


def test_chang_dist_preset_intermediates():
    # RM_dist at d = 1 fuzzified per SPEC (Table 1 clamped):
    #   (1,1,1)        (1,2,3)     (3,4,5)
    #   (1/3,1/2,1)    (1,1,1)     (1,1,2)
    #   (1/5,1/4,1/3)  (1/2,1,1)   (1,1,1)
    # Row sums by hand: (5,7,9), (7/3, 5/2, 4), (17/10, 9/4, 7/3).
    f = fahp.fuzzify(DIST, 1.0)
    np.testing.assert_allclose(f[0, 1], [1, 2, 3])
    np.testing.assert_allclose(f[0, 2], [3, 4, 5])
    np.testing.assert_allclose(f[1, 2], [1, 1, 2])
    np.testing.assert_allclose(f[2, 1], [0.5, 1, 1])
    rows = f.sum(axis=1)
    np.testing.assert_allclose(rows[0], [5, 7, 9])
    np.testing.assert_allclose(rows[1], [1 / 3 + 2, 0.5 + 2, 4])
    np.testing.assert_allclose(rows[2], [0.2 + 1.5, 0.25 + 2, 1 / 3 + 2])
    s = fahp.extent_synthesis(f)
    # Totals (l,m,u) = (9.0333, 11.75, 15.3333); S1 = (5/15.333, 7/11.75, 9/9.0333)
    # = (0.3261, 0.5957, 0.9963); S3 = (1.7/15.333, 2.25/11.75, 2.333/9.0333)
    # = (0.1109, 0.1915, 0.2583). l1 = 0.3261 >= u3 = 0.2583, so V(S3 >= S1) = 0 (eq. 11)
    # and d'(O3) = 0: the rotation weight is exactly zero, the flaw SPEC section 1 names.
    np.testing.assert_allclose(s[0], [0.3261, 0.5957, 0.9963], atol=1e-4)
    np.testing.assert_allclose(s[2], [0.1109, 0.1915, 0.2583], atol=1e-4)
    assert fahp.possibility(s[2], s[0]) == 0.0


def test_buckley_hand_worked_crisp_case():
    # With d = 0 the fuzzy numbers are crisp and Buckley reduces to the row geometric mean.
    a = np.array(DIST)
    g = np.prod(a, axis=1) ** (1 / 3)
    np.testing.assert_allclose(_w(DIST, "buckley", 0.0).weights, g / g.sum())


# ----------------------------------------------------------------- validation


@pytest.mark.parametrize(
    "matrix, match",
    [
        ([[1, 2], [1 / 2, 1], [1, 1]], "square"),
        ([[1, 2], [0.4, 1]], r"cell \(2,1\)"),
        ([[1, 0], [1, 1]], r"cell \(1,2\) must be positive"),
        ([[1, -2], [-0.5, 1]], "must be positive"),
        ([[2, 1], [1, 1]], r"cell \(1,1\) is on the diagonal"),
        ([["a", 1], [1, 1]], "not numeric"),
    ],
)
def test_invalid_matrices(matrix, match):
    with pytest.raises(fahp.FAHPError, match=match):
        fahp.validate_matrix(matrix)


def test_inconsistent_matrix_rejected_with_cr():
    bad = [[1, 9, 1 / 9], [1 / 9, 1, 9], [9, 1 / 9, 1]]  # cyclic preferences
    with pytest.raises(fahp.InconsistentMatrixError, match=r"CR = \d+\.\d+ .*0\.1"):
        fahp.weights(bad)


def test_two_by_two_is_always_consistent():
    r = fahp.weights([[1, 9], [1 / 9, 1]], "crisp")
    assert r.cr == 0.0
    np.testing.assert_allclose(r.weights, [0.9, 0.1])


def test_parse_matrix_fractions_and_decimals():
    m = fahp.parse_matrix("1, 2, 4; 0.5, 1, 1; 1/4, 1, 1")
    np.testing.assert_allclose(m, DIST)
    with pytest.raises(fahp.FAHPError, match=r"cell \(1,2\) is not a number"):
        fahp.parse_matrix("1,__import__('os');1,1")
    with pytest.raises(fahp.FAHPError, match="square"):
        fahp.parse_matrix("1,2;1/2")


def test_negative_spread_rejected():
    with pytest.raises(fahp.FAHPError, match="spread"):
        fahp.weights(DIST, "buckley", -1.0)


def test_unknown_method_rejected():
    with pytest.raises(fahp.FAHPError, match="unknown weighting method 'topsis'"):
        fahp.weights(DIST, "topsis")


# ----------------------------------------------------------------- candidates, choice


def _literal_candidate_weights(scores):
    """Eqs. 16-19 exactly as printed: ratio matrix, column-normalise, row-average."""
    gamma, n = scores.shape
    out = np.empty((gamma, n))
    for i in range(n):
        s = scores[:, i]
        e = s[:, None] / s[None, :]            # eq. 16
        e_norm = e / e.sum(axis=0, keepdims=True)  # eq. 17
        out[:, i] = e_norm.sum(axis=1) / gamma     # eq. 18
    return out                                 # eq. 19 stacks the columns


@settings(max_examples=200, deadline=None)
@given(st.integers(2, 20), st.integers(1, 5), st.integers(0, 2**32 - 1))
def test_closed_form_equals_literal_matrix_procedure(gamma, n, seed):
    rng = np.random.default_rng(seed)
    scores = rng.uniform(0.01, 10.0, size=(gamma, n))
    np.testing.assert_allclose(fahp.candidate_weights(scores),
                               _literal_candidate_weights(scores), rtol=1e-12)


def test_candidate_weights_survive_zero_scores():
    s = np.array([[0.0, 1.0], [0.0, 3.0]])
    w = fahp.candidate_weights(s)
    np.testing.assert_allclose(w, [[0.5, 0.25], [0.5, 0.75]])


def test_choose_argmax_and_tie_break():
    assert fahp.choose([0.1, 0.5, 0.5, 0.2]) == 1  # tie: lowest index
    assert fahp.choose([0.1, 0.5, 0.4], feasible=[True, False, True]) == 2
    assert fahp.choose([0.1, 0.5], feasible=[False, False]) == -1


# ----------------------------------------------------------------- properties


@st.composite
def consistent_matrices(draw, perturb=True):
    """Random near-consistent matrices of size 3-9 on Saaty's scale bounds."""
    n = draw(st.integers(3, 9))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    w = rng.uniform(1.0, 3.0, size=n)
    a = w[:, None] / w[None, :]
    if perturb:
        noise = np.exp(rng.normal(0, 0.05, size=(n, n)))
        a = a * noise
    iu = np.triu_indices(n, 1)
    out = np.ones((n, n))
    out[iu] = a[iu]
    out[(iu[1], iu[0])] = 1 / a[iu]
    return out, w / w.sum()


@settings(max_examples=100, deadline=None)
@given(consistent_matrices(), st.sampled_from(fahp.METHODS), st.floats(0.0, 3.0))
def test_weights_nonnegative_and_sum_to_one(mw, method, spread):
    a, _ = mw
    w = _w(a, method, spread).weights
    assert np.all(w >= 0)
    assert w.sum() == pytest.approx(1.0)


@settings(max_examples=100, deadline=None)
@given(consistent_matrices(perturb=False))
def test_crisp_recovers_consistent_weights(mw):
    a, w = mw
    r = fahp.weights(a, "crisp")
    np.testing.assert_allclose(r.weights, w, rtol=1e-9)
    assert r.cr == pytest.approx(0.0, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(consistent_matrices(), st.floats(0.0, 3.0))
def test_chang_largest_middle_gets_full_possibility(mw, spread):
    a, _ = mw
    s = fahp.extent_synthesis(fahp.fuzzify(a, spread))
    top = int(np.argmax(s[:, 1]))
    d = [min(fahp.possibility(s[i], s[k]) for k in range(len(s)) if k != i)
         for i in range(len(s))]
    assert d[top] == 1.0
    w = fahp.chang_weights(fahp.fuzzify(a, spread))
    assert w[top] == pytest.approx(max(w))


@settings(max_examples=100, deadline=None)
@given(consistent_matrices(), st.floats(0.0, 3.0))
def test_fuzzy_matrix_is_reciprocal_and_ordered(mw, spread):
    a, _ = mw
    f = fahp.fuzzify(a, spread)
    n = len(a)
    for i in range(n):
        for j in range(n):
            lo, m, u = f[i, j]
            assert 0 < lo <= m <= u <= fahp.SCALE_MAX
            np.testing.assert_allclose(f[j, i], [1 / u, 1 / m, 1 / lo], rtol=1e-12)


def test_cells_outside_saaty_scale_rejected():
    with pytest.raises(fahp.FAHPError, match=r"cell \(1,2\) = 12 is outside Saaty's scale"):
        fahp.validate_matrix([[1, 12], [1 / 12, 1]])
