"""EKF of paper eqs. 1–6: hand-worked cases, the KF closed form, filterpy, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.estimation import ekf
from nao_teach.geometry import wrap_angle

pytestmark = pytest.mark.timeout(30)


def _spd(rng, n, scale=1.0):
    A = rng.normal(size=(n, n))
    return scale * (A @ A.T + n * np.eye(n))


def test_scalar_hand_worked():
    # prior N(0, 1), predict with F = 1, Q = 1 -> N(0, 2); z = 3 with R = 1:
    # K = 2/3, x = 2, P = 2 - (2/3)^2 * 3 = 2/3, NIS = 9 / 3 = 3
    x, P = ekf.predict([0.0], [[1.0]], lambda x: x, np.eye(1), [[1.0]])
    assert P[0, 0] == pytest.approx(2.0)
    x, P, nis = ekf.update(x, P, [3.0], lambda x: x, np.eye(1), [[1.0]])
    assert x[0] == pytest.approx(2.0)
    assert P[0, 0] == pytest.approx(2.0 / 3.0)
    assert nis == pytest.approx(3.0)


@pytest.mark.parametrize("joseph", [False, True])
def test_linear_gaussian_equals_information_form(joseph):
    # for a linear model the EKF is the KF, whose posterior has the closed (information) form
    # P⁺ = (P⁻¹ + Hᵀ R⁻¹ H)⁻¹, x⁺ = P⁺ (P⁻¹ x + Hᵀ R⁻¹ z)
    rng = np.random.default_rng(1)
    n, m = 4, 2
    x = rng.normal(size=n)
    P = _spd(rng, n, 0.3)
    H = rng.normal(size=(m, n))
    R = _spd(rng, m, 0.1)
    z = rng.normal(size=m)
    xu, Pu, nis = ekf.update(x, P, z, H @ x, H, R, joseph=joseph)
    Pi = np.linalg.inv(np.linalg.inv(P) + H.T @ np.linalg.inv(R) @ H)
    xi = Pi @ (np.linalg.solve(P, x) + H.T @ np.linalg.solve(R, z))
    np.testing.assert_allclose(Pu, Pi, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(xu, xi, rtol=1e-9, atol=1e-12)
    nu = z - H @ x
    assert nis == pytest.approx(nu @ np.linalg.solve(H @ P @ H.T + R, nu))
    np.testing.assert_array_equal(Pu, Pu.T)


def test_one_step_equals_filterpy():
    from filterpy.kalman import ExtendedKalmanFilter

    rng = np.random.default_rng(2)
    n = 3
    x0 = np.array([1.0, 2.0, 0.3])
    P0 = _spd(rng, n, 0.05)
    F = np.array([[1.0, 0.0, -0.1], [0.0, 1.0, 0.2], [0.0, 0.0, 1.0]])
    Q = np.diag([0.01, 0.02, 0.005])
    lm = np.array([4.0, 3.0])

    def hx(x):
        d = lm - x[:2]
        return np.array([np.hypot(*d), np.arctan2(d[1], d[0]) - x[2]])

    def HJ(x):
        d = lm - x[:2]
        q = d @ d
        r = np.sqrt(q)
        return np.array([[-d[0] / r, -d[1] / r, 0.0], [d[1] / q, -d[0] / q, -1.0]])

    R = np.diag([0.05**2, 0.02**2])
    z = np.array([3.2, 0.15])
    f = ExtendedKalmanFilter(dim_x=3, dim_z=2)
    f.x = x0.reshape(3, 1).copy()
    f.P = P0.copy()
    f.F = F
    f.Q = Q
    f.predict()
    f.update(z.reshape(2, 1), lambda x: HJ(x.ravel()), lambda x: hx(x.ravel()).reshape(2, 1), R=R)
    x, P = ekf.predict(x0, P0, F @ x0, F, Q)
    for joseph in (True, False):  # filterpy uses the Joseph form; eq. 6 agrees to rounding
        xu, Pu, _ = ekf.update(x, P, z, hx, HJ, R, joseph=joseph)
        np.testing.assert_allclose(xu, f.x.ravel(), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(Pu, f.P, rtol=1e-8, atol=1e-12)


def test_residual_and_state_add_hooks_wrap_angles():
    # heading estimate just below +π, measured just above -π: the true error is 0.2 rad, not
    # 2π − 0.2 — without the hook the update would swing the heading through 0
    x = np.array([np.pi - 0.1])
    P = np.eye(1)

    def res(a, b):
        return wrap_angle(a - b)

    def add(x, dx):
        return wrap_angle(x + dx)

    xu, _, nis = ekf.update(
        x, P, [-np.pi + 0.1], x, np.eye(1), [[1.0]], residual=res, state_add=add
    )
    assert abs(wrap_angle(xu[0] - np.pi)) < 0.05
    assert nis == pytest.approx(0.04 / 2.0)
    xu_bad, _, _ = ekf.update(x, P, [-np.pi + 0.1], x, np.eye(1), [[1.0]])
    assert abs(xu_bad[0]) < 0.1  # what goes wrong without it


@pytest.mark.parametrize(
    "what, kwargs",
    [
        ("z", dict(z=[np.nan])),
        ("R", dict(R=[[-1.0]])),
        ("P", dict(P=[[0.0, 0.0], [0.0, -1.0]])),
        ("x", dict(x=[np.inf, 0.0])),
    ],
)
def test_bad_input_raises_and_leaves_state(what, kwargs):
    args = dict(x=[0.0, 0.0], P=np.eye(2), z=[1.0], R=[[1.0]])
    args.update(kwargs)
    H = np.array([[1.0, 0.0]])
    with pytest.raises(ValueError, match=what):
        ekf.update(args["x"], args["P"], args["z"], lambda x: H @ x, H, args["R"])
    f = ekf.EKF([0.0, 0.0], np.eye(2))
    before = (f.x.copy(), f.P.copy())
    if what in ("z", "R"):
        with pytest.raises(ValueError):
            f.update(args["z"], lambda x: H @ x, H, args["R"])
        np.testing.assert_array_equal(f.x, before[0])
        np.testing.assert_array_equal(f.P, before[1])


def test_predict_rejects_non_psd_q_and_bad_shapes():
    with pytest.raises(ValueError, match="Q"):
        ekf.predict([0.0], [[1.0]], [0.0], [[1.0]], [[-1.0]])
    with pytest.raises(ValueError, match="F"):
        ekf.predict([0.0, 0.0], np.eye(2), [0.0, 0.0], np.eye(3), np.eye(2))
    with pytest.raises(ValueError, match="not symmetric"):
        ekf.check_covariance([[1.0, 0.5], [0.0, 1.0]])


def test_inputs_not_modified_and_ekf_class():
    rng = np.random.default_rng(3)
    x = rng.normal(size=3)
    P = _spd(rng, 3)
    H = rng.normal(size=(2, 3))
    xc, Pc = x.copy(), P.copy()
    ekf.update(x, P, [0.0, 0.0], H @ x, H, np.eye(2))
    np.testing.assert_array_equal(x, xc)
    np.testing.assert_array_equal(P, Pc)
    f = ekf.EKF(x, P, joseph=True)
    f.predict(lambda v: 2 * v, 2 * np.eye(3), np.eye(3))
    np.testing.assert_allclose(f.x, 2 * x)
    np.testing.assert_allclose(f.P, 4 * P + np.eye(3))
    nis = f.update([0.0, 0.0], lambda v: H @ v, H, np.eye(2))
    assert nis > 0 and np.all(np.linalg.eigvalsh(f.P) > 0)
