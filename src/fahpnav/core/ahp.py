"""The decision engine: (fuzzy) Analytic Hierarchy Process, pure numpy.

Implements section 3 of Kim et al., "A Fuzzy Analytic Hierarchy Process and Cooperative
Game Theory Combined Multiple Mobile Robot Navigation Algorithm", Sensors 2020, 20(10), 2827
(equation numbers below are the paper's), and the two alternatives that SPEC section 1 asks
for because Chang's extent analysis, the paper's method, gives zero weights:

* ``chang``   -- Chang (1996) extent analysis, eqs. 6-15, implemented faithfully.
* ``buckley`` -- Buckley (1985) geometric-mean fuzzy AHP, centroid defuzzified.
* ``crisp``   -- Saaty's AHP: principal right eigenvector of the crisp matrix.

Objective order everywhere: (distance to target, collision safety, rotation to target).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .errors import InputError

__all__ = [
    "OBJECTIVE_NAMES",
    "METHODS",
    "PRESETS",
    "RANDOM_CONSISTENCY",
    "CR_LIMIT",
    "FAHPError",
    "InconsistentMatrixError",
    "ZeroWeightWarning",
    "WeightResult",
    "validate_matrix",
    "parse_matrix",
    "as_matrix",
    "consistency",
    "fuzzify",
    "extent_synthesis",
    "possibility",
    "chang_weights",
    "buckley_weights",
    "crisp_weights",
    "weights",
    "candidate_weights",
    "choose",
]

METHODS = ("chang", "buckley", "crisp")

#: FAHP's three objectives, in the order of the preference matrices (the paper's).
OBJECTIVE_NAMES = ("distance to target", "collision safety", "rotation")

#: The paper's two preference matrices (section 5.1), objectives ordered
#: (distance to target, collision safety, rotation to target).
PRESETS: dict[str, tuple[tuple[float, ...], ...]] = {
    "dist": ((1.0, 2.0, 4.0), (1 / 2, 1.0, 1.0), (1 / 4, 1.0, 1.0)),
    "safety": ((1.0, 1 / 4, 2.0), (4.0, 1.0, 3.0), (1 / 2, 1 / 3, 1.0)),
}

#: Saaty's random consistency index RC by matrix size: the paper's Table 2 (after Saaty
#: 1980). Sizes 1 and 2 are always consistent, so they need no entry.
RANDOM_CONSISTENCY: dict[int, float] = {
    3: 0.58, 4: 0.90, 5: 1.12, 6: 1.24, 7: 1.32, 8: 1.41, 9: 1.45,
}

#: Saaty's acceptance limit: the paper accepts a matrix only if CR < 0.1 (section 3, step 2).
CR_LIMIT = 0.1

#: Saaty's scale runs 1/9..9; a fuzzified judgement is clamped to it (Table 1 caps 9 at 9).
SCALE_MAX = 9.0

#: a_ij * a_ji may differ from 1 by this much, so that a user may type 0.333 for 1/3; the
#: matrix is then made exactly reciprocal from its upper triangle.
RECIPROCAL_RTOL = 1e-3

#: Scores within this of the best are ties (floating-point noise, not preference).
TIE_TOL = 1e-12


class FAHPError(InputError):
    """A preference matrix or parameter that cannot be used; the message names the problem."""


class InconsistentMatrixError(FAHPError):
    """The consistency ratio is not below ``CR_LIMIT``."""

    def __init__(self, cr: float):
        self.cr = cr
        super().__init__(
            f"preference matrix is inconsistent: CR = {cr:.4f} is not below the limit "
            f"{CR_LIMIT} (Saaty); revise the judgements"
        )


class ZeroWeightWarning(UserWarning):
    """A method gave an objective weight of exactly zero: that objective is ignored."""


@dataclass(frozen=True)
class WeightResult:
    """Objective weights of a preference matrix and its consistency figures."""

    weights: np.ndarray
    lambda_max: float
    ci: float
    cr: float
    method: str
    spread: float
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        return {
            "weights": [float(w) for w in self.weights],
            "lambda_max": self.lambda_max,
            "ci": self.ci,
            "cr": self.cr,
            "method": self.method,
            "spread": self.spread,
            "warnings": list(self.warnings),
        }


# --------------------------------------------------------------------------- matrices


def _cell(i: int, j: int) -> str:
    return f"cell ({i + 1},{j + 1})"


def validate_matrix(matrix) -> np.ndarray:
    """Check a pairwise-comparison matrix (eq. 2-3) and return it exactly reciprocal.

    Requires a square matrix of finite positive numbers with a unit diagonal and
    a_ji = 1/a_ij (to ``RECIPROCAL_RTOL``). Cells are named 1-based, row first.
    """
    try:
        a = np.array(matrix, dtype=float)
    except (TypeError, ValueError) as exc:
        raise FAHPError(f"preference matrix is not numeric: {exc}") from None
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise FAHPError(f"preference matrix must be square, got shape {a.shape}")
    n = a.shape[0]
    if n > max(RANDOM_CONSISTENCY):
        raise FAHPError(
            f"preference matrix has {n} objectives; Saaty's consistency table covers at most "
            f"{max(RANDOM_CONSISTENCY)}"
        )
    for i in range(n):
        for j in range(n):
            v = a[i, j]
            if not np.isfinite(v) or v <= 0:
                raise FAHPError(f"preference matrix {_cell(i, j)} must be positive, got {v:g}")
            if not 1 / SCALE_MAX - RECIPROCAL_RTOL <= v <= SCALE_MAX + RECIPROCAL_RTOL:
                raise FAHPError(f"preference matrix {_cell(i, j)} = {v:g} is outside Saaty's "
                                f"scale 1/9..9")
    for i in range(n):
        if not np.isclose(a[i, i], 1.0, rtol=0, atol=RECIPROCAL_RTOL):
            raise FAHPError(f"preference matrix {_cell(i, i)} is on the diagonal and must be 1, "
                            f"got {a[i, i]:g}")
    for i in range(n):
        for j in range(i + 1, n):
            if abs(a[i, j] * a[j, i] - 1.0) > RECIPROCAL_RTOL:
                raise FAHPError(
                    f"preference matrix is not reciprocal: {_cell(j, i)} = {a[j, i]:g} "
                    f"should be 1/{a[i, j]:g} = {1 / a[i, j]:.4g}"
                )
    exact = np.ones((n, n))
    iu = np.triu_indices(n, 1)
    exact[iu] = a[iu]
    exact[(iu[1], iu[0])] = 1.0 / a[iu]
    return exact


def parse_matrix(text: str) -> np.ndarray:
    """Parse ``"1,2,4;1/2,1,1;1/4,1,1"`` (rows by ``;``, cells by ``,``) without eval.

    Cells may be decimals or fractions. The result is validated by ``validate_matrix``.
    """
    rows = [r for r in text.strip().split(";")]
    cells: list[list[float]] = []
    for i, row in enumerate(rows):
        parts = [p.strip() for p in row.split(",")]
        parsed = []
        for j, p in enumerate(parts):
            try:
                value = Fraction(p)
            except (ValueError, ZeroDivisionError):
                raise FAHPError(f"preference matrix {_cell(i, j)} is not a number: {p!r}") from None
            parsed.append(float(value))
        cells.append(parsed)
    widths = {len(r) for r in cells}
    if len(widths) != 1 or widths.pop() != len(cells):
        raise FAHPError(
            f"preference matrix must be square: rows have {[len(r) for r in cells]} cells "
            f"for {len(cells)} rows"
        )
    return validate_matrix(cells)


def consistency(matrix) -> tuple[float, float, float]:
    """(lambda_max, CI, CR) of a reciprocal matrix (eqs. 4-5, Table 2).

    lambda_max is the largest real eigenvalue; sizes 1 and 2 are always consistent (CR 0).
    """
    a = np.asarray(matrix, dtype=float)
    n = a.shape[0]
    eig = np.linalg.eigvals(a)
    lam = float(np.max(eig.real[np.abs(eig.imag) < 1e-9])) if n > 1 else 1.0
    if n <= 2:
        return float(n), 0.0, 0.0
    ci = (lam - n) / (n - 1)
    return lam, ci, ci / RANDOM_CONSISTENCY[n]


# --------------------------------------------------------------------------- fuzzy


def fuzzify(matrix, spread: float = 1.0) -> np.ndarray:
    """Triangular fuzzy matrix (n, n, 3) of (l, m, u) per Table 1 / eq. 6, exactly reciprocal.

    A judgement a > 1 becomes (max(a-d, 1), a, min(a+d, 9)); a < 1 is the reciprocal
    (1/u, 1/m, 1/l) of the fuzzified 1/a, so no bound ever goes negative (eq. 6 as printed
    forms a-d for any a). Equal importance off the diagonal is (1, 1, 1+d) above the
    diagonal and its reciprocal (1/(1+d), 1, 1) below; the diagonal is (1, 1, 1).
    """
    if not np.isfinite(spread) or spread < 0:
        raise FAHPError(f"fuzzy spread must be a number >= 0, got {spread:g}")
    a = validate_matrix(matrix)
    n = a.shape[0]
    f = np.ones((n, n, 3))

    def up(x: float) -> tuple[float, float, float]:  # x >= 1
        if x == 1.0:
            return 1.0, 1.0, 1.0 + spread
        return max(x - spread, 1.0), x, min(x + spread, SCALE_MAX)

    def recip(t: tuple[float, float, float]) -> tuple[float, float, float]:
        return 1.0 / t[2], 1.0 / t[1], 1.0 / t[0]

    for i in range(n):
        for j in range(i + 1, n):
            if a[i, j] >= 1.0:
                t = up(a[i, j])
            else:
                t = recip(up(1.0 / a[i, j]))
            f[i, j] = t
            f[j, i] = recip(t)
    return f


def extent_synthesis(fuzzy: np.ndarray) -> np.ndarray:
    """Chang's fuzzy synthetic extents S_i (eqs. 7-9), shape (n, 3) of (l, m, u)."""
    row = fuzzy.sum(axis=1)  # (n, 3): sums of l, m, u along each row
    total = row.sum(axis=0)  # (3,)
    return np.stack([row[:, 0] / total[2], row[:, 1] / total[1], row[:, 2] / total[0]], axis=1)


def possibility(m2, m1) -> float:
    """Degree of possibility V(M2 >= M1) of triangular numbers (eq. 11)."""
    l1, mid1, u1 = m1
    l2, mid2, u2 = m2
    if mid2 >= mid1:
        return 1.0
    if l1 >= u2:
        return 0.0
    return float((l1 - u2) / ((mid2 - u2) - (mid1 - l1)))


def chang_weights(fuzzy: np.ndarray) -> np.ndarray:
    """Chang's extent analysis weights (eqs. 12-15): d'(O_i) = min_k V(S_i >= S_k), normalised.

    Known flaw (Wang, Luo & Hua 2008): weights can be exactly 0 for objectives that clearly
    matter, so the result does not represent relative importance. Kept for fidelity.
    """
    s = extent_synthesis(fuzzy)
    n = s.shape[0]
    d = np.array([min((possibility(s[i], s[k]) for k in range(n) if k != i), default=1.0)
                  for i in range(n)])
    return d / d.sum()


def buckley_weights(fuzzy: np.ndarray) -> np.ndarray:
    """Buckley's geometric-mean fuzzy weights, centroid-defuzzified and normalised.

    r_i = (prod_j a_ij)^(1/n) per bound; w_i = r_i (x) (sum_k r_k)^-1 = (r_l/sum r_u,
    r_m/sum r_m, r_u/sum r_l); crisp weight = (l+m+u)/3, normalised to sum 1.
    """
    r = np.exp(np.log(fuzzy).mean(axis=1))  # (n, 3)
    tot = r.sum(axis=0)
    w = np.stack([r[:, 0] / tot[2], r[:, 1] / tot[1], r[:, 2] / tot[0]], axis=1)
    c = w.mean(axis=1)
    return c / c.sum()


def crisp_weights(matrix) -> np.ndarray:
    """Saaty's AHP: the principal right eigenvector, normalised to sum 1."""
    a = np.asarray(matrix, dtype=float)
    vals, vecs = np.linalg.eig(a)
    k = int(np.argmax(vals.real))
    v = np.abs(vecs[:, k].real)
    return v / v.sum()


def as_matrix(spec) -> np.ndarray:
    """A preference matrix from a preset name (``"dist"``), rows as text
    (``"1,2,4;1/2,1,1;1/4,1,1"``) or an array-like, validated (``validate_matrix``)."""
    if isinstance(spec, str):
        if spec in PRESETS:
            return validate_matrix(PRESETS[spec])
        if ";" not in spec and "," not in spec:
            raise FAHPError(f"unknown preset {spec!r}; use one of {', '.join(PRESETS)} or a "
                            f"matrix such as '1,2,4;1/2,1,1;1/4,1,1'")
        return parse_matrix(spec)
    return validate_matrix(spec)


def weights(matrix, method: str = "crisp", spread: float = 1.0, *,
            check_consistency: bool = True) -> WeightResult:
    """Objective weights W_obj of a preference matrix (eqs. 2-15).

    ``matrix``: a preset name, rows as text or an array-like (``as_matrix``). Validates the
    matrix, rejects CR >= 0.1 (``InconsistentMatrixError``), then applies ``method``
    (``chang``, ``buckley`` or ``crisp``) with fuzzy spread ``spread``. Emits
    ``ZeroWeightWarning`` (and lists it in ``.warnings``) if any weight is 0.
    """
    if method not in METHODS:
        raise FAHPError(f"unknown weighting method {method!r}; choose one of {', '.join(METHODS)}")
    if not np.isfinite(spread) or spread < 0:
        raise FAHPError(f"fuzzy spread must be a number >= 0, got {spread:g}")
    a = as_matrix(matrix)
    lam, ci, cr = consistency(a)
    if check_consistency and cr >= CR_LIMIT:
        raise InconsistentMatrixError(cr)
    if method == "crisp":
        w = crisp_weights(a)
    elif method == "chang":
        w = chang_weights(fuzzify(a, spread))
    else:
        w = buckley_weights(fuzzify(a, spread))
    notes = []
    # FAHP's three objectives by name (the paper's order); other sizes by number
    names = OBJECTIVE_NAMES if len(w) == len(OBJECTIVE_NAMES) else None
    zero = [names[i] if names else f"objective {i + 1}" for i in range(len(w)) if w[i] <= 0.0]
    if zero:
        msg = (f"{method} weights give {', '.join(zero)} a weight of exactly 0, so "
               f"{'it is' if len(zero) == 1 else 'they are'} "
               f"ignored (a known flaw of Chang's extent analysis; try --method buckley or a "
               f"larger --spread)")
        notes.append(msg)
        warnings.warn(msg, ZeroWeightWarning, stacklevel=2)
    return WeightResult(w, lam, ci, cr, method, float(spread), tuple(notes))


# --------------------------------------------------------------------------- candidates


def candidate_weights(scores) -> np.ndarray:
    """W_candi of eqs. 16-19 in closed form: each objective column divided by its sum.

    For the ratio matrix E_lm = s_l/s_m, normalising columns then averaging rows gives
    exactly s/sum(s) (O(gamma) instead of O(gamma^2)). ``scores`` has shape (..., gamma, n)
    of non-negative benefits. A column that is all zero tells the candidates apart in no way
    and gets equal weights 1/gamma (the ratio matrix is then undefined).
    """
    s = np.asarray(scores, dtype=float)
    tot = s.sum(axis=-2, keepdims=True)
    gamma = s.shape[-2]
    safe = np.where(tot > 0, tot, 1.0)
    return np.where(tot > 0, s / safe, 1.0 / gamma)


def choose(total, feasible=None) -> int:
    """Eq. 20: index of the best candidate; ties (within ``TIE_TOL``) go to the lowest index.

    ``total`` is W_candi x W_obj (gamma,); infeasible candidates never win. Returns -1 if
    no candidate is feasible.
    """
    t = np.asarray(total, dtype=float)
    if feasible is not None:
        t = np.where(np.asarray(feasible, dtype=bool), t, -np.inf)
    if t.size == 0 or not np.isfinite(t.max()):
        return -1
    return int(np.flatnonzero(t >= t.max() - TIE_TOL)[0])
