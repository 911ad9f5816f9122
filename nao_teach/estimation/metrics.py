"""Accuracy and consistency metrics: ATE, landmark RMSE, NEES/NIS with χ² bounds (numpy + scipy).

* ATE (absolute trajectory error): RMS of the position error, raw or after the rigid 2-D
  alignment (rotation + translation, no scale) that best maps the estimate onto the truth
  (Umeyama 1991). SLAM fixes its world frame only up to such a transform, so the aligned figure
  is the fair one for SLAM; localisation on a known map uses the raw one.
* NEES ``eᵀ P⁻¹ e`` (needs the truth) and NIS ``νᵀ S⁻¹ ν`` (does not): for a consistent filter,
  their average over N Monte Carlo runs times N is χ² with N·dof degrees of freedom, which gives
  the two-sided bounds of :func:`chi2_bounds` (Bar-Shalom, Li & Kirubarajan 2001, §5.4).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "align_umeyama_2d",
    "apply_alignment",
    "ate_rmse",
    "landmark_rmse",
    "nees",
    "nis",
    "quadratic_form_inv",
    "chi2_bounds",
    "fraction_inside",
    "monte_carlo",
]

Array = NDArray[np.float64]


def _points(a: ArrayLike, name: str) -> Array:
    a = np.asarray(a, dtype=float)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ValueError(f"{name}: expected shape (N, 2) or (N, 3), got {a.shape}")
    if not np.all(np.isfinite(a[:, :2])):
        raise ValueError(f"{name}: contains NaN or inf")
    return a[:, :2]


def align_umeyama_2d(src: ArrayLike, dst: ArrayLike) -> tuple[Array, Array]:
    """Rigid transform (no scale) minimising ``Σ ‖dst_i − (R src_i + t)‖²`` (Umeyama 1991).

    Parameters
    ----------
    src, dst : (N, 2) corresponding points (N ≥ 2), or (N, 3) poses (θ ignored)

    Returns
    -------
    R : (2, 2) rotation (det +1); t : (2,) so that ``dst ≈ src @ R.T + t``
    """
    s = _points(src, "src")
    d = _points(dst, "dst")
    if s.shape != d.shape:
        raise ValueError(f"src, dst: shapes differ: {s.shape} vs {d.shape}")
    if s.shape[0] < 2:
        raise ValueError("src: need at least 2 points to align")
    ms, md = s.mean(axis=0), d.mean(axis=0)
    C = (d - md).T @ (s - ms) / s.shape[0]
    U, _, Vt = np.linalg.svd(C)
    D = np.diag([1.0, np.sign(np.linalg.det(U @ Vt)) or 1.0])  # no reflection
    R = U @ D @ Vt
    return R, md - R @ ms


def apply_alignment(R: ArrayLike, t: ArrayLike, pts: ArrayLike) -> Array:
    """``pts @ R.T + t`` for (N, 2) points; for (N, 3) poses θ is rotated too (wrapped)."""
    pts = np.asarray(pts, dtype=float)
    R = np.asarray(R, dtype=float)
    out = pts.copy()
    out[..., :2] = pts[..., :2] @ R.T + t
    if pts.shape[-1] == 3:
        dth = np.arctan2(R[1, 0], R[0, 0])
        out[..., 2] = (pts[..., 2] + dth + np.pi) % (2 * np.pi) - np.pi
    return out


def ate_rmse(est: ArrayLike, gt: ArrayLike, align: bool = False) -> float:
    """Absolute trajectory error: RMS position error (m) over N matched samples.

    Parameters
    ----------
    est, gt : (N, 2) or (N, 3) estimated and true positions/poses at the same times
    align : first align ``est`` onto ``gt`` rigidly (:func:`align_umeyama_2d`)
    """
    e = _points(est, "est")
    g = _points(gt, "gt")
    if e.shape != g.shape:
        raise ValueError(f"est, gt: shapes differ: {e.shape} vs {g.shape}")
    if e.shape[0] == 0:
        raise ValueError("est: empty trajectory")
    if align:
        R, t = align_umeyama_2d(e, g)
        e = e @ R.T + t
    return float(np.sqrt(np.mean(np.sum((e - g) ** 2, axis=1))))


def landmark_rmse(
    est: Mapping[int, ArrayLike], gt: Mapping[int, ArrayLike], align: bool = False
) -> float:
    """RMS landmark position error (m) over the ids in both maps, raw or rigidly aligned."""
    ids = sorted(set(est) & set(gt))
    if not ids:
        raise ValueError("est, gt: no landmark id in common")
    e = np.array([np.asarray(est[i], float)[:2] for i in ids])
    g = np.array([np.asarray(gt[i], float)[:2] for i in ids])
    if align and len(ids) >= 2:
        R, t = align_umeyama_2d(e, g)
        e = e @ R.T + t
    return float(np.sqrt(np.mean(np.sum((e - g) ** 2, axis=1))))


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


def chi2_bounds(dof: int, n_runs: int = 1, alpha: float = 0.05) -> tuple[float, float]:
    """Two-sided ``1 − alpha`` bounds of the *average* NEES/NIS over ``n_runs`` runs.

    ``n_runs · mean`` is χ² with ``n_runs · dof`` degrees of freedom, so the bounds are
    ``χ²_{α/2}(N·dof) / N`` and ``χ²_{1−α/2}(N·dof) / N``.

    >>> lo, hi = chi2_bounds(3, 50, 0.05)
    >>> round(lo, 2), round(hi, 2)
    (2.36, 3.72)
    """
    if dof < 1 or n_runs < 1:
        raise ValueError(f"dof, n_runs: must be >= 1, got {dof}, {n_runs}")
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha: must be in (0, 1), got {alpha}")
    from scipy.stats import chi2

    k = dof * n_runs
    return float(chi2.ppf(alpha / 2, k) / n_runs), float(chi2.ppf(1 - alpha / 2, k) / n_runs)


def fraction_inside(values: ArrayLike, lo: float, hi: float) -> float:
    """Fraction of the (T,) values inside ``[lo, hi]`` (e.g. average NEES per time step)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        raise ValueError("values: empty")
    return float(np.mean((v >= lo) & (v <= hi)))


def monte_carlo(
    run_fn: Callable[[np.random.Generator], object], n_runs: int, seed: int = 0
) -> list:
    """Call ``run_fn(rng)`` ``n_runs`` times with independent, reproducible random streams."""
    if n_runs < 1:
        raise ValueError(f"n_runs: must be >= 1, got {n_runs}")
    seqs = np.random.SeedSequence(seed).spawn(n_runs)
    return [run_fn(np.random.default_rng(s)) for s in seqs]
