# WRONG ON PURPOSE (tests/unit/test_grading.py): update does not wrap the bearing innovation.
"""Exercise 05 — EKF-SLAM with range-bearing landmarks (paper eqs. 1–6).

The state stacks the robot pose and the landmarks seen so far::

    x = [x, y, θ, m1x, m1y, m2x, m2y, ...]        landmark j at x[3+2j : 5+2j]   (W, metres)

with covariance ``P`` (n, n), n = 3 + 2·(number of landmarks). Its blocks matter: ``P[:3, :3]``
is the pose uncertainty, ``P[3:, 3:]`` the map's, and the *cross-covariances* ``P[:3, 3:]`` say
how pose and map errors are correlated — the reason re-seeing an old landmark corrects the pose.

* predict: the odometry increment ``delta_R = [dx, dy, dθ]`` (robot frame, covariance ``Q``,
  3×3) moves only the pose: ``X' = X ⊕ delta_R``; with ``F_x``, ``F_u`` its Jacobians (exercise
  01), ``P_rr' = F_x P_rr F_xᵀ + F_u Q F_uᵀ`` and ``P_rm' = F_x P_rm`` (eq. 2 in blocks).
* observe (eq. 1's h): ``z = [r, φ]`` of landmark j seen from the pose, φ in R; its Jacobian H.
* update (eqs. 3–6): innovation (bearing wrapped), ``Z = H P Hᵀ + R``, ``K = P Hᵀ Z⁻¹``,
  ``x' = x + K y``, ``P' = P − K Z Kᵀ``.
* add_landmark: a new landmark's position from the pose and ``z``, with its covariance and its
  cross-covariances from the Jacobians of that inverse observation.

Noise names as filterpy: Q is process (odometry) noise, R measurement noise.
"""

from __future__ import annotations

import numpy as np


def _wrap(a):
    """Angle(s) wrapped to [-π, π)."""
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def predict(
    x: np.ndarray, P: np.ndarray, delta_R: np.ndarray, Q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """EKF-SLAM prediction with a robot-frame odometry increment (paper eq. 2).

    Parameters
    ----------
    x : (n,) state ``[x, y, θ, m1x, m1y, ...]`` [m, m, rad, m, ...]
    P : (n, n) covariance
    delta_R : (3,) odometry increment ``[dx, dy, dθ]`` in R [m, m, rad]
    Q : (3, 3) covariance of ``delta_R``

    Returns
    -------
    x : (n,) predicted state, θ wrapped; the landmarks do not move
    P : (n, n) predicted covariance: pose block, **and** pose–map cross-covariances
    """
    x = np.array(x, dtype=float)
    P = np.array(P, dtype=float)
    th = x[2]
    dx, dy, dth = (float(v) for v in delta_R)
    c, s = np.cos(th), np.sin(th)
    F_x = np.array([[1.0, 0.0, -s * dx - c * dy], [0.0, 1.0, c * dx - s * dy], [0.0, 0.0, 1.0]])
    F_u = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    x[0] += c * dx - s * dy
    x[1] += s * dx + c * dy
    x[2] = _wrap(th + dth)
    P[:3, :3] = F_x @ P[:3, :3] @ F_x.T + F_u @ Q @ F_u.T
    P[:3, 3:] = F_x @ P[:3, 3:]
    P[3:, :3] = P[:3, 3:].T
    return x, P


def observe(x: np.ndarray, j: int) -> tuple[np.ndarray, np.ndarray]:
    """Predicted measurement of landmark j and its Jacobian (paper eq. 1's h and H).

    With ``d = m_j − [x, y]`` and ``q = d·d``::

        z_hat = [√q, wrap(atan2(d_y, d_x) − θ)]
        H[:, :3]        = [[−d_x/√q, −d_y/√q,  0], [ d_y/q, −d_x/q, −1]]
        H[:, 3+2j:5+2j] = [[ d_x/√q,  d_y/√q],     [−d_y/q,  d_x/q]]

    and zeros elsewhere.

    Parameters
    ----------
    x : (n,) state
    j : landmark index (0-based), ``3 + 2j + 2 <= n``

    Returns
    -------
    z_hat : (2,) ``[r, φ]`` [m, rad], φ in R, wrapped
    H : (2, n) Jacobian ∂z_hat/∂x
    """
    x = np.asarray(x, dtype=float)
    d = x[3 + 2 * j : 5 + 2 * j] - x[:2]
    q = float(d @ d)
    r = np.sqrt(q)
    z_hat = np.array([r, float(_wrap(np.arctan2(d[1], d[0]) - x[2]))])
    H = np.zeros((2, len(x)))
    H[:, :3] = [[-d[0] / r, -d[1] / r, 0.0], [d[1] / q, -d[0] / q, -1.0]]
    H[:, 3 + 2 * j : 5 + 2 * j] = [[d[0] / r, d[1] / r], [-d[1] / q, d[0] / q]]
    return z_hat, H


def add_landmark(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Append a newly seen landmark to the state (the inverse observation model).

    ``m = [x + r cos(θ + φ), y + r sin(θ + φ)]``; with ``G_r = ∂m/∂[x, y, θ]`` and
    ``G_z = ∂m/∂z``::

        P_mm = G_r P_rr G_rᵀ + G_z R G_zᵀ      P_mx = G_r P[:3, :]

    Parameters
    ----------
    x : (n,) state
    P : (n, n) covariance
    z : (2,) measurement ``[r, φ]`` in R [m, rad]
    R : (2, 2) measurement noise covariance

    Returns
    -------
    x : (n + 2,) the state with the landmark appended
    P : (n + 2, n + 2) covariance with the new blocks (symmetric)
    """
    x = np.asarray(x, dtype=float)
    P = np.asarray(P, dtype=float)
    r, phi = float(z[0]), float(z[1])
    a = x[2] + phi
    c, s = np.cos(a), np.sin(a)
    m = np.array([x[0] + r * c, x[1] + r * s])
    G_r = np.array([[1.0, 0.0, -r * s], [0.0, 1.0, r * c]])
    G_z = np.array([[c, -r * s], [s, r * c]])
    n = len(x)
    P_new = np.zeros((n + 2, n + 2))
    P_new[:n, :n] = P
    P_mx = G_r @ P[:3, :]
    P_new[n:, :n] = P_mx
    P_new[:n, n:] = P_mx.T
    P_new[n:, n:] = G_r @ P[:3, :3] @ G_r.T + G_z @ R @ G_z.T
    return np.concatenate([x, m]), P_new


def update(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, j: int, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """EKF correction with a range-bearing measurement of landmark j (paper eqs. 3–6).

    ``y = z − z_hat`` (bearing difference wrapped!), ``Z = H P Hᵀ + R``, ``K = P Hᵀ Z⁻¹`` (the
    inverse the paper's eq. 4 omits), ``x' = x + K y`` (θ wrapped), ``P' = P − K Z Kᵀ``.

    Parameters
    ----------
    x : (n,) state
    P : (n, n) covariance
    z : (2,) measurement ``[r, φ]`` [m, rad]
    j : landmark index (0-based)
    R : (2, 2) measurement noise covariance

    Returns
    -------
    x : (n,) corrected state
    P : (n, n) corrected covariance (symmetric)
    """
    x = np.asarray(x, dtype=float)
    P = np.asarray(P, dtype=float)
    z_hat, H = observe(x, j)
    y = np.asarray(z, dtype=float) - z_hat
    Z = H @ P @ H.T + R
    K = P @ H.T @ np.linalg.inv(Z)
    x = x + K @ y
    x[2] = _wrap(x[2])
    P = P - K @ Z @ K.T
    return x, 0.5 * (P + P.T)
