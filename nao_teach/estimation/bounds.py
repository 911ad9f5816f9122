"""The posterior Cramér–Rao bound of planar SLAM: how well any estimator could have done.

For Gaussian noise the posterior CRB (Tichavský, Muravchik & Nehorai, IEEE TSP 1998) of a
trajectory and map is the inverse of the Fisher information of all the data, linearised at the
truth. For SLAM the data are factors on the states (the batch, "full SLAM" form of
Thrun, Burgard & Fox, *Probabilistic Robotics*, ch. 11):

* a prior on the first pose, ``X_0 ~ N(x_0, Σ_0)``;
* one odometry increment per step, ``δ_k = X_{k−1}⁻¹ ⊕ X_k − B_k b + w_k`` with
  ``w_k ~ N(0, Q_k)`` in the robot frame at ``X_{k−1}`` (paper eq. 2; ``b`` optional extra
  robot states that the increment depends on linearly, e.g. the walk biases, with a prior);
* range–bearing measurements ``z = h(X_k, m_j) + v``, ``v ~ N(0, R)`` (paper eq. 1).

The block of the inverse information for one pose is the smallest covariance an unbiased
estimator of it can have. An EKF linearised at the truth (the "ideal EKF") computes exactly
this matrix for the latest pose, step by step; the test holds the two equal.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy import sparse
from scipy.sparse.linalg import splu

from nao_teach.checks import covariance, finite_vector
from nao_teach.estimation.ekf_slam import jacobians_odometry, observe_point
from nao_teach.geometry import between

__all__ = ["between_jacobians", "slam_crlb"]

Array = np.ndarray


def between_jacobians(X_a: ArrayLike, X_b: ArrayLike) -> tuple[Array, Array]:
    """Jacobians of the relative pose ``δ = X_a⁻¹ ⊕ X_b`` by ``X_a`` and by ``X_b``.

    From eq. 2's composition ``X_b = X_a ⊕ δ`` and its Jacobians ``F_x, F_u``
    (:func:`~nao_teach.estimation.ekf_slam.jacobians_odometry`): ``dX_b = F_x dX_a + F_u dδ``,
    so ``J_b = F_u⁻¹ = F_uᵀ`` (a rotation) and ``J_a = −F_uᵀ F_x``.

    Parameters
    ----------
    X_a, X_b : (3,) poses ``[x, y, θ]`` in W [m, m, rad]

    Returns
    -------
    J_a, J_b : (3, 3) each
    """
    F_x, F_u = jacobians_odometry(X_a, between(X_a, X_b))
    return -F_u.T @ F_x, F_u.T


def slam_crlb(
    poses: ArrayLike,
    Q: Sequence[ArrayLike],
    measurements: Sequence[tuple[int, int, ArrayLike]],
    landmarks: Mapping[int, ArrayLike],
    pose_cov0: ArrayLike,
    *,
    B: Sequence[ArrayLike] | None = None,
    extra_cov0: ArrayLike | None = None,
    pose_index: int = -1,
) -> Array:
    """Posterior Cramér–Rao bound of one pose of a SLAM run (batch information at the truth).

    Parameters
    ----------
    poses : (T+1, 3) true poses ``X_0 … X_T`` in W [m, m, rad]
    Q : T covariances (3, 3) of the odometry increments ``δ_1 … δ_T`` (robot frame)
    measurements : ``(k, landmark id, R (2, 2))``: a range–bearing measurement taken at pose k
    landmarks : ``{id: (2,)}`` true landmark positions in W [m]; every id measured must be here
    pose_cov0 : (3, 3) prior covariance of ``X_0``
    B : T matrices (3, n_b) ``∂δ_k/∂b`` of extra robot states ``b`` (e.g.
        ``mission.models.walk_bias_jacobian``), or None for none
    extra_cov0 : (n_b, n_b) prior covariance of ``b`` (required with ``B``)
    pose_index : which pose's bound (default: the last)

    Returns
    -------
    (3, 3) the bound: ``cov(X̂_k − X_k) ⪰`` this for any unbiased estimator ``X̂_k``
    """
    X = np.asarray(poses, dtype=float)
    if X.ndim != 2 or X.shape[1] != 3 or not np.isfinite(X).all():
        raise ValueError(f"slam_crlb: poses must be a finite (T+1, 3) array, got {X.shape}")
    T = X.shape[0] - 1
    if len(Q) != T:
        raise ValueError(f"slam_crlb: {T + 1} poses need {T} increments' Q, got {len(Q)}")
    if (B is None) != (extra_cov0 is None):
        raise ValueError("slam_crlb: B and extra_cov0 go together")
    if B is not None and len(B) != T:
        raise ValueError(f"slam_crlb: B must have one matrix per increment ({T}), got {len(B)}")
    nb = 0 if B is None else np.shape(extra_cov0)[0]
    lids = sorted({int(m[1]) for m in measurements})
    missing = [i for i in lids if i not in landmarks]
    if missing:
        raise ValueError(f"slam_crlb: measured landmark {missing[0]} has no true position")
    b0 = 3 * (T + 1)
    col = {lid: b0 + nb + 2 * i for i, lid in enumerate(lids)}
    n = b0 + nb + 2 * len(lids)
    rows: list[Array] = []
    cols: list[Array] = []
    vals: list[Array] = []

    def factor(idx: Sequence[int], A: Array, cov: Array) -> None:
        """Add ``Aᵀ cov⁻¹ A`` on the states ``idx``."""
        info = A.T @ np.linalg.solve(cov, A)
        ii = np.asarray(idx)
        rows.append(np.repeat(ii, ii.size))
        cols.append(np.tile(ii, ii.size))
        vals.append(info.ravel())

    factor([0, 1, 2], np.eye(3), covariance(pose_cov0, "pose_cov0", 3))
    b_idx = list(range(b0, b0 + nb))
    if nb:
        factor(b_idx, np.eye(nb), covariance(extra_cov0, "extra_cov0", nb))
    for k in range(1, T + 1):
        J_a, J_b = between_jacobians(X[k - 1], X[k])
        A = np.hstack((J_a, J_b) if B is None else (J_a, J_b, -np.asarray(B[k - 1], float)))
        factor(list(range(3 * k - 3, 3 * k + 3)) + b_idx, A, covariance(Q[k - 1], "Q", 3))
    for k, lid, R in measurements:
        if not 0 <= k <= T:
            raise ValueError(f"slam_crlb: measurement at pose {k}, outside 0..{T}")
        m = finite_vector(landmarks[int(lid)], f"landmarks[{lid}]", 2)
        _, H_r, H_m = observe_point(X[k], m)
        j = col[int(lid)]
        factor(
            [3 * k, 3 * k + 1, 3 * k + 2, j, j + 1], np.hstack((H_r, H_m)), covariance(R, "R", 2)
        )
    info = sparse.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsc()
    k = pose_index % (T + 1)
    E = np.zeros((n, 3))
    E[3 * k : 3 * k + 3] = np.eye(3)
    C = splu(info).solve(E)[3 * k : 3 * k + 3]
    return 0.5 * (C + C.T)
