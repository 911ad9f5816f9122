"""Cluster → object: circle fits, the arc-centroid bias, covariance (scan-like data)."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.geometry import ray_cast
from nao_teach.perception.objects import (
    ObjectConfig,
    arc_centroid_bias,
    fit_circle_kasa,
    fit_circle_known_radius,
    known_radius_center_cov,
    object_from_points,
    objects_from_clusters,
)
from nao_teach.perception.scan import URG_STEP

pytestmark = pytest.mark.timeout(30)
ANGLES = (np.arange(44, 726) - 384) * URG_STEP


def scan_circle(center, radius, rng=None, sigma=0.005):
    """URG-04LX hits on one circle (points in R), with range noise like the simulator's."""
    r, _ = ray_cast([0.0, 0.0], ANGLES, 5.6, None, np.array([[*center, radius]]))
    ok = np.isfinite(r)
    rr = r[ok] + (0 if rng is None else rng.normal(0, sigma, ok.sum()))
    return np.c_[rr * np.cos(ANGLES[ok]), rr * np.sin(ANGLES[ok])]


def test_kasa_exact_on_a_perfect_arc():
    t = np.linspace(2.0, 4.0, 20)
    pts = np.c_[1.0 + 0.3 * np.cos(t), -2.0 + 0.3 * np.sin(t)]
    c, r, rms = fit_circle_kasa(pts)
    np.testing.assert_allclose(c, [1.0, -2.0], atol=1e-10)
    assert r == pytest.approx(0.3) and rms < 1e-10
    with pytest.raises(ValueError, match="collinear"):
        fit_circle_kasa(np.c_[np.arange(5.0), np.zeros(5)])
    with pytest.raises(ValueError, match="at least 3"):
        fit_circle_kasa(np.zeros((2, 2)))


def test_known_radius_fit_exact_on_a_perfect_arc():
    pts = scan_circle((1.2, 0.3), 0.06)
    c, rms = fit_circle_known_radius(pts, 0.06)
    np.testing.assert_allclose(c, [1.2, 0.3], atol=1e-9)


@pytest.mark.parametrize("radius, distance", [(0.06, 1.0), (0.12, 1.0), (0.06, 0.5)])
def test_arc_centroid_bias_is_shown_and_corrected(radius, distance):
    """The centroid of the visible arc is about 0.79 ρ closer than the centre; fits remove it."""
    pts = scan_circle((distance, 0.0), radius)
    # the theory (dense beams) and the scan agree, and both are close to ρ π / 4
    theory = arc_centroid_bias(radius, distance)
    assert theory == pytest.approx(radius * np.pi / 4, rel=0.1)  # exact as d/ρ → ∞
    measured = distance - pts.mean(axis=0)[0]
    assert measured == pytest.approx(theory, rel=0.05)
    assert measured > 0.7 * radius  # e.g. 4.7 cm for the paper's 6 cm landmarks at 1 m

    rng = np.random.default_rng(0)
    errs = {"centroid": [], "known_radius": [], "circle": []}
    for _ in range(50):
        noisy = scan_circle((distance, 0.0), radius, rng)
        errs["centroid"].append(abs(noisy.mean(axis=0)[0] - distance))
        known = object_from_points(noisy, radius=radius)
        errs["known_radius"].append(abs(known.range - distance))
        free = object_from_points(noisy)
        errs["circle"].append(abs(free.range - distance))
    med = {k: float(np.median(v)) for k, v in errs.items()}
    assert med["known_radius"] < 0.1 * med["centroid"]  # bias removed: a few mm are left
    assert med["known_radius"] < 0.005
    assert med["circle"] < 0.5 * med["centroid"]  # the free fit (or its fallback) helps too


def test_object_range_bearing_and_covariance():
    rng = np.random.default_rng(1)
    c = np.array([0.9, -0.4])
    obj = object_from_points(scan_circle(c, 0.06, rng), radius=0.06)
    assert obj.method == "known_radius" and obj.radius == 0.06
    assert obj.range == pytest.approx(np.hypot(*c), abs=0.01)
    assert obj.bearing == pytest.approx(np.arctan2(c[1], c[0]), abs=0.01)
    np.testing.assert_allclose(obj.z, [obj.range, obj.bearing])
    # symmetric positive definite, and at least the sensor floor
    assert np.allclose(obj.cov, obj.cov.T) and np.all(np.linalg.eigvalsh(obj.cov) > 0)
    cfg = ObjectConfig()
    assert obj.cov[0, 0] >= cfg.sigma_r_min**2 and obj.cov[1, 1] >= cfg.sigma_phi**2
    # the angular width is that of the circle seen from the robot
    assert obj.width == pytest.approx(2 * np.arcsin(0.06 / np.hypot(*c)), abs=2 * URG_STEP)


def test_covariance_grows_with_spread():
    rng = np.random.default_rng(2)
    tight = rng.normal([1.0, 0.0], 0.01, (20, 2))
    loose = rng.normal([1.0, 0.0], 0.1, (20, 2))
    a, b = object_from_points(tight), object_from_points(loose)
    assert b.cov[0, 0] > a.cov[0, 0] and b.cov[1, 1] > a.cov[1, 1]
    assert a.method == b.method == "centroid"  # no plausible circle in a blob


def test_flat_face_uses_centroid_and_single_point_works():
    face = np.c_[np.full(15, 1.0), np.linspace(-0.1, 0.1, 15)]
    assert object_from_points(face).method == "centroid"
    one = object_from_points([[2.0, 0.0]])
    assert one.n_points == 1 and one.range == 2.0 and np.all(np.isfinite(one.cov))
    with pytest.raises(ValueError, match="NaN"):
        object_from_points([[np.nan, 0.0]])
    with pytest.raises(ValueError, match="n >= 1"):
        object_from_points(np.zeros((0, 2)))


def test_objects_from_clusters_sorted_by_bearing():
    pts = np.vstack([scan_circle((1.0, 0.5), 0.06), scan_circle((1.0, -0.5), 0.06)])
    labels = np.r_[np.zeros(len(pts) // 2, int), np.ones(len(pts) - len(pts) // 2, int)]
    objs = objects_from_clusters(pts, labels, 3)
    assert len(objs) == 2 and objs[0].bearing < objs[1].bearing


@pytest.mark.parametrize(("center", "radius"), [((0.8, 0.3), 0.06), ((2.2, -0.4), 0.08)])
def test_known_radius_center_cov_matches_monte_carlo(center, radius):
    """The sandwich covariance of the fit against the spread of 400 noisy fits."""
    rng = np.random.default_rng(7)
    sigma = 0.005
    fits = np.array(
        [
            fit_circle_known_radius(scan_circle(center, radius, rng, sigma), radius)[0]
            for _ in range(400)
        ]
    )
    emp = np.cov(fits.T)
    clean = scan_circle(center, radius)
    pred = known_radius_center_cov(clean, fit_circle_known_radius(clean, radius)[0], sigma)
    # same ellipse: each principal variance within 25 % (400 samples: ±14 % at 2σ)
    w_pred, V = np.linalg.eigh(pred)
    w_emp = np.diag(V.T @ emp @ V)
    np.testing.assert_allclose(w_emp, w_pred, rtol=0.25)
    # and the spread of the points over n (the arc's extent) is not the centre's error
    q = clean - clean.mean(axis=0)
    assert np.trace(q.T @ q / (len(q) - 1) / len(q)) > 3 * np.trace(emp)


def test_known_radius_center_cov_degenerate_and_per_beam_sigma():
    one = known_radius_center_cov(np.array([[1.0, 0.0]]), np.array([1.06, 0.0]), 0.005)
    assert np.all(np.isinf(np.diag(one)))
    pts = scan_circle((1.0, 0.2), 0.06)
    c = fit_circle_known_radius(pts, 0.06)[0]
    a = known_radius_center_cov(pts, c, 0.005)
    b = known_radius_center_cov(pts, c, np.full(len(pts), 0.010))
    np.testing.assert_allclose(b, 4 * a)  # variance scales with σ²
