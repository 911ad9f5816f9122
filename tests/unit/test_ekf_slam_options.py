"""EKFSLAM options, each on its own: extra robot states, scalar updates, unknown association
(mutual gate, refit, no new landmarks, track-quality expiry), FEJ linearisation points, and the
LandmarkMeasurement record. Hand-worked and dense-matrix references, finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.estimation import ekf_slam as es
from nao_teach.geometry import compose, range_bearing, wrap_angle

pytestmark = pytest.mark.timeout(60)

R0 = np.diag([0.05**2, 0.02**2])
Q0 = np.diag([1e-3, 5e-4, 2e-3])


def _bias_jacobian(delta):
    dx, dy, dth = delta
    d = np.hypot(dx, dy)
    return np.array([[dx, 0.0, 0.0, 0.0], [dy, d, 0.0, 0.0], [0.0, 0.0, d, dth]])


def _extra(cov_diag=(0.05, 0.02, 0.03, 0.05)):
    return es.RobotExtraStates(
        ("stride", "lateral", "heading", "turn"),
        np.zeros(4),
        np.diag(np.square(cov_diag)),
        _bias_jacobian,
    )


def _num_jac(f, x, eps=1e-6):
    cols = []
    for i in range(x.size):
        d = np.zeros_like(x)
        d[i] = eps
        diff = f(x + d) - f(x - d)
        diff[2] = wrap_angle(diff[2])
        cols.append(diff / (2 * eps))
    return np.stack(cols, axis=-1)


def _snapshot(f):
    return f.x, f.P, f.rejected, f.updates, sorted(f.landmarks())


def test_extra_states_predict_equals_the_dense_augmented_ekf():
    """P' = F P Fᵀ + G Q Gᵀ, F the numerical Jacobian of (pose, b) ↦ pose ⊕ (δ + B b)."""
    f = es.EKFSLAM([0.3, -0.2, 0.4], np.diag([1e-3, 2e-3, 1e-3]), extra=_extra())
    f.update_landmark(1, [2.0, 0.3], R0)
    f.update_landmark(1, [2.0, 0.3], R0)  # confirmed: one landmark in the state
    f._x[3:7] = [0.04, -0.01, 0.02, -0.03]  # a non-zero bias estimate
    x, P = f.x, f.P
    delta = np.array([0.08, 0.01, 0.05])
    f.predict_odometry(delta, Q0)

    def motion(s):
        b = s[3:7]
        return compose(s[:3], delta + _bias_jacobian(delta) @ b)

    F = np.eye(x.size)
    F[:3, :7] = _num_jac(motion, x[:7])
    G = np.zeros((x.size, 3))
    G[:3] = _num_jac(lambda d: compose(x[:3], d + _bias_jacobian(delta) @ x[3:7]), delta)
    np.testing.assert_allclose(f.pose, motion(x), atol=1e-12)
    np.testing.assert_allclose(f.x[3:], x[3:], atol=0)  # biases and landmarks do not move
    np.testing.assert_allclose(f.P, F @ P @ F.T + G @ Q0 @ G.T, atol=1e-9)
    np.testing.assert_allclose(f.extra_cov, f.P[3:7, 3:7])
    assert set(f.landmarks()) == {1} and f.landmarks()[1].shape == (2,)


def test_extra_states_are_learnt_from_landmarks():
    """A walk that is 10 % longer than its odometry: the stride bias converges to +0.1."""
    rng = np.random.default_rng(3)
    lms = np.array([[2.0, 1.5], [3.0, -1.5], [5.0, 0.5], [1.0, -1.0]])
    f = es.EKFSLAM([0.0, 0.0, 0.0], extra=_extra(), settings=es.SLAMSettings(confirm_sightings=1))
    truth = np.zeros(3)
    Q = np.diag([1e-6, 1e-6, 1e-6])
    for k in range(200):
        delta = np.array([0.05, 0.0, 0.03 * np.sin(k / 20)])
        truth = compose(truth, delta * [1.1, 1.0, 1.0])
        f.predict_odometry(delta, Q)
        for i, p in enumerate(lms):
            z = range_bearing(truth, p) + rng.normal(0, [0.02, 0.005])
            f.update_landmark(i, z, np.diag([0.02**2, 0.005**2]))
    assert abs(f.extra_mean[0] - 0.1) < 0.02, f.extra_mean
    assert np.sqrt(f.extra_cov[0, 0]) < 0.02


def test_extra_states_bad_input_names_the_field():
    with pytest.raises(ValueError, match="RobotExtraStates.cov0"):
        es.RobotExtraStates(("a",), [0.0], [[-1.0]], lambda d: np.zeros((3, 1)))
    with pytest.raises(ValueError, match="RobotExtraStates.mean0"):
        es.RobotExtraStates(("a",), [np.nan], [[1.0]], lambda d: np.zeros((3, 1)))
    with pytest.raises(TypeError, match="input_jacobian"):
        es.RobotExtraStates(("a",), [0.0], [[1.0]], None)
    bad = es.RobotExtraStates(("a",), [0.0], [[1.0]], lambda d: np.zeros((2, 1)))
    f = es.EKFSLAM([0.0, 0.0, 0.0], extra=bad)
    x0 = f.x
    with pytest.raises(ValueError, match=r"input_jacobian: must return a finite \(3, 1\)"):
        f.predict_odometry([0.1, 0.0, 0.0], Q0)
    np.testing.assert_array_equal(f.x, x0)


def test_scalar_update_hand_worked_and_gated():
    f = es.EKFSLAM([0.0, 0.0, 0.2], np.diag([0.01, 0.01, 0.04]))
    # heading measured 0.1 rad below the estimate with variance 0.01: K = 0.04 / 0.05 = 0.8
    assert f.update_heading(-0.1, 0.01) == "updated"
    assert f.pose[2] == pytest.approx(0.2 - 0.08)
    assert f.pose_cov[2, 2] == pytest.approx(0.04 - 0.8 * 0.04)
    assert f.pose_cov[0, 0] == pytest.approx(0.01)  # uncorrelated: untouched
    before = _snapshot(f)
    assert f.update_heading(1.0, 1e-4) == "rejected"  # ν² / S ≈ 120 > 10.83
    after = _snapshot(f)
    np.testing.assert_array_equal(after[0], before[0])
    assert after[2] == before[2] + 1
    for bad, match in (
        ((np.nan, [0, 0, 1], 0.1), "nu"),
        ((0.1, [0, 0, 1], -0.1), "r"),
        ((0.1, [0, 1], 0.1), "H must have 3"),
        ((0.1, [0, np.inf, 1], 0.1), "H"),
    ):
        with pytest.raises(ValueError, match=match):
            f.update_scalar(*bad)
    np.testing.assert_array_equal(f.x, after[0])


def test_heading_update_is_the_scalar_update_with_e_theta_bit_for_bit():
    """update_heading's own arithmetic (P's heading column, no H) against update_scalar with
    H = e_θ over a random drive: same statuses, same state and covariance to the bit."""
    rng = np.random.default_rng(8)
    filters = [
        es.EKFSLAM(
            [0.0, 0.0, 0.3],
            np.diag([0.02, 0.03, 0.01]),
            extra=_extra(),
            settings=es.SLAMSettings(confirm_sightings=1),
        )  # fmt: skip
        for _ in range(2)
    ]
    statuses = [[], []]
    for _ in range(60):
        delta, lid = [0.1, 0.01 * rng.normal(), 0.05 * rng.normal()], int(rng.integers(3))
        z = [2.0 + 0.1 * rng.normal(), rng.uniform(-1, 1)]
        nu, var = float(rng.normal(0.0, 0.2)), float(rng.choice([1e-4, 1e-2]))
        H = np.zeros(7)
        H[2] = 1.0
        for i, f in enumerate(filters):
            f.predict_odometry(delta, Q0)
            f.update_landmark(lid, z, R0)
            statuses[i].append(f.update_heading(nu, var) if i == 0 else f.update_scalar(nu, H, var))
    assert statuses[0] == statuses[1] and {"updated", "rejected"} <= set(statuses[0])
    assert np.array_equal(filters[0].x, filters[1].x)
    assert np.array_equal(filters[0].P, filters[1].P)
    assert filters[0].rejected == filters[1].rejected
    with pytest.raises(ValueError, match="update_heading: nu"):
        filters[0].update_heading(np.nan, 0.1)
    with pytest.raises(ValueError, match="update_heading: var"):
        filters[0].update_heading(0.1, 0.0)


def test_scalar_update_matches_the_dense_kalman_update():
    rng = np.random.default_rng(5)
    f = es.EKFSLAM(
        [0.0, 0.0, 0.0],
        np.diag([0.02, 0.03, 0.01]),
        extra=_extra(),
        settings=es.SLAMSettings(confirm_sightings=1),
    )
    f.update_landmark(4, [2.0, 0.5], R0)
    f.predict_odometry([0.2, 0.0, 0.1], Q0)
    x, P = f.x, f.P
    H = rng.normal(size=x.size)
    r, nu = 0.05, 0.02
    assert f.update_scalar(nu, H, r) == "updated"
    S = H @ P @ H + r
    K = P @ H / S
    np.testing.assert_allclose(f.x, x + K * nu, atol=1e-12)
    np.testing.assert_allclose(f.P, P - np.outer(K, K) * S, atol=1e-12)


def _two_landmark_filter():
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    f.update_landmark(1, range_bearing([0, 0, 0], [3.0, 0.0]), R0)
    f.update_landmark(2, range_bearing([0, 0, 0], [0.0, 3.0]), R0)
    return f


def test_unknown_without_new_landmarks_and_with_refit():
    f = _two_landmark_filter()
    before = _snapshot(f)
    assert f.update_unknown([1.0, -2.0], R0, new_landmarks=False) == (None, "unmatched")
    np.testing.assert_array_equal(f.x, before[0])
    assert not f._tentative
    seen = []

    def refit(lid):
        seen.append(lid)
        return range_bearing([0, 0, 0], [3.01, 0.0]), R0 / 4

    lid, status = f.update_unknown(range_bearing([0, 0, 0], [3.05, 0.02]), R0, refit=refit)
    assert (lid, status, seen) == (1, "updated", [1])
    assert f.landmarks()[1][0] == pytest.approx(3.0, abs=0.012)  # the refitted z was used


def test_unknown_ambiguous_is_counted_and_changes_nothing():
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    f.update_landmark(1, [3.0, 0.0], R0 * 25)
    f.update_landmark(2, [3.0, 0.05], R0 * 25)
    before = _snapshot(f)
    assert f.update_unknown([3.0, 0.025], R0) == (None, "ambiguous")
    assert f.ambiguous == 1 and f.rejected == before[2]
    np.testing.assert_array_equal(f.x, before[0])


def test_vectorised_gate_equals_the_per_landmark_loop():
    from nao_teach.estimation.association import innovations_all, mahalanobis2_all

    rng = np.random.default_rng(8)
    L = 6
    x = np.concatenate(([0.5, -0.2, 0.7], rng.uniform(-4, 4, 2 * L)))
    A = rng.normal(size=(x.size, x.size))
    P = 0.01 * (A @ A.T) + 1e-3 * np.eye(x.size)
    z = np.array([2.0, 0.3])
    nu, S = innovations_all(x, P, z, R0)
    d2 = mahalanobis2_all(nu, S)
    for j in range(L):
        nu_j, S_j = es.innovation(x, P, z, j, R0)
        np.testing.assert_allclose(nu[j], nu_j, atol=1e-12)
        np.testing.assert_allclose(S[j], S_j, atol=1e-12)
        assert d2[j] == pytest.approx(nu_j @ np.linalg.solve(S_j, nu_j), rel=1e-10)


def test_tentative_unknown_landmarks_expire():
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(tentative_max_age=3))
    lid, status = f.update_unknown([2.0, 0.5], R0)
    assert status == "tentative" and lid == es.UNKNOWN_ID0
    for _ in range(4):
        f.predict_odometry([0.0, 0.0, 0.0], np.eye(3) * 1e-8)
    # too late to confirm: a fresh candidate, not a landmark
    assert f.update_unknown([2.0, 0.5], R0) == (es.UNKNOWN_ID0 + 1, "tentative")
    assert f.landmarks() == {}
    assert f.update_unknown([2.0, 0.5], R0) == (es.UNKNOWN_ID0 + 1, "initialised")


def test_fej_linearisation_points():
    """FEJ: Φ from propagated poses, H at the landmark's first estimate; equal without updates."""
    a = es.EKFSLAM([0.0, 0.0, 0.0], np.eye(3) * 1e-3, es.SLAMSettings(confirm_sightings=1))
    b = es.EKFSLAM(
        [0.0, 0.0, 0.0], np.eye(3) * 1e-3, es.SLAMSettings(confirm_sightings=1, fej=True)
    )
    for f in (a, b):
        f.update_landmark(1, [2.0, 0.4], R0)
        for d in ([0.3, 0.0, 0.1], [0.2, 0.05, -0.2]):
            f.predict_odometry(d, Q0)
    np.testing.assert_allclose(b.P, a.P, atol=1e-15)  # no update in between: the same Φ
    m_first = b.landmarks()[1].copy()
    pose_prior = b.pose.copy()
    P_prior = b.P
    assert b.update_landmark(1, [1.6, 0.5], R0) == "updated"
    # a second update in the same step still linearises at the prior pose and first estimate
    x1, P1 = b.x, b.P
    z = np.array([1.55, 0.52])
    assert b.update_landmark(1, z, R0) == "updated"
    dx, dy = m_first - pose_prior[:2]
    q = dx * dx + dy * dy
    r = np.sqrt(q)
    H = np.zeros((2, 5))
    H[:, :3] = [[-dx / r, -dy / r, 0.0], [dy / q, -dx / q, -1.0]]
    H[:, 3:] = [[dx / r, dy / r], [-dy / q, dx / q]]
    nu = z - range_bearing(x1[:3], x1[3:5])
    nu[1] = wrap_angle(nu[1])
    S = H @ P1 @ H.T + R0
    K = P1 @ H.T @ np.linalg.inv(S)
    np.testing.assert_allclose(b.x, x1 + K @ nu, atol=1e-12)
    np.testing.assert_allclose(b.P, P1 - K @ S @ K.T, atol=1e-12)
    # the next prediction: F_x column 2 from p_{k+1|k} − p_{k|k-1}, not from the posterior
    x2, P2 = b.x, b.P
    d = np.array([0.25, 0.0, 0.05])
    b.predict_odometry(d, Q0)
    p_new = compose(x2[:3], d)
    F = np.eye(5)
    F[0, 2], F[1, 2] = -(p_new[1] - pose_prior[1]), p_new[0] - pose_prior[0]
    c, s = np.cos(x2[2]), np.sin(x2[2])
    Fu = np.zeros((5, 3))
    Fu[:3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    np.testing.assert_allclose(b.P, F @ P2 @ F.T + Fu @ Q0 @ Fu.T, atol=1e-12)
    assert not np.allclose(P_prior, P2)


def test_landmark_measurement_dispatch():
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    m = es.LandmarkMeasurement(np.array([2.0, 0.1]), R0, id=3)
    assert (m.range, m.bearing) == (2.0, 0.1) and m.cov is m.R
    assert f.update_measurement(m) == "initialised"
    assert f.update_measurement(es.LandmarkMeasurement(np.array([2.0, 0.1]), R0)) == "updated"
    assert (
        f.update_measurement(es.LandmarkMeasurement(np.array([1.0, -2.0]), R0), new_landmarks=False)
        == "unmatched"
    )


def _drive(f, rng, steps=30):
    lms = np.array([[2.0, 1.0], [3.0, -1.0]])
    truth = np.zeros(3)
    for _ in range(steps):
        d = np.array([0.05, 0.0, 0.02])
        truth = compose(truth, d * [1.05, 1.0, 1.0])
        f.predict_odometry(d, Q0 / 10)
        for i, p in enumerate(lms):
            f.update_landmark(i, range_bearing(truth, p) + rng.normal(0, [0.02, 0.01]), R0)
    return f


@pytest.mark.parametrize("with_extra", [False, True])
def test_pluggable_steps_drive_the_same_filter(with_extra):
    """The textbook functions plugged in as FilterSteps give the kernels' numbers."""
    import solutions.ex05_ekf_slam as ex05

    steps = es.FilterSteps(ex05.predict, ex05.update, ex05.add_landmark)
    extra = _extra() if with_extra else None
    st = es.SLAMSettings(fej=False)
    a = _drive(es.EKFSLAM([0.0, 0.0, 0.0], extra=extra, settings=st), np.random.default_rng(2))
    b = _drive(es.EKFSLAM([0.0, 0.0, 0.0], extra=extra, steps=steps), np.random.default_rng(2))
    np.testing.assert_allclose(b.x, a.x, atol=1e-9)
    np.testing.assert_allclose(b.P, a.P, atol=1e-9)
    assert (b.updates, b.rejected, b.initialised) == (a.updates, a.rejected, a.initialised)


def test_pluggable_steps_bad_output_names_the_step():
    def broken_update(x, P, z, j, R):
        return x * np.nan, P

    steps = es.FilterSteps(es.predict_odometry, broken_update, es.add_landmark)
    f = es.EKFSLAM([0.0, 0.0, 0.0], steps=steps, settings=es.SLAMSettings(confirm_sightings=1))
    f.update_landmark(1, [2.0, 0.1], R0)
    x0 = f.x
    with pytest.raises(ValueError, match="FilterSteps.update: returned NaN"):
        f.update_landmark(1, [2.0, 0.1], R0)
    np.testing.assert_array_equal(f.x, x0)
    with pytest.raises(TypeError, match="FilterSteps.predict"):
        es.FilterSteps(None, broken_update, es.add_landmark)
    with pytest.raises(ValueError, match="even"):
        odd = es.RobotExtraStates(("a",), [0.0], [[1.0]], lambda d: np.zeros((3, 1)))
        es.EKFSLAM([0.0, 0.0, 0.0], extra=odd, steps=steps)


def _outdoor_nees(n_seeds, steps, settings, known):
    from nao_teach.estimation.stats import pose_nees
    from nao_teach.sim.outdoor import OutdoorScenario, run_slam, simulate

    scn = OutdoorScenario(steps=steps)
    nees, rmse, lms = [], [], []
    for seed in range(n_seeds):
        tr = run_slam(
            simulate(scn, seed), scn, es.EKFSLAM([0, 0, 0], settings=settings), known=known
        )
        nees.append(pose_nees(tr.errors[1:], tr.covs[1:]))
        rmse.append(np.sqrt(np.mean(np.sum(tr.errors[:, :2] ** 2, axis=1))))
        lms.append(tr.n_landmarks)
    return np.mean(nees, axis=0), float(np.mean(rmse)), lms


def test_fej_stays_consistent_where_the_textbook_ekf_does_not():
    """Outdoor scenario, 8 seeds x 400 steps: the textbook EKF's late NEES leaves the 95 % band
    of the 8-run mean; FEJ with unknown association stays inside and maps exactly 4."""
    from nao_teach.estimation.stats import chi2_bounds

    lo, hi = chi2_bounds(3, 8, alpha=0.05)
    textbook = es.SLAMSettings(confirm_sightings=1, bearing_fallback=False, fej=False)
    nees_t, _, _ = _outdoor_nees(8, 400, textbook, known=True)
    nees_f, _, lms = _outdoor_nees(8, 400, es.SLAMSettings(), known=False)
    assert nees_t[-100:].mean() > hi, nees_t[-100:].mean()
    assert lo <= nees_f[:50].mean() <= hi and lo <= nees_f[-100:].mean() <= hi
    assert lms == [4] * 8  # (the RMSE gain needs 20 seeds to show: the slow test below)


@pytest.mark.slow
def test_outdoor_issue_goals_over_20_seeds():
    """The issue's goals over 20 seeds x 500 steps (the benchmark's figures)."""
    from nao_teach.estimation.stats import chi2_bounds

    lo, hi = chi2_bounds(3, 20, alpha=0.05)
    textbook = es.SLAMSettings(confirm_sightings=1, bearing_fallback=False, fej=False)
    _, rmse_t, _ = _outdoor_nees(20, 500, textbook, known=True)
    nees_f, rmse_f, lms = _outdoor_nees(20, 500, es.SLAMSettings(), known=False)
    assert np.mean((nees_f >= lo) & (nees_f <= hi)) >= 0.95
    assert lms == [4] * 20
    assert rmse_f <= 0.8 * rmse_t


def _rotation_information(f):
    """Information ``vᵀ P⁻¹ v`` of filter ``f`` along the global rotation ``v`` of its FEJ
    linearisation points ``[−p_y, p_x, 1, −m1y, m1x, ...]`` (p the step's propagated pose, m
    the landmarks' first estimates; notebook 10's direction)."""
    px, py = f._pose_lin[0], f._pose_lin[1]
    v = np.concatenate(([-py, px, 1.0], (f._m_first[:, ::-1] * [-1.0, 1.0]).ravel()))
    return float(v @ np.linalg.solve(f.P, v))


@pytest.mark.parametrize("per_landmark", [True, False], ids=["update_landmark", "update_scan"])
def test_fej_claims_no_rotation_information_with_landmarks_first_seen_mid_scan(per_landmark):
    """No relative measurement tells the world's rotation, so no update and no new landmark may
    add information along it: with FEJ each ``update_landmark`` / ``update_scan`` call leaves
    ``vᵀ P⁻¹ v`` unchanged to 1e-9 (a prediction only loses some, through Q), although
    landmarks keep entering the state after other updates of their step have moved the pose
    (the mapped ones are processed first; update_scan always adds new ones after its pairs).
    The textbook EKF, on the same run, claims information it does not have."""
    from nao_teach.sim.outdoor import OutdoorScenario, odometry_increment, simulate

    g = np.array([-8.0, 4.0, 16.0])
    landmarks = np.array([[a, b + 10.0] for a in g for b in g])  # 9: many first seen mid-scan
    scn = OutdoorScenario(landmarks, steps=150, max_range=15.0)
    run = simulate(scn, 0)
    deltas, Q = odometry_increment(scn, run.odometry)
    mid_scan, gained = 0, {}
    for fej in (True, False):
        st = es.SLAMSettings(confirm_sightings=1, bearing_fallback=False, fej=fej)
        f = es.EKFSLAM([0.0, 0.0, 0.0], np.eye(3) * 0.01, st)
        gained[fej] = 0.0
        for t in range(scn.steps):
            before = _rotation_information(f)
            f.predict_odometry(deltas[t], Q)
            info = _rotation_information(f)
            assert not fej or info <= before * (1 + 1e-9)  # a prediction gains nothing
            obs = run.observations[t]
            if per_landmark:
                updated = False
                for r, b, lid in sorted(obs.tolist(), key=lambda o: o[2] not in f.id_to_index):
                    mid_scan += fej and updated and int(lid) not in f.id_to_index
                    updated |= f.update_landmark(int(lid), [r, b], scn.R) == "updated"
            elif len(obs):
                mid_scan += fej and bool(f.id_to_index) and len(f.id_to_index) < 9
                f.update_scan(obs[:, :2], scn.R)
            gained[fej] += abs(_rotation_information(f) - info) / info
        assert len(f.landmarks()) >= 5 and f.updates > 150
    assert mid_scan >= 2  # the case of the leak did occur
    assert gained[True] < 1e-9
    assert gained[False] > 0.1  # the test can fail: the textbook EKF claims information


def test_add_landmark_fej_point_carries_the_rotation_direction_exactly():
    """add_landmark(pose_lin=p): G_r's heading column is J (m − p), so the rotation direction
    [−p_y, p_x, 1] maps onto the new landmark's [−m_y, m_x]; at p = the pose it is the textbook
    G_r; the mean never depends on p; a bad pose_lin is named."""
    x = np.array([1.0, 2.0, 0.3, 4.0, -1.0])
    P = np.diag([0.04, 0.03, 0.02, 0.5, 0.6])
    z = [3.0, 0.4]
    x0, P0 = es.add_landmark(x, P, z, R0)
    x1, P1 = es.add_landmark(x, P, z, R0, pose_lin=x[:3])
    np.testing.assert_allclose(P1, P0, atol=1e-15)
    p = np.array([1.2, 1.7, 0.35])
    x2, P2 = es.add_landmark(x, P, z, R0, pose_lin=p)
    np.testing.assert_array_equal(x2, x0)
    # P_mx = G_r P_r·, so G_r = P_mx[:, :3] P_rr⁻¹ (P_rr diagonal here, no robot–map terms)
    G_r = P2[5:, :3] @ np.linalg.inv(P[:3, :3])
    m = x2[5:]
    np.testing.assert_allclose(G_r @ [-p[1], p[0], 1.0], [-m[1], m[0]], atol=1e-12)
    assert not np.allclose(P2, P0)  # the updated pose differs from p: G_r does too
    with pytest.raises(ValueError, match="pose_lin"):
        es.add_landmark(x, P, z, R0, pose_lin=[np.nan, 0.0])


def _outdoor_fej_drive(f, per_landmark, steps=150):
    """An outdoor run (9 landmarks, range outliers) through ``f``: per id with the mapped
    landmarks first (new ones enter mid-scan), or by update_scan."""
    from nao_teach.sim.outdoor import OutdoorScenario, odometry_increment, simulate

    g = np.array([-8.0, 4.0, 16.0])
    scn = OutdoorScenario(np.array([[a, b + 10.0] for a in g for b in g]), steps=steps)
    run = simulate(scn, 1)
    deltas, Q = odometry_increment(scn, run.odometry)
    for t in range(steps):
        f.predict_odometry(deltas[t], Q)
        obs = run.observations[t].copy()
        if t % 29 == 4 and len(obs):
            obs[0, 0] += 4.0  # a range outlier: rejected by the gate
        if per_landmark:
            for r, b, lid in sorted(obs.tolist(), key=lambda o: o[2] not in f.id_to_index):
                f.update_landmark(int(lid), [r, b], scn.R)
        elif len(obs):
            f.update_scan(obs[:, :2], scn.R)
    return f


@pytest.mark.parametrize("per_landmark", [True, False], ids=["update_landmark", "update_scan"])
@pytest.mark.parametrize("with_extra", [False, True])
def test_students_fej_functions_drive_the_same_fej_filter(per_landmark, with_extra):
    """ex05's predict_fej / observe_fej as FilterSteps hooks give the built-in FEJ run: x, P
    and every counter equal over 150 steps with landmarks first seen mid-scan; without the
    hooks the same steps give the textbook run, which differs."""
    import solutions.ex05_ekf_slam as ex05

    # FEJ on (the default). The steps update a scan one pair at a time; the built-in stacked
    # update evaluates every z_hat before the first correction, so for update_scan the
    # built-in runs its one-at-a-time path too (Joseph form: equal in exact arithmetic)
    st = es.SLAMSettings(bearing_fallback=False, joseph=not per_landmark)
    plain = es.FilterSteps(ex05.predict, ex05.update, ex05.add_landmark)
    hooks = es.FilterSteps(
        ex05.predict, ex05.update, ex05.add_landmark, ex05.predict_fej, ex05.observe_fej
    )
    extra = _extra() if with_extra else None
    runs = [
        _outdoor_fej_drive(
            es.EKFSLAM([0.0, 0.0, 0.0], settings=st, extra=extra, steps=s), per_landmark
        )
        for s in (None, hooks, plain)
    ]
    a, b, c = runs
    counts = [(f.updates, f.rejected, f.initialised, len(f.landmarks())) for f in runs]
    assert counts[1] == counts[0] and a.updates > 150
    assert a.rejected >= 3 or not per_landmark  # (update_scan leaves them "unmatched")
    np.testing.assert_allclose(b.x, a.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(b.P, a.P, rtol=0, atol=1e-9)
    assert np.abs(c.P - a.P).max() > 1e-6  # the plain steps are the textbook filter


def test_fej_hooks_go_together_and_bad_output_names_the_hook():
    import solutions.ex05_ekf_slam as ex05

    with pytest.raises(ValueError, match="predict_fej and observe_fej go together"):
        es.FilterSteps(ex05.predict, ex05.update, ex05.add_landmark, ex05.predict_fej)
    with pytest.raises(TypeError, match="FilterSteps.observe_fej"):
        es.FilterSteps(ex05.predict, ex05.update, ex05.add_landmark, ex05.predict_fej, 3)

    def short_H(x, j, pose_lin, m_first):
        z_hat, H = ex05.observe_fej(x, j, pose_lin, m_first)
        return z_hat, H[:, :5]

    steps = es.FilterSteps(ex05.predict, ex05.update, ex05.add_landmark, ex05.predict_fej, short_H)
    f = es.EKFSLAM([0.0, 0.0, 0.0], steps=steps, settings=es.SLAMSettings(confirm_sightings=1))
    f.update_landmark(1, [2.0, 0.1], R0)
    f.update_landmark(2, [3.0, -0.4], R0)
    f.predict_odometry([0.1, 0.0, 0.0], Q0)
    x0, P0 = f.x, f.P
    with pytest.raises(ValueError, match=r"FilterSteps.observe_fej: returned z_hat \(2,\), H"):
        f.update_landmark(1, [1.9, 0.1], R0)
    np.testing.assert_array_equal(f.x, x0)
    np.testing.assert_array_equal(f.P, P0)
