"""Graded: exercise 05, EKF-SLAM — finite-difference Jacobians, filterpy's EKF, χ² NEES bounds."""

from __future__ import annotations

import numpy as np
import pytest
from gradelib import as_array, check_close, check_jacobian, diagnose, fmt, num_jacobian, wrap

from nao_teach import geometry

pytestmark = pytest.mark.timeout(30)

R_Z = np.diag([0.02, 0.01]) ** 2
Q_U = np.diag([0.004, 0.003, 0.008]) ** 2


def state_and_cov(seed=0, n_lm=2):
    rng = np.random.default_rng(seed)
    x = np.concatenate([[0.3, -0.2, 0.7], rng.uniform(-2, 2, 2 * n_lm)])
    A = rng.normal(size=(len(x), len(x)))
    P = A @ A.T * 1e-3 + np.eye(len(x)) * 1e-3  # full, with pose–map cross-covariances
    return x, P


def state_names(n):
    """Column names of an n-entry state: x, y, θ, m1x, m1y, m2x, ..."""
    return ["x", "y", "θ"] + [f"m{1 + i // 2}{'xy'[i % 2]}" for i in range(n - 3)]


def h(x, j):
    return geometry.range_bearing(x[:3], x[3 + 2 * j : 5 + 2 * j])


@pytest.mark.points(2)
def test_predict_mean(ex):
    x, P = state_and_cov()
    d = np.array([0.08, 0.01, 0.05])
    x_new, _ = ex.predict(x.copy(), P.copy(), d, Q_U)
    x_new = as_array(x_new, x.shape, "predict x")
    check_close(x_new[:3], geometry.compose(x[:3], d), "predict: the pose X ⊕ delta_R")
    check_close(x_new[3:], x[3:], "predict: landmarks must not move")
    x_w, _ = ex.predict(np.array([0.0, 0.0, 3.1]), np.eye(3) * 1e-3, np.array([0, 0, 0.1]), Q_U)
    assert -np.pi <= float(x_w[2]) < np.pi, f"predict: theta {float(x_w[2]):.3f} is not wrapped"


@pytest.mark.points(3)
def test_predict_covariance_with_cross_terms(ex):
    x, P = state_and_cov()
    d = np.array([0.08, 0.01, 0.05])
    _, P_new = ex.predict(x.copy(), P.copy(), d, Q_U)
    P_new = as_array(P_new, P.shape, "predict P")

    def g(xu):  # the whole state transition as a function of (state, increment)
        xs, u = xu[: len(x)], xu[len(x) :]
        return np.concatenate([geometry.compose(xs[:3], u), xs[3:]])

    J = num_jacobian(g, np.concatenate([x, d]), angles=(2,))
    Jx, Ju = J[:, : len(x)], J[:, len(x) :]
    ref = Jx @ P @ Jx.T + Ju @ Q_U @ Ju.T
    pose, lms = ["x", "y", "θ"], state_names(len(x))[3:]
    check_close(P_new[:3, :3], ref[:3, :3], "predict: pose block P_rr", 1e-8, names=[pose, pose])
    check_close(
        P_new[:3, 3:],
        ref[:3, 3:],
        "predict: pose–map cross-covariance P_rm (rows the pose, columns the landmarks)",
        atol=1e-8,
        names=[pose, lms],
    )
    check_close(P_new[3:, 3:], ref[3:, 3:], "predict: map block P_mm (unchanged)", atol=1e-8)
    check_close(P_new, P_new.T, "predict: P must stay symmetric", atol=1e-12)


@pytest.mark.points(2)
def test_observe_matches_geometry_and_finite_differences(ex):
    x, _ = state_and_cov(1, 3)
    for j in range(3):
        z_hat, H = ex.observe(x.copy(), j)
        check_close(z_hat, h(x, j), f"observe(x, {j}) z_hat = [r, phi]")
        ref = num_jacobian(lambda s, j=j: h(s, j), x, angles=(1,))
        check_jacobian(H, ref, f"observe(x, {j}) H", state_names(len(x)), ["r", "φ"])


@pytest.mark.points(3)
def test_inverse_observe_jacobians_match_finite_differences(ex):
    for X, z in [
        (np.array([0.3, -0.2, 0.7]), np.array([1.2, -0.4])),
        (np.array([-1.0, 2.0, -2.8]), np.array([0.6, 1.9])),
        (np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.0])),
    ]:
        got = ex.inverse_observe(X.copy(), z.copy())
        try:
            m, G_r, G_z = got
        except (TypeError, ValueError):
            raise AssertionError(
                f"inverse_observe should return (m, G_r, G_z), got {got!r}"
            ) from None
        where = f"inverse_observe({fmt(X)}, {fmt(z)})"
        check_close(m, geometry.from_range_bearing(X, z), f"{where} m")
        ref_r = num_jacobian(lambda s, z=z: geometry.from_range_bearing(s, z), X)
        check_jacobian(G_r, ref_r, f"{where} G_r", ["x", "y", "θ"], ["m_x", "m_y"])
        ref_z = num_jacobian(lambda zz, X=X: geometry.from_range_bearing(X, zz), z)
        check_jacobian(G_z, ref_z, f"{where} G_z", ["r", "φ"], ["m_x", "m_y"])


@pytest.mark.points(2)
def test_add_landmark(ex):
    x, P = state_and_cov(2, 1)
    z = np.array([1.2, -0.4])
    x_new, P_new = ex.add_landmark(x.copy(), P.copy(), z, R_Z)
    n = len(x)
    x_new = as_array(x_new, (n + 2,), "add_landmark x (the landmark appended)")
    P_new = as_array(P_new, (n + 2, n + 2), "add_landmark P")
    check_close(x_new[:n], x, "add_landmark: the old state must not change")
    check_close(x_new[n:], geometry.from_range_bearing(x[:3], z), "add_landmark: the new landmark")

    def g(xz):
        xs, zz = xz[:n], xz[n:]
        return np.concatenate([xs, geometry.from_range_bearing(xs[:3], zz)])

    J = num_jacobian(g, np.concatenate([x, z]))
    ref = J[:, :n] @ P @ J[:, :n].T + J[:, n:] @ R_Z @ J[:, n:].T
    check_close(P_new[:n, :n], P, "add_landmark: the old covariance block must not change")
    names = [["m_x", "m_y"], state_names(n)]
    check_close(
        P_new[n:, :n],
        ref[n:, :n],
        "add_landmark: the new landmark's cross-covariance with the old state (rows m, columns "
        "the old state)",
        atol=1e-8,
        names=names,
    )
    check_close(P_new[:n, n:], P_new[n:, :n].T, "add_landmark: P must be symmetric", atol=1e-12)
    check_close(
        P_new[n:, n:],
        ref[n:, n:],
        "add_landmark: the new landmark's own covariance",
        atol=1e-8,
        names=[["m_x", "m_y"], ["m_x", "m_y"]],
    )


def _filterpy_update(x, P, z, j, R):
    from filterpy.kalman import ExtendedKalmanFilter

    ekf = ExtendedKalmanFilter(dim_x=len(x), dim_z=2)
    ekf.x, ekf.P = x.copy(), P.copy()

    def Hj(s):
        return num_jacobian(lambda t: h(t, j), s, angles=(1,))

    def residual(a, b):
        y = np.asarray(a, dtype=float) - b
        y[1] = wrap(y[1])
        return y

    ekf.update(z, HJacobian=Hj, Hx=lambda s: h(s, j), R=R, residual=residual)
    x_ref = ekf.x.copy()
    x_ref[2] = wrap(x_ref[2])
    return x_ref, ekf.P


@pytest.mark.points(3)
def test_update_matches_filterpy(ex):
    x, P = state_and_cov(3, 2)
    z = h(x, 1) + np.array([0.05, -0.03])
    x_new, P_new = ex.update(x.copy(), P.copy(), z, 1, R_Z)
    x_ref, P_ref = _filterpy_update(x, P, z, 1, R_Z)
    check_close(x_new, x_ref, "update x versus filterpy's EKF (K = P H^T Z^-1?)", atol=1e-6)
    check_close(P_new, P_ref, "update P versus filterpy's EKF", atol=1e-7)


@pytest.mark.points(1)
def test_update_wraps_the_bearing_innovation(ex):
    # A landmark straight behind: predicted bearing ~ +pi, measured just across at ~ -pi.
    x = np.array([0.0, 0.0, 0.0, -2.0, 0.001])
    P = np.diag([1e-3, 1e-3, 1e-3, 1e-2, 1e-2])
    z = np.array([2.0, -np.pi + 0.01])
    x_new, _ = ex.update(x.copy(), P.copy(), z, 0, R_Z)
    x_ref, _ = _filterpy_update(x, P, z, 0, R_Z)
    check_close(
        x_new,
        x_ref,
        "update with a bearing across ±pi",
        atol=1e-4,
        names=[state_names(5)],
        hint="wrap the bearing of the innovation z - z_hat",
    )
    # Heading just below +pi, the landmark behind; the measurement turns it further, across
    # +pi: the corrected heading is an angle too, in [-pi, pi).
    x = np.array([0.0, 0.0, np.pi - 0.004, 2.0, 0.0])
    P = np.diag([1e-4, 1e-4, 1e-1, 1e-4, 1e-4])
    z = h(x, 0) + np.array([0.0, -0.03])
    x_new, _ = ex.update(x.copy(), P.copy(), z, 0, R_Z)
    x_ref, _ = _filterpy_update(x, P, z, 0, R_Z)
    assert x_ref[2] < 0, "the grader's case must carry the heading across +pi"
    theta = float(as_array(x_new, (5,), "update x")[2])
    assert -np.pi <= theta < np.pi, (
        f"update: the corrected heading {theta:.4f} is outside [-pi, pi): wrap theta after x + K y"
    )
    check_close(x_new, x_ref, "update with a heading corrected across +pi", atol=1e-4,
                names=[state_names(5)])  # fmt: skip


@pytest.mark.points(3)
def test_slam_run_is_consistent_nees_chi2(ex):
    """30 simulated runs round two landmarks: the pose NEES stays within the 95 % χ² bounds."""
    from scipy.stats import chi2

    landmarks = np.array([[1.5, 0.8], [1.0, -0.9]])
    runs, steps = 30, 40
    rng = np.random.default_rng(5)
    lo, hi = chi2.ppf([0.025, 0.975], 3 * runs) / runs
    nees = np.zeros((runs, steps))
    u = np.array([0.05, 0.0, 0.06])
    for k in range(runs):
        X = np.zeros(3)
        x, P = np.zeros(3), np.eye(3) * 1e-8
        seen: list[int] = []
        for t in range(steps):
            X = geometry.compose(X, rng.multivariate_normal(u, Q_U))
            x, P = ex.predict(x, P, u, Q_U)
            for lid, m in enumerate(landmarks):
                z = geometry.range_bearing(X, m) + rng.multivariate_normal(np.zeros(2), R_Z)
                z[1] = wrap(z[1])
                if lid not in seen:
                    x, P = ex.add_landmark(x, P, z, R_Z)
                    seen.append(lid)
                else:
                    x, P = ex.update(x, P, z, seen.index(lid), R_Z)
            e = np.asarray(x[:3], dtype=float) - X
            e[2] = wrap(e[2])
            nees[k, t] = e @ np.linalg.solve(np.asarray(P)[:3, :3], e)
    mean = nees.mean(axis=0)
    inside = np.mean((mean >= lo) & (mean <= hi))
    assert inside >= 0.8, (
        f"EKF-SLAM is not consistent: average pose NEES inside the 95 % chi-square bounds "
        f"[{lo:.2f}, {hi:.2f}] at only {100 * inside:.0f} % of steps (median NEES "
        f"{np.median(mean):.2f}, want about 3)"
    )


# ------------------------------------------------------------ the first-estimates Jacobian (FEJ)
# Notebook 10. A state whose estimate has moved since its first estimates: the pose by this
# step's updates, the landmarks by every update since they were added.
def fej_case(seed=4, n_lm=2):
    x, P = state_and_cov(seed, n_lm)
    rng = np.random.default_rng(seed + 100)
    pose_lin = x[:3] + rng.normal(0.0, [0.15, 0.15, 0.1])
    m_first = x[3:].reshape(-1, 2) + rng.normal(0.0, 0.3, (n_lm, 2))
    return x, P, pose_lin, m_first


def _fej_motion_reference(x, P, d, Q, pose_lin):
    """The grader's FEJ prediction from finite differences only.

    F_x of the step that goes from the first estimate ``pose_lin`` to this step's prediction
    (the increment between them: that step's textbook Jacobian, taken numerically); F_u at the
    current estimate, as ``predict``.
    """
    pose_new = geometry.compose(x[:3], d)
    d_lin = geometry.between(pose_lin, pose_new)
    F_x = num_jacobian(lambda p: geometry.compose(p, d_lin), pose_lin, angles=(2,))
    F_u = num_jacobian(lambda u: geometry.compose(x[:3], u), d, angles=(2,))
    F = np.eye(len(x))
    F[:3, :3] = F_x
    G = np.zeros((len(x), 3))
    G[:3] = F_u
    return np.concatenate([pose_new, x[3:]]), F @ P @ F.T + G @ Q @ G.T, F_x


def _textbook_P(x, P, d, Q):
    """The textbook prediction's P (F_x at the current estimate), for the diagnosis."""
    _, P_ref, _ = _fej_motion_reference(x, P, d, Q, x[:3])
    return P_ref


@pytest.mark.points(3)
def test_predict_fej_matches_finite_differences_at_the_first_estimates(ex):
    x, P, pose_lin, _ = fej_case()
    d = np.array([0.3, 0.02, 0.08])
    out = ex.predict_fej(x.copy(), P.copy(), d, Q_U, pose_lin.copy())
    x_new = as_array(out[0], x.shape, "predict_fej x")
    P_new = as_array(out[1], P.shape, "predict_fej P")
    x_ref, P_ref, _ = _fej_motion_reference(x, P, d, Q_U, pose_lin)
    where = (
        f"predict_fej(x, P, delta_R={fmt(d)}, Q, pose_lin={fmt(pose_lin)}) with x[:3]={fmt(x[:3])}"
    )
    check_close(x_new, x_ref, f"{where}: the mean (the current estimate composed with delta_R)")
    pose, lms = ["x", "y", "θ"], state_names(len(x))[3:]
    hint = diagnose(P_new, {"F_x is evaluated at the current estimate x[:3] (the textbook "
                            "predict), not at the first estimates": _textbook_P(x, P, d, Q_U)},
                    atol=1e-8)  # fmt: skip
    check_close(
        P_new[:3, :3], P_ref[:3, :3], f"{where}: pose block P_rr", 1e-8, names=[pose, pose],
        hint=hint,
    )  # fmt: skip
    check_close(
        P_new[:3, 3:], P_ref[:3, 3:], f"{where}: pose–map cross-covariance P_rm", 1e-8,
        names=[pose, lms], hint=hint,
    )  # fmt: skip
    check_close(P_new[3:, 3:], P[3:, 3:], f"{where}: map block P_mm (unchanged)", atol=1e-8)
    check_close(P_new, P_new.T, f"{where}: P must stay symmetric", atol=1e-12)


@pytest.mark.points(1)
def test_predict_fej_hand_worked(ex):
    # The step starts at x[:3] = [1, 2, 0] (updated) whose first estimate was [0.9, 2.1, 0.05];
    # it moves 0.5 m ahead: the prediction is [1.5, 2, 0.1]. The step that FEJ linearises runs
    # from (0.9, 2.1) to (1.5, 2.0): dθ column of F_x = [-(2.0 - 2.1), 1.5 - 0.9] = [0.1, 0.6]
    # (the textbook's, from (1, 2): [0, 0.5]). With P_rr = diag(0, 0, 0.01), Q = 0:
    # P_rr' = 0.01 · [0.1, 0.6, 1]ᵀ[0.1, 0.6, 1].
    x = np.array([1.0, 2.0, 0.0])
    P = np.diag([0.0, 0.0, 0.01])
    out = ex.predict_fej(
        x, P, np.array([0.5, 0.0, 0.1]), np.zeros((3, 3)), np.array([0.9, 2.1, 0.05])
    )
    col = np.array([0.1, 0.6, 1.0])
    check_close(out[0], [1.5, 2.0, 0.1], "predict_fej's mean in the hand-worked case")
    hint = diagnose(out[1], {"F_x is the textbook one, at the current estimate":
                             0.01 * np.outer([0.0, 0.5, 1.0], [0.0, 0.5, 1.0])})  # fmt: skip
    check_close(
        out[1], 0.01 * np.outer(col, col),
        "predict_fej P in the hand-worked case (x[:3] = [1, 2, 0], pose_lin = [0.9, 2.1, 0.05], "
        "delta_R = [0.5, 0, 0.1], P = diag(0, 0, 0.01), Q = 0)", atol=1e-12,
        names=[["x", "y", "θ"], ["x", "y", "θ"]], hint=hint,
    )  # fmt: skip


@pytest.mark.points(2)
def test_observe_fej_matches_finite_differences_at_the_first_estimates(ex):
    x, _, pose_lin, m_first = fej_case(5, 3)
    for j in range(3):
        z_hat, H = ex.observe_fej(x.copy(), j, pose_lin.copy(), m_first[j].copy())
        where = f"observe_fej(x, {j}, pose_lin={fmt(pose_lin)}, m_first={fmt(m_first[j])})"
        check_close(z_hat, h(x, j), f"{where} z_hat: [r, φ] at the current estimate x")
        x_lin = x.copy()
        x_lin[:3] = pose_lin
        x_lin[3 + 2 * j : 5 + 2 * j] = m_first[j]
        ref = num_jacobian(lambda s, j=j: h(s, j), x_lin, angles=(1,))
        H = as_array(H, ref.shape, f"{where} H")
        current = num_jacobian(lambda s, j=j: h(s, j), x, angles=(1,))
        assert not np.allclose(H, current, atol=1e-5), (
            f"{where}: H is the Jacobian at the current estimate x (what observe gives); FEJ "
            "evaluates it with the robot at pose_lin and landmark j at m_first"
        )
        check_jacobian(H, ref, f"{where} H at the first estimates", state_names(len(x)), ["r", "φ"])


@pytest.mark.points(1)
def test_observe_fej_hand_worked(ex):
    # Robot first estimated at (0, 0), landmark first at (3, 4): d = (3, 4), r = 5, q = 25, so
    # H_pose = [[-0.6, -0.8, 0], [0.16, -0.12, -1]] and H_m = [[0.6, 0.8], [-0.16, 0.12]],
    # whatever the current estimate; z_hat from the current estimate (0.2, -0.1, 0.3), (3.3, 3.8).
    x = np.array([0.2, -0.1, 0.3, 3.3, 3.8])
    z_hat, H = ex.observe_fej(x, 0, np.array([0.0, 0.0, 0.25]), np.array([3.0, 4.0]))
    check_close(z_hat, h(x, 0), "observe_fej z_hat in the hand-worked case")
    want = np.array([[-0.6, -0.8, 0.0, 0.6, 0.8], [0.16, -0.12, -1.0, -0.16, 0.12]])
    check_close(
        H, want, "observe_fej H in the hand-worked case (pose_lin = [0, 0, 0.25], m_first = "
        "[3, 4], x = [0.2, -0.1, 0.3, 3.3, 3.8])", atol=1e-9,
        names=[["r", "φ"], state_names(5)],
    )  # fmt: skip


def _outdoor_nees(scn, runs, predict, observe, fej: bool):
    """The mean pose NEES per step of an EKF-SLAM over ``runs`` (known association).

    ``predict``/``observe`` are the FEJ pair (with ``pose_lin``, ``m_first``) when ``fej``, else
    the textbook pair; new landmarks and the correction are the package's (graded above).
    """
    from nao_teach.estimation import ekf_slam as es
    from nao_teach.sim.outdoor import odometry_increment

    R = scn.R
    out = np.zeros((len(runs), scn.steps))
    for k, run in enumerate(runs):
        x, P = np.zeros(3), np.eye(3) * 1e-6
        pose_lin, first, slot = x.copy(), [], {}
        for t in range(scn.steps):
            d, Q = odometry_increment(scn, run.odometry[t])
            out_p = predict(x, P, d, Q, pose_lin) if fej else predict(x, P, d, Q)
            x = as_array(out_p[0], x.shape, "predict_fej x")
            P = as_array(out_p[1], P.shape, "predict_fej P")
            pose_lin = x[:3].copy()
            for r, b, i in run.observations[t]:
                if i not in slot:
                    slot[i] = len(slot)
                    x, P = es.add_landmark(x, P, [r, b], R)
                    first.append(x[-2:].copy())
                    continue
                j = slot[i]
                o = observe(x, j, pose_lin, first[j]) if fej else observe(x, j)
                z_hat, H = np.asarray(o[0], dtype=float), as_array(o[1], (2, x.size), "H")
                nu = np.array([r, b]) - z_hat
                nu[1] = wrap(nu[1])
                x, P, _ = es.kalman_correct(x, P, nu, H, R)
            e = run.truth[t + 1] - x[:3]
            e[2] = wrap(e[2])
            out[k, t] = e @ np.linalg.solve(P[:3, :3], e)
    return out.mean(axis=0)


@pytest.mark.points(3)
def test_fej_filter_stays_in_its_nees_band_on_the_outdoor_scenario(ex):
    """4 runs of the outdoor scenario (steps of 0.25 s): the textbook EKF-SLAM's mean pose NEES
    leaves its 95 % χ² band; a filter on your predict_fej and observe_fej must stay inside."""
    from nao_teach.estimation import ekf_slam as es
    from nao_teach.estimation.stats import chi2_bounds
    from nao_teach.sim.outdoor import OutdoorScenario, simulate

    scn = OutdoorScenario(dt=0.25, steps=120)
    runs = [simulate(scn, seed) for seed in range(4)]
    lo, hi = chi2_bounds(3, len(runs))
    textbook = _outdoor_nees(scn, runs, es.predict_odometry, es.observe, fej=False)
    inside_tb = float(np.mean((textbook >= lo) & (textbook <= hi)))
    # the scenario must show the problem, or this test would grade nothing
    assert inside_tb < 0.5, f"grader: the textbook filter is inside its band at {inside_tb:.0%}"
    yours = _outdoor_nees(scn, runs, ex.predict_fej, ex.observe_fej, fej=True)
    inside = float(np.mean((yours >= lo) & (yours <= hi)))
    assert inside >= 0.8, (
        f"an EKF-SLAM on your predict_fej and observe_fej is over-confident: its mean pose NEES "
        f"over {len(runs)} runs is inside the 95 % χ² band [{lo:.2f}, {hi:.2f}] at only "
        f"{inside:.0%} of the {scn.steps} steps (want ≥ 80 %; the textbook filter: "
        f"{inside_tb:.0%}); mean NEES {yours.mean():.2f} (textbook {textbook.mean():.2f}, "
        "consistent: 3). Are both Jacobians evaluated at the first estimates?"
    )
