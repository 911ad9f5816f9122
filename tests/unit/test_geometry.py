"""geometry.py: SE(2) helpers and the vectorised ray casters (hand-worked cases, round trips)."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach import geometry as G

pytestmark = pytest.mark.timeout(30)


def test_wrap_angle_range_and_values():
    a = np.linspace(-20, 20, 2001)
    w = G.wrap_angle(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    assert np.allclose(np.cos(w), np.cos(a)) and np.allclose(np.sin(w), np.sin(a))
    assert float(G.wrap_angle(np.pi)) == pytest.approx(-np.pi)


def test_wrap_angle_edges_are_half_open():
    below = np.nextafter(-np.pi, -4.0)  # (a + pi) mod 2 pi rounds up to 2 pi here
    for a in (np.pi, -np.pi, 3 * np.pi, -3 * np.pi, below):
        assert float(G.wrap_angle(a)) == -np.pi
        assert G.wrap_angle_scalar(float(a)) == -np.pi
    # 0.5 lies well inside: it comes back unchanged; a value 1e-6 below pi stays below pi
    assert G.wrap_angle_scalar(0.5) == 0.5 and float(G.wrap_angle(0.5)) == 0.5
    assert G.wrap_angle_scalar(np.pi - 1e-6) == pytest.approx(np.pi - 1e-6, abs=1e-15)
    assert G.wrap_angle_scalar(0.0) == 0.0 and G.wrap_angle_scalar(-0.0) == 0.0
    assert G.wrap_angle_scalar(7.0) == pytest.approx(7.0 - 2 * np.pi, abs=1e-15)
    assert np.isnan(G.wrap_angle_scalar(float("nan"))) and np.isnan(G.wrap_angle(np.nan))


def test_wrap_angle_scalar_equals_array_version():
    rng = np.random.default_rng(1)
    a = np.concatenate(
        [
            rng.uniform(-10, 10, 2000),
            rng.uniform(-1e6, 1e6, 500),
            10.0 ** rng.uniform(5, 300, 500) * rng.choice([-1, 1], 500),  # huge
            np.arange(-20, 21) * np.pi,  # the multiples of pi, where the edges are
            [np.nextafter(k * np.pi, d) for k in range(-5, 6, 2) for d in (-np.inf, np.inf)],
        ]
    )
    w = G.wrap_angle(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    scalar = np.array([G.wrap_angle_scalar(float(x)) for x in a])
    assert np.array_equal(scalar, w)
    # each element of the array version is the 0-d version of that element (a float's path)
    assert np.array_equal(w, [float(G.wrap_angle(x)) for x in a])
    assert np.array_equal(w, [float(G.wrap_angle(float(x))) for x in a])
    one = G.wrap_angle(4.0)
    assert isinstance(one, np.ndarray) and one.shape == () and one.dtype == float
    # the angle is kept: same sine and cosine (up to the rounding of a + pi for big a)
    small = np.abs(a) < 1e3
    assert np.allclose(np.cos(w[small]), np.cos(a[small]), atol=1e-12)
    assert np.allclose(np.sin(w[small]), np.sin(a[small]), atol=1e-12)


def test_wrap_angle_does_not_modify_its_input():
    a = np.array([4.0, -4.0])
    G.wrap_angle(a)
    assert a.tolist() == [4.0, -4.0]


def test_compose_hand_worked():
    # R at (1, 2) facing +y; a step 1 m forward and 1 m left lands at (0, 3), facing -x
    X = G.compose([1.0, 2.0, np.pi / 2], [1.0, 1.0, np.pi / 2])
    assert np.allclose(X, [0.0, 3.0, -np.pi])


def test_inverse_between_round_trip():
    rng = np.random.default_rng(0)
    for _ in range(20):
        A = np.array([*rng.normal(size=2), rng.uniform(-np.pi, np.pi)])
        B = np.array([*rng.normal(size=2), rng.uniform(-np.pi, np.pi)])
        assert np.allclose(G.compose(A, G.inverse(A))[:2], 0.0, atol=1e-12)
        Z = G.compose(A, G.between(A, B))
        assert np.allclose(Z[:2], B[:2]) and np.isclose(G.wrap_angle(Z[2] - B[2]), 0.0)


def test_frames_and_range_bearing_round_trip():
    X = np.array([0.5, -1.0, 0.7])
    p = np.array([[1.0, 2.0], [-3.0, 0.5], [0.0, 0.0]])
    assert np.allclose(G.transform_points(X, G.to_frame(X, p)), p)
    z = G.range_bearing(X, p)
    assert np.allclose(G.from_range_bearing(X, z), p)
    # hand-worked: from the origin facing +y, a point at (0, 2) is straight ahead at 2 m
    assert np.allclose(G.range_bearing([0, 0, np.pi / 2], [0.0, 2.0]), [2.0, 0.0])


def test_ray_cast_hand_worked_segment_and_circle():
    segs = np.array([[[2.0, -1.0], [2.0, 1.0]]])  # a wall at x = 2
    circ = np.array([[0.0, 3.0, 0.5]])  # a circle ahead on +y, surface at y = 2.5
    r, hit = G.ray_cast([0, 0], [0.0, np.pi / 2, np.pi, np.arctan2(0.5, 2.0)], 10.0, segs, circ)
    assert r[0] == pytest.approx(2.0) and hit[0] == 0
    assert r[1] == pytest.approx(2.5) and hit[1] == 1
    assert np.isinf(r[2]) and hit[2] == -1  # nothing behind
    assert r[3] == pytest.approx(np.hypot(2.0, 0.5)) and hit[3] == 0  # oblique
    r, hit = G.ray_cast([0, 0], [0.0], 1.5, segs, circ)  # beyond max_range
    assert np.isinf(r[0]) and hit[0] == -1


def test_ray_cast_inside_circle_and_parallel_miss():
    circ = np.array([[0.0, 0.0, 0.15]])  # the sensor's own body
    segs = np.array([[[1.0, 0.0], [3.0, 0.0]]])  # collinear with the ray at angle 0
    r, hit = G.ray_cast([0, 0], [0.0, 1.0], 10.0, segs, circ)
    assert np.all(np.isinf(r)) and np.all(hit == -1)


def _random_world(rng, n_seg=12, n_circ=6):
    a = rng.uniform(-4, 4, size=(n_seg, 2))
    segs = np.stack([a, a + rng.uniform(-2, 2, size=(n_seg, 2))], axis=1)
    cen = rng.uniform(-4, 4, size=(n_circ, 2))
    circ = np.column_stack([cen, rng.uniform(0.05, 0.5, n_circ)])
    return segs, circ


def test_ray_hits_min_is_ray_cast_and_fan_agrees():
    rng = np.random.default_rng(1)
    ang = np.sort(rng.uniform(-np.pi, np.pi, 500))
    dx, dy = np.cos(ang), np.sin(ang)
    for _ in range(30):
        segs, circ = _random_world(rng)
        r, hit = G.ray_cast([0, 0], ang, 6.0, segs, circ)
        T = G.ray_hits([0, 0], ang, segs, circ)
        tmin = T.min(axis=1)
        tmin[tmin > 6.0] = np.inf
        assert np.array_equal(np.isfinite(r), np.isfinite(tmin))
        assert np.allclose(r[np.isfinite(r)], tmin[np.isfinite(r)])
        rf, hf = G.ray_cast_fan(ang, dx, dy, 6.0, segs, circ)
        assert np.array_equal(np.isfinite(rf), np.isfinite(r))
        ok = np.isfinite(r)
        assert np.allclose(rf[ok], r[ok], atol=1e-9)
        assert np.array_equal(hf, hit)


def test_fan_segment_behind_across_pi():
    # a wall behind the sensor, crossing the ±π direction: the fan must split its arc
    segs = np.array([[[-2.0, 1.0], [-2.0, -1.0]]])
    ang = np.linspace(-np.pi, np.pi, 721)
    r, _ = G.ray_cast_fan(ang, np.cos(ang), np.sin(ang), 10.0, segs, None)
    r2, _ = G.ray_cast([0, 0], ang, 10.0, segs, None)
    assert np.isfinite(r).sum() > 50
    assert np.array_equal(np.isfinite(r), np.isfinite(r2))
    assert np.allclose(r[np.isfinite(r)], r2[np.isfinite(r2)])
    assert r[0] == pytest.approx(2.0)


def test_ray_fan_matches_ray_cast_on_a_laser_fan_with_awkward_primitives():
    # the URG's 682 uniform beams (not the whole turn): arcs behind the sensor, across ±π,
    # circles around the origin, a segment on a line through the origin, a zero-length one
    ang = (np.arange(44, 726) - 384) * (2 * np.pi / 1024)
    fan = G.RayFan(ang)
    rng = np.random.default_rng(7)
    for trial in range(40):
        segs, circ = _random_world(rng)
        if trial % 4 == 0:
            segs[0] = [[0.5, 0.5], [2.0, 2.0]]  # along the ray at 45°: parallel, no hit
            segs[1] = [[1.0, -1.0], [1.0, -1.0]]  # a point
            circ[0] = [0.1, 0.0, 0.3]  # the origin inside: never hit
        r, hit = G.ray_cast([0, 0], ang, 6.0, segs, circ)
        rf, hf = fan.cast(6.0, segs, circ)
        assert np.array_equal(np.isfinite(rf), np.isfinite(r))
        ok = np.isfinite(r)
        assert np.allclose(rf[ok], r[ok], atol=1e-9)
        assert np.array_equal(hf, hit)
        # the stacked-points entry is the same cast
        pts = np.concatenate([segs[:, 0], segs[:, 1], circ[:, :2]])
        rp, hp = fan.cast_points(6.0, pts, segs.shape[0], circ[:, 2].copy())
        assert np.array_equal(rp, rf) and np.array_equal(hp, hf)
    # nothing to hit, and a fan whose arrays are shared read-only
    rf, hf = fan.cast(6.0, None, None)
    assert np.all(np.isinf(rf)) and np.all(hf == -1)
    assert not fan.dx.flags.writeable


def test_pose_algebra_in_floats_is_numpys():
    """compose, inverse and between work in Python floats and math: the numbers of numpy's
    element-wise formulas (np.cos/np.sin of the angles, wrap_angle), bit for bit, on random
    poses, angles at and near ±π and large ones."""
    rng = np.random.default_rng(8)
    A, B = rng.normal(0, 3, (3000, 3)), rng.normal(0, 0.5, (3000, 3))
    edge = [np.pi, -np.pi, np.nextafter(np.pi, 0), np.nextafter(-np.pi, -4), 0.0, 50.0]
    A[:36, 2], B[:36, 2] = np.repeat(edge, 6), np.tile(edge, 6)
    ca, sa = np.cos(A[:, 2]), np.sin(A[:, 2])
    AB = np.c_[A[:, 0] + ca * B[:, 0] - sa * B[:, 1], A[:, 1] + sa * B[:, 0] + ca * B[:, 1]]
    AB = np.c_[AB, G.wrap_angle(A[:, 2] + B[:, 2])]
    Ai = np.c_[-ca * A[:, 0] - sa * A[:, 1], sa * A[:, 0] - ca * A[:, 1], G.wrap_angle(-A[:, 2])]
    ci, si = np.cos(Ai[:, 2]), np.sin(Ai[:, 2])
    AiB = np.c_[Ai[:, 0] + ci * B[:, 0] - si * B[:, 1], Ai[:, 1] + si * B[:, 0] + ci * B[:, 1]]
    AiB = np.c_[AiB, G.wrap_angle(Ai[:, 2] + B[:, 2])]
    for a, b, ab, ai, aib in zip(A, B, AB, Ai, AiB, strict=True):
        assert np.array_equal(G.compose(a, b), ab)
        assert np.array_equal(G.inverse(a), ai)
        assert np.array_equal(G.between(a, b), aib)
    assert G.compose([1, 2, 0], (0, 0, 1)).dtype == float  # any sequence of numbers


def test_fan_arcs_in_floats_are_numpys():
    """RayFan's primitive arcs are worked out in floats: numpy's element-wise numbers
    (arctan2, minimum/maximum, the ±π wrap, hypot, arcsin) bit for bit, on random segments
    and circles, some around the origin and some passing behind it."""
    rng = np.random.default_rng(10)
    eps = 1e-9
    for _ in range(300):
        m, k = int(rng.integers(0, 8)), int(rng.integers(0, 5))
        pts = rng.normal(0, 2, (2 * m + k, 2))
        radii = rng.uniform(0.01, 3.0, k)  # some circles hold the origin
        lo, hi, dc = G._arcs(pts, m, radii, eps)
        ang = np.arctan2(pts[:, 1], pts[:, 0])
        ap, aq = ang[:m], ang[m : 2 * m]
        lo_s, hi_s = np.minimum(ap, aq), np.maximum(ap, aq)
        wrap = hi_s - lo_s > np.pi
        d = np.hypot(pts[2 * m :, 0], pts[2 * m :, 1])
        half = np.arcsin(np.minimum(radii / np.maximum(d, 1e-300), 1.0))
        ref_lo = np.r_[np.where(wrap, hi_s, lo_s) - eps, ang[2 * m :] - half - eps]
        ref_hi = np.r_[np.where(wrap, lo_s + 2 * np.pi, hi_s) + eps, ang[2 * m :] + half + eps]
        assert np.array_equal(lo, ref_lo) and np.array_equal(hi, ref_hi)
        assert np.array_equal(dc, d)
