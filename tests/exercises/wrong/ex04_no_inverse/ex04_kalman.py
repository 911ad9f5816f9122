# WRONG ON PURPOSE (tests/unit/test_grading.py): K = P H^T Z, the paper's misprinted eq. 4.
"""Exercise 04 — the (linear) Kalman filter, paper eqs. 2–6.

A state ``x`` (n,) with covariance ``P`` (n, n). Prediction through a linear model
``x' = F x`` with process noise ``Q`` (eq. 2); correction with a measurement ``z = H x + v``,
``v ~ N(0, R)`` (eqs. 3–6). Names follow filterpy: Q is *process* noise and R *measurement*
noise (Probabilistic Robotics swaps the letters).

Beware eq. 4 as printed in the paper: the gain is ``K = P Hᵀ Z⁻¹`` — with the inverse of the
innovation covariance Z (the print drops it).
"""

from __future__ import annotations

import numpy as np


def kf_predict(
    x: np.ndarray, P: np.ndarray, F: np.ndarray, Q: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Prediction: ``x' = F x``, ``P' = F P Fᵀ + Q`` (paper eq. 2).

    Parameters
    ----------
    x : (n,) state mean
    P : (n, n) state covariance
    F : (n, n) state transition matrix
    Q : (n, n) process noise covariance

    Returns
    -------
    x : (n,) predicted mean
    P : (n, n) predicted covariance (new arrays; the inputs are not modified)
    """
    x = F @ x
    P = F @ P @ F.T + Q
    return x, P


def kf_update(
    x: np.ndarray, P: np.ndarray, z: np.ndarray, H: np.ndarray, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Correction with a measurement ``z`` (paper eqs. 3–6)::

        y = z − H x              innovation (eq. 3)
        Z = H P Hᵀ + R           innovation covariance (eq. 3)
        K = P Hᵀ Z⁻¹             Kalman gain (eq. 4, with the inverse)
        x' = x + K y             (eq. 5)
        P' = P − K Z Kᵀ          (eq. 6)

    Parameters
    ----------
    x : (n,) state mean
    P : (n, n) state covariance
    z : (m,) measurement
    H : (m, n) measurement matrix
    R : (m, m) measurement noise covariance

    Returns
    -------
    x : (n,) corrected mean
    P : (n, n) corrected covariance (symmetric)
    """
    y = z - H @ x
    Z = H @ P @ H.T + R
    K = P @ H.T @ Z
    x = x + K @ y
    P = P - K @ Z @ K.T
    return x, 0.5 * (P + P.T)
