"""sim/sensors.py: URG-04LX rows vs pymunk, sonar cones, camera detections and images."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from nao_teach.sim import sensors as S
from nao_teach.sim.nao import SimNao
from nao_teach.sim.world import ROBOT_RADIUS, World, load_scenario, scenario_names

pytestmark = pytest.mark.timeout(60)

ROOM = {
    "name": "box_room",
    "walls": [
        [[-1.0, -3.0], [5.0, -3.0]],
        [[5.0, -3.0], [5.0, 3.0]],
        [[5.0, 3.0], [-1.0, 3.0]],
        [[-1.0, 3.0], [-1.0, -3.0]],
    ],
    "landmarks": [],
    "obstacles": [],
    "robot": {"start": [0.0, 0.0, 0.0]},
    "goal": [4.5, 2.5, 0.0],
}


def _room(landmarks=(), obstacles=()):
    d = copy.deepcopy(ROOM)
    d["landmarks"] = list(landmarks)
    d["obstacles"] = list(obstacles)
    return World(d)


def _lm(i, x, y, r=0.06, **kw):
    return {"id": i, "shape": "circle", "center": [x, y], "radius": r, **kw}


# -------------------------------------------------------------------------------------- laser


def test_laser_angles_urg_layout():
    a = S.laser_angles()
    # the 1.14 ALLaser page: 683 points, steps 44..726, 240 degrees
    assert a.shape == (683,) == (S.N_BEAMS,)
    assert a[0] == pytest.approx((44 - 384) * 2 * math.pi / 1024)
    assert a[-1] == pytest.approx((726 - 384) * 2 * math.pi / 1024)
    assert np.allclose(np.diff(a), 2 * math.pi / 1024)
    assert math.degrees(a[-1] - a[0]) == pytest.approx(239.77, abs=0.01)  # 682 steps, ~240°


def test_laser_rows_types_units_and_padding():
    w = World("aisl_lab", seed=0)
    rows = S.laser_rows(w, S.LaserConfig.paper(), np.random.default_rng(0))
    assert len(rows) == 683 and all(len(r) == 4 for r in rows)
    passing = [r for r in rows if r != [0, 0, 0, 0]]
    n = len(passing)
    assert 0 < n < 683
    assert rows[:n] == passing  # packed at the front
    assert all(r == [0, 0, 0, 0] and all(type(v) is float for v in r) for r in rows[n:])
    for length, ang, x, y in passing:
        # floats, as a robot's ALValue holds them; lengths and coordinates whole millimetres
        assert all(type(v) is float for v in (length, ang, x, y))
        assert length == round(length) and x == round(x) and y == round(y)
        assert 20 <= length <= 1500 and -math.pi / 2 <= ang <= math.pi / 2
        # x, y are the point in R in mm (rounded from the same length)
        assert abs(x - length * math.cos(ang)) <= 0.5 + 1e-9
        assert abs(y - length * math.sin(ang)) <= 0.5 + 1e-9
    angles = [r[1] for r in passing]
    assert angles == sorted(angles)  # step order
    # mm: the beam straight ahead from (0.3, 0) meets the obstacle at x = 2.0 - 0.12 -> 1580 mm
    full = S.laser_rows(w)  # default: all beams, 20..5600 mm, no noise
    ahead = [r for r in full if r != [0, 0, 0, 0] and abs(r[1]) < 1e-9]
    assert ahead[0][0] == 1580 and ahead[0][2] == 1580 and ahead[0][3] == 0


def test_laser_filters_opening_angle_and_detecting_length():
    w = World("aisl_lab")
    cfg = S.LaserConfig(min_angle=-0.5, max_angle=0.25, min_length_mm=1000, max_length_mm=2500)
    rows = [r for r in S.laser_rows(w, cfg) if r != [0, 0, 0, 0]]
    r_all = S.laser_ranges(w)
    a = S.laser_angles()
    mm = np.rint(r_all * 1000)
    expect = (a >= -0.5) & (a <= 0.25) & (mm >= 1000) & (mm <= 2500)
    assert len(rows) == int(expect.sum()) > 0
    assert int(expect.sum()) < int(((a >= -0.5) & (a <= 0.25)).sum())  # the length cut bites
    assert [r[0] for r in rows] == mm[expect].astype(int).tolist()
    for bad in (
        dict(min_angle=-3.0),
        dict(max_angle=2.5),
        dict(min_angle=0.5, max_angle=0.1),
        dict(min_length_mm=10),
        dict(max_length_mm=6000),
        dict(min_length_mm=20.5),
    ):
        with pytest.raises(ValueError, match="LaserConfig"):
            S.LaserConfig(**bad)


@pytest.mark.parametrize("name", scenario_names())
def test_laser_matches_pymunk_beam_by_beam(name):
    """Noise off, every beam within 1 mm of pymunk's segment_query_first, at poses along the way."""
    sc = load_scenario(name)
    w = World(sc)
    rng = np.random.default_rng(7)
    lo = sc.walls.reshape(-1, 2).min(axis=0) + 0.2
    hi = sc.walls.reshape(-1, 2).max(axis=0) - 0.2
    objs = [lm.shape for lm in sc.landmarks] + [ob.shape for ob in sc.obstacles]
    poses = [sc.start]
    while len(poses) < 25:
        p = rng.uniform(lo, hi)
        if min(s.distance(p) for s in objs) > ROBOT_RADIUS:
            poses.append(np.array([*p, rng.uniform(-math.pi, math.pi)]))
    for X in poses:
        w.set_true_pose(X)
        ours = S.laser_ranges(w)
        peer = S.laser_ranges_pymunk(w)
        assert np.array_equal(np.isfinite(ours), np.isfinite(peer)), X
        ok = np.isfinite(ours)
        assert np.max(np.abs(ours[ok] - peer[ok])) < 1e-3, X
        assert np.all(ours[ok] > ROBOT_RADIUS)  # never its own body


def test_laser_sees_pushed_obstacle_where_it_is():
    w = World("aisl_lab")
    w.set_body_velocity([0.1, 0, 0])
    w.step(19.0)
    w.set_body_velocity([0, 0, 0])
    w.step(1.0)
    assert w.objects_moved() == 1
    ours, peer = S.laser_ranges(w), S.laser_ranges_pymunk(w)
    ok = np.isfinite(ours)
    assert np.max(np.abs(ours[ok] - peer[ok])) < 1e-3


def test_laser_noise_urg_like():
    d = copy.deepcopy(ROOM)
    d["walls"] += [[[-1.0, 0.8], [5.0, 0.8]], [[-1.0, -0.8], [5.0, -0.8]]]  # a 1.6 m corridor
    w = World(d)  # side walls 0.8 m away, the end wall 5 m ahead
    truth = S.laser_ranges(w)
    rng = np.random.default_rng(3)
    samples = np.array([S.laser_ranges(w, rng) for _ in range(200)])
    err = samples - truth
    near = truth < 1.0
    far = truth > 2.0
    sd_near = err[:, near].std()
    rel_far = (err[:, far] / truth[far]).std()
    assert 0.004 < sd_near < 0.006  # ±10 mm as 2σ
    assert 0.004 < rel_far < 0.006  # ±1 % as 2σ
    assert abs(err[:, near].mean()) < 5e-4


# -------------------------------------------------------------------------------------- sonar


def test_sonar_cones():
    # nothing within 2.55 m in front: the walls are 5 m ahead and 3 m to the sides
    w = _room()
    assert S.sonar(w) == (S.SONAR_MAX, S.SONAR_MAX)
    # an obstacle 1 m out at +40° is in the left cone (-5°..55°) only
    a = math.radians(40)
    w = _room(obstacles=[{"shape": "circle", "center": [math.cos(a), math.sin(a)], "radius": 0.1}])
    left, right = S.sonar(w)
    assert right == S.SONAR_MAX
    d = math.hypot(math.cos(a) - S.SONAR_X, math.sin(a)) - 0.1
    assert left == pytest.approx(d, abs=2e-3)
    # mirrored: the right cone
    w = _room(obstacles=[{"shape": "circle", "center": [math.cos(a), -math.sin(a)], "radius": 0.1}])
    left, right = S.sonar(w)
    assert left == S.SONAR_MAX and right == pytest.approx(d, abs=2e-3)
    # straight ahead both cones (they overlap by ±5°); at 70° neither
    w = _room(obstacles=[{"shape": "circle", "center": [1.2, 0.0], "radius": 0.1}])
    assert S.sonar(w) == pytest.approx((1.2 - 0.1 - S.SONAR_X,) * 2, abs=2e-3)
    b = math.radians(70)
    w = _room(obstacles=[{"shape": "circle", "center": [math.cos(b), math.sin(b)], "radius": 0.05}])
    assert S.sonar(w) == (S.SONAR_MAX, S.SONAR_MAX)


def test_sonar_too_close_reads_minimum_and_noise():
    w = _room(obstacles=[{"shape": "circle", "center": [0.35, 0.0], "radius": 0.1}])
    assert S.sonar(w) == (S.SONAR_MIN, S.SONAR_MIN)
    w = _room(obstacles=[{"shape": "circle", "center": [1.2, 0.0], "radius": 0.1}])
    rng = np.random.default_rng(0)
    vals = np.array([S.sonar(w, rng)[0] for _ in range(300)])
    assert vals.std() == pytest.approx(S.SONAR_SIGMA, rel=0.2)
    assert vals.mean() == pytest.approx(1.2 - 0.1 - S.SONAR_X, abs=2e-3)


# ------------------------------------------------------------------------------------- camera


def test_detection_alpha_size_and_range():
    w = _room(landmarks=[_lm(5, 1.5, 0.4)])
    marks = S.landmark_detections(w)
    assert len(marks) == 1
    (shape, ids) = marks[0]
    assert ids == [5] and shape[0] == 1 and shape[5] == 0.0
    alpha, beta, sx, sy = shape[1:5]
    assert alpha == pytest.approx(math.atan2(0.4, 1.5))  # positive left
    d = math.hypot(1.5, 0.4)
    assert 0.12 / (2 * math.tan(sx / 2)) == pytest.approx(d)  # range from the known size
    assert sy == sx
    assert beta == pytest.approx(math.atan2(0.5 - 0.45 / 2, d))  # mid-height below the axis
    w = _room(landmarks=[_lm(5, 1.5, -0.4)])
    assert S.landmark_detections(w)[0][0][1] < 0  # right is negative


def test_detection_field_of_view_and_range_limit():
    half = math.radians(60.9) / 2
    for ang, seen in [(half - 0.08, True), (half + 0.05, False), (-half + 0.08, True)]:
        w = _room(landmarks=[_lm(1, 2 * math.cos(ang), 2 * math.sin(ang))])
        assert bool(S.landmark_detections(w)) is seen, ang
    w = _room(landmarks=[_lm(1, 3.5, 0.0)])  # beyond max_range 3 m
    assert S.landmark_detections(w) == []
    w = _room(landmarks=[_lm(1, -1.0 + 0.5, 0.0)])  # behind
    assert S.landmark_detections(w) == []
    w = _room(landmarks=[_lm(1, 0.35, 0.0)])  # so close its middle is below the image
    assert S.landmark_detections(w) == []


def test_detection_occlusion_and_obstacles_never_marks():
    lm = _lm(2, 2.0, 0.0)
    w = _room(landmarks=[lm])
    assert len(S.landmark_detections(w)) == 1
    tall = {"shape": "circle", "center": [1.0, 0.0], "radius": 0.1, "height": 0.6}
    w = _room(landmarks=[lm], obstacles=[tall])
    assert S.landmark_detections(w) == []  # hidden behind the obstacle
    w = _room(landmarks=[lm], obstacles=[{**tall, "center": [1.0, 0.3]}])
    assert len(S.landmark_detections(w)) == 1  # the obstacle is beside the line of sight
    # a low obstacle is seen over: line of sight from 0.5 m to the mark's mid-height 0.225 m
    # is at 0.3625 m above the obstacle at 1 m; a 0.3 m box does not hide it, a 0.4 m one does
    for h, seen in [(0.3, True), (0.4, False)]:
        ob = {"shape": "circle", "center": [1.0, 0.0], "radius": 0.1, "height": h}
        w = _room(landmarks=[lm], obstacles=[ob])
        assert bool(S.landmark_detections(w)) is seen, h
    w = _room(obstacles=[{"shape": "circle", "center": [1.5, 0.0], "radius": 0.1}])
    assert S.landmark_detections(w) == []
    w = _room(landmarks=[_lm(1, 2.0, 0.3), _lm(3, 1.0, -0.2)])
    assert [m[1][0] for m in S.landmark_detections(w)] == [3, 1]  # nearest first


def test_landmark_detected_value_layout():
    w = World("aisl_lab")
    v = S.landmark_detected_value(w, S.CameraModel(), 12.345678, None)
    assert isinstance(v, list) and len(v) == 5
    assert v[0] == [12, 345678]
    assert {m[1][0] for m in v[1]} == {1, 2}
    assert v[2] == [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]
    assert v[3][:2] == pytest.approx([0.3, 0.0]) and len(v[3]) == 6
    assert v[4] == "CameraTop"
    v = S.landmark_detected_value(w, X_WR=[1.0, 2.0, 0.5])
    assert v[3] == [1.0, 2.0, 0.5, 0.0, 0.0, 0.5]
    w.set_true_pose([0.3, 0.0, math.pi])  # facing the wall behind
    assert S.landmark_detected_value(w) == []


def test_centre_ray_hits_are_ray_hits_exactly():
    """The camera's one-ray cast in floats gives geometry.ray_hits' numbers bit for bit: every
    primitive of the shipped worlds and of a room with boxes and circles, from many poses, rays
    through segment end points, along walls and tangent to circles included."""
    from nao_teach.geometry import ray_hits

    rng = np.random.default_rng(6)
    room = _room(
        landmarks=[_lm(1, 2.0, 0.5), _lm(2, 1.0, -1.0, 0.2)],
        obstacles=[{"shape": "box", "center": [3.0, 1.0], "size": [0.4, 0.3], "angle": 0.4}],
    )
    worlds = [World(n) for n in scenario_names()] + [room]
    for w in worlds:
        g = w.geometry()
        pts = np.concatenate([g.segments.reshape(-1, 2), g.circles[:, :2]])
        for _ in range(40):
            o = pts[rng.integers(len(pts))] + rng.normal(0.0, 1.0, 2)
            aim = pts[rng.integers(len(pts), size=4)] - o  # rays through end points, centres
            ang = np.concatenate([rng.uniform(-np.pi, np.pi, 4), np.arctan2(aim[:, 1], aim[:, 0])])
            ang = np.concatenate([ang, [0.0, np.pi / 2, np.pi]])  # along axis-parallel walls
            T = ray_hits(o, ang, g.segments, g.circles)
            ox, oy = o.tolist()
            for row, (dx, dy) in enumerate(
                zip(np.cos(ang).tolist(), np.sin(ang).tolist(), strict=True)
            ):
                got = S._centre_ray_hits(g, ox, oy, dx, dy)
                assert got == T[row].tolist(), (w.scenario.name, o, ang[row])
        assert np.isfinite(T).any()  # hits were compared, not only misses


def _detections_by_arrays(world, cam, rng):
    """landmark_detections as first written, on numpy arrays and geometry.ray_hits (the
    reference the float version is held to)."""
    from nao_teach.geometry import ray_hits, wrap_angle

    sc, X, g = world.scenario, world.true_pose(), world.geometry()
    centers = np.array([lm.shape.center for lm in sc.landmarks], dtype=float).reshape(-1, 2)
    half_diam = np.array([lm.shape.diameter for lm in sc.landmarks], dtype=float) / 2.0
    half_h = np.array([lm.height for lm in sc.landmarks], dtype=float) / 2.0
    rel = centers - X[:2]
    d = np.hypot(rel[:, 0], rel[:, 1])
    alpha = wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - X[2])
    size = 2.0 * np.arctan2(half_diam, d)
    beta = np.arctan2(cam.height - half_h, d)
    cand = (d <= cam.max_range) & (np.abs(alpha) + size / 2 <= cam.hfov / 2)
    idx = np.flatnonzero(cand & (np.abs(beta) <= cam.vfov / 2))
    if idx.size == 0:
        return []
    T = ray_hits(X[:2], X[2] + alpha[idx], g.segments, g.circles)
    out = []
    for row, j in enumerate(idx.tolist()):
        lm, t_row = sc.landmarks[j], T[row]
        own = g.landmark_ids == lm.id
        t_self = float(np.min(t_row[own])) if own.any() else math.inf
        if not math.isfinite(t_self):
            continue
        front = (~own) & (t_row < t_self)
        sight = cam.height + (lm.height / 2.0 - cam.height) * t_row[front] / float(d[j])
        if np.any(g.heights[front] >= sight):
            continue
        a, b, sx = float(alpha[j]), float(beta[j]), float(size[j])
        if rng is not None:
            n = rng.standard_normal(3)
            a += cam.angle_noise * float(n[0])
            b += cam.angle_noise * float(n[1])
            sx *= 1.0 + cam.size_noise * float(n[2])
        out.append((float(d[j]), [[1, a, b, sx, sx, 0.0], [int(lm.id)]]))
    out.sort(key=lambda t: t[0])
    return [m for _, m in out]


def test_landmark_detections_are_the_array_reference_exactly():
    """Seen or hidden, and every number of each mark, as the numpy reference gives them, from
    poses all over each shipped world (tall and low obstacles in front of landmarks)."""
    rng = np.random.default_rng(9)
    cams = (S.CameraModel(), S.CameraModel(height=0.2, max_range=5.0, hfov=1.2))
    seen = 0
    for name in scenario_names():
        w = World(name)
        g = w.geometry()
        lo, hi = g.segments.reshape(-1, 2).min(axis=0), g.segments.reshape(-1, 2).max(axis=0)
        for _ in range(60):
            w.set_true_pose([*rng.uniform(lo, hi), rng.uniform(-np.pi, np.pi)])
            for cam in cams:
                seed = int(rng.integers(1000))
                got = S.landmark_detections(w, cam, np.random.default_rng(seed))
                assert got == _detections_by_arrays(w, cam, np.random.default_rng(seed))
                seen += len(got)
    assert seen > 50


def _plain(v) -> bool:
    """Only what libqi sends as it is: lists, ints, floats, str (no numpy, no tuples)."""
    if type(v) is list:
        return all(_plain(x) for x in v)
    return type(v) in (int, float, str)


def test_landmark_detected_value_is_plain_python():
    """The simulator stores and serves the value as it is (no to_plain pass): plain Python."""
    w = World("aisl_lab")
    cam = S.CameraModel(height=np.float64(0.5), max_range=np.float64(3.0))
    for layout in ("1.14", "2.x"):
        for rng in (None, np.random.default_rng(2)):
            v = S.landmark_detected_value(
                w, cam, np.float64(3.25), rng, X_WR=np.array([0.1, 0.0, 0.05]), layout=layout
            )
            assert len(v[1]) == 2 and _plain(v), v


def test_detection_noise_and_determinism():
    w = World("aisl_lab")
    a = S.landmark_detections(w, None, np.random.default_rng(1))
    b = S.landmark_detections(w, None, np.random.default_rng(1))
    c = S.landmark_detections(w)
    assert a == b and a != c
    assert a[0][0][1] == pytest.approx(c[0][0][1], abs=0.03)


# ------------------------------------------------------------------------------------- images


@pytest.mark.parametrize("size", [(160, 120), (320, 240)])
def test_render_shape_and_landmark_pixels(size):
    W, H = size
    w = World("aisl_lab")
    img = S.render_image(w, S.CameraModel(), W, H)
    assert img.shape == (H, W, 3) and img.dtype == np.uint8
    sc = w.scenario
    X = w.true_pose()
    cols = S.camera_column_angles(S.CameraModel(), W)
    for lm in sc.landmarks:
        col = np.asarray(lm.color, float)
        close = np.all(np.abs(img.astype(float) - col) <= 0.2 * col + 2, axis=2)
        ys, xs = np.nonzero(close)
        assert xs.size > 0, lm.id
        bearing = math.atan2(lm.shape.center[1] - X[1], lm.shape.center[0] - X[0]) - X[2]
        mean_col_angle = cols[int(round(xs.mean()))]
        assert mean_col_angle == pytest.approx(bearing, abs=0.03)
    # obstacles are dull: no pixel of the obstacle colour is saturated
    obc = np.asarray(sc.obstacles[0].color, float)
    assert np.any(np.all(np.abs(img.astype(float) - obc) <= 0.2 * obc + 2, axis=2))


def test_render_occlusion_and_perspective():
    red = [230, 25, 75]
    near = _room(landmarks=[_lm(1, 2.0, 0.0, r=0.1, color=red)])
    far = _room(landmarks=[_lm(1, 4.0, 0.0, r=0.1, color=red)])

    def span(img):
        m = np.all(np.abs(img.astype(int) - red) <= np.array(red) * 0.2 + 2, axis=2)
        rows = np.nonzero(m[:, 160])[0]
        cols = np.nonzero(m[int(rows.mean())])[0]
        return rows.max() - rows.min() + 1, cols.max() - cols.min() + 1

    hn, wn = span(S.render_image(near))
    hf, wf = span(S.render_image(far))
    # apparent size ∝ 1 / depth (depth of the front surface: 1.9 m vs 3.9 m)
    assert hn / hf == pytest.approx(3.9 / 1.9, rel=0.1)
    assert wn / wf == pytest.approx(2.0, rel=0.15)
    # a grey box in front hides the landmark in the image, as it does for detection
    hidden = _room(
        landmarks=[_lm(1, 2.0, 0.0, r=0.1, color=red)],
        obstacles=[{"shape": "box", "center": [1.0, 0.0], "size": [0.2, 0.6], "height": 1.0}],
    )
    img = S.render_image(hidden)
    m = np.all(np.abs(img.astype(int) - red) <= np.array(red) * 0.2 + 2, axis=2)
    assert not m.any()
    # a taller wall behind a low obstacle still shows above it
    low = _room(obstacles=[{"shape": "circle", "center": [1.0, 0.0], "radius": 0.3, "height": 0.2}])
    img = S.render_image(low)
    assert tuple(img[100, 160]) != tuple(img[200, 160])


def test_render_rejects_bad_size():
    with pytest.raises(ValueError, match="render_image"):
        S.render_image(World("aisl_lab"), None, 4, 3)


def test_laser_table_is_the_rows_in_numpy():
    w = World("office", seed=2)
    for cfg in (S.LaserConfig(), S.LaserConfig.paper()):
        a = S.laser_table(w, cfg, np.random.default_rng(5))
        rows = S.laser_rows(w, cfg, np.random.default_rng(5))
        assert a.shape == (S.N_BEAMS, 4) and np.array_equal(a, np.array(rows, dtype=float))
        assert S.table_rows(a) == rows
        k = int((a[:, 0] > 0).sum())
        assert not a[k:].any()  # padding at the back


def _table_by_the_whole_scan(w, cfg, rng):
    """The laser table as the specification reads: noise on every beam, then both filters."""
    r = S.laser_ranges(w, rng, cfg)
    mm = np.rint(r * 1000.0)
    a = S.laser_angles()
    ok = (a >= cfg.min_angle) & (a <= cfg.max_angle)
    ok &= (mm >= cfg.min_length_mm) & (mm <= cfg.max_length_mm)
    T = np.zeros((S.N_BEAMS, 4))
    k = int(ok.sum())
    T[:k, 0], T[:k, 1] = mm[ok], a[ok]
    T[:k, 2] = np.rint(mm[ok] * np.cos(a[ok]))
    T[:k, 3] = np.rint(mm[ok] * np.sin(a[ok]))
    return T, k


def test_laser_table_count_works_on_the_opening_angle_only():
    """The table (worked out on the beams of the opening angle alone) is the one of the whole
    scan, noise and all (every beam keeps its own draw), and ``k`` counts its passing rows."""
    w = World("office", seed=2)
    nao = SimNao(w, rng=np.random.default_rng(1))
    narrow = S.LaserConfig(min_angle=-0.4, max_angle=1.1, min_length_mm=300, max_length_mm=2500)
    for cfg in (S.LaserConfig(), S.LaserConfig.paper(), narrow):
        for seed in range(3):
            nao.move(0.1, 0.0, 0.3)
            nao.step(0.4)
            T, k = S.laser_table_count(w, cfg, np.random.default_rng(seed))
            ref, k_ref = _table_by_the_whole_scan(w, cfg, np.random.default_rng(seed))
            assert k == k_ref == int(np.count_nonzero(T[:, 0])) and 0 < k < S.N_BEAMS
            assert np.array_equal(T, ref)
            # the next draw of the generator is the same: all N_BEAMS normals were drawn
            g1, g2 = np.random.default_rng(seed), np.random.default_rng(seed)
            S.laser_table_count(w, cfg, g1)
            S.laser_ranges(w, g2, cfg)
            assert g1.standard_normal() == g2.standard_normal()


def test_sonar_echoes_first_is_sonar_and_further_are_each_objects_nearest_point():
    w = World("office", seed=1)
    nao = SimNao(w)
    for k in range(15):
        nao.move(0.1, 0.0, 0.4)
        nao.step(0.7)
        for profile in ("nao4", "nao6"):
            lo, hi, nothing = S.sonar_limits(profile)
            left, right = S.sonar_echoes(w, np.random.default_rng(k), profile=profile)
            assert (left[0], right[0]) == S.sonar(w, np.random.default_rng(k), profile=profile)
            for side, echoes in ((0, left), (1, right)):
                assert len(echoes) == 10 and all(lo <= e <= nothing for e in echoes)
                assert echoes[1:] == sorted(echoes[1:])
                # the readable reference: per hit object, its nearest beam end, sorted
                r, hit = S._true_scan(w)
                beams = S._SONAR_LEFT if side == 0 else S._SONAR_RIGHT
                near: dict[int, float] = {}
                for b in beams.tolist():
                    if np.isfinite(r[b]):
                        d = math.hypot(r[b] * S._LASER_DX[b] - S.SONAR_X, r[b] * S._LASER_DY[b])
                        near[int(hit[b])] = min(d, near.get(int(hit[b]), math.inf))
                ref = [S._echo(d, None, profile) for d in sorted(near.values())[1:]]
                ref = [e for e in ref if e < nothing]
                assert echoes[1 : 1 + len(ref)] == pytest.approx(ref[:9], abs=1e-12)
    with pytest.raises(ValueError, match="profile must be one of"):
        S.sonar(w, profile="nao3")
