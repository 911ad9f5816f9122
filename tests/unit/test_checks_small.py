"""``checks.small_covariance``, the scalar test of the Q and R a filter is handed every step,
held to ``checks.covariance`` (the one rule): whatever it accepts, ``covariance`` accepts too,
definite or not, with the same values bit for bit; and the filter's cache of checks
(``_ekf_fast.CovarianceCache``) hands out those same values."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach import checks
from nao_teach.estimation._ekf_fast import CovarianceCache


def _cases(n: int, rng: np.random.Generator, count: int = 600):
    """Matrices near every edge of the rule: PSD boundary, asymmetry near COV_TOL, NaN, inf,
    scales from 1e-12 to 1e3."""
    for _ in range(count):
        A = rng.normal(size=(n, n))
        C = A @ A.T + rng.choice([-1e-3, -1e-12, 0.0, 1e-12, 1e-3]) * np.eye(n)
        C *= 10.0 ** rng.integers(-12, 4)
        kind = rng.integers(0, 6)
        if kind == 1 and n > 1:  # asymmetric by a little (rounding) or by a lot
            i, j = rng.choice(n, 2, replace=False)
            C[i, j] += rng.choice([0.3, 1.0, 3.0, 1e3]) * checks.COV_TOL * np.abs(C).max()
        elif kind == 2:
            C[rng.integers(n), rng.integers(n)] = rng.choice([np.nan, np.inf, -np.inf])
        elif kind == 3:  # singular
            C[:] = 0.0
        yield C


@pytest.mark.parametrize("n", [1, 2, 3])
def test_small_covariance_is_covariance(n):
    rng = np.random.default_rng(10 + n)
    accepted = refused = 0
    for C in _cases(n, rng):
        got = checks.small_covariance(C)
        if got is None:
            refused += 1
            continue
        accepted += 1
        for definite in (False, True):
            ref = checks.covariance(C, "C", n, definite=definite)
            assert ref.dtype == got.dtype and ref.shape == got.shape
            assert np.array_equal(ref, got), (C, ref, got)
            assert ref is not C  # covariance always returns a new array
        assert np.array_equal(got, got.T)  # symmetrised exactly
    assert accepted > 100 and refused > 50  # both sides of the rule were exercised


def test_small_covariance_refuses_what_it_cannot_decide():
    assert checks.small_covariance([[1.0, 0.0], [0.0, 1.0]]) is None  # not an array: the slow way
    assert checks.small_covariance(np.eye(2, dtype=np.float32)) is None
    assert checks.small_covariance(np.eye(4)) is None
    assert checks.small_covariance(np.zeros((0, 0))) is None
    assert checks.small_covariance(np.diag([1.0, 0.0])) is None  # singular: the eigenvalue test
    C = np.array([[1.0, 2e-3], [2e-3 + 1e-12, 1.0]])  # asymmetric within COV_TOL
    S = checks.small_covariance(C)
    assert S is not C and S[0, 1] == S[1, 0] == 0.5 * (C[0, 1] + C[1, 0])
    assert checks.small_covariance(np.eye(3)) is not None


@pytest.mark.parametrize("n", [2, 3])
def test_covariance_cache_hands_out_the_values_of_covariance(n):
    rng = np.random.default_rng(20 + n)
    cache = CovarianceCache()
    for C in _cases(n, rng, 300):
        try:
            ref = checks.covariance(C, "R", n, definite=True)
        except ValueError as e:
            with pytest.raises(ValueError, match=str(e).split(":")[0]):
                cache.check(C, "R", n, definite=True)
            continue
        assert np.array_equal(cache.check(C, "R", n, definite=True), ref)
        assert np.array_equal(cache.check(C.copy(), "R", n, definite=True), ref)  # again
