"""The compiled ray cast (``nao_teach/_geometry_kernels.py``) against the readable
:meth:`nao_teach.geometry.RayFan.cast_points`, with the kernels on and off: scans of the
simulated worlds from random poses, and hand cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_teach import kernels
from nao_teach.geometry import RayFan
from nao_teach.sim import sensors as S
from nao_teach.sim.world import World

pytest.importorskip("numba")

FAN = S._LASER_FAN


def _both(fan: RayFan, max_range: float, pts, m: int, radii):
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    ref = fan.cast_points(max_range, pts, m, radii)
    with kernels.compiled():
        got = fan.cast_points(max_range, pts, m, radii)
    return ref, got


def _same(ref, got) -> None:
    (r0, h0), (r1, h1) = ref, got
    assert h1.dtype == np.int64 and r1.dtype == np.float64
    np.testing.assert_array_equal(h1, h0)  # the primitive hit: exact
    np.testing.assert_allclose(r1, r0, rtol=1e-12, atol=1e-12)


def _world_points(world: World):
    X = world.true_pose()
    g = world.geometry()
    c, s = math.cos(X[2]), math.sin(X[2])
    pts = (g.points - X[:2]) @ np.array([[c, -s], [s, c]])
    return pts, g.segments.shape[0], g.radii


@pytest.mark.parametrize("scenario", ["aisl_lab", "office"])
def test_scans_of_the_worlds_from_random_poses(scenario: str) -> None:
    world = World(scenario, seed=0)
    rng = np.random.default_rng(7)
    seg = world.geometry().segments.reshape(-1, 2)
    lo, hi = seg.min(axis=0), seg.max(axis=0)
    hits = 0
    for _ in range(300):
        x, y = rng.uniform(lo, hi)
        world.set_true_pose([x, y, rng.uniform(-math.pi, math.pi)])
        pts, m, radii = _world_points(world)
        ref, got = _both(FAN, S._URG_MAX, pts, m, radii)
        _same(ref, got)
        hits += int((ref[1] >= 0).sum())
    assert hits > 300 * 100  # the casts did hit things


def test_the_scan_table_is_the_same_with_the_kernels_on() -> None:
    world = World("office", seed=0)
    world.set_true_pose([1.0, 0.5, 0.3])
    T0, k0 = S.laser_table_count(world, None, np.random.default_rng(3))
    world2 = World("office", seed=0)
    world2.set_true_pose([1.0, 0.5, 0.3])
    with kernels.compiled():
        T1, k1 = S.laser_table_count(world2, None, np.random.default_rng(3))
    assert k0 == k1 > 50
    np.testing.assert_array_equal(T1, T0)  # whole millimetres after rounding


FAN8 = RayFan(np.linspace(-math.pi, math.pi, 8, endpoint=False))


@pytest.mark.parametrize(
    ("pts", "m", "radii"),
    [
        ([], 0, []),  # nothing to hit
        ([[1.0, -1.0], [1.0, 1.0]], 1, []),  # one wall in front
        ([[2.0, 0.0]], 0, [0.5]),  # one circle
        ([[1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [1.0, 1.0]], 2, []),  # a tie: the lower index
        ([[1.0, -1.0], [1.0, 1.0], [1.0, 1.0], [1.0, -1.0]], 2, []),  # a tie, one reversed
        ([[2.0, -1.0], [1.0, -1.0], [2.0, 1.0], [1.0, 1.0]], 2, []),  # the nearer one
        ([[-1.0, 1.0], [-1.0, -1.0]], 1, []),  # behind, across ±π
        ([[1.0, 0.0], [2.0, 0.0]], 1, []),  # along a ray: den = 0, never hit
        ([[1.0, 1.0], [1.0, 1.0]], 1, []),  # zero length on a ray's line (45°)
        ([[0.1, 0.0]], 0, [0.5]),  # from inside a circle: never hit
        ([[10.0, 0.0]], 0, [0.5]),  # beyond max_range
        ([[1.0, -1.0], [1.0, 1.0], [1.5, 0.0]], 1, [0.6]),  # circle ahead of the wall
        ([[0.0, 0.0], [1.0, 1.0]], 1, []),  # through the origin
        ([[np.nan, 0.0], [1.0, 1.0]], 1, []),  # NaN end point
        ([[1.0, 1.0], [1.0, np.inf]], 1, []),  # infinite end point
        ([[np.nan, 1.0]], 0, [0.5]),  # NaN centre
    ],
)
def test_hand_cases(pts, m, radii) -> None:
    with np.errstate(all="ignore"):
        ref, got = _both(FAN8, 5.0, pts, m, radii)
    _same(ref, got)


def test_a_tie_goes_to_the_lower_index() -> None:
    pts = [[1.0, -1.0], [1.0, 1.0], [1.0, 1.0], [1.0, -1.0]]  # one wall twice (starts, ends)
    ref, got = _both(FAN8, 5.0, pts, 2, [])
    _same(ref, got)
    assert ref[1][4] == 0 and ref[0][4] == 1.0  # the beam at 0 rad


def test_rays_exactly_through_end_points_and_tangents() -> None:
    # beams at multiples of 45°: end points on them, circles tangent to them
    pts = [[1.0, 1.0], [1.0, -1.0], [2.0, 0.0], [-1.0, 0.0], [0.0, 3.0]]
    ref, got = _both(FAN8, 5.0, pts, 1, [math.sqrt(2.0), 0.5, 3.0 / math.sqrt(2.0)])
    _same(ref, got)
    assert (ref[1] >= 0).sum() >= 3


def test_a_wrong_kernel_would_be_caught(monkeypatch) -> None:
    from nao_teach import _geometry_kernels as K

    real = K.cast_points

    def off_by_one(*args):
        r, h = real(*args)
        return r, h[::-1].copy()  # hits of the wrong beams

    monkeypatch.setattr(K, "cast_points", off_by_one)
    world = World("aisl_lab", seed=0)
    pts, m, radii = _world_points(world)
    with pytest.raises(AssertionError):
        _same(*_both(FAN, S._URG_MAX, pts, m, radii))
