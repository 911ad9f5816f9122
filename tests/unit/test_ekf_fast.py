"""The fast kernels (estimation/_ekf_fast.py) held equal to the textbook functions of ekf_slam."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.estimation import _ekf_fast as fast
from nao_teach.estimation import ekf_slam as es
from nao_teach.estimation.association import predicted_all, scan_d2
from nao_teach.geometry import wrap_angle

pytestmark = pytest.mark.timeout(60)

R0 = np.diag([0.05**2, 0.02**2])


def _state(seed, L):
    rng = np.random.default_rng(seed)
    x = np.concatenate(([0.5, -0.2, 0.7], rng.uniform(-4, 4, 2 * L)))
    A = rng.normal(size=(x.size, x.size))
    return rng, x, 0.01 * (A @ A.T) + 1e-3 * np.eye(x.size)


@pytest.mark.parametrize("L", [0, 3, 25])
def test_sparse_predict_equals_dense_eq2(L):
    _, x, P = _state(1, L)
    d, Q = np.array([0.3, -0.05, 0.2]), np.diag([1e-3, 4e-4, 2e-3])
    x_ref, P_ref = es.predict_odometry(x, P, d, Q)
    f = es.EKFSLAM(x[:3], P[:3, :3], es.SLAMSettings(fej=False))
    f._x, f._P = x.copy(), P.copy()
    f.predict_odometry(d, Q)
    np.testing.assert_allclose(f.x, x_ref, atol=1e-12)
    np.testing.assert_allclose(f.P, P_ref, atol=1e-12)
    x_v, P_v = es.predict_velocity(x, P, 0.4, -0.3, 0.5, np.diag([1e-3, 3e-3]))
    f._x, f._P = x.copy(), P.copy()
    f.predict_velocity(0.4, -0.3, 0.5, np.diag([1e-3, 3e-3]))
    np.testing.assert_allclose(f.x, x_v, atol=1e-12)
    np.testing.assert_allclose(f.P, P_v, atol=1e-12)


@pytest.mark.parametrize("order", ["C", "F"])
def test_predict_inplace_writes_p_in_either_memory_layout(order):
    """The robot rows are updated in place by BLAS axpy on a C-ordered P; a Fortran-ordered P
    (rows not contiguous, where axpy would return a copy) must get the same eq. 2."""
    _, x, P = _state(2, 5)
    d, Q = np.array([0.2, 0.04, -0.1]), np.diag([1e-3, 4e-4, 2e-3])
    _, P_ref = es.predict_odometry(x, P, d, Q)
    P = np.asarray(P, order=order).copy(order=order)
    c, s = np.cos(x[2]), np.sin(x[2])
    p = es.motion_odometry(x[:3], d)
    fast.predict_inplace(P, c, s, -(p[1] - x[1]), p[0] - x[0], Q)
    np.testing.assert_allclose(P, P_ref, atol=1e-12)


@pytest.mark.parametrize("L", [1, 4, 30, 80])  # 80: BLAS on one thread (ONE_THREAD_STATE)
def test_sparse_update_equals_textbook_eqs_3_to_6(L):
    rng, x, P = _state(2, L)
    for j in range(min(L, 3)):
        z = es.observe(x, j)[0] + rng.normal(0, [0.03, 0.01])
        x_ref, P_ref, nis_ref = es.update(x, P, z, j, R0)
        nu, S, PHt = fast.sparse_innovation(x, P, z, 3 + 2 * j, R0)
        x1, P1, nis = fast.correct(x, P, nu, S, PHt)
        np.testing.assert_allclose(x1, x_ref, atol=1e-12)
        np.testing.assert_allclose(P1, P_ref, atol=1e-12)
        assert nis == pytest.approx(nis_ref, rel=1e-9)


@pytest.mark.parametrize("L", [1, 4, 80])
def test_correct_in_place_and_with_the_gate_factor_is_the_same_correction(L):
    """``correct(inplace=True)`` writes the very numbers ``correct`` returns into x and P (so
    EKFSLAM keeps one P and its row views), and handing it the gate's ``chol2(S)`` changes
    nothing; one and two rows alike."""
    rng, x, P = _state(3, L)
    for j in range(min(L, 2)):
        z = es.observe(x, j)[0] + rng.normal(0, [0.03, 0.01])
        nu, S, PHt = fast.sparse_innovation(x, P, z, 3 + 2 * j, R0)
        for rows in (slice(0, 2), slice(1, 2)):
            args = (nu[rows], S[rows, rows], PHt[:, rows])
            x_ref, P_ref, nis_ref = fast.correct(x, P, *args)
            xi, Pi = x.copy(), P.copy()
            chol = fast.chol2(S) if rows.start == 0 else None
            out = fast.correct(xi, Pi, *args, inplace=True, chol=chol)
            assert out[0] is xi and out[1] is Pi and out[2] == nis_ref
            assert np.array_equal(xi, x_ref) and np.array_equal(Pi, P_ref)
        x, P = x_ref, P_ref


# the dense H, (beyond SMALL_STATE) the compact one, and (80) BLAS on one thread
@pytest.mark.parametrize("L", [6, 30, 80])
def test_stacked_update_equals_textbook_batch(L):
    rng, x, P = _state(3, L)
    js = [4, 0, 2]
    Z = np.array([es.observe(x, j)[0] for j in js]) + rng.normal(0, [0.03, 0.01], (3, 2))
    x_ref, P_ref, nis_ref = es.update_batch(x, P, Z, js, R0)
    terms = fast.landmark_terms(x, P, R0, 3, None, js)
    x1, P1 = x.copy(), P.copy()
    nis = fast.correct_stacked(x1, P1, 3, js, Z.tolist(), R0, terms, lambda dof: np.inf)
    np.testing.assert_allclose(x1, x_ref, atol=1e-12)
    np.testing.assert_allclose(P1, P_ref, atol=1e-12)
    np.testing.assert_array_equal(P1, P1.T)  # P − Uᵀ U by syrk: exactly symmetric
    assert nis == pytest.approx(nis_ref, rel=1e-9)
    # beyond the joint gate: nothing changes, the NIS is not returned
    x2, P2 = x.copy(), P.copy()
    assert fast.correct_stacked(x2, P2, 3, js, Z.tolist(), R0, terms, lambda dof: 0.0) is None
    np.testing.assert_array_equal(x2, x)
    np.testing.assert_array_equal(P2, P)


@pytest.mark.parametrize("turns", [-2, 1, 3])
def test_scan_gate_and_stacked_update_wrap_bearings_given_in_other_turns(turns):
    """A bearing in R (k turns off) gates and updates as the same bearing in [-pi, pi): the
    scalar paths wrap only the innovations outside [-pi, pi), held to the vectorised gate and
    to the textbook batch update."""
    rng, x, P = _state(6, 4)
    js = [0, 2, 3]
    Z = np.array([es.observe(x, j)[0] for j in js]) + rng.normal(0, [0.03, 0.01], (3, 2))
    Zk = Z + [0.0, 2 * np.pi * turns]
    nu, d2 = fast.scan_gate(x, P, Zk, R0, 3, None)
    nu0, d2_0 = scan_d2(Z, *predicted_all(x, P, R0))
    np.testing.assert_allclose(nu, nu0, atol=1e-9)
    np.testing.assert_allclose(d2, d2_0, rtol=1e-7)
    terms = fast.landmark_terms(x, P, R0, 3, None, js)
    x1, P1 = x.copy(), P.copy()
    fast.correct_stacked(x1, P1, 3, js, Zk.tolist(), R0, terms, lambda dof: np.inf)
    x_ref, P_ref, _ = es.update_batch(x, P, Z, js, R0)
    np.testing.assert_allclose(x1, x_ref, atol=1e-9)
    np.testing.assert_allclose(P1, P_ref, atol=1e-12)


def test_one_blas_thread_limits_large_maps_only_and_restores():
    from threadpoolctl import threadpool_info

    def blas_threads():
        return [d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"]

    fast._lapack()  # scipy's BLAS loaded, as in an update
    before = blas_threads()
    with fast.one_blas_thread(fast.ONE_THREAD_STATE - 1):
        assert blas_threads() == before  # a small map: nothing changes
    with fast.one_blas_thread(fast.ONE_THREAD_STATE):
        assert blas_threads() and set(blas_threads()) == {1}
    assert blas_threads() == before


@pytest.mark.parametrize("L", [3, 20])  # the scalar gate, held to the vectorised one
@pytest.mark.parametrize("fej", [False, True])
def test_scan_gate_scalar_and_vectorised_paths_agree(L, fej):
    rng, x, P = _state(4, L)
    Z = np.array([es.observe(x, j)[0] for j in (0, 2)]) + rng.normal(0, [0.03, 0.01], (2, 2))
    lin = (x[:3] + [0.1, -0.1, 0.0], x[3:].reshape(L, 2) + 0.05) if fej else None
    nu, d2 = fast.scan_gate(x, P, Z, R0, 3, lin)
    kw = {} if lin is None else {"lin_pose": lin[0], "lin_m": lin[1]}
    nu_v, d2_v = scan_d2(Z, *predicted_all(x, P, R0, **kw))
    np.testing.assert_allclose(nu, nu_v, atol=1e-12)
    np.testing.assert_allclose(d2, d2_v, rtol=1e-9)
    if not fej:  # and both equal the textbook innovation of each pair
        for i in range(2):
            for j in range(L):
                nu_j, S_j = es.innovation(x, P, Z[i], j, R0)
                assert d2[i, j] == pytest.approx(nu_j @ np.linalg.solve(S_j, nu_j), rel=1e-9)


def test_textbook_update_matches_filterpy():
    filterpy = pytest.importorskip("filterpy.kalman")
    rng, x, P = _state(5, 3)
    z = es.observe(x, 1)[0] + [0.02, -0.01]
    kf = filterpy.ExtendedKalmanFilter(dim_x=x.size, dim_z=2)
    kf.x, kf.P, kf.R = x.reshape(-1, 1).copy(), P.copy(), R0

    def residual(a, b):
        d = a - b
        d[1] = wrap_angle(d[1])
        return d

    kf.update(
        z.reshape(2, 1),
        lambda s: es.observe(s.ravel(), 1)[1],
        lambda s: es.observe(s.ravel(), 1)[0].reshape(2, 1),
        residual=residual,
    )
    x1, P1, _ = es.update(x, P, z, 1, R0)
    np.testing.assert_allclose(x1, kf.x.ravel(), atol=1e-10)
    np.testing.assert_allclose(P1, kf.P, atol=1e-10)


def test_scalar_wrap_equals_geometry_wrap_angle():

    a = np.concatenate((np.linspace(-20, 20, 4001), [np.pi, -np.pi, 3 * np.pi, 0.0]))
    np.testing.assert_array_equal([fast._wrap(float(v)) for v in a], wrap_angle(a))


# --------------------------------------------------------------- whole runs against the textbook
def _textbook_predict_inplace(P, c, s, f02, f12, Q, rows=None):
    """Eq. 2 as written, with full matrices: P ← F P Fᵀ + G Q Gᵀ (es._predict_dense)."""
    n = P.shape[0]
    F_x = np.array([[1.0, 0.0, f02], [0.0, 1.0, f12], [0.0, 0.0, 1.0]])
    F_u = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    P[...] = es._predict_dense(np.zeros(n), P, np.zeros(3), F_x, F_u, Q)[1]


def _textbook_H(x, o, j, lin):
    """Full (2, n) H of landmark j from es.observe_point at the linearisation point."""
    sl = slice(o + 2 * j, o + 2 * j + 2)
    pose, m = (x[:3], x[sl]) if lin is None else (np.asarray(lin[0]), lin[1][j])
    _, H_r, H_m = es.observe_point(pose, m)
    H = np.zeros((2, x.size))
    H[:, :3], H[:, sl] = H_r, H_m
    return H


def _textbook_terms(x, P, R, o, lin, js=None, Zl=None, rows=None):
    """The gate with es.observe_point, S = H P Hᵀ + R and d² = νᵀ S⁻¹ ν by np.linalg.solve."""
    L = (x.size - o) // 2
    out = {}
    for j in range(L) if js is None else js:
        z_hat = es.observe_point(x[:3], x[o + 2 * j : o + 2 * j + 2])[0]
        H = _textbook_H(x, o, j, lin)
        S = H @ P @ H.T + R
        for z, row in zip(Zl or [], rows or [], strict=True):
            nu = np.asarray(z) - z_hat
            nu[1] = wrap_angle(nu[1])
            row.append(float(nu @ np.linalg.solve(S, nu)))
        # what the stacked update reads: the prediction and H's rows on (x, y)
        out[j] = (z_hat[0], z_hat[1], H[0, 0], H[0, 1], H[1, 0], H[1, 1])
    return [out[j] for j in range(L)] if js is None else out


def _textbook_correct_stacked(x, P, o, js, Zl, R, terms, gate):
    """es.kalman_correct (eqs. 3–6) of the k stacked measurements; the state written in place."""
    H = np.zeros((2 * len(js), x.size))
    nu = []
    for i, (j, z) in enumerate(zip(js, Zl, strict=True)):
        r_hat, b_hat, a0, a1, b0, b1 = terms[j][:6]
        lj = o + 2 * j
        H[2 * i, [0, 1, lj, lj + 1]] = a0, a1, -a0, -a1
        H[2 * i + 1, [0, 1, 2, lj, lj + 1]] = b0, b1, -1.0, -b0, -b1
        nu += [z[0] - r_hat, float(wrap_angle(z[1] - b_hat))]
    x1, P1, nis = es.kalman_correct(x, P, np.array(nu), H, np.kron(np.eye(len(js)), R))
    if not nis <= gate(2 * len(js)):
        return None
    x[...], P[...] = x1, P1
    return nis


def _outdoor_drive(settings, seed, steps=300, landmarks=None):
    """An outdoor run with range outliers and clutter (rejections, new and expired landmarks)."""
    from nao_teach.sim.outdoor import OutdoorScenario, odometry_increment, simulate

    scn = (
        OutdoorScenario(steps=steps)
        if landmarks is None
        else OutdoorScenario(landmarks, steps=steps)
    )
    run = simulate(scn, seed)
    rng = np.random.default_rng(100 + seed)
    deltas, Q = odometry_increment(scn, run.odometry)
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=settings)
    trace = []
    for t in range(steps):
        f.predict_odometry(deltas[t], Q)
        Z = run.observations[t][:, :2].copy()
        if t % 37 == 5 and len(Z):
            Z[0, 0] += 5.0  # a range outlier
        if t % 53 == 7:  # clutter: a tentative landmark that expires
            Z = np.vstack((Z, [[rng.uniform(2, 15), rng.uniform(-3, 3)]]))
        if t % 61 == 3:
            Z = np.vstack((Z, [[np.nan, 0.1]]))  # a bad reading
        trace.append((f.update_scan(Z, scn.R), f.x, f.P))
    return trace, (f.updates, f.rejected, f.initialised, f.ambiguous), f.nis


@pytest.mark.parametrize(
    "settings",
    [
        es.SLAMSettings(),  # the defaults: FEJ, χ² confirmation of 2 sightings
        es.SLAMSettings(fej=False),
        es.SLAMSettings(confirm_sightings=1, bearing_fallback=False, fej=False),  # textbook
    ],
    ids=["fej", "no-fej", "textbook"],
)
def test_fast_path_equals_the_textbook_functions_over_whole_runs(settings, monkeypatch):
    """EKFSLAM on its fast kernels vs the same class on ekf_slam's textbook functions (dense
    F P Fᵀ + G Q Gᵀ, H from observe_point, kalman_correct): every status equal, x and P to
    1e-10 at every step of a 300-step outdoor run with outliers, clutter and NaN readings."""
    fast_trace, fast_counts, fast_nis = _outdoor_drive(settings, 3)
    monkeypatch.setattr(fast, "predict_inplace", _textbook_predict_inplace)
    monkeypatch.setattr(fast, "landmark_terms", _textbook_terms)
    monkeypatch.setattr(fast, "correct_stacked", _textbook_correct_stacked)
    ref_trace, ref_counts, ref_nis = _outdoor_drive(settings, 3)
    assert fast_counts == ref_counts
    np.testing.assert_allclose(fast_nis, ref_nis, rtol=1e-9)
    rejected, new = 0, 0
    for (st_f, x_f, P_f), (st_r, x_r, P_r) in zip(fast_trace, ref_trace, strict=True):
        assert st_f == st_r
        np.testing.assert_allclose(x_f, x_r, rtol=0, atol=1e-10)
        np.testing.assert_allclose(P_f, P_r, rtol=0, atol=1e-10)
        rejected += sum(s in ("rejected", "unmatched", "ambiguous") for _, s in st_f)
        new += sum(s in ("tentative", "initialised") for _, s in st_f)
    assert rejected >= 5 and new >= 4  # the runs did exercise both
    assert fast_counts[0] > 500  # and hundreds of updates


def test_fast_path_equals_the_textbook_functions_on_a_large_map(monkeypatch):
    """Beyond SCALAR_GATE_STATE (36 landmarks): association's vectorised gate, the matched
    landmarks' terms row by row and the compact stacked H, against the textbook functions."""
    g = np.arange(-12.5, 15.0, 5.0)
    landmarks = np.array([[a, b + 5.0] for a in g for b in g])  # 36 on a 5 m grid
    fast_trace, fast_counts, fast_nis = _outdoor_drive(es.SLAMSettings(), 4, 150, landmarks)
    assert fast_trace[-1][1].size > max(fast.SMALL_STATE, fast.SCALAR_GATE_STATE)
    monkeypatch.setattr(fast, "landmark_terms", _textbook_terms)
    monkeypatch.setattr(fast, "correct_stacked", _textbook_correct_stacked)
    ref_trace, ref_counts, ref_nis = _outdoor_drive(es.SLAMSettings(), 4, 150, landmarks)
    assert fast_counts == ref_counts
    np.testing.assert_allclose(fast_nis, ref_nis, rtol=1e-9)
    for (st_f, x_f, P_f), (st_r, x_r, P_r) in zip(fast_trace, ref_trace, strict=True):
        assert st_f == st_r
        np.testing.assert_allclose(x_f, x_r, rtol=0, atol=1e-10)
        np.testing.assert_allclose(P_f, P_r, rtol=0, atol=1e-10)


def test_per_step_checks_still_name_the_argument_and_leave_the_state():
    """The cached Q/R checks and the ndarray fast path of delta_R: a matrix accepted once and
    then changed in place is checked again; bad input raises naming it, the state unchanged."""
    f = es.EKFSLAM([0.0, 0.0, 0.0], settings=es.SLAMSettings(confirm_sightings=1))
    R = R0.copy()
    Q = np.diag([1e-4, 0.0, 1e-4])  # singular: the check takes the eigenvalue path once
    f.update_scan([[2.0, 0.1]], R)
    f.predict_odometry(np.array([0.1, 0.0, 0.0]), Q)
    f.update_scan([[1.9, 0.1]], R)
    x0, P0 = f.x, f.P
    R[0, 0] = -1.0  # the same array, now not a covariance
    with pytest.raises(ValueError, match="R"):
        f.update_scan([[1.9, 0.1]], R)
    Q[1, 1] = -1e-4
    with pytest.raises(ValueError, match="Q"):
        f.predict_odometry(np.array([0.1, 0.0, 0.0]), Q)
    with pytest.raises(ValueError, match="delta_R"):
        f.predict_odometry(np.array([np.nan, 0.0, 0.0]), np.eye(3) * 1e-4)
    with pytest.raises(ValueError, match="delta_R"):
        f.predict_odometry(np.array([0.1, 0.0]), np.eye(3) * 1e-4)
    np.testing.assert_array_equal(f.x, x0)
    np.testing.assert_array_equal(f.P, P0)
    Qs = np.diag([1e-4, 0.0, 1e-4])  # singular: the eigenvalue test once, then the cache
    cached = f._covs.check(Qs, "Q", 3)
    assert not cached.flags.writeable  # handed out again and again: read-only
    assert f._covs.check(Qs.copy(), "Q", 3) is cached
    # a clearly definite matrix is the scalar test's, returned as given (no copy, no entry)
    assert f._covs.check(R0, "R", 2, definite=True) is R0
