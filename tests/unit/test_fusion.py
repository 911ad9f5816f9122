"""Landmark or obstacle? (paper Fig. 7): matching, fusion, and the whole perception step."""

from __future__ import annotations

import math

import numpy as np
import pytest

import nao_teach.sim.sensors as sim
import nao_teach.sim.world as world_mod
from nao_teach.geometry import range_bearing, ray_cast
from nao_teach.perception import (
    Detection,
    FusionConfig,
    PerceptionConfig,
    detections_from_landmark_detected,
    fuse,
    laser_objects,
    match_by_bearing,
    object_from_points,
    perceive,
)

pytestmark = pytest.mark.timeout(60)


def test_match_one_to_one_hungarian_beats_greedy():
    # greedy nearest would give detection 0 the object at 0.05 and leave detection 1 unmatched;
    # the assignment pairs both within the gate.
    pairs = match_by_bearing([0.0, 0.09], [0.05, -0.06], 0.1)
    assert sorted(pairs) == [(0, 1), (1, 0)]


def test_match_gates():
    assert match_by_bearing([0.0], [0.2], 0.1) == []
    assert match_by_bearing([], [0.1], 0.1) == [] and match_by_bearing([0.1], [], 0.1) == []
    # wrap-around: +pi and -pi are the same direction
    assert match_by_bearing([np.pi - 0.01], [-np.pi + 0.01], 0.1) == [(0, 0)]
    # a range gate keeps a far landmark off the near obstacle at the same bearing
    assert match_by_bearing([0.0], [0.0], 0.1, [2.5], [0.9]) == []
    assert match_by_bearing([0.0], [0.0], 0.1, [1.0], [0.9]) == [(0, 0)]
    assert match_by_bearing([0.0], [0.0], 0.1, [np.nan], [0.9]) == [(0, 0)]


def _obj(x, y, r=0.06):
    phi = np.arctan2(-y, -x) + np.linspace(-1.2, 1.2, 15)
    return object_from_points(np.c_[x + r * np.cos(phi), y + r * np.sin(phi)])


def test_fuse_landmarks_and_obstacles():
    objs = [_obj(1.0, 0.5), _obj(1.2, 0.0, 0.12), _obj(0.9, -0.5)]
    dets = [
        Detection(7, float(np.arctan2(0.5, 1.0)), 0.1),
        Detection(None, 0.0, 0.2),  # an unknown blob: obstacle
        Detection(3, 0.9, 0.1),  # seen by the camera, no laser object there
    ]
    meas, obstacles = fuse(dets, objs)
    assert [m.id for m in meas] == [7]
    assert meas[0].range == pytest.approx(np.hypot(1.0, 0.5), abs=0.02)
    np.testing.assert_allclose(meas[0].z, [meas[0].range, meas[0].bearing])
    assert meas[0].R.shape == (2, 2) and np.all(np.linalg.eigvalsh(meas[0].R) > 0)
    assert len(obstacles) == 2  # the unknown blob's object and the unseen one
    # nothing is a landmark without a recognised detection
    assert fuse([], objs)[0] == [] and len(fuse([], objs)[1]) == 3


def test_known_radius_refit_and_camera_only():
    objs = [_obj(1.0, 0.0)]
    meas, _ = fuse([Detection(1, 0.0, 0.1)], objs, FusionConfig(landmark_radius={1: 0.06}))
    assert meas[0].range == pytest.approx(1.0, abs=1e-6)  # exact arc → exact centre
    cfg = FusionConfig(camera_only=True)
    meas, _ = fuse([Detection(2, 0.3, 0.05, range=2.4)], objs, cfg)
    assert [(m.id, m.source) for m in meas] == [(2, "camera")]
    assert meas[0].cov[0, 0] == pytest.approx((0.1 * 2.4) ** 2)


def test_landmark_detected_conversion():
    size = 0.12
    d_true = 1.3
    sx = 2 * np.arctan(size / (2 * d_true))
    value = [
        [10, 5000],
        [[[0, 0.2, 0.1, sx, sx, 0.0], [64]], [[0, -0.3, 0.1, sx, sx, 0.0], [68]]],
        [0.0, 0.0, 0.5, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.5, 0.0, 0.0, 0.0],
        "CameraTop",
    ]
    dets = detections_from_landmark_detected(value, mark_size=size)
    assert [d.id for d in dets] == [68, 64]  # sorted by bearing
    assert dets[1].bearing == pytest.approx(0.2) and dets[1].range == pytest.approx(d_true)
    assert dets[1].width == pytest.approx(sx)
    assert detections_from_landmark_detected([]) == []
    assert detections_from_landmark_detected(value)[0].range is None  # size unknown
    # a camera turned left by 0.1 rad and 5 cm ahead: bearing and range are moved into R
    value[2] = [0.05, 0.0, 0.5, 0.0, 0.0, 0.1]
    d = detections_from_landmark_detected(value, mark_size={64: size, 68: size})[1]
    p = np.array([0.05, 0.0]) + d_true * np.array([np.cos(0.3), np.sin(0.3)])
    assert d.range == pytest.approx(np.hypot(*p)) and d.bearing == pytest.approx(
        np.arctan2(p[1], p[0])
    )
    with pytest.raises(ValueError, match=r"LandmarkDetected\[1\]\[0\]"):
        detections_from_landmark_detected([[0, 0], [["bad"]], [0] * 6, [0] * 6, "CameraTop"])


# -- in the simulator --------------------------------------------------------------------------


def _poses(sc, rng, n, clearance=0.35):
    """Seeded poses on the robot's side of the room, clear of every object."""
    objs = [np.array(o.shape.center) for o in (*sc.landmarks, *sc.obstacles)]
    out = []
    while len(out) < n:
        x, y = rng.uniform([0.3, -0.7], [3.0, 0.7])
        if all(np.hypot(x - c[0], y - c[1]) > clearance for c in objs):
            out.append([x, y, rng.uniform(-0.8, 0.8)])
    return out


def test_perceive_in_the_simulator_with_naomarks():
    sc = world_mod.load_scenario("aisl_lab")
    w = world_mod.World(sc, seed=0)
    rng = np.random.default_rng(4)
    cam = sim.CameraModel()
    cfg = PerceptionConfig(fusion=FusionConfig(landmark_radius=0.06))
    n_meas, n_expected, errs = 0, 0, []
    for pose in _poses(sc, rng, 100):
        w.set_true_pose(pose)
        X = w.true_pose()
        rows = sim.laser_rows(w, sim.LaserConfig.paper(), rng)
        value = sim.landmark_detected_value(w, cam, 0.0, rng)
        dets = detections_from_landmark_detected(value, mark_size=0.12)
        meas, obstacles = perceive(rows, dets, cfg)
        # every landmark the camera recognises and the laser reaches is measured
        g = w.geometry()
        for d in dets:
            r, b = range_bearing(X, np.array(sc.landmark(d.id).shape.center))
            _, hit = ray_cast(X[:2], [X[2] + b], 1.45, g.segments, g.circles)
            laser_sees = hit[0] >= 0 and g.owners[hit[0]] == ("landmark", d.id)
            if laser_sees and r + 0.06 < 1.45 and abs(b) < np.pi / 2 - 0.1:
                n_expected += 1
                assert d.id in [m.id for m in meas]
        ob = np.array(sc.obstacles[0].shape.center)
        r_ob, b_ob = range_bearing(X, ob)
        for m in meas:
            r, b = range_bearing(X, np.array(sc.landmark(m.id).shape.center))
            errs.append((m.range - r, float(np.angle(np.exp(1j * (m.bearing - b))))))
            n_meas += 1
            # no obstacle ever reported as a landmark
            assert not (abs(m.range - r_ob) < 0.1 and abs(m.bearing - b_ob) < 0.1)
        # the obstacle, when inside the laser's reach and view, is among the obstacles
        if r_ob - 0.12 < 1.4 and abs(b_ob) < 1.4:
            assert any(abs(o.bearing - b_ob) < 0.1 for o in obstacles)
    e = np.abs(np.array(errs))
    assert n_meas >= n_expected >= 15
    assert np.all(e[:, 0] < 0.03) and np.all(e[:, 1] < 0.03)
    assert np.median(e[:, 0]) < 0.005


def test_laser_objects_choose_k_without_camera():
    sc = world_mod.load_scenario("aisl_lab")
    w = world_mod.World(sc, seed=0)
    w.set_true_pose([1.2, 0.1, 0.0])  # landmark 1 at 0.5 m left, obstacle 0.8 m ahead, walls
    rows = sim.laser_rows(w, sim.LaserConfig.paper(), np.random.default_rng(0))
    objs = laser_objects(rows)
    X = w.true_pose()
    items = (*sc.landmarks, *sc.obstacles)
    expect = [(*range_bearing(X, np.array(o.shape.center)), o.shape.radius) for o in items]
    seen = [(r, b) for r, b, rad in expect if r - rad < 1.49 and abs(b) < np.pi / 2 - 0.1]
    assert len(seen) == 3
    for r, b in seen:  # each object once, at its place (centre from the circle fit)
        near = [o for o in objs if abs(o.bearing - b) < 0.05]
        assert len(near) == 1 and abs(near[0].range - r) < 0.05
    # the long walls are dropped; a short wall fragment cut off by the range filter and by
    # the landmark's shadow remains (an unknown object is an obstacle)
    assert len(objs) <= len(seen) + 1


def test_empty_and_degenerate_scans():
    assert perceive([[0, 0.0, 0, 0]] * 682, []) == ([], [])
    assert perceive([], [Detection(1, 0.0, 0.1)]) == ([], [])
    one = [[800, 0.0, 800, 0]] + [[0, 0.0, 0, 0]] * 681
    assert perceive(one, []) == ([], [])  # a single point is not an object
    nan_rows = [[np.nan, 0.1, 0, 0]] * 5 + [[0, 0.0, 0, 0]] * 677
    assert perceive(nan_rows, []) == ([], [])


def test_skipping_kmeans_when_the_segments_are_the_clusters_changes_nothing(monkeypatch):
    """scan_objects skips k-means when Lloyd would converge on the segments at once; with the
    skip switched off (k-means always runs) every object must come out the same, on office scans
    (touching objects included) and the aisl_lab room."""
    import nao_teach.perception.fusion as fusion

    real = fusion._segments_are_the_clusters
    used = []
    for name, seed in (("office", 5), ("aisl_lab", 6)):
        sc = world_mod.load_scenario(name)
        w = world_mod.World(sc, seed=0)
        rng = np.random.default_rng(seed)
        cam = sim.CameraModel()
        for pose in _poses(sc, rng, 25):
            w.set_true_pose(pose)
            rows = sim.laser_rows(w, sim.LaserConfig(), rng)
            dets = detections_from_landmark_detected(
                sim.landmark_detected_value(w, cam, 0.0, rng), mark_size=0.12
            )
            cam_b = [d.bearing for d in dets] if dets else None
            cfg = PerceptionConfig(max_range=4.0, min_angle=-2.0, max_angle=2.0)
            monkeypatch.setattr(fusion, "_segments_are_the_clusters", lambda *a: False)
            slow = laser_objects(rows, cam_b, cfg)
            monkeypatch.setattr(
                fusion, "_segments_are_the_clusters", lambda *a: used.append(real(*a)) or used[-1]
            )
            fast = laser_objects(rows, cam_b, cfg)
            assert len(fast) == len(slow)
            for a, b in zip(fast, slow, strict=True):
                assert np.array_equal(a.points, b.points)
                assert np.array_equal(a.center, b.center) and np.array_equal(a.cov, b.cov)
    assert sum(used) > 20  # the skip did happen (its refusal: the hand-worked test below)


def test_segments_are_the_clusters_hand_worked():
    import nao_teach.perception.fusion as fusion

    pts = np.array([[0.0, 0.0], [0.1, 0.0], [1.0, 0.0], [1.1, 0.0]])
    seg_of = np.array([0, 0, 1, 1])
    means = np.array([[0.05, 0.0], [1.05, 0.0]])
    assert fusion._segments_are_the_clusters(pts, means, seg_of)
    # a point of segment 0 nearer segment 1's mean: Lloyd would move it, no skip
    pts2 = np.array([[0.0, 0.0], [0.9, 0.0], [1.0, 0.0], [1.1, 0.0]])
    means2 = np.array([[0.45, 0.0], [1.05, 0.0]])
    assert not fusion._segments_are_the_clusters(pts2, means2, seg_of)


def test_scan_objects_names_nan_points():
    """Points are checked once in scan_objects (not per object): a NaN is named there."""
    from nao_teach.perception.fusion import scan_objects
    from nao_teach.perception.scan import Scan

    ang = np.linspace(-0.1, 0.1, 8)
    pts = np.c_[np.cos(ang), np.sin(ang)]
    pts[3] = np.nan
    scan = Scan(pts, np.ones(8), ang)
    with pytest.raises(ValueError, match="scan_objects: .*NaN"):
        scan_objects(scan, None, PerceptionConfig(), segments=[np.arange(8)])


def _touching_objects_scan(rng):
    """Points in R of four 0.1 m arcs and a 0.45 m flat piece (longer than
    ``single_object_size``), 1.5 m away at bearings −1 … 1 rad, with 5 mm of noise."""
    parts = []
    for b in (-1.0, -0.5, 0.0, 0.5):
        c = 1.5 * np.array([np.cos(b), np.sin(b)])
        t = b + np.pi + np.linspace(-1.0, 1.0, 12)
        parts.append(c + 0.1 * np.c_[np.cos(t), np.sin(t)])
    c = 1.5 * np.array([np.cos(1.0), np.sin(1.0)])
    u = np.array([-np.sin(1.0), np.cos(1.0)])
    parts.append(c + np.linspace(-0.225, 0.225, 30)[:, None] * u)
    P = np.concatenate(parts)
    return P + rng.normal(0.0, 0.005, P.shape)


def test_skipping_the_choice_of_k_when_it_cannot_matter_changes_nothing(monkeypatch):
    """Without a camera, scan_objects skips choose_k when no candidate k exceeds the number of
    segments (its answer would be raised to that number); forced to search (the module's
    ``any`` made always true), every object must come out the same."""
    import nao_teach.perception.fusion as fusion

    real = fusion.choose_k
    calls = []
    monkeypatch.setattr(fusion, "choose_k", lambda *a, **kw: calls.append(1) or real(*a, **kw))
    skipped = searched = 0
    for seed in range(3):
        scan = fusion._scan_of_points(_touching_objects_scan(np.random.default_rng(seed)))
        for k_max in (4, 5, 6, 7):
            cfg = PerceptionConfig(k_max=k_max)
            monkeypatch.delattr(fusion, "any", raising=False)
            n0 = len(calls)
            fast = fusion.scan_objects(scan, None, cfg)
            n1 = len(calls)
            monkeypatch.setattr(fusion, "any", lambda it: True, raising=False)
            slow = fusion.scan_objects(scan, None, cfg)
            searched += n1 - n0
            skipped += len(calls) - n1 - (n1 - n0)
            assert len(fast) == len(slow)
            for a, b in zip(fast, slow, strict=True):
                assert np.array_equal(a.points, b.points)
                assert np.array_equal(a.center, b.center) and np.array_equal(a.cov, b.cov)
    assert skipped > 0 and searched > 0


def test_float_matching_equals_match_by_bearing():
    """The mission's float matching gives match_by_bearing's pairs: random detections and
    objects (conflicts, where the Hungarian assignment decides, and one-to-one gates), ranges
    known or NaN."""
    from nao_teach.perception.fusion import _match_by_bearing_floats

    rng = np.random.default_rng(3)
    n_direct = n_hungarian = 0
    for _ in range(400):
        nd, no = rng.integers(0, 5), rng.integers(0, 6)
        db, ob = rng.uniform(-1.0, 1.0, nd).tolist(), rng.uniform(-1.0, 1.0, no).tolist()
        dr = [float(v) if rng.random() < 0.5 else math.nan for v in rng.uniform(0.2, 3.0, nd)]
        orr = rng.uniform(0.2, 3.0, no).tolist()
        gate = float(rng.choice([0.05, 0.3, 1.0]))
        ref = match_by_bearing(db, ob, gate, dr, orr, (0.15, 0.25))
        got = _match_by_bearing_floats(db, ob, gate, dr, orr, (0.15, 0.25))
        assert got == ref
        ok = [(i, j) for i in range(nd) for j in range(no) if abs(db[i] - ob[j]) <= gate]
        if len({i for i, _ in ok}) < len(ok) or len({j for _, j in ok}) < len(ok):
            n_hungarian += 1
        else:
            n_direct += 1
    assert n_direct > 50 and n_hungarian > 50


def test_scan_objects_with_its_segments_given_is_the_same():
    """scan_objects(segments=segment(scan)) gives the objects it finds on its own (the given
    segments are gathered into a scan of contiguous runs), with and without a camera count."""
    from nao_teach.perception import fusion
    from nao_teach.perception.scan import segment

    for seed in range(4):
        scan = fusion._scan_of_points(_touching_objects_scan(np.random.default_rng(seed)))
        segs = segment(scan)
        for cam in (None, [-1.0, -0.5, 0.0, 0.5, 1.0]):
            a = fusion.scan_objects(scan, cam, PerceptionConfig())
            b = fusion.scan_objects(scan, cam, PerceptionConfig(), segments=segs)
            assert len(a) == len(b) > 0
            for u, v in zip(a, b, strict=True):
                assert np.array_equal(u.points, v.points) and np.array_equal(u.cov, v.cov)
                assert u.bearing == v.bearing and u.width == v.width


def test_known_radius_measurement_is_its_textbook_parts():
    """known_radius_measurement shares the fit's offsets and ranges with the covariance: the
    same z and R, bit for bit, as fit_circle_known_radius → known_radius_center_cov →
    range_bearing_cov (plus the shape term), on noisy arcs, a box corner and one point."""
    from nao_teach.perception.fusion import LaserSettings, known_radius_measurement
    from nao_teach.perception.objects import (
        fit_circle_known_radius,
        known_radius_center_cov,
        range_bearing_cov,
    )

    rng = np.random.default_rng(11)
    cfg = LaserSettings()
    cases = []
    for _ in range(40):
        c = rng.uniform(0.5, 3.0) * np.array([1.0, rng.uniform(-1.0, 1.0)])
        t = np.pi + math.atan2(c[1], c[0]) + np.linspace(-1.2, 1.2, int(rng.integers(3, 40)))
        cases.append(c + 0.06 * np.c_[np.cos(t), np.sin(t)] + rng.normal(0, 0.003, (len(t), 2)))
    cases += [np.array([[1.0, 0.0], [1.0, 0.1], [1.1, 0.1]]), np.array([[1.2, 0.3]])]
    for p in cases:
        z, R = known_radius_measurement(p, 0.06, cfg)
        c, rms = fit_circle_known_radius(p, 0.06)
        ranges = np.hypot(p[:, 0], p[:, 1])
        s_b = np.maximum(cfg.laser_sigma[0], cfg.laser_sigma[1] * ranges)
        cov = known_radius_center_cov(p, c, s_b)
        if not np.all(np.isfinite(cov)):
            cov = np.eye(2) * (0.06**2 + float(s_b.max()) ** 2)
        ref = range_bearing_cov(c, cov, cfg.objects)
        n = len(p)
        if n > 2:
            e2 = max(0.0, rms**2 - float((s_b @ s_b) / n) * (n - 2) / n)
            r = float(np.hypot(*c))
            ref[0, 0] += 4.0 * e2
            ref[1, 1] += 4.0 * e2 / max(r, 1e-3) ** 2
        assert np.array_equal(z, [np.hypot(*c), math.atan2(c[1], c[0])])
        assert np.array_equal(R, ref)
