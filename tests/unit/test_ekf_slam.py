"""EKF-SLAM: Jacobians vs finite differences, the sparse update vs the generic EKF, NEES
consistency in Monte Carlo, and bad input that never corrupts the state."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.estimation import ekf
from nao_teach.estimation import ekf_slam as es
from nao_teach.estimation.metrics import chi2_bounds, fraction_inside, monte_carlo, nees
from nao_teach.geometry import compose, from_range_bearing, range_bearing, wrap_angle

pytestmark = pytest.mark.timeout(60)


def num_jac(f, x, eps=1e-6, wrap_rows=()):
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        d = np.zeros_like(x)
        d[i] = eps
        diff = np.asarray(f(x + d)) - np.asarray(f(x - d))
        for r in wrap_rows:
            diff[r] = wrap_angle(diff[r])
        cols.append(diff / (2 * eps))
    return np.stack(cols, axis=-1)


def _state(rng, L=3):
    x = np.concatenate(([0.5, -0.2, 0.7], rng.uniform(-4, 4, 2 * L)))
    A = rng.normal(size=(x.size, x.size))
    return x, 0.01 * (A @ A.T) + 1e-3 * np.eye(x.size)


@pytest.mark.parametrize("delta", [[0.3, 0.1, 0.2], [0.0, 0.0, 0.0], [-0.1, 0.2, -2.0]])
def test_odometry_jacobians(delta):
    pose = np.array([1.0, 2.0, 2.9])
    F_x, F_u = es.jacobians_odometry(pose, delta)
    np.testing.assert_allclose(
        F_x, num_jac(lambda p: es.motion_odometry(p, delta), pose, wrap_rows=(2,)), atol=1e-7
    )
    np.testing.assert_allclose(
        F_u, num_jac(lambda d: es.motion_odometry(pose, d), delta, wrap_rows=(2,)), atol=1e-7
    )
    np.testing.assert_allclose(es.motion_odometry(pose, delta), compose(pose, delta), atol=1e-12)


@pytest.mark.parametrize("v, w", [(0.3, 0.8), (0.2, 0.0), (0.1, 1e-6), (-0.1, -2.0)])
def test_velocity_jacobians(v, w):
    pose = np.array([-1.0, 0.5, -3.0])
    dt = 0.7
    G, V = es.jacobians_velocity(pose, v, w, dt)
    np.testing.assert_allclose(
        G, num_jac(lambda p: es.motion_velocity(p, v, w, dt), pose, wrap_rows=(2,)), atol=1e-7
    )
    num_V = num_jac(lambda u: es.motion_velocity(pose, u[0], u[1], dt), [v, w], wrap_rows=(2,))
    np.testing.assert_allclose(V, num_V, atol=1e-6)


def test_arc_hand_worked_quarter_circle():
    # v = 1 m/s, w = π/2 rad/s for 1 s: a quarter circle of radius 2/π, ending at (2/π, 2/π)
    p = es.motion_velocity([0.0, 0.0, 0.0], 1.0, np.pi / 2, 1.0)
    np.testing.assert_allclose(p, [2 / np.pi, 2 / np.pi, np.pi / 2], atol=1e-12)
    # w = 0: a straight line along the heading
    p = es.motion_velocity([1.0, 1.0, np.pi / 2], 0.5, 0.0, 2.0)
    np.testing.assert_allclose(p, [1.0, 2.0, np.pi / 2], atol=1e-12)


def test_observation_and_inverse_jacobians():
    rng = np.random.default_rng(0)
    x, _ = _state(rng)
    for j in range(3):
        z_hat, H = es.observe(x, j)
        np.testing.assert_allclose(z_hat, range_bearing(x[:3], x[es.landmark_slice(j)]))
        num = num_jac(lambda s, j=j: es.observe(s, j)[0], x, wrap_rows=(1,))
        np.testing.assert_allclose(H, num, atol=1e-6)
        assert np.count_nonzero(np.any(H != 0, axis=0)) == 5  # robot 3 + landmark 2 columns
    pose = x[:3]
    z = np.array([2.0, 0.4])
    m, G_r, G_z = es._landmark_from_z(pose, z)
    np.testing.assert_allclose(m, from_range_bearing(pose, z))
    np.testing.assert_allclose(
        G_r, num_jac(lambda p: es._landmark_from_z(p, z)[0], pose), atol=1e-7
    )
    np.testing.assert_allclose(
        G_z, num_jac(lambda q: es._landmark_from_z(pose, q)[0], z), atol=1e-7
    )


def test_add_landmark_is_the_linearised_augmentation():
    # x_aug = g(x, z) = [x, m(pose, z)]; P_aug = J blockdiag(P, R) Jᵀ with J from differences
    rng = np.random.default_rng(1)
    x, P = _state(rng, L=2)
    z = np.array([1.5, -0.3])
    R = np.diag([0.04, 0.001])
    xa, Pa = es.add_landmark(x, P, z, R)
    u = np.concatenate((x, z))
    J = num_jac(lambda s: np.concatenate((s[:-2], es._landmark_from_z(s[:3], s[-2:])[0])), u)
    B = np.zeros((u.size, u.size))
    B[: x.size, : x.size] = P
    B[x.size :, x.size :] = R
    np.testing.assert_allclose(xa, np.concatenate((x, from_range_bearing(x[:3], z))))
    np.testing.assert_allclose(Pa, J @ B @ J.T, atol=1e-8)
    assert np.all(np.linalg.eigvalsh(Pa) > 0)


def test_predict_velocity_equals_generic_ekf_and_preintegration():
    rng = np.random.default_rng(2)
    x, P = _state(rng)
    M = np.diag([1e-3, 4e-3])
    v, w, dt = 0.3, 0.5, 0.1
    G, V = es.jacobians_velocity(x[:3], v, w, dt)
    F = np.eye(x.size)
    F[:3, :3] = G
    Q = np.zeros_like(P)
    Q[:3, :3] = V @ M @ V.T
    xg, Pg = ekf.predict(x, P, np.r_[es.motion_velocity(x[:3], v, w, dt), x[3:]], F, Q)
    xs, Ps = es.predict_velocity(x, P, v, w, dt, M)
    np.testing.assert_allclose(xs, xg, atol=1e-12)
    np.testing.assert_allclose(Ps, Pg, atol=1e-12)
    # N steps folded into one increment give the same mean and covariance
    N = 40
    vs, ws = rng.uniform(0, 0.1, N), rng.uniform(-0.6, 0.6, N)
    ws[5:9] = 0.0
    dts = rng.uniform(0.0, 0.03, N)
    Ms = np.array([np.diag(rng.uniform(1e-4, 1e-2, 2)) for _ in range(N)])
    xs, Ps = x, P
    for k in range(N):
        xs, Ps = es.predict_velocity(xs, Ps, vs[k], ws[k], dts[k], Ms[k])
    d, Qd = es.preintegrate_velocity(vs, ws, dts, Ms)
    xp, Pp = es.predict_odometry(x, P, d, Qd)
    np.testing.assert_allclose(xp, xs, atol=1e-12)
    np.testing.assert_allclose(Pp, Ps, atol=1e-12)
    pre = es.ArcPreintegrator(vs, ws, dts, Ms)
    ds, Qs = pre.segments([0, 10, 10, 40])
    np.testing.assert_array_equal(Qs[1], 0.0)  # an empty run is no motion
    x2, P2 = x, P
    for i in range(3):
        x2, P2 = es.predict_odometry(x2, P2, ds[i], Qs[i])
    np.testing.assert_allclose(x2, xs, atol=1e-12)
    np.testing.assert_allclose(P2, Ps, atol=1e-12)


def test_predict_odometry_only_touches_robot_block():
    rng = np.random.default_rng(3)
    x, P = _state(rng)
    xo, Po = es.predict_odometry(x, P, [0.2, 0.0, 0.1], np.diag([1e-4, 1e-4, 1e-3]))
    np.testing.assert_array_equal(xo[3:], x[3:])
    np.testing.assert_array_equal(Po[3:, 3:], P[3:, 3:])


def test_sparse_update_equals_generic_ekf():
    rng = np.random.default_rng(4)
    x, P = _state(rng, L=4)
    R = np.diag([0.05**2, 0.02**2])
    for j in range(4):
        z = range_bearing(x[:3], x[es.landmark_slice(j)]) + rng.normal(0, [0.05, 0.02])
        xs, Ps, nis = es.update(x, P, z, j, R)
        zh, H = es.observe(x, j)

        def res(a, b):
            d = a - b
            d[1] = wrap_angle(d[1])
            return d

        def add(s, dx):
            s = s + dx
            s[2] = wrap_angle(s[2])
            return s

        xg, Pg, nisg = ekf.update(x, P, z, zh, H, R, residual=res, state_add=add)
        np.testing.assert_allclose(xs, xg, atol=1e-12)
        np.testing.assert_allclose(Ps, Pg, atol=1e-12)
        assert nis == pytest.approx(nisg)
        xj, Pj, _ = es.update(x, P, z, j, R, joseph=True)
        np.testing.assert_allclose(Pj, Pg, atol=1e-10)
    # batch = one stacked generic update
    Z = np.array([range_bearing(x[:3], x[es.landmark_slice(j)]) for j in (0, 2)]) + 0.01
    xb, Pb, _ = es.update_batch(x, P, Z, [0, 2], R)
    H = np.vstack([es.observe(x, j)[1] for j in (0, 2)])
    zh = np.concatenate([es.observe(x, j)[0] for j in (0, 2)])
    xg, Pg, _ = ekf.update(x, P, Z.ravel(), zh, H, np.kron(np.eye(2), R))
    np.testing.assert_allclose(xb, xg, atol=1e-12)
    np.testing.assert_allclose(Pb, Pg, atol=1e-12)


def test_bearing_wrap_in_update():
    # landmark straight behind the robot: predicted bearing ≈ +π, measured ≈ −π
    x = np.array([0.0, 0.0, 0.0, -2.0, 1e-3])
    P = np.eye(5) * 0.01
    z = np.array([2.0, -np.pi + 0.001])
    xs, _, nis = es.update(x, P, z, 0, np.diag([0.01, 0.001]))
    assert nis < 1.0  # the innovation is ~0.0015 rad, not 2π
    assert abs(xs[2]) < 0.01


def test_update_known_equals_pose_only_ekf():
    x = np.array([1.0, 0.5, 0.3])
    P = np.diag([0.02, 0.03, 0.01])
    m = np.array([3.0, 2.0])
    R = np.diag([0.01, 0.001])
    z = range_bearing(x, m) + np.array([0.05, -0.01])
    xs, Ps, _ = es.update_known(x, P, z, m, R)
    zh, H_r, _ = es.observe_point(x, m)
    xg, Pg, _ = ekf.update(x, P, z, zh, H_r, R)
    np.testing.assert_allclose(xs, xg, atol=1e-12)
    np.testing.assert_allclose(Ps, Pg, atol=1e-12)


def _simulate(rng, n_steps=60, landmarks=None, q=(0.02, 0.01, 0.01), r=(0.05, 0.01)):
    """Robot circling among landmarks; returns NEES of the pose per step."""
    lm = (
        landmarks
        if landmarks is not None
        else np.array([[2.0, 0.0], [0.0, 2.0], [-2.0, 0.0], [0.0, -2.0], [1.5, 1.5]])
    )
    Q = np.diag(np.square(q))
    R = np.diag(np.square(r))
    truth = np.array([1.0, 0.0, np.pi / 2])
    f = es.EKFSLAM(truth, np.eye(3) * 1e-8, es.SLAMSettings(confirm_sightings=1, gate_prob=0.9999))
    out = []
    u = np.array([0.1, 0.0, 0.1])
    for _ in range(n_steps):
        truth = compose(truth, u + rng.normal(0, q))
        f.predict_odometry(u, Q)
        for i, p in enumerate(lm):
            z = range_bearing(truth, p)
            if z[0] < 3.5 and abs(z[1]) < 1.2:
                f.update_landmark(i, z + rng.normal(0, r), R)
        e = f.pose - truth
        e[2] = wrap_angle(e[2])
        out.append(nees(e, f.pose_cov))
    return np.array(out)


def test_nees_consistency_monte_carlo():
    n_runs = 50
    runs = np.array(monte_carlo(_simulate, n_runs, seed=7))
    avg = runs.mean(axis=0)
    lo, hi = chi2_bounds(3, n_runs, 0.05)
    assert fraction_inside(avg, lo, hi) >= 0.90, (avg.min(), avg.max(), lo, hi)


def test_nees_detects_an_overconfident_filter():
    # the same kind of run with Q understated 5x must fail the check: the check can fail
    def overconfident(rng):
        lm = np.array([[2.0, 0.0], [0.0, 2.0], [-2.0, 0.0], [0.0, -2.0], [1.5, 1.5]])
        truth = np.array([1.0, 0.0, np.pi / 2])
        f = es.EKFSLAM(truth, np.eye(3) * 1e-8, es.SLAMSettings(confirm_sightings=1))
        q = np.array([0.02, 0.01, 0.01])
        out = []
        for _ in range(30):
            truth = compose(truth, [0.1, 0.0, 0.1] + rng.normal(0, q))
            f.predict_odometry([0.1, 0.0, 0.1], np.diag(np.square(q / 5)))
            for i, p in enumerate(lm):
                z = range_bearing(truth, p)
                if z[0] < 3.5 and abs(z[1]) < 1.2:
                    f.update_landmark(
                        i, z + rng.normal(0, [0.05, 0.01]), np.diag([0.05, 0.01]) ** 2
                    )
            e = f.pose - truth
            e[2] = wrap_angle(e[2])
            out.append(nees(e, f.pose_cov))
        return np.array(out)

    avg = np.array(monte_carlo(overconfident, 20, seed=8)).mean(axis=0)
    lo, hi = chi2_bounds(3, 20, 0.05)
    assert fraction_inside(avg, lo, hi) < 0.5


# ---------------------------------------------------------------------------- EKFSLAM class
R0 = np.diag([0.05**2, 0.02**2])


def _snapshot(f):
    return f.x, f.P, f.updates, dict(f.id_to_index)


def test_class_bad_measurements_rejected_and_counted():
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    assert f.update_landmark(3, [2.0, 0.1], R0) == "initialised"
    x0, P0, n0, ids0 = _snapshot(f)
    for z in ([np.nan, 0.1], [2.0, np.inf], [-1.0, 0.1], [0.0, 0.0], [1.0, 2.0, 3.0]):
        assert f.update_landmark(3, z, R0) == "rejected"
        assert f.update_landmark(99, z, R0) == "rejected"  # also for a new id
    assert f.rejected == 10
    x1, P1, n1, ids1 = _snapshot(f)
    np.testing.assert_array_equal(x1, x0)
    np.testing.assert_array_equal(P1, P0)
    assert (n1, ids1) == (n0, ids0)
    # a gross outlier on both range and bearing is gated out
    assert f.update_landmark(3, [5.0, 1.5], R0) == "rejected"
    np.testing.assert_array_equal(f.x, x0)


@pytest.mark.parametrize(
    "lid, z, exc, match",
    [
        (1, "ab", TypeError, r"update_landmark: z must be \[range, bearing\].*got 'ab'"),
        (1, [[1.0], [2.0, 3.0]], TypeError, r"update_landmark: z must be \[range, bearing\]"),
        ([3], [2.0, 0.1], TypeError, r"update_landmark: lid must be an integer.*\[3\] \(list\)"),
        ("3", [2.0, 0.1], TypeError, r"update_landmark: lid must be an integer.*'3' \(str\)"),
        (2.7, [2.0, 0.1], TypeError, r"update_landmark: lid must be an integer.*2\.7 \(float\)"),
        (True, [2.0, 0.1], TypeError, r"update_landmark: lid must be an integer.*True \(bool\)"),
    ],
)
def test_class_caller_bugs_raise_naming_the_argument(lid, z, exc, match):
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    assert f.update_landmark(3, [2.0, 0.1], R0) == "initialised"
    before = _snapshot(f), f.rejected
    with pytest.raises(exc, match=match):
        f.update_landmark(lid, z, R0)
    after = _snapshot(f), f.rejected
    np.testing.assert_array_equal(after[0][0], before[0][0])
    np.testing.assert_array_equal(after[0][1], before[0][1])
    assert after[0][2:] == before[0][2:] and after[1] == before[1]


def test_class_numpy_integer_id_and_bad_known_id():
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    assert f.update_landmark(np.int64(3), [2.0, 0.1], R0) == "initialised"
    assert f.update_landmark(3, [2.0, 0.1], R0) == "updated"  # the same landmark
    with pytest.raises(TypeError, match=r"update_unknown: z must be"):
        f.update_unknown("ab", R0)
    with pytest.raises(TypeError, match=r"known_landmarks key must be an integer.*1\.5"):
        es.EKFSLAM([0.0, 0.0, 0.0], known_landmarks={1.5: [1.0, 2.0]})


def test_class_non_pd_covariances_raise_and_leave_state():
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    f.update_landmark(3, [2.0, 0.1], R0)
    x0, P0, n0, ids0 = _snapshot(f)
    for R in (
        np.diag([-0.01, 0.01]),
        np.array([[0.01, 0.1], [0.1, 0.01]]),
        np.full((2, 2), np.nan),
    ):
        with pytest.raises(ValueError, match="R"):
            f.update_landmark(3, [2.0, 0.1], R)
    with pytest.raises(ValueError, match="Q"):
        f.predict_odometry([0.1, 0.0, 0.0], np.diag([1e-4, -1e-4, 1e-4]))
    with pytest.raises(ValueError, match="delta_R"):
        f.predict_odometry([np.nan, 0.0, 0.0], np.eye(3) * 1e-4)
    with pytest.raises(ValueError, match="M"):
        f.predict_velocity(0.1, 0.0, 0.1, -np.eye(2))
    x1, P1, n1, ids1 = _snapshot(f)
    np.testing.assert_array_equal(x1, x0)
    np.testing.assert_array_equal(P1, P0)
    with pytest.raises(KeyError):
        f.landmark_cov(12345)


def test_functional_unknown_landmark_index_raises():
    x = np.array([0.0, 0.0, 0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="out of range"):
        es.update(x, np.eye(5), [1.0, 0.0], 1, R0)
    with pytest.raises(ValueError, match="out of range"):
        es.observe(x, -1)


@pytest.mark.parametrize(
    "bad, match",
    [
        (lambda x, P: (x * np.nan, P), "x: contains NaN"),
        (lambda x, P: (x, P * np.inf), "P: contains NaN"),
        (lambda x, P: (x, P - 2 * np.diag(np.diag(P))), "negative variance"),
        (lambda x, P: (x[:4], P[:4, :4]), "3 \\+ 2L"),
    ],
)
def test_functional_core_rejects_corrupt_state(bad, match):
    rng = np.random.default_rng(12)
    x, P = _state(rng, L=2)
    xb, Pb = bad(x, P)
    with pytest.raises(ValueError, match=match):
        es.update(xb, Pb, [1.0, 0.0], 0, R0)
    with pytest.raises(ValueError, match=match):
        es.predict_odometry(xb, Pb, [0.1, 0.0, 0.0], np.eye(3) * 1e-4)


def test_unknown_id_rejected_when_map_is_fixed():
    f = es.EKFSLAM(
        [0.0, 0.0, 0.0],
        settings=es.SLAMSettings(add_landmarks=False),
        known_landmarks={1: [2.0, 0.0]},
    )
    assert f.update_landmark(1, [2.0, 0.0], R0) == "updated"
    assert f.update_landmark(42, [2.0, 0.0], R0) == "rejected"
    assert f.rejected == 1 and f.landmarks() == {}


def test_one_outlier_cannot_poison_a_new_landmark():
    rng = np.random.default_rng(9)
    truth_lm = np.array([3.0, 1.0])
    for confirm, expect_good in ((2, True), (1, False)):
        f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=confirm))
        z_true = range_bearing([0.0, 0.0, 0.0], truth_lm)
        statuses = [f.update_landmark(5, z_true + [2.0, 0.0], R0)]  # first sighting: outlier
        for _ in range(5):
            statuses.append(f.update_landmark(5, z_true + rng.normal(0, [0.05, 0.02]), R0))
        err = np.linalg.norm(f.landmarks()[5] - truth_lm)
        assert (err < 0.15) == expect_good, (confirm, statuses, err)
    # with confirmation: tentative, replaced (rejected), tentative, initialised, updated...
    f = es.EKFSLAM([0.0, 0.0, 0.0])
    assert f.update_landmark(5, z_true + [2.0, 0.0], R0) == "tentative"
    assert f.update_landmark(5, z_true, R0) == "tentative"
    assert f.rejected == 1
    assert f.update_landmark(5, z_true, R0) == "initialised"
    assert f.update_landmark(5, z_true, R0) == "updated"


def test_bearing_only_fallback_on_range_outlier():
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    f.update_landmark(5, [3.0, 0.2], R0)
    f.predict_odometry([0.0, 0.0, 0.0], np.diag([1e-4, 1e-4, 1e-3]))
    P0 = f.P
    assert f.update_landmark(5, [4.5, 0.2], R0) == "updated"
    assert f.bearing_only == 1 and f.rejected == 0
    assert f.P[2, 2] < P0[2, 2]  # the bearing still informs the heading
    assert abs(f.landmarks()[5][0] - 3.0 * np.cos(0.2)) < 0.05  # the range did not drag it
    g = es.EKFSLAM(
        [0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1, bearing_fallback=False)
    )
    g.update_landmark(5, [3.0, 0.2], R0)
    assert g.update_landmark(5, [4.5, 0.2], R0) == "rejected" and g.rejected == 1


def test_unknown_association_builds_the_map():
    rng = np.random.default_rng(11)
    lm = np.array([[3.0, 0.0], [2.0, 2.0], [0.0, 3.0]])
    f = es.EKFSLAM([0.0, 0.0, 0.0])
    for _ in range(4):
        for p in lm:
            z = range_bearing([0.0, 0.0, 0.0], p) + rng.normal(0, [0.02, 0.005])
            f.update_unknown(z, np.diag([0.02**2, 0.005**2]))
    est = np.array(sorted(f.landmarks().values(), key=lambda p: (p[0], p[1])))
    ref = np.array(sorted(lm.tolist()))
    assert est.shape == (3, 2)
    np.testing.assert_allclose(est, ref, atol=0.1)
    assert f.initialised == 3 and f.updates >= 6


def test_class_predictions_match_the_functional_core():
    rng = np.random.default_rng(13)
    v, w = rng.uniform(0, 0.1, 25), rng.uniform(-0.5, 0.5, 25)
    dt = np.full(25, 0.01)
    M = np.diag([1e-3, 4e-3])
    a = es.EKFSLAM([1.0, 2.0, 3.0], np.eye(3) * 1e-4)
    b = es.EKFSLAM([1.0, 2.0, 3.0], np.eye(3) * 1e-4)
    for k in range(25):
        a.predict_velocity(v[k], w[k], dt[k], M)
    b.predict_preintegrated(v, w, dt, M)
    np.testing.assert_allclose(b.pose, a.pose, atol=1e-12)
    np.testing.assert_allclose(b.pose_cov, a.pose_cov, atol=1e-12)
    assert -np.pi <= a.pose[2] < np.pi  # wrapped (3.0 + ~0 rad turned stays near π)
