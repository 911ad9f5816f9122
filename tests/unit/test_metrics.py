"""Metrics: Umeyama alignment, ATE, landmark RMSE, NEES/NIS and χ² bounds, Monte Carlo."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from nao_teach.estimation import metrics as mt
from nao_teach.geometry import rot2

pytestmark = pytest.mark.timeout(30)


def test_umeyama_recovers_a_rigid_transform():
    rng = np.random.default_rng(0)
    src = rng.uniform(-5, 5, (30, 2))
    Rt, t = rot2(2.5), np.array([1.0, -3.0])
    dst = src @ Rt.T + t
    R, tt = mt.align_umeyama_2d(src, dst)
    np.testing.assert_allclose(R, Rt, atol=1e-12)
    np.testing.assert_allclose(tt, t, atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    # a mirrored point set is not explained by a rotation: no reflection is returned
    R2, _ = mt.align_umeyama_2d(src, src * [1.0, -1.0])
    assert np.linalg.det(R2) == pytest.approx(1.0)
    poses = np.c_[src, np.zeros(30)]
    aligned = mt.apply_alignment(R, t, poses)
    np.testing.assert_allclose(aligned[:, :2], dst, atol=1e-12)
    np.testing.assert_allclose(aligned[:, 2], 2.5)  # headings rotate with the frame


def test_ate_raw_and_aligned():
    gt = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    est = gt + [0.0, 0.3]  # a constant offset: raw ATE 0.3, aligned 0
    assert mt.ate_rmse(est, gt) == pytest.approx(0.3)
    assert mt.ate_rmse(est, gt, align=True) == pytest.approx(0.0, abs=1e-12)
    # hand-worked: errors 0, 0, 0, 2 -> sqrt(4/4) = 1
    est2 = gt.copy()
    est2[3, 1] = 2.0
    assert mt.ate_rmse(est2, gt) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="shapes"):
        mt.ate_rmse(est[:2], gt)
    with pytest.raises(ValueError, match="NaN"):
        mt.ate_rmse(np.full((4, 2), np.nan), gt)


def test_landmark_rmse_over_common_ids():
    gt = {6: [0.0, 0.0], 7: [2.0, 0.0], 8: [0.0, 2.0]}
    rot = {k: rot2(0.4) @ np.asarray(v) + [1.0, 1.0] for k, v in gt.items()}
    rot[99] = [50.0, 50.0]  # not in the truth: ignored
    assert mt.landmark_rmse(rot, gt, align=True) == pytest.approx(0.0, abs=1e-12)
    assert mt.landmark_rmse(rot, gt) > 1.0
    assert mt.landmark_rmse({6: [0.0, 0.1], 7: [2.0, 0.0]}, gt) == pytest.approx(0.1 / np.sqrt(2))
    with pytest.raises(ValueError, match="common"):
        mt.landmark_rmse({1: [0, 0]}, gt)


def test_nees_nis_and_chi2_bounds():
    assert mt.nees([1.0, 2.0], np.diag([1.0, 4.0])) == pytest.approx(2.0)
    assert mt.nis([3.0], [[9.0]]) == pytest.approx(1.0)
    lo, hi = mt.chi2_bounds(2, 1, 0.05)
    assert (lo, hi) == pytest.approx((chi2.ppf(0.025, 2), chi2.ppf(0.975, 2)))
    lo, hi = mt.chi2_bounds(3, 50, 0.05)
    assert lo == pytest.approx(chi2.ppf(0.025, 150) / 50) and hi == pytest.approx(
        chi2.ppf(0.975, 150) / 50
    )
    assert lo < 3 < hi
    assert mt.fraction_inside([1.0, 2.0, 5.0, 3.0], 1.5, 3.5) == pytest.approx(0.5)


def test_nees_matches_the_explicit_inverse():
    rng = np.random.default_rng(2)
    A = rng.normal(size=(3, 3))
    P = A @ A.T + 0.1 * np.eye(3)
    e = rng.normal(size=3)
    assert mt.nees(e, P) == pytest.approx(float(e @ np.linalg.inv(P) @ e), rel=1e-10)


@pytest.mark.parametrize(
    "err, P, match",
    [
        ([1.0, 2.0], [[1.0, 1.0], [1.0, 1.0]], r"nees: P is not positive definite .*singular"),
        ([1.0, 2.0], np.zeros((2, 2)), r"nees: P is not positive definite"),
        ([1.0, 2.0], np.diag([1.0, -4.0]), r"nees: P is not positive definite.*-4"),
        ([1.0, 2.0], [[1.0, np.nan], [np.nan, 1.0]], r"nees: P has NaN/inf"),
        ([1.0, 2.0], [[1.0, np.inf], [0.0, 1.0]], r"nees: P has NaN/inf"),
        ([1.0, 2.0], [[1.0, 0.5], [0.0, 1.0]], r"nees: P is not symmetric"),
        ([1.0, 2.0], np.eye(3), r"nees: P must have shape \(2, 2\).*got \(3, 3\)"),
        ([1.0, np.nan], np.eye(2), r"nees: err has NaN/inf"),
        ([[1.0, 2.0]], np.eye(2), r"nees: err must be a 1-D vector"),
    ],
)
def test_nees_rejects_a_bad_covariance_by_name(err, P, match):
    with pytest.raises(ValueError, match=match):
        mt.nees(err, P)


def test_nis_names_S():
    with pytest.raises(ValueError, match=r"nis: S is not positive definite"):
        mt.nis([1.0, 0.0], np.zeros((2, 2)))


def test_nees_of_a_consistent_gaussian_is_inside_the_bounds():
    # draw e ~ N(0, P) for 200 runs: the average NEES must fall inside the 99 % bounds
    rng = np.random.default_rng(5)
    P = np.array([[2.0, 0.3], [0.3, 0.5]])
    e = rng.multivariate_normal([0, 0], P, size=200)
    avg = np.mean([mt.nees(v, P) for v in e])
    lo, hi = mt.chi2_bounds(2, 200, 0.01)
    assert lo <= avg <= hi
    avg_bad = np.mean([mt.nees(v, P / 4) for v in e])  # overconfident: 4x too small
    assert avg_bad > hi


def test_monte_carlo_streams_are_reproducible_and_independent():
    a = mt.monte_carlo(lambda rng: rng.normal(), 5, seed=3)
    b = mt.monte_carlo(lambda rng: rng.normal(), 5, seed=3)
    assert a == b and len(set(a)) == 5
    with pytest.raises(ValueError):
        mt.monte_carlo(lambda rng: 0, 0)
