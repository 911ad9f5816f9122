"""Consistency statistics: χ² gates and bounds, NEES and NIS (numpy + scipy's χ² quantiles).

The one home of these in the package (issue 12); ``metrics``, ``association``, the mission and
``viz.plots`` call them. One convention for ``alpha``: it is a **significance level** — the
probability mass left *outside* a band or gate — so ``alpha = 0.05`` gives the 95 % band.
Gates are written with ``prob = 1 − alpha``, the probability a consistent value falls inside.

* NEES ``eᵀ P⁻¹ e`` (needs the truth) and NIS ``νᵀ S⁻¹ ν`` (does not) of a consistent filter
  are χ² with ``dof`` degrees of freedom; their average over N Monte Carlo runs times N is χ²
  with ``N·dof``, which gives the two-sided bounds of :func:`chi2_bounds` (Bar-Shalom, Li &
  Kirubarajan 2001, §5.4).
* A χ² gate (:func:`gate_threshold`) accepts a measurement whose NIS is below the ``prob``
  quantile: a consistent measurement is wrongly rejected with probability ``1 − prob``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_teach.geometry import wrap_angle

__all__ = [
    "gate_threshold",
    "chi2_bounds",
    "quadratic_form_inv",
    "nees",
    "nis",
    "pose_nees",
    "pose_nees_parts",
    "fraction_inside",
]

Array = NDArray[np.float64]


@lru_cache(maxsize=64)
def gate_threshold(prob: float = 0.99, dof: int = 2) -> float:
    """χ² quantile: a consistent NIS of ``dof`` dimensions is below it with probability ``prob``.

    ``prob = 1 − alpha`` (see the module docstring). Cached: the mission and the filters ask for
    the same few gates at every step.

    >>> round(gate_threshold(0.95, 2), 3)
    5.991
    """
    if not 0.0 < prob < 1.0:
        raise ValueError(f"prob: must be in (0, 1), got {prob}")
    if dof < 1:
        raise ValueError(f"dof: must be >= 1, got {dof}")
    return _chi2_ppf(prob, dof)


def _chi2_ppf(p: float, k: float) -> float:
    """The χ² quantile ``scipy.stats.chi2.ppf(p, k)``, computed as it computes it,
    ``2 P⁻¹(k/2, p)`` (the inverse regularised lower incomplete gamma function), without
    importing scipy.stats: that import alone costs a fresh process about 0.4 s, paid by the
    first mission of every notebook, grader and demo (a test holds the two equal)."""
    from scipy.special import gammaincinv

    return float(2.0 * gammaincinv(k / 2, p))


def chi2_bounds(dof: int, n_runs: int = 1, alpha: float = 0.05) -> tuple[float, float]:
    """Two-sided ``1 − alpha`` bounds of the *average* NEES/NIS over ``n_runs`` runs.

    ``n_runs · mean`` is χ² with ``n_runs · dof`` degrees of freedom, so the bounds are
    ``χ²_{α/2}(N·dof) / N`` and ``χ²_{1−α/2}(N·dof) / N``.

    Parameters
    ----------
    dof : dimension of the error (3 for a pose NEES, 2 for a range-bearing NIS)
    n_runs : number of independent runs averaged
    alpha : significance (0.05 → the 95 % band)

    >>> lo, hi = chi2_bounds(3, 50, 0.05)
    >>> round(lo, 2), round(hi, 2)
    (2.36, 3.72)
    """
    if dof < 1 or n_runs < 1:
        raise ValueError(f"dof, n_runs: must be >= 1, got {dof}, {n_runs}")
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha: must be in (0, 1), got {alpha}")
    k = dof * n_runs
    return _chi2_ppf(alpha / 2, k) / n_runs, _chi2_ppf(1 - alpha / 2, k) / n_runs


def quadratic_form_inv(
    v: ArrayLike, M: ArrayLike, *, fn: str = "nees", v_name: str = "err", M_name: str = "P"
) -> float:
    """``vᵀ M⁻¹ v`` for a covariance ``M``, by a Cholesky factor and one triangular solve.

    Parameters
    ----------
    v : (n,) vector; M : (n, n) symmetric positive-definite covariance
    fn, v_name, M_name : the caller's function and argument names, for the error messages

    Raises
    ------
    ValueError
        Naming ``M_name`` (or ``v_name``) when the shapes disagree, an entry is NaN/inf, ``M`` is
        not symmetric, or ``M`` is not positive definite (singular or indefinite): numpy's
        ``LinAlgError`` from inside a solve, or a silent NaN, would say neither which nor why.
    """
    v = np.asarray(v, dtype=float)
    M = np.asarray(M, dtype=float)
    if v.ndim != 1:
        raise ValueError(f"{fn}: {v_name} must be a 1-D vector, got shape {v.shape}")
    n = v.shape[0]
    if M.shape != (n, n):
        raise ValueError(
            f"{fn}: {M_name} must have shape {(n, n)} for {v_name} of length {n}, got {M.shape}"
        )
    if not np.isfinite(v).all():
        raise ValueError(f"{fn}: {v_name} has NaN/inf: {v.tolist()}")
    if not np.isfinite(M).all():
        raise ValueError(f"{fn}: {M_name} has NaN/inf entries")
    scale = float(np.abs(M).max()) if n else 0.0
    if not np.allclose(M, M.T, rtol=1e-9, atol=1e-12 * scale):
        raise ValueError(
            f"{fn}: {M_name} is not symmetric (max |{M_name} - {M_name}ᵀ| ="
            f" {float(np.abs(M - M.T).max()):.3g})"
        )
    try:
        L = np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        eig = np.linalg.eigvalsh(M)
        raise ValueError(
            f"{fn}: {M_name} is not positive definite (singular or indefinite): smallest"
            f" eigenvalue {float(eig[0]):.3g}"
        ) from None
    from scipy.linalg import solve_triangular

    w = solve_triangular(L, v, lower=True, check_finite=False)
    return float(w @ w)


def nees(err: ArrayLike, P: ArrayLike) -> float:
    """Normalised estimation error squared ``eᵀ P⁻¹ e``. Wrap angle errors first.

    Raises
    ------
    ValueError
        If ``P`` is singular, indefinite, non-symmetric, non-finite or of the wrong shape, or
        ``err`` is not a finite 1-D vector (see :func:`quadratic_form_inv`).
    """
    return quadratic_form_inv(err, P, fn="nees", v_name="err", M_name="P")


def nis(nu: ArrayLike, S: ArrayLike) -> float:
    """Normalised innovation squared ``νᵀ S⁻¹ ν``; ValueError naming ``S`` as :func:`nees`."""
    return quadratic_form_inv(nu, S, fn="nis", v_name="nu", M_name="S")


def pose_nees(err: ArrayLike, cov: ArrayLike) -> Array:
    """NEES of N pose errors at once, the heading error wrapped (the mission's per-step NEES).

    Parameters
    ----------
    err : (N, 3) true minus estimated poses ``[dx, dy, dθ]`` (m, m, rad) in W
    cov : (N, 3, 3) the estimated pose covariances

    Returns
    -------
    (N,) ``eᵢᵀ Pᵢ⁻¹ eᵢ``; a consistent filter's values are χ²(3).

    Raises
    ------
    ValueError
        naming ``err`` or ``cov`` on a shape mismatch, NaN/inf, or a covariance that is not
        positive definite (with the index of the first bad one).
    """
    w = _whitened_pose_errors(err, cov, (0, 1, 2), "pose_nees")
    return np.einsum("ni,ni->n", w, w)


def pose_nees_parts(err: ArrayLike, cov: ArrayLike) -> tuple[Array, Array]:
    """:func:`pose_nees` split into the heading's part and the position's given the heading.

    ``eᵀ P⁻¹ e = e_θ² / P_θθ + (e_p − m)ᵀ C⁻¹ (e_p − m)``, with ``m = P_pθ e_θ / P_θθ`` and
    ``C = P_pp − P_pθ P_θp / P_θθ`` (the position's error and covariance conditioned on the
    heading's): χ²(1) and χ²(2) for a consistent filter. In SLAM the second is where the
    linearised lever from a landmark (a heading error moves the position along a line, where the
    truth moves it on an arc) shows: the pose NEES of an over-confident run says which part
    is over-confident.

    Parameters and errors as :func:`pose_nees`.

    Returns
    -------
    heading (N,), position given heading (N,): they add up to :func:`pose_nees`.
    """
    w = _whitened_pose_errors(err, cov, (2, 0, 1), "pose_nees_parts")
    return w[:, 0] ** 2, w[:, 1] ** 2 + w[:, 2] ** 2


def _whitened_pose_errors(err: ArrayLike, cov: ArrayLike, order: tuple, fn: str) -> Array:
    """``L⁻¹ e`` (N, 3) for the components in ``order``, ``L`` the Cholesky factor of the
    covariance in that order (its first component is whitened alone, the later ones given
    the earlier ones); the checks of :func:`pose_nees`, named after ``fn``."""
    e = np.array(err, dtype=float)
    C = np.asarray(cov, dtype=float)
    if e.ndim != 2 or e.shape[1] != 3:
        raise ValueError(f"{fn}: err must have shape (N, 3), got {e.shape}")
    if C.shape != (e.shape[0], 3, 3):
        raise ValueError(f"{fn}: cov must have shape ({e.shape[0]}, 3, 3), got {C.shape}")
    if not (np.isfinite(e).all() and np.isfinite(C).all()):
        raise ValueError(f"{fn}: err or cov has NaN/inf entries")
    e[:, 2] = wrap_angle(e[:, 2])
    if order != (0, 1, 2):
        idx = list(order)
        e, C = e[:, idx], C[:, idx][:, :, idx]
    try:
        L = np.linalg.cholesky(C)
    except np.linalg.LinAlgError:
        bad = next(i for i in range(len(C)) if np.linalg.eigvalsh(C[i])[0] <= 0.0)
        raise ValueError(f"{fn}: cov[{bad}] is not positive definite") from None
    return np.linalg.solve(L, e[..., None])[..., 0]


def fraction_inside(values: ArrayLike, lo: float, hi: float) -> float:
    """Fraction of the (T,) values inside ``[lo, hi]`` (e.g. average NEES per time step)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        raise ValueError("values: empty")
    return float(np.mean((v >= lo) & (v <= hi)))
