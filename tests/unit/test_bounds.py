"""The SLAM Cramér–Rao bound against the EKF linearised at the truth (the ideal EKF).

The ideal EKF's covariance recursion is the sequential form of the batch information at the
truth (it marginalises the past poses as it goes), so its final pose covariance must equal
:func:`slam_crlb` exactly; with walk-bias-like extra states too. And a bound must shrink
when data are added and be what a hand-worked one-step case gives.
"""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.estimation import ekf_slam
from nao_teach.estimation.bounds import between_jacobians, slam_crlb
from nao_teach.geometry import between, compose


def _run(seed: int, T: int = 40):
    """A circle with three landmarks: true poses, per-step Q, the measurements (k, id, R)."""
    rng = np.random.default_rng(seed)
    X = [np.array([0.0, 0.0, 0.3])]
    deltas, Qs = [], []
    for _ in range(T):
        d = np.array([0.1, 0.01 * rng.standard_normal(), 0.05 + 0.02 * rng.standard_normal()])
        deltas.append(d)
        Qs.append(np.diag([1e-4, 4e-5, 3e-4]) * rng.uniform(0.5, 2.0))
        X.append(compose(X[-1], d))
    lms = {7: np.array([1.0, 1.5]), 8: np.array([-0.5, 2.0]), 9: np.array([0.8, -0.4])}
    meas = []
    for k in range(T + 1):
        for lid in lms:
            if rng.random() < 0.4:
                meas.append((k, lid, np.diag([0.01, 0.002]) * rng.uniform(0.5, 2.0)))
    return np.array(X), deltas, Qs, lms, meas


def _ideal_ekf(X, deltas, Qs, lms, meas, P0, B=None, Pb=None):
    """EKF-SLAM with every Jacobian at the truth: the mean is reset to the truth each step."""
    nb = 0 if B is None else Pb.shape[0]
    x = np.concatenate((X[0], np.zeros(nb)))
    P = np.zeros((3 + nb, 3 + nb))
    P[:3, :3] = P0
    if nb:
        P[3:, 3:] = Pb
    order: list[int] = []

    def state(k):
        s = np.concatenate((X[k], np.zeros(nb), *[lms[i] for i in order]))
        return s

    def measure(k):
        nonlocal x, P
        for kk, lid, R in meas:
            if kk != k:
                continue
            x = state(k)
            z = ekf_slam.observe_point(X[k], lms[lid])[0]
            if lid not in order:  # augment (exact in information form: no landmark prior)
                P = ekf_slam.add_landmark(x, P, z, R)[1]
                order.append(lid)
            else:
                j = order.index(lid)
                # the extra states ride in the first landmark slots, as in EKFSLAM
                P = ekf_slam.update(x, P, z, j + nb // 2, R)[1]

    measure(0)
    for k, (d, Q) in enumerate(zip(deltas, Qs, strict=True), start=1):
        x = state(k - 1)
        _, P = ekf_slam.predict_odometry(x, P, d, Q)
        if nb:  # the increment's dependence on b: F_u B in the pose rows
            c, s = np.cos(X[k - 1][2]), np.sin(X[k - 1][2])
            F_u = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            T_ = np.eye(P.shape[0])
            T_[:3, 3 : 3 + nb] = F_u @ B[k - 1]
            P = T_ @ P @ T_.T
        measure(k)
    return P[:3, :3]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_bound_equals_the_ideal_ekf(seed):
    X, deltas, Qs, lms, meas = _run(seed)
    P0 = np.diag([1e-4, 1e-4, 1e-5])
    C = slam_crlb(X, Qs, [(k, i, R) for k, i, R in meas], lms, P0)
    np.testing.assert_allclose(C, _ideal_ekf(X, deltas, Qs, lms, meas, P0), rtol=1e-8, atol=1e-14)


def test_bound_with_extra_states_equals_the_ideal_ekf():
    X, deltas, Qs, lms, meas = _run(3)
    P0 = np.diag([1e-4, 1e-4, 1e-5])
    B = [np.array([[d[0], 0.0], [0.0, d[0]], [0.0, 0.0]]) for d in deltas]
    Pb = np.diag([0.05, 0.04]) ** 2
    C = slam_crlb(X, Qs, meas, lms, P0, B=B, extra_cov0=Pb)
    np.testing.assert_allclose(
        C, _ideal_ekf(X, deltas, Qs, lms, meas, P0, B, Pb), rtol=1e-8, atol=1e-14
    )


def test_more_data_never_loosens_the_bound():
    X, _, Qs, lms, meas = _run(4)
    P0 = np.eye(3) * 1e-4
    full = slam_crlb(X, Qs, meas, lms, P0)
    half = slam_crlb(X, Qs, meas[::2], lms, P0)
    assert np.linalg.eigvalsh(half - full).min() > -1e-12
    assert np.trace(half) > np.trace(full)


def test_one_step_by_hand():
    """No measurement: the bound of X_1 is F_x Σ_0 F_xᵀ + F_u Q F_uᵀ (eq. 2's covariance)."""
    X0, d = np.array([1.0, 2.0, 0.7]), np.array([0.3, -0.1, 0.2])
    X1 = compose(X0, d)
    S0, Q = np.diag([0.01, 0.02, 0.003]), np.diag([1e-3, 2e-3, 5e-4])
    F_x, F_u = ekf_slam.jacobians_odometry(X0, d)
    C = slam_crlb(np.array([X0, X1]), [Q], [], {}, S0)
    np.testing.assert_allclose(C, F_x @ S0 @ F_x.T + F_u @ Q @ F_u.T, rtol=1e-10)


def test_between_jacobians_by_finite_differences():
    a, b = np.array([0.4, -1.0, 2.5]), np.array([1.1, 0.3, -2.9])
    J_a, J_b = between_jacobians(a, b)
    eps = 1e-6
    for J, which in ((J_a, 0), (J_b, 1)):
        for i in range(3):
            e = np.zeros(3)
            e[i] = eps
            p, m = (
                (a + e, b) if which == 0 else (a, b + e),
                (a - e, b) if which == 0 else (a, b - e),
            )
            diff = between(*p) - between(*m)
            diff[2] = (diff[2] + np.pi) % (2 * np.pi) - np.pi
            np.testing.assert_allclose(J[:, i], diff / (2 * eps), atol=1e-7)


def test_bad_input_names_it():
    X, _, Qs, lms, meas = _run(5, T=3)
    with pytest.raises(ValueError, match="increments"):
        slam_crlb(X, Qs[:-1], meas, lms, np.eye(3))
    with pytest.raises(ValueError, match="landmark 8"):
        slam_crlb(X, Qs, [(0, 8, np.eye(2) * 0.01)], {7: [0.0, 1.0]}, np.eye(3))
    with pytest.raises(ValueError, match="outside"):
        slam_crlb(X, Qs, [(9, 7, np.eye(2) * 0.01)], lms, np.eye(3))
    with pytest.raises(ValueError, match="R"):
        slam_crlb(X, Qs, [(0, 7, -np.eye(2))], lms, np.eye(3))
