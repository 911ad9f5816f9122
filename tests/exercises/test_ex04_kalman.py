"""Graded: exercise 04, the linear Kalman filter (eqs. 2–6), against filterpy and χ² bounds."""

from __future__ import annotations

import numpy as np
import pytest
from gradelib import as_array, check_close

pytestmark = pytest.mark.timeout(20)

T = 0.1
F = np.array([[1, 0, T, 0], [0, 1, 0, T], [0, 0, 1, 0], [0, 0, 0, 1.0]])
Q = np.diag([1e-4, 1e-4, 4e-3, 4e-3])
H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
R = np.diag([0.04, 0.09])


@pytest.mark.points(2)
def test_predict_matches_filterpy(ex):
    from filterpy.kalman import KalmanFilter

    x0 = np.array([1.0, -0.5, 0.3, 0.1])
    P0 = np.diag([0.2, 0.3, 0.1, 0.05])
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.x, kf.P, kf.F, kf.Q = x0.copy(), P0.copy(), F, Q
    kf.predict()
    x, P = ex.kf_predict(x0.copy(), P0.copy(), F, Q)
    check_close(x, kf.x, "kf_predict x (x = F x)")
    check_close(P, kf.P, "kf_predict P (P = F P F^T + Q)")


@pytest.mark.points(3)
def test_update_matches_filterpy(ex):
    from filterpy.kalman import KalmanFilter

    rng = np.random.default_rng(2)
    x0 = np.array([1.0, -0.5, 0.3, 0.1])
    A = rng.normal(size=(4, 4))
    P0 = A @ A.T * 0.1 + np.eye(4) * 0.05
    z = np.array([1.3, -0.2])
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.x, kf.P, kf.H, kf.R = x0.copy(), P0.copy(), H, R
    kf.update(z)
    x, P = ex.kf_update(x0.copy(), P0.copy(), z, H, R)
    check_close(x, kf.x, "kf_update x (is K = P H^T Z^-1, with the inverse of Z?)", atol=1e-8)
    check_close(P, kf.P, "kf_update P (P - K Z K^T)", atol=1e-8)


@pytest.mark.points(1)
def test_update_keeps_covariance_symmetric_positive(ex):
    x0 = np.zeros(4)
    P0 = np.diag([1.0, 2.0, 0.5, 0.5])
    _, P = ex.kf_update(x0, P0.copy(), np.array([0.5, 0.5]), H, R)
    P = as_array(P, (4, 4), "kf_update P")
    assert np.allclose(P, P.T, atol=1e-12), "kf_update returned a P that is not symmetric"
    assert np.all(np.linalg.eigvalsh(P) > 0), "kf_update returned a P that is not positive definite"
    assert np.all(np.diag(P) <= np.diag(P0) + 1e-12), "a measurement must not increase variances"


@pytest.mark.points(2)
def test_filter_is_consistent_nees_chi2(ex):
    from scipy.stats import chi2

    # 30 Monte Carlo runs of 40 steps: the average NEES of the 4-D state stays in the 95 % bounds.
    runs, steps = 30, 40
    rng = np.random.default_rng(11)
    lo, hi = chi2.ppf([0.025, 0.975], 4 * runs) / runs
    nees = np.zeros((runs, steps))
    for k in range(runs):
        x_true = np.array([0.0, 0.0, 0.2, -0.1])
        x, P = x_true + rng.normal(0, 0.3, 4), np.eye(4) * 0.09
        for t in range(steps):
            x_true = F @ x_true + rng.multivariate_normal(np.zeros(4), Q)
            x, P = ex.kf_predict(x, P, F, Q)
            z = H @ x_true + rng.multivariate_normal(np.zeros(2), R)
            x, P = ex.kf_update(x, P, z, H, R)
            e = np.asarray(x) - x_true
            nees[k, t] = e @ np.linalg.solve(np.asarray(P), e)
    inside = np.mean((nees.mean(axis=0) >= lo) & (nees.mean(axis=0) <= hi))
    assert inside >= 0.85, (
        f"the filter is not consistent: average NEES inside the 95 % chi-square bounds "
        f"[{lo:.2f}, {hi:.2f}] at only {100 * inside:.0f} % of steps (want >= 85 %)"
    )
