"""Data association for range-bearing landmarks: χ² gates and nearest neighbour (numpy + scipy).

Known association is by landmark id (NAO's camera reads the Naomark number; MRCLAM's barcodes
are mapped to subjects): :class:`~nao_teach.estimation.ekf_slam.EKFSLAM` keeps ``id_to_index``.
Unknown association (laser clusters, Victoria Park's trees) uses :func:`nearest_neighbour`: the
landmark with the smallest Mahalanobis distance ``d² = νᵀ S⁻¹ ν`` wins if it is inside the χ²
gate *and* no other landmark is nearly as close — an ambiguous match is rejected, because one
wrong association corrupts an EKF for good while a skipped one costs almost nothing.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_teach.estimation.metrics import quadratic_form_inv

__all__ = ["gate_threshold", "mahalanobis2", "nearest_neighbour", "innovations_all"]

Array = NDArray[np.float64]


@lru_cache(maxsize=64)
def gate_threshold(prob: float = 0.99, dof: int = 2) -> float:
    """χ² quantile: a consistent NIS of ``dof`` dimensions is below it with probability ``prob``.

    >>> round(gate_threshold(0.95, 2), 3)
    5.991
    """
    if not 0.0 < prob < 1.0:
        raise ValueError(f"prob: must be in (0, 1), got {prob}")
    if dof < 1:
        raise ValueError(f"dof: must be >= 1, got {dof}")
    from scipy.stats import chi2

    return float(chi2.ppf(prob, dof))


def mahalanobis2(nu: ArrayLike, S: ArrayLike) -> float:
    """Squared Mahalanobis distance ``νᵀ S⁻¹ ν`` (Cholesky factor and a triangular solve).

    Raises
    ------
    ValueError
        Naming ``S`` when it is singular, indefinite, non-symmetric, non-finite or of the wrong
        shape, or ``nu`` when it is not a finite 1-D vector.
    """
    return quadratic_form_inv(nu, S, fn="mahalanobis2", v_name="nu", M_name="S")


def innovations_all(x: ArrayLike, P: ArrayLike, z: ArrayLike, R: ArrayLike) -> tuple[Array, Array]:
    """Innovations of one measurement against every landmark in the state, vectorised.

    Parameters
    ----------
    x : (3 + 2L,) SLAM state; P : its covariance; z : (2,) ``[r, φ]``; R : (2, 2)

    Returns
    -------
    nu : (L, 2) innovations (bearing wrapped); S : (L, 2, 2) their covariances
    """
    x = np.asarray(x, dtype=float)
    P = np.asarray(P, dtype=float)
    z = np.asarray(z, dtype=float)
    L = (x.size - 3) // 2
    if L == 0:
        return np.zeros((0, 2)), np.zeros((0, 2, 2))
    m = x[3:].reshape(L, 2)
    d = m - x[:2]
    q = np.maximum(np.sum(d * d, axis=1), 1e-12)
    r = np.sqrt(q)
    zh = np.stack([r, np.arctan2(d[:, 1], d[:, 0]) - x[2]], axis=1)
    nu = z - zh
    nu[:, 1] = (nu[:, 1] + np.pi) % (2 * np.pi) - np.pi
    # H_j = [H_r | 0 .. H_m .. 0] with H_m = -H_r[:, :2]; build the 5-column blocks for all j
    Hr = np.zeros((L, 2, 3))
    Hr[:, 0, 0] = -d[:, 0] / r
    Hr[:, 0, 1] = -d[:, 1] / r
    Hr[:, 1, 0] = d[:, 1] / q
    Hr[:, 1, 1] = -d[:, 0] / q
    Hr[:, 1, 2] = -1.0
    Hm = -Hr[:, :, :2]
    idx = 3 + 2 * np.arange(L)
    Prr = P[:3, :3]
    Prm = np.stack([P[:3, idx], P[:3, idx + 1]], axis=2)  # (3, L, 2) -> per j (3, 2)
    Prm = np.transpose(Prm, (1, 0, 2))  # (L, 3, 2)
    Pmm = np.stack(
        [
            np.stack([P[idx, idx], P[idx, idx + 1]], 1),
            np.stack([P[idx + 1, idx], P[idx + 1, idx + 1]], 1),
        ],
        axis=1,
    )  # (L, 2, 2)
    S = (
        Hr @ Prr @ np.transpose(Hr, (0, 2, 1))
        + Hr @ Prm @ np.transpose(Hm, (0, 2, 1))
        + Hm @ np.transpose(Prm, (0, 2, 1)) @ np.transpose(Hr, (0, 2, 1))
        + Hm @ Pmm @ np.transpose(Hm, (0, 2, 1))
        + np.asarray(R, dtype=float)
    )
    return nu, S


def nearest_neighbour(
    x: ArrayLike,
    P: ArrayLike,
    z: ArrayLike,
    R: ArrayLike,
    *,
    gate: float = 0.99,
    ambiguity: float | None = None,
) -> tuple[int | None, float, str]:
    """Nearest-neighbour association with a χ² gate that rejects ambiguous matches.

    Parameters
    ----------
    x, P : SLAM state (3 + 2L,) and covariance
    z : (2,) measurement ``[r, φ]`` (m, rad in R)
    R : (2, 2) measurement noise
    gate : probability of the χ² gate (2 dof) on the squared Mahalanobis distance
    ambiguity : a second landmark within the gate whose d² exceeds the best by less than this
        makes the match ambiguous; default: the gate threshold itself (any second candidate
        inside the gate is too close to call).

    Returns
    -------
    j : index of the matched landmark, or None
    d2 : the best squared Mahalanobis distance (inf when there is no landmark)
    status : ``"match"``, ``"new"`` (nothing inside the gate: a new landmark or an outlier) or
        ``"ambiguous"`` (two or more candidates inside the gate, too close to call)
    """
    nu, S = innovations_all(x, P, z, R)
    if nu.shape[0] == 0:
        return None, float("inf"), "new"
    if not (np.isfinite(nu).all() and np.isfinite(S).all()):
        raise ValueError(
            "nearest_neighbour: the innovations or their covariances S = H P Hᵀ + R have NaN/inf:"
            " check x, P, z and R"
        )
    try:
        d2 = np.einsum("li,li->l", nu, np.linalg.solve(S, nu[:, :, None])[:, :, 0])
    except np.linalg.LinAlgError:
        raise ValueError(
            "nearest_neighbour: an innovation covariance S = H P Hᵀ + R is singular: R (and the"
            f" landmark block of P) must be positive definite, got R = {np.asarray(R).tolist()}"
        ) from None
    thr = gate_threshold(gate, 2)
    amb = thr if ambiguity is None else float(ambiguity)
    order = np.argsort(d2)
    best = int(order[0])
    if d2[best] > thr:
        return None, float(d2[best]), "new"
    if order.size > 1 and d2[order[1]] <= thr and d2[order[1]] - d2[best] < amb:
        return None, float(d2[best]), "ambiguous"
    return best, float(d2[best]), "match"
