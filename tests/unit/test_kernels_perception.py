"""The perception kernels (``nao_teach/perception/_*_kernels.py``) against the readable code
they mirror, on scans of the simulator at random poses in aisl_lab and office and on hand and
edge cases: the same results to 1e-12 (exactly where the readable code decides)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_teach import kernels
from nao_teach.naoqi.services.session import SimSession
from nao_teach.perception import scan as scan_mod
from nao_teach.perception.fusion import (
    LaserSettings,
    _perception_config_of,
    _scan_objects,
    _scan_of_points,
    _segments_are_the_clusters,
    known_radius_measurement,
)
from nao_teach.perception.objects import ObjectConfig, _object_from_points
from nao_teach.robot import Robot
from nao_teach.sim.scenario import load_scenario

pytest.importorskip("numba")

TOL = {"rtol": 1e-12, "atol": 1e-12}


def _scans(name: str, n: int, seed: int) -> list[np.ndarray]:
    """Laser points (N, 2) in R of ``n`` scans at random poses inside the scenario's walls."""
    session = SimSession(load_scenario(name), seed=seed)
    robot = Robot(session)
    walls = session.backend.world.scenario.walls.reshape(-1, 2)
    lo, hi = walls.min(axis=0) + 0.3, walls.max(axis=0) - 0.3
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        xy = rng.uniform(lo, hi)
        session.backend.world.set_true_pose([xy[0], xy[1], rng.uniform(-math.pi, math.pi)])
        out.append(np.array(robot.laser_scan().points, dtype=float))
    return out


@pytest.fixture(scope="module")
def sim_scans() -> list[np.ndarray]:
    return _scans("aisl_lab", 150, 1) + _scans("office", 150, 2)


def _walls(P: np.ndarray, on: bool) -> np.ndarray:
    scan = _scan_of_points(P)
    bounds = scan_mod._segment_bounds(scan, scan_mod.SegmentConfig())
    ends = scan_mod._segment_ends(scan.points, bounds) if bounds else []
    with kernels.compiled(on):
        return scan_mod._wall_directions(scan.points, bounds, ends)


def _same(a: np.ndarray, b: np.ndarray) -> None:
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, **TOL)


def test_wall_directions_on_simulated_scans(sim_scans) -> None:
    n_walls = 0
    for P in sim_scans:
        ref = _walls(P, False)
        _same(_walls(P, True), ref)
        n_walls += len(ref)
    assert n_walls > len(sim_scans)  # the scans hold walls, corners among them


def _corner(n1: int = 30, n2: int = 30, e: float = 0.0, seed: int = 0) -> np.ndarray:
    """Two walls meeting at a right angle at (2, 0.5), n1 then n2 points, noise e [m]."""
    t1 = np.linspace(-1.0, 0.5, n1)[:, None] * [0.0, 1.0] + [2.0, 0.0]
    t2 = np.linspace(2.0, 0.5, n2)[:, None] * [1.0, 0.0] + [0.0, 0.5]
    p = np.vstack([t1, t2[1:]])
    return p + np.random.default_rng(seed).normal(0.0, e, p.shape)


def _wall_with_tail(
    k: int = 3, step: float = 0.01, e: float = 0.002, off: float = 0.0
) -> np.ndarray:
    """A 1.5 m wall of 40 points, ``k`` points of the next wall at each end, ``off`` and then
    each ``step`` further off it and under the corner split's 5 cm: the end trim leaves them
    out."""
    wall = np.linspace([2.0, -1.0], [2.0, 0.5], 40)
    wall += np.random.default_rng(1).normal(0.0, e, wall.shape)
    tail = np.c_[2.0 - off - step * np.arange(1, k + 1), np.full(k, 0.5)]
    return np.vstack([tail[::-1] - [0.0, 1.5], wall, tail])


def _stepped(n: int, k: int, d: float) -> np.ndarray:
    """A 1 m wall of ``n`` points whose first ``k`` stand ``d`` [m] behind it (a recess)."""
    p = np.linspace([2.0, -0.5], [2.0, 0.5], n)
    p[:k, 0] += d
    return p + np.random.default_rng(0).normal(0.0, 1e-4, p.shape)


@pytest.mark.parametrize(
    "pts",
    [
        _wall_with_tail(),
        _wall_with_tail(3, 0.012)[3:],  # at one end only
        _wall_with_tail(12, 0.002),
        _stepped(15, 1, 0.01),  # trimmed, fewer than 15 points are left: not a wall
        _stepped(16, 1, 0.01),  # trimmed to 15
        _stepped(24, 7, 0.01),
        np.r_[
            np.linspace([2.0, -1.0], [2.065, 0.0], 30),
            np.linspace([2.065, 0.0], [2.0, 1.0], 30)[1:],
        ],  # a bend 6.5 cm off its chord: cut
        _corner(),
        _corner(e=0.003),
        _corner(40, 8, e=0.002),  # a corner's few points of the next wall: trimmed
        np.vstack([_corner(e=0.002), _corner(e=0.002)[::-1][1:] + [0.0, 2.0]]),  # a U
        _corner(15, 2),
        np.linspace([1.0, -1.0], [1.0, 1.0], 15),  # the fewest points of a wall
        np.linspace([1.0, -0.39], [1.0, 0.39], 20),  # shorter than min_length
        np.linspace([1.0, -1.0], [1.0, 1.0], 14),  # too few points
        np.vstack([np.linspace([1.0, -1.0], [1.0, 1.0], 20)] * 2)[np.r_[0:20, 20:21]],
    ],
)
def test_wall_directions_hand_cases(pts) -> None:
    for bounds in ([(0, len(pts))], [(0, len(pts) // 2), (len(pts) // 2, len(pts))], []):
        ends = scan_mod._segment_ends(pts, bounds) if bounds else []
        ref = scan_mod._wall_directions(pts, bounds, ends)
        with kernels.compiled():
            _same(scan_mod._wall_directions(pts, bounds, ends), ref)


@pytest.mark.parametrize("where", [0, 7, 29])
def test_wall_directions_nan_points(where) -> None:
    pts = _corner(e=0.002)
    pts[where] = np.nan
    bounds = [(0, len(pts))]
    ends = scan_mod._segment_ends(pts, bounds)
    ref = scan_mod._wall_directions(pts, bounds, ends)
    with kernels.compiled():
        got = scan_mod._wall_directions(pts, bounds, ends)
    assert got.shape == ref.shape
    np.testing.assert_allclose(got, ref, equal_nan=True, **TOL)


def test_the_public_wall_directions_on_both_paths() -> None:
    pts = _corner(e=0.002)
    segs = [np.arange(len(pts))]
    ref = scan_mod.wall_directions(pts, segs)
    assert len(ref) == 2
    with kernels.compiled():
        _same(scan_mod.wall_directions(pts, segs), ref)
        assert scan_mod.wall_directions(pts, []).shape == (0, 3)


def _objects_points(P: np.ndarray) -> list[np.ndarray]:
    """The candidate objects' points of one scan, as the mission cuts them."""
    scan = _scan_of_points(P)
    pcfg = _perception_config_of(LaserSettings())
    bounds = scan_mod._segment_bounds(scan, pcfg.segment)
    ends = scan_mod._segment_ends(scan.points, bounds)
    return [o.points for o in _scan_objects(scan, None, pcfg, bounds, ends)[0]]


def _krm(p, radius, cfg, on):
    with kernels.compiled(on):
        return known_radius_measurement(p, radius, cfg)


def _same_measurement(p, radius, cfg=None) -> None:
    z0, R0 = _krm(p, radius, cfg, False)
    z1, R1 = _krm(p, radius, cfg, True)
    assert z1.shape == (2,) and R1.shape == (2, 2)
    np.testing.assert_allclose(z1, z0, equal_nan=True, **TOL)
    np.testing.assert_allclose(R1, R0, equal_nan=True, **TOL)


def test_known_radius_measurement_on_simulated_objects(sim_scans) -> None:
    n = 0
    for P in sim_scans[::3]:
        for p in _objects_points(P):
            _same_measurement(p, 0.05)
            n += 1
    assert n > 50


@pytest.mark.parametrize(
    "cfg",
    [None, LaserSettings(shape_residual_in_r=False), LaserSettings(laser_sigma=(0.01, 0.0))],
)
def test_known_radius_measurement_hand_cases(cfg) -> None:
    ang = np.linspace(-0.8, 0.8, 9)
    arc = np.c_[2.0 - 0.05 * np.cos(ang), 0.3 + 0.05 * np.sin(ang)]
    noisy = arc + np.random.default_rng(3).normal(0.0, 0.003, arc.shape)
    box = np.c_[np.full(6, 1.5), np.linspace(-0.1, 0.1, 6)]
    for p in (arc, noisy, box, arc[:1], arc[:2], arc[:3], np.array([[1.0, 0.0], [1.0, 0.0]])):
        _same_measurement(p, 0.05, cfg)
    _same_measurement(np.array([[0.0, 0.0], [1.0, 0.0]]), 0.05, cfg)  # a point at the origin
    _same_measurement(np.array([[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]), 0.05, cfg)  # on one ray


def test_known_radius_measurement_checks_on_both_paths() -> None:
    for on in (False, True):
        with kernels.compiled(on):
            with pytest.raises(ValueError, match="radius must be > 0"):
                known_radius_measurement(np.ones((3, 2)), 0.0)
            with pytest.raises(ValueError, match=r"need \(n, 2\) points"):
                known_radius_measurement(np.zeros((0, 2)), 0.05)


def _same_object(p, radius=None, cfg=None, centroid=None, span=None) -> None:
    cfg = cfg or ObjectConfig()
    objs = []
    for on in (False, True):
        with kernels.compiled(on):
            objs.append(_object_from_points(p, radius, cfg, centroid, span))
    a, b = objs
    assert (a.method, a.n_points, a.radius is None) == (b.method, b.n_points, b.radius is None)
    assert b.points is p
    for f in ("center", "range", "bearing", "cov", "width") + (
        () if a.radius is None else ("radius",)
    ):
        np.testing.assert_allclose(getattr(b, f), getattr(a, f), **TOL)


def test_objects_on_simulated_scans(sim_scans) -> None:
    methods = set()
    for P in sim_scans[::3]:
        for p in _objects_points(P):
            _same_object(p)
            _same_object(p, centroid=p.sum(axis=0) / len(p), span=(-0.5, 0.25))
            _same_object(p, radius=0.05)
            with kernels.compiled(False):
                methods.add(_object_from_points(p, None, ObjectConfig()).method)
    assert methods == {"circle", "centroid"}


def test_objects_hand_cases() -> None:
    ang = np.linspace(-0.8, 0.8, 9)
    arc = np.c_[2.0 - 0.05 * np.cos(ang), 0.3 + 0.05 * np.sin(ang)]
    line = np.c_[np.full(8, 1.5), np.linspace(-0.1, 0.1, 8)]  # collinear: no Kåsa circle
    far = np.c_[2.0 + 0.5 * np.cos(ang), 0.5 * np.sin(ang)]  # a circle too large: centroid
    inside = np.c_[2.0 + 0.05 * np.cos(ang), 0.05 * np.sin(ang)]  # centre before the arc
    for p in (arc, line, far, inside, arc[:1], arc[:2], arc[:5], arc[:6]):
        _same_object(p)
        _same_object(p, radius=0.05)
        _same_object(p, cfg=ObjectConfig(min_points_circle=3, max_fit_rms=1.0, max_radius=1.0))
    for on in (False, True):
        with kernels.compiled(on), pytest.raises(ValueError, match="radius must be > 0"):
            _object_from_points(arc, -1.0, ObjectConfig())


def _same_segments(scan, cfg=None) -> None:
    cfg = cfg or scan_mod.SegmentConfig()
    res = []
    for on in (False, True):
        with kernels.compiled(on):
            res.append((scan_mod.breakpoints(scan, cfg), scan_mod._segment_bounds(scan, cfg)))
    (m0, b0), (m1, b1) = res
    assert m1.dtype == m0.dtype and m1.shape == m0.shape
    np.testing.assert_array_equal(m1, m0)
    assert b1 == b0


def test_segments_on_simulated_scans(sim_scans) -> None:
    n_cut = 0
    for P in sim_scans:
        scan = _scan_of_points(P)
        _same_segments(scan)
        _same_segments(scan, scan_mod.SegmentConfig(incidence_deg=20.0, min_points=1))
        with kernels.compiled(False):
            n_cut += int(scan_mod.breakpoints(scan).sum())
    assert n_cut > len(sim_scans)


def _polar(r, a) -> scan_mod.Scan:
    r, a = np.asarray(r, dtype=float), np.asarray(a, dtype=float)
    return scan_mod.Scan(np.c_[r * np.cos(a), r * np.sin(a)], r, a)


def test_segments_hand_cases() -> None:
    step = scan_mod.URG_STEP
    a = np.arange(20) * step
    r = np.full(20, 1.0)
    r_jump = r.copy()
    r_jump[10:] = 1.3  # a range jump
    a_gap = a.copy()
    a_gap[12:] += 5 * step  # beams without return
    a_back = a.copy()
    a_back[[5, 6]] = a_back[[6, 5]]  # out of order: a negative Δφ
    r_nan = r_jump.copy()
    r_nan[4] = np.nan
    a_nan = a.copy()
    a_nan[7] = np.nan
    for rr, aa in [
        ([], []),
        ([1.0], [0.0]),
        ([1.0, 1.0], [0.0, step]),
        ([1.0, 1.5], [0.0, step]),
        ([1.0, 1.0, 1.0], [0.0, 0.0, 0.0]),  # Δφ = 0: the nominal step
        ([1.0] * 5, [0.0, 0.0, 0.0, 0.0, 3 * step]),  # a median Δφ of 0: the nominal step
        ([1.0, 1.0, 2.2, 2.2], np.radians([0.0, 6.0, 12.0, 18.0])),  # Δφ capped at λ / 2
        (r, a),
        (r_jump, a),
        (r, a_gap),
        (r_jump, a_back),
        (r_nan, a),
        (r, a_nan),
    ]:
        _same_segments(_polar(rr, aa))
        _same_segments(_polar(rr, aa), scan_mod.SegmentConfig(min_points=1))


def _same_scan(P) -> None:
    scans = []
    for on in (False, True):
        with kernels.compiled(on):
            scans.append(_scan_of_points(P))
    a, b = scans
    for f in ("points", "ranges", "angles"):
        assert getattr(b, f).shape == getattr(a, f).shape
        np.testing.assert_allclose(getattr(b, f), getattr(a, f), equal_nan=True, **TOL)


def test_scan_of_points(sim_scans) -> None:
    for P in sim_scans[::10]:
        _same_scan(P)
        _same_scan(P[::-1])  # out of order: sorted
    P = sim_scans[0].copy()
    P[5] = np.nan
    for Q in (P, np.zeros((0, 2)), np.array([[1.0, 0.5]]), np.array([[1.0, 0.5], [1.0, -0.5]])):
        _same_scan(Q)


def _clusters_test(pts, means, seg_of, on) -> bool:
    with kernels.compiled(on):
        return _segments_are_the_clusters(pts, means, seg_of)


def test_segments_are_the_clusters(sim_scans) -> None:
    answers = []
    for P in sim_scans:
        scan = _scan_of_points(P)
        bounds = scan_mod._segment_bounds(scan, scan_mod.SegmentConfig())
        ext = (
            scan_mod._extents(
                scan_mod._segment_ends(scan.points, bounds), [b - a for a, b in bounds]
            )
            if bounds
            else []
        )
        bounds = [ab for ab, e in zip(bounds, ext, strict=True) if e <= 0.6]  # no walls
        if not bounds:
            continue
        pts = np.concatenate([scan.points[a:b] for a, b in bounds])
        means = np.array([scan.points[a:b].sum(axis=0) / (b - a) for a, b in bounds])
        seg_of = np.repeat(np.arange(len(bounds)), [b - a for a, b in bounds])
        for m in (means, means[::-1].copy()):  # the right means, and the wrong ones
            ref = _clusters_test(pts, m, seg_of, False)
            assert _clusters_test(pts, m, seg_of, True) is ref
            answers.append(ref)
    assert True in answers and False in answers
    pts = np.array([[0.0, 0.0], [1.0, 0.0]])
    for gap in (0.0, 0.5e-4, 2e-4):  # a point just nearer another mean, on the margin, beyond
        means = np.array([[0.5 - gap, 0.0], [0.5 + gap, 0.0]])
        seg_of = np.array([0, 1])
        assert _clusters_test(pts, means, seg_of, True) is _clusters_test(pts, means, seg_of, False)


def test_segment_means_are_numpy_s_sums(sim_scans) -> None:
    from nao_teach.perception import _fusion_kernels

    for P in sim_scans[::5]:
        lengths = [
            b - a for a, b in scan_mod._segment_bounds(_scan_of_points(P), scan_mod.SegmentConfig())
        ]
        stops = np.cumsum(lengths)
        ref = [P[b - n : b].sum(axis=0) / n for n, b in zip(lengths, stops, strict=True)]
        got = _fusion_kernels.segment_means(P, np.array(lengths, dtype=np.int64))
        np.testing.assert_array_equal(got, np.array(ref).reshape(-1, 2))  # the same sums: exact


def test_scan_objects_on_both_paths(sim_scans) -> None:
    pcfg = _perception_config_of(LaserSettings())
    for P in sim_scans[::4]:
        scan = _scan_of_points(P)
        bounds = scan_mod._segment_bounds(scan, pcfg.segment)
        ends = scan_mod._segment_ends(scan.points, bounds)
        res = []
        for on in (False, True):
            with kernels.compiled(on):
                res.append(_scan_objects(scan, [0.1, 0.5], pcfg, bounds, ends, True, (-2.0, 2.0)))
        (o0, s0), (o1, s1) = res
        assert len(o0) == len(o1) and s0 == s1
        for a, b in zip(o0, o1, strict=True):
            assert a.method == b.method and a.n_points == b.n_points
            np.testing.assert_allclose(b.center, a.center, **TOL)
            np.testing.assert_allclose(b.cov, a.cov, **TOL)


def test_perceive_points_on_both_paths() -> None:
    """The whole perception step of the mission (mission.steps.perceive) at random poses."""
    from nao_teach.mission.steps import perceive

    session = SimSession(load_scenario("office"), seed=4)
    robot = Robot(session)
    walls = session.backend.world.scenario.walls.reshape(-1, 2)
    rng = np.random.default_rng(4)
    n_marks = 0
    for _ in range(40):
        xy = rng.uniform(walls.min(axis=0) + 0.3, walls.max(axis=0) - 0.3)
        session.backend.world.set_true_pose([xy[0], xy[1], rng.uniform(-math.pi, math.pi)])
        points, marks = robot.laser_scan().points, robot.landmarks()
        out = []
        for on in (False, True):
            with kernels.compiled(on):
                out.append(perceive(points, marks, robot.mark_size))
        a, b = out
        _same(b.walls, a.walls)
        _same(b.obstacles, a.obstacles)
        _same(b.obstacle_radii, a.obstacle_radii)
        assert [m.id for m in b.landmarks] == [m.id for m in a.landmarks]
        for ma, mb in zip(a.landmarks, b.landmarks, strict=True):
            np.testing.assert_allclose(mb.z, ma.z, **TOL)
            np.testing.assert_allclose(mb.R, ma.R, **TOL)
        n_marks += sum(m.id is not None for m in a.landmarks)
    assert n_marks > 5  # labelled landmarks were measured (the known-radius fits ran)


def test_the_kernels_median_is_numpy_s() -> None:
    from nao_teach.perception import _scan_kernels

    rng = np.random.default_rng(0)
    for trial in range(3000):
        n = int(rng.integers(1, 80))
        v = rng.integers(0, 5, n).astype(float) if trial % 2 else rng.random(n)  # ties, or none
        w = v.copy()
        assert _scan_kernels._median(v) == np.median(v)
        np.testing.assert_array_equal(v, w)  # the input is left as it was
    assert math.isnan(_scan_kernels._median(np.array([1.0, np.nan, 2.0])))


def test_a_scan_of_mismatched_arrays_is_refused_not_read_past() -> None:
    bad = scan_mod.Scan(np.zeros((5, 2)), np.ones(3), np.arange(5.0))
    with kernels.compiled(), pytest.raises(ValueError, match=r"ranges \(3,\)"):
        scan_mod.breakpoints(bad)
    pts3 = np.c_[_corner(), np.zeros(len(_corner()))]  # (N, 3): the readable code's error
    for on in (False, True):
        with kernels.compiled(on), pytest.raises(ValueError):
            scan_mod.wall_directions(pts3, [np.arange(len(pts3))])
