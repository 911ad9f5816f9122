"""estimation.stats (the one home of χ² gates, bounds, NEES, NIS) and the small-matrix fast path
of checks.covariance that the filter steps rely on."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from nao_teach import checks
from nao_teach.estimation import stats

pytestmark = pytest.mark.timeout(30)


def test_alpha_is_significance_everywhere():
    lo, hi = stats.chi2_bounds(3, 20, alpha=0.05)
    assert lo == pytest.approx(chi2.ppf(0.025, 60) / 20)
    assert hi == pytest.approx(chi2.ppf(0.975, 60) / 20)
    # the plots' confidence argument is converted, not reinterpreted
    pytest.importorskip("matplotlib")
    from nao_teach.viz import plots

    np.testing.assert_allclose(plots.chi2_bounds(3, 20, 0.95), (lo, hi), rtol=1e-12)
    with pytest.raises(ValueError, match="confidence"):
        plots.chi2_bounds(3, 20, 1.5)
    assert stats.gate_threshold(0.999, 1) == pytest.approx(10.828, abs=1e-3)  # mission's 10.83


def test_pose_nees_equals_the_per_sample_nees_with_wrapped_heading():
    rng = np.random.default_rng(1)
    N = 40
    A = rng.normal(size=(N, 3, 3))
    C = A @ np.transpose(A, (0, 2, 1)) + 0.1 * np.eye(3)
    e = rng.normal(size=(N, 3))
    e_shift = e.copy()
    e_shift[:, 2] += 2 * np.pi  # one turn more: the same heading error
    got = stats.pose_nees(e_shift, C)
    ref = [stats.nees(e[i], C[i]) for i in range(N)]
    np.testing.assert_allclose(got, ref, rtol=1e-10)
    C_bad = C.copy()
    C_bad[7] = -np.eye(3)
    with pytest.raises(ValueError, match=r"cov\[7\] is not positive definite"):
        stats.pose_nees(e, C_bad)
    with pytest.raises(ValueError, match=r"err must have shape \(N, 3\)"):
        stats.pose_nees(e[:, :2], C)


def test_pose_nees_parts_are_the_heading_and_the_position_given_it():
    """By hand: the heading's part is e_θ²/P_θθ and the rest the conditional Gaussian's form;
    the two add up to pose_nees, and a consistent sample gives χ²(1) and χ²(2) means."""
    rng = np.random.default_rng(2)
    N = 30
    A = rng.normal(size=(N, 3, 3))
    C = A @ np.transpose(A, (0, 2, 1)) + 0.1 * np.eye(3)
    e = rng.normal(size=(N, 3))
    head, pos = stats.pose_nees_parts(e, C)
    np.testing.assert_allclose(head + pos, stats.pose_nees(e, C), rtol=1e-10)
    np.testing.assert_allclose(head, e[:, 2] ** 2 / C[:, 2, 2], rtol=1e-12)
    for i in range(N):
        P = C[i]
        m = P[:2, 2] * e[i, 2] / P[2, 2]
        Cc = P[:2, :2] - np.outer(P[:2, 2], P[2, :2]) / P[2, 2]
        assert pos[i] == pytest.approx(stats.nees(e[i, :2] - m, Cc), rel=1e-10)
    # a lever: the position error follows the heading error along a line (P nearly singular)
    # and the truth leaves that line by 3σ of its narrow direction: only the second part sees it
    L = np.array([[1.0, 0.0, 2.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    P = L @ np.diag([1e-6, 1e-2, 1e-2]) @ L.T
    off = np.array([[2.0 * 0.1 + 3e-3, 0.0, 0.1]])
    h1, p1 = stats.pose_nees_parts(off, P[None])
    assert h1[0] == pytest.approx(1.0) and p1[0] == pytest.approx(9.0, rel=1e-6)
    C0 = np.diag([0.04, 0.09, 0.01])
    ok = rng.multivariate_normal(np.zeros(3), C0, size=4000)
    h, p = stats.pose_nees_parts(ok, np.broadcast_to(C0, (4000, 3, 3)))
    assert h.mean() == pytest.approx(1.0, abs=0.1) and p.mean() == pytest.approx(2.0, abs=0.15)
    with pytest.raises(ValueError, match=r"pose_nees_parts: cov\[0\] is not positive definite"):
        stats.pose_nees_parts(off, -P[None])


def test_nees_of_a_consistent_gaussian_is_inside_its_band():
    rng = np.random.default_rng(4)
    C = np.diag([0.04, 0.09, 0.01])
    e = rng.multivariate_normal(np.zeros(3), C, size=500)
    lo, hi = stats.chi2_bounds(3, 500, 0.01)
    assert lo <= stats.pose_nees(e, np.broadcast_to(C, (500, 3, 3))).mean() <= hi
    assert not lo <= stats.pose_nees(3 * e, np.broadcast_to(C, (500, 3, 3))).mean() <= hi


@pytest.mark.parametrize("n", [1, 2, 3])
def test_covariance_fast_path_keeps_the_eigenvalue_rule(n):
    """Random matrices near the PSD boundary: the scalar fast path never accepts what the
    eigenvalue test refuses, for PSD and PD alike."""
    rng = np.random.default_rng(n)
    tol_rule = checks.COV_TOL
    for _ in range(400):
        A = rng.normal(size=(n, n))
        C = A @ A.T + rng.choice([-1e-3, -1e-12, 0.0, 1e-12, 1e-3]) * np.eye(n)
        C *= 10.0 ** rng.integers(-6, 3)
        for definite in (False, True):
            ev = np.linalg.eigvalsh(0.5 * (C + C.T))
            tol = tol_rule * max(float(np.abs(C).max()), 1e-300)
            ok = ev[0] >= -tol and (not definite or ev[0] > tol)
            if ok:
                np.testing.assert_allclose(checks.covariance(C, "C", n, definite=definite), C)
            else:
                with pytest.raises(ValueError, match="C: must be positive"):
                    checks.covariance(C, "C", n, definite=definite)


def test_chi2_quantiles_are_scipy_stats_to_the_bit():
    """gate_threshold and chi2_bounds compute the χ² quantile as scipy.stats.chi2.ppf does,
    without importing scipy.stats (0.4 s of a fresh process): the same numbers, bit for bit,
    over the gates and bands the package asks for and beyond."""
    from scipy.stats import chi2

    for dof in (1, 2, 3, 4, 6, 10, 60, 150, 3000):
        for prob in (1e-6, 0.0125, 0.025, 0.05, 0.5, 0.9, 0.95, 0.975, 0.99, 0.999, 1 - 1e-9):
            assert stats.gate_threshold(prob, dof) == float(chi2.ppf(prob, dof))
    for dof, n, alpha in ((2, 1, 0.05), (3, 20, 0.05), (3, 50, 0.01), (1, 500, 0.1)):
        lo, hi = stats.chi2_bounds(dof, n, alpha)
        assert lo == float(chi2.ppf(alpha / 2, dof * n) / n)
        assert hi == float(chi2.ppf(1 - alpha / 2, dof * n) / n)
