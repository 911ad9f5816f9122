"""The standard error of a wall's direction (``wall_directions``' third column) against a
Monte Carlo of noisy straight walls, and the numbers it is made of, by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_teach.perception.scan import wall_directions


def _wall(rng, n: int, length: float, sigma: float, angle: float) -> np.ndarray:
    """n points evenly along a line of ``length`` through (1.5, 0.3) at ``angle``, each moved
    across it by N(0, sigma²)."""
    t = np.linspace(-length / 2, length / 2, n)
    u = np.array([math.cos(angle), math.sin(angle)])
    nrm = np.array([-u[1], u[0]])
    return np.array([1.5, 0.3]) + t[:, None] * u + rng.normal(0.0, sigma, n)[:, None] * nrm


@pytest.mark.parametrize(("n", "length", "sigma"), [(40, 1.0, 0.005), (300, 3.0, 0.002)])
def test_direction_sigma_is_the_spread_of_the_direction(n, length, sigma):
    rng = np.random.default_rng(5)
    ang, sig = [], []
    for _ in range(1500):
        w = wall_directions(_wall(rng, n, length, sigma, 0.4), [np.arange(n)])
        assert w.shape == (1, 3)
        ang.append(w[0, 0])
        sig.append(w[0, 2])
    spread = float(np.std(ang))
    # the textbook value, σ / sqrt(Σ (t − t̄)²), and what the fit says of itself
    t = np.linspace(-length / 2, length / 2, n)
    assert spread == pytest.approx(sigma / math.sqrt(np.sum(t**2)), rel=0.06)
    assert float(np.sqrt(np.mean(np.square(sig)))) == pytest.approx(spread, rel=0.06)
    assert float(np.mean(ang)) == pytest.approx(0.4, abs=3 * spread / math.sqrt(1500))


def test_direction_sigma_by_hand():
    """Three points off a line by +e, −2e, +e (the residuals sum to 0, are uncorrelated with t):
    λ₀ = 2e², λ₁ = d²·2/3, so σ² = λ₀ / ((n − 2) λ₁) = 3e² / d²; 15 such points repeat it."""
    e, d = 0.001, 0.5
    base = np.array([[-d, e], [0.0, -2 * e], [d, e]])
    pts = np.tile(base, (5, 1)) + [1.0, 0.0]  # 15 points (the wall minimum), 5 at each spot
    pts = pts[np.argsort(pts[:, 0], kind="stable")]
    w = wall_directions(pts, [np.arange(15)], min_length=0.8)
    # scatter of the 15: across λ₀ = 2e², along λ₁ = 2d²/3 (the tilt is second order)
    lam0, lam1 = 2 * e * e, 2 * d * d / 3
    assert w[0, 2] == pytest.approx(math.sqrt(lam0 / (13 * lam1)), rel=1e-6)
    assert w[0, 1] == pytest.approx(2 * d)
    assert abs(w[0, 0]) < 1e-9


def test_a_corner_s_first_points_of_the_next_wall_do_not_bias_the_direction():
    """A wall seen with a corner's first five points of the next wall (each under the corner
    split's 5 cm off the chord, so the piece is not cut): its direction stays within 3σ of the
    truth, where a line through all the points is off by many σ."""
    from nao_teach.perception.scan import _tls_line, split_at_corners

    rng = np.random.default_rng(3)
    x = np.linspace(0.0, 2.0, 100)
    wall = np.c_[x, 1.0 + rng.normal(0.0, 0.003, x.size)]
    k = np.arange(1, 6)
    nxt = np.c_[2.0 + 0.002 * k, 1.0 + 0.009 * k]  # the next wall, almost at right angles
    pts = np.vstack([wall, nxt])
    assert split_at_corners(pts) == [(0, len(pts))]  # the split does not see this corner
    w = wall_directions(pts, [np.arange(len(pts))])
    assert w.shape == (1, 3)
    assert abs(w[0, 0]) < 3 * w[0, 2], (w[0, 0], w[0, 2])
    naive = _tls_line(pts)[0]
    assert abs(naive) > 5 * w[0, 2], (naive, w[0, 2])
