"""Data association: χ² gates, vectorised innovations, nearest neighbour with ambiguity."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from nao_teach.estimation import ekf_slam as es
from nao_teach.estimation.association import (
    gate_threshold,
    innovations_all,
    mahalanobis2,
    nearest_neighbour,
)
from nao_teach.geometry import range_bearing

pytestmark = pytest.mark.timeout(30)

R = np.diag([0.05**2, 0.01**2])


def _map(points, pose=(0.0, 0.0, 0.0), sd=0.01):
    x = np.concatenate((pose, np.ravel(points)))
    P = np.eye(x.size) * sd**2
    return x, P


def test_gate_threshold_is_the_chi2_quantile():
    assert gate_threshold(0.95, 2) == pytest.approx(5.991, abs=1e-3)
    assert gate_threshold(0.999, 1) == pytest.approx(chi2.ppf(0.999, 1))
    with pytest.raises(ValueError, match="prob"):
        gate_threshold(1.5, 2)
    assert mahalanobis2([2.0, 0.0], np.diag([4.0, 1.0])) == pytest.approx(1.0)


def test_mahalanobis2_rejects_a_bad_S_by_name():
    with pytest.raises(ValueError, match=r"mahalanobis2: S is not positive definite"):
        mahalanobis2([1.0, 0.0], [[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match=r"mahalanobis2: S has NaN/inf"):
        mahalanobis2([1.0, 0.0], [[np.nan, 0.0], [0.0, 1.0]])


def test_nearest_neighbour_singular_S_is_a_clear_error():
    x, P = _map([[3.0, 0.0]], sd=0.0)  # exact map and pose: S = R
    with pytest.raises(ValueError, match=r"nearest_neighbour: .*S = H P Hᵀ \+ R is singular"):
        nearest_neighbour(x, P, [3.0, 0.0], np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"nearest_neighbour: .*NaN/inf"):
        nearest_neighbour(x, P, [3.0, 0.0], np.full((2, 2), np.nan))


def test_innovations_all_match_one_at_a_time():
    rng = np.random.default_rng(0)
    x = np.concatenate(([0.3, -0.2, 2.8], rng.uniform(-3, 3, 8)))
    A = rng.normal(size=(x.size, x.size))
    P = 0.01 * A @ A.T + 1e-3 * np.eye(x.size)
    z = np.array([2.0, -3.0])  # bearing near -π exercises the wrap
    nu, S = innovations_all(x, P, z, R)
    for j in range(4):
        nu_j, S_j = es.innovation(x, P, z, j, R)
        np.testing.assert_allclose(nu[j], nu_j, atol=1e-12)
        np.testing.assert_allclose(S[j], S_j, atol=1e-12)


def test_nearest_neighbour_match_new_ambiguous():
    lm = np.array([[3.0, 0.0], [0.0, 3.0]])
    x, P = _map(lm)
    z = range_bearing(x[:3], lm[1]) + [0.02, 0.005]
    j, d2, status = nearest_neighbour(x, P, z, R)
    assert (j, status) == (1, "match") and d2 < gate_threshold(0.99, 2)
    # far from both: a new landmark (or an outlier)
    j, d2, status = nearest_neighbour(x, P, [2.0, -1.5], R)
    assert (j, status) == (None, "new") and d2 > gate_threshold(0.99, 2)
    # two landmarks 2 cm apart, both inside the gate: too close to call
    x2, P2 = _map([[3.0, 0.0], [3.0, 0.02]])
    j, _, status = nearest_neighbour(x2, P2, range_bearing(x2[:3], [3.0, 0.01]), R)
    assert (j, status) == (None, "ambiguous")
    # the same pair with a tiny ambiguity margin: the nearer one wins
    j, _, status = nearest_neighbour(x2, P2, range_bearing(x2[:3], [3.0, 0.0]), R, ambiguity=1e-9)
    assert (j, status) == (0, "match")
    # an empty map: everything is new
    assert nearest_neighbour(np.zeros(3), np.eye(3), [1.0, 0.0], R)[2] == "new"
