"""The compiled kernels of the sense phase against their readable code, with the kernels on
and off: the ray cast (``nao_teach/_geometry_kernels.py``, :meth:`RayFan.cast_points`), the
laser table, the sonar cones and the camera's visibility test (``sim/_sensors_kernels.py``:
:func:`laser_table_count`, :func:`sonar`, :func:`landmark_detections`) and the laser's side
ranges (``control/_avoidance_kernels.py``, :func:`side_ranges`); scans of the simulated worlds
from random poses, and hand cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_teach import kernels
from nao_teach.control.avoidance import side_ranges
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


@pytest.mark.parametrize("scenario", ["aisl_lab", "office"])
def test_scan_tables_sonar_and_side_ranges_of_the_worlds(scenario: str) -> None:
    configs = [None, S.LaserConfig.paper(), S.LaserConfig(min_length_mm=500, max_length_mm=900)]
    rng = np.random.default_rng(11)
    seg = World(scenario).geometry().segments.reshape(-1, 2)
    lo, hi = seg.min(axis=0), seg.max(axis=0)
    worlds = {False: World(scenario, seed=0), True: World(scenario, seed=0)}  # own casts
    passed = 0
    for i in range(60):
        X = [*rng.uniform(lo, hi), rng.uniform(-math.pi, math.pi)]
        cfg, noisy = configs[i % 3], i % 2 == 0
        out = []
        for on, world in worlds.items():
            world.set_true_pose(X)
            with kernels.compiled(on):
                T, k = S.laser_table_count(world, cfg, np.random.default_rng(i) if noisy else None)
                sides = side_ranges(T[:k, 2:] / 1000.0)  # the points in R [m]
            out.append((T, k, sides))
            for profile in ("nao4", "nao5"):
                with kernels.compiled(on):
                    out[-1] += (S.sonar(world, np.random.default_rng(i), profile=profile),)
        (T0, k0, s0, *e0), (T1, k1, s1, *e1) = out
        assert k1 == k0 and type(k1) is int
        np.testing.assert_array_equal(T1, T0)  # whole millimetres after rounding
        assert s1 == s0
        assert e1 == e0 and all(type(v) is float for e in e1 for v in e)  # the sonar echoes
        passed += k0
    assert passed > 60 * 50


def test_scan_table_hand_ranges(monkeypatch) -> None:
    # half millimetres (rint rounds half to even), the detecting length's edges, misses, NaN
    r = np.full(S.N_BEAMS, np.inf)
    r[300:310] = [0.0205, 0.0215, 1.5005, 1.4995, 0.0195, 0.0, np.nan, 5.0, 1.0, 0.99999]
    monkeypatch.setattr(S, "_true_scan", lambda world: (r, None))
    for rng in (None, 0):
        out = []
        for on in (False, True):
            with kernels.compiled(on):
                gen = None if rng is None else np.random.default_rng(rng)
                out.append(S.laser_table_count(None, None, gen))
        (T0, k0), (T1, k1) = out
        assert k1 == k0 >= 4
        np.testing.assert_array_equal(T1, T0)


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


@pytest.mark.parametrize(
    "points",
    [
        [],
        [[0.0, 1.0]],  # left
        [[0.0, -2.0], [-0.5, -1.0]],  # right, one of them behind the rear limit
        [[1.0, 0.0], [1.0, 0.1]],  # ahead: inside the sonar cones
        [[math.cos(1.0), math.sin(1.0)]],  # on the cover edge (excluded)
        [[np.nan, 1.0], [np.inf, 1.0], [0.0, np.inf], [0.0, 0.5]],
        [[1.0, 1.0], [-2.0, 2.0], [-3.0, -3.0], [4.0, -4.0]],  # exactly on the edges (45°, 135°)
    ],
)
def test_side_ranges_hand_cases(points) -> None:
    edges = (math.atan2(1.0, 1.0), math.atan2(1.0, -1.0))
    for cover, rear in ((1.0, math.radians(120.0)), (-0.5, 2.0), edges):  # -0.5: sides overlap
        ref = side_ranges(points, cover, rear)
        with kernels.compiled():
            got = side_ranges(points, cover, rear)
        assert got == ref and all(type(v) is float for v in got)


@pytest.mark.parametrize("scenario", ["aisl_lab", "office"])
def test_camera_detections_of_the_worlds(scenario: str) -> None:
    worlds = {False: World(scenario, seed=0), True: World(scenario, seed=0)}
    seg = worlds[False].geometry().segments.reshape(-1, 2)
    lo, hi = seg.min(axis=0), seg.max(axis=0)
    rng = np.random.default_rng(13)
    seen = 0
    for i in range(300):
        X = [*rng.uniform(lo, hi), rng.uniform(-math.pi, math.pi)]
        out = []
        for on, world in worlds.items():
            world.set_true_pose(X)
            with kernels.compiled(on):
                out.append(S.landmark_detections(world, None, np.random.default_rng(i)))
        assert out[1] == out[0]  # the same marks, the same noise draws
        seen += len(out[0])
    assert seen > 50
