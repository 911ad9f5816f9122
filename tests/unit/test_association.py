"""Data association: χ² gates, vectorised innovations, nearest neighbour with ambiguity."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.stats import chi2

from nao_teach.estimation import ekf_slam as es
from nao_teach.estimation.association import (
    gate_threshold,
    innovations_all,
    jcbb,
    jcbb_scan,
    mahalanobis2,
    nearest_neighbour,
    nn_exclusive,
    nn_exclusive_rows,
    nn_plain,
    nn_plain_rows,
    pair_jacobians,
    pairs_covariance,
    predicted_all,
    scan_d2,
)
from nao_teach.geometry import range_bearing

pytestmark = pytest.mark.timeout(30)

R = np.diag([0.05**2, 0.01**2])
R2 = np.diag([0.1**2, 0.02**2])  # the scan problems' noise


def _map(points, pose=(0.0, 0.0, 0.0), sd=0.01):
    x = np.concatenate((pose, np.ravel(points)))
    P = np.eye(x.size) * sd**2
    return x, P


def test_gate_threshold_is_the_chi2_quantile():
    assert gate_threshold(0.95, 2) == pytest.approx(5.991, abs=1e-3)
    assert gate_threshold(0.999, 1) == pytest.approx(chi2.ppf(0.999, 1))
    with pytest.raises(ValueError, match="prob"):
        gate_threshold(1.5, 2)
    assert mahalanobis2([2.0, 0.0], np.diag([4.0, 1.0])) == pytest.approx(1.0)


def test_mahalanobis2_rejects_a_bad_S_by_name():
    with pytest.raises(ValueError, match=r"mahalanobis2: S is not positive definite"):
        mahalanobis2([1.0, 0.0], [[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match=r"mahalanobis2: S has NaN/inf"):
        mahalanobis2([1.0, 0.0], [[np.nan, 0.0], [0.0, 1.0]])


def test_nearest_neighbour_singular_S_is_a_clear_error():
    x, P = _map([[3.0, 0.0]], sd=0.0)  # exact map and pose: S = R
    with pytest.raises(ValueError, match=r"nearest_neighbour: .*S = H P Hᵀ \+ R is singular"):
        nearest_neighbour(x, P, [3.0, 0.0], np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"nearest_neighbour: .*NaN/inf"):
        nearest_neighbour(x, P, [3.0, 0.0], np.full((2, 2), np.nan))


def test_innovations_all_match_one_at_a_time():
    rng = np.random.default_rng(0)
    x = np.concatenate(([0.3, -0.2, 2.8], rng.uniform(-3, 3, 8)))
    A = rng.normal(size=(x.size, x.size))
    P = 0.01 * A @ A.T + 1e-3 * np.eye(x.size)
    z = np.array([2.0, -3.0])  # bearing near -π exercises the wrap
    nu, S = innovations_all(x, P, z, R)
    for j in range(4):
        nu_j, S_j = es.innovation(x, P, z, j, R)
        np.testing.assert_allclose(nu[j], nu_j, atol=1e-12)
        np.testing.assert_allclose(S[j], S_j, atol=1e-12)


def test_nearest_neighbour_match_new_ambiguous():
    lm = np.array([[3.0, 0.0], [0.0, 3.0]])
    x, P = _map(lm)
    z = range_bearing(x[:3], lm[1]) + [0.02, 0.005]
    j, d2, status = nearest_neighbour(x, P, z, R)
    assert (j, status) == (1, "match") and d2 < gate_threshold(0.99, 2)
    # far from both: a new landmark (or an outlier)
    j, d2, status = nearest_neighbour(x, P, [2.0, -1.5], R)
    assert (j, status) == (None, "new") and d2 > gate_threshold(0.99, 2)
    # two landmarks 2 cm apart, both inside the gate: too close to call
    x2, P2 = _map([[3.0, 0.0], [3.0, 0.02]])
    j, _, status = nearest_neighbour(x2, P2, range_bearing(x2[:3], [3.0, 0.01]), R)
    assert (j, status) == (None, "ambiguous")
    # the same pair with a tiny ambiguity margin: the nearer one wins
    j, _, status = nearest_neighbour(x2, P2, range_bearing(x2[:3], [3.0, 0.0]), R, ambiguity=1e-9)
    assert (j, status) == (0, "match")
    # an empty map: everything is new
    assert nearest_neighbour(np.zeros(3), np.eye(3), [1.0, 0.0], R)[2] == "new"


# --------------------------------------------------------------------------- joint compatibility
def _scan_problem(rng, L, M, *, pose_err=0.3, twin=False):
    """A random map, a correlated P and M measurements of random landmarks taken from a pose
    that is off by ``pose_err`` (the case where nearest neighbour goes wrong)."""
    lm = rng.uniform(-8, 8, (L, 2))
    if twin:
        lm[1] = lm[0] + rng.normal(0, 0.3, 2)
    x = np.concatenate(([0.1, -0.2, 0.3], lm.ravel()))
    G = rng.normal(size=(x.size, x.size)) * 0.1
    P = G @ G.T + 0.05 * np.eye(x.size)
    err = rng.normal(0, pose_err, 3)
    truth = rng.choice(L, size=M, replace=False)
    Z = np.array([range_bearing(x[:3] + err, lm[j]) for j in truth])
    Z += rng.normal(0, 1, Z.shape) * [0.1, 0.02]
    return x, P, Z, truth


def _dense_joint_S(x, P, R, hyp):
    """The textbook joint S of a hypothesis: dense stacked H, H P Hᵀ + blockdiag(R)."""
    H = np.zeros((2 * len(hyp), x.size))
    for a, (_, j) in enumerate(hyp):
        lj = 3 + 2 * j
        _, H_r, H_m = es.observe_point(x[:3], x[lj : lj + 2])
        H[2 * a : 2 * a + 2, :3] = H_r
        H[2 * a : 2 * a + 2, lj : lj + 2] = H_m
    return H @ P @ H.T + np.kron(np.eye(len(hyp)), R)


def test_pairs_covariance_equals_the_dense_product():
    rng = np.random.default_rng(3)
    x, P, Z, _ = _scan_problem(rng, 7, 4)
    pairs = np.array([[0, 2], [1, 2], [1, 5], [3, 0], [2, 6]])
    A = pair_jacobians(x, pairs[:, 1])
    S = pairs_covariance(P, pairs, R, A)
    for a, b in [(0, 0), (0, 1), (1, 2), (3, 4), (4, 4)]:
        dense = _dense_joint_S(x, P, R, [tuple(pairs[a]), tuple(pairs[b])])
        blk = S[2 * a : 2 * a + 2, 2 * b : 2 * b + 2]
        # pairs a and b of the same measurement (0 and 1 share none; 1 and 2 share i = 1)
        want = dense[0:2, 2:4] + (R if pairs[a, 0] == pairs[b, 0] and a != b else 0)
        np.testing.assert_allclose(blk, dense[0:2, 0:2] if a == b else want, atol=1e-12)
    # FEJ linearisation points reach the Jacobian: a finite-difference check of h at them
    lin_m = x[3:].reshape(-1, 2) + 0.5
    A_lin = pair_jacobians(x, [4], lin_pose=x[:3] - 0.1, lin_m=lin_m)[0]
    _, H_r, H_m = es.observe_point(x[:3] - 0.1, lin_m[4])
    np.testing.assert_allclose(A_lin, np.hstack((H_r, H_m)), atol=1e-12)


def _best_hereditary(nu, d2, x, P, thr, prob):
    """Brute force: the most pairs (then the least joint NIS) over the hypotheses whose every
    sub-hypothesis is jointly compatible, which JCBB's tree can always reach."""
    M, L = d2.shape
    cands = [[-1] + [j for j in range(L) if d2[i, j] <= thr] for i in range(M)]

    def nis(hyp):
        v = np.concatenate([nu[i, j] for i, j in hyp])
        return float(v @ np.linalg.solve(_dense_joint_S(x, P, R, hyp), v))

    best = (0, 0.0)
    for h in itertools.product(*cands):
        hyp = [(i, j) for i, j in enumerate(h) if j >= 0]
        if len({j for _, j in hyp}) < len(hyp):
            continue
        subs = (s for k in range(1, len(hyp) + 1) for s in itertools.combinations(hyp, k))
        if all(nis(list(s)) <= gate_threshold(prob, 2 * len(s)) for s in subs):
            n = nis(hyp) if hyp else 0.0
            if len(hyp) > best[0] or (len(hyp) == best[0] and n < best[1]):
                best = (len(hyp), n)
    return best


@pytest.mark.parametrize("seed", range(12))
def test_jcbb_finds_the_largest_jointly_compatible_hypothesis(seed):
    rng = np.random.default_rng(seed)
    x, P, Z, _ = _scan_problem(rng, 6, 4, twin=seed % 2 == 1)
    nu, d2 = scan_d2(Z, *predicted_all(x, P, R2))
    thr = gate_threshold(0.999, 2)
    out = jcbb_scan(x, P, R2, nu, d2, thr, 0.999)
    hyp = [(i, int(j)) for i, j in enumerate(out) if j >= 0]
    assert len({j for _, j in hyp}) == len(hyp)  # a landmark explains one measurement
    assert all(d2[i, j] <= thr for i, j in hyp)
    n_best, nis_best = _best_hereditary(nu, d2, x, P, thr, 0.999)
    assert len(hyp) >= n_best
    if hyp:
        v = np.concatenate([nu[i, j] for i, j in hyp])
        nis = float(v @ np.linalg.solve(_dense_joint_S(x, P, R2, hyp), v))
        assert nis <= gate_threshold(0.999, 2 * len(hyp))
        if len(hyp) == n_best:  # its tree may reach more (only its prefixes must pass)
            assert nis <= nis_best * (1 + 1e-9)


def test_jcbb_fixes_what_nearest_neighbour_gets_wrong():
    """Two landmarks 1 m apart seen from a pose whose heading is off: each measurement's nearest
    landmark is the wrong one, but only the true pairing is compatible *together* with a third,
    isolated landmark that pins the pose error."""
    lm = np.array([[10.0, 0.0], [10.0, 1.0], [0.0, 10.0]])
    x = np.concatenate(([0.0, 0.0, 0.0], lm.ravel()))
    P = np.zeros((9, 9))
    P[:3, :3] = np.diag([0.01, 0.01, np.radians(5.0) ** 2])
    P[3:, 3:] = np.eye(6) * 1e-4
    true_pose = [0.0, 0.0, np.radians(-5.5)]  # the robot turned right: bearings read larger
    Z = np.array([range_bearing(true_pose, m) for m in lm])
    nu, d2 = scan_d2(Z, *predicted_all(x, P, R2))
    thr = gate_threshold(0.999, 2)
    nn, _ = nn_exclusive(d2, thr, gate_threshold(0.99999, 2), ambiguity=1e-9)
    assert nn[0] == 1  # nearest neighbour takes the upper landmark for the lower one
    np.testing.assert_array_equal(jcbb_scan(x, P, R2, nu, d2, thr, 0.999), [0, 1, 2])


def test_jcbb_node_cap_and_bad_joint_S():
    rng = np.random.default_rng(5)
    x, P, Z, _ = _scan_problem(rng, 6, 4, pose_err=0.0)
    nu, d2 = scan_d2(Z, *predicted_all(x, P, R2))
    thr = gate_threshold(0.999, 2)
    capped = jcbb_scan(x, P, R2, nu, d2, thr, 0.999, max_nodes=1)
    assert (capped >= 0).sum() <= 1  # one node tested: at most one pairing
    with pytest.raises(ValueError, match=r"jcbb: joint_S must be \(2c, 2c\) for the c = 2"):
        jcbb(nu, d2, np.eye(3), thr, 0.999, pairs=[[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="jcbb: an array joint_S needs the pairs"):
        jcbb(nu, d2, np.eye(4), thr, 0.999)


def test_nn_plain_lets_two_measurements_take_one_landmark():
    d2 = np.array([[1.0, 30.0], [2.0, 3.0], [50.0, 40.0], [20.0, 30.0]])
    match, status = nn_plain(d2, 13.8, 23.0)
    np.testing.assert_array_equal(match, [0, 0, -1, -1])  # no mutual exclusion, no ambiguity
    assert status == ["match", "match", "new", "unmatched"]
    ex, st = nn_exclusive(d2, 13.8, 23.0)
    assert st[1] == "ambiguous" and ex[0] == 0  # the package's NN refuses the second
    assert nn_plain(np.zeros((2, 0)), 13.8, 23.0)[1] == ["new", "new"]


@pytest.mark.parametrize("association", ["jcbb", "nn", "nn_plain"])
def test_update_scan_after_a_heading_error(association):
    """EKFSLAM.update_scan end to end on the hand-worked case above: after a 5.5° heading
    error, JCBB pairs every tree with its own landmark; the plain baseline pairs the first
    with its neighbour; the package's NN refuses the too-close-to-call pair."""
    lm = np.array([[10.0, 0.0], [10.0, 1.0], [0.0, 10.0]])
    st = es.SLAMSettings(confirm_sightings=1, association=association, fej=False)
    f = es.EKFSLAM([0.0, 0.0, 0.0], np.eye(3) * 1e-8, st)
    Rm = np.diag([0.01**2, np.radians(0.05) ** 2])
    ids = [f.update_scan(range_bearing([0.0, 0.0, 0.0], m)[None], Rm)[0][0] for m in lm]
    f.predict_odometry([0.0, 0.0, 0.0], np.diag([1e-4, 1e-4, np.radians(5.0) ** 2]))
    Z = np.array([range_bearing([0.0, 0.0, np.radians(-5.5)], m) for m in lm])
    got = [lid for lid, _ in f.update_scan(Z, R2)]
    if association == "jcbb":
        assert got == ids
        assert f.pose[2] == pytest.approx(np.radians(-5.5), abs=np.radians(0.3))
    elif association == "nn_plain":
        assert got[0] == ids[1]  # the wrong tree
    else:
        assert got[0] is None and got[2] == ids[2]


def _nn_exclusive_reference(d2, threshold, new_threshold, amb):
    """The rule of nn_exclusive written out with numpy: per measurement its status from the
    gate, then the candidate pairs greedily in increasing (d2, measurement, landmark)."""
    M, L = d2.shape
    match = np.full(M, -1)
    if L == 0:
        return match, ["new"] * M
    status = []
    for row in d2:
        inside = np.sort(row[row <= threshold])
        if row.min() > new_threshold:
            status.append("new")
        elif row.min() > threshold:
            status.append("unmatched")
        elif inside.size > 1 and inside[1] - inside[0] < amb:
            status.append("ambiguous")
        else:
            status.append("")
    pairs = sorted(
        (d2[i, j], i, j)
        for i in range(M)
        for j in range(L)
        if status[i] == "" and d2[i, j] <= threshold
    )
    for _, i, j in pairs:
        if match[i] < 0 and j not in match:
            match[i], status[i] = j, "match"
    return match, [st or "ambiguous" for st in status]


def test_nn_exclusive_and_nn_plain_rows_equal_their_rule_on_random_scans():
    """The list kernels of EKFSLAM.update_scan against the rule written with numpy, on 2000
    random scans with ties (integer distances), infinities and empty maps."""
    rng = np.random.default_rng(11)
    thr, new_thr = 6.0, 12.0
    for case in range(2000):
        M, L = int(rng.integers(1, 6)), int(rng.integers(0, 7))
        d2 = rng.integers(0, 16, size=(M, L)).astype(float)
        d2[rng.random((M, L)) < 0.1] = np.inf
        amb = [None, 0.5, 2.0][case % 3]
        want = _nn_exclusive_reference(d2, thr, new_thr, thr if amb is None else amb)
        got = nn_exclusive_rows(d2.tolist(), L, thr, new_thr, amb)
        assert got[0] == want[0].tolist() and got[1] == want[1], (d2, amb)
        arr = nn_exclusive(d2, thr, new_thr, amb)
        np.testing.assert_array_equal(arr[0], want[0])
        plain = nn_plain_rows(d2.tolist(), L, thr, new_thr)
        if L:
            j = np.argmin(d2, axis=1)
            best = d2[np.arange(M), j]
            assert plain[0] == np.where(best <= thr, j, -1).tolist()
            assert plain[1] == [
                "match" if b <= thr else ("new" if b > new_thr else "unmatched") for b in best
            ]
        else:
            assert plain == ([-1] * M, ["new"] * M)
        np.testing.assert_array_equal(nn_plain(d2, thr, new_thr)[0], plain[0])


def test_nn_decision_of_a_list_is_the_array_rule():
    """A short list is decided in Python floats: the same answers as the array, over random
    distances with ties, infinities (S not definite) and NaN (which the array decides)."""
    from nao_teach.estimation.association import nn_decision

    rng = np.random.default_rng(11)
    seen = set()
    for _ in range(4000):
        L = int(rng.integers(0, 7))
        d2 = rng.choice([0.5, 3.0, 9.0, 9.21, 20.0, np.inf], size=L) * rng.choice([1.0, 0.9])
        if L and rng.random() < 0.3:
            d2 = d2 + rng.uniform(0.0, 5.0, size=L)
        if L and rng.random() < 0.05:
            d2[rng.integers(L)] = np.nan
        amb = None if rng.random() < 0.7 else float(rng.choice([0.5, 4.0]))
        ref = nn_decision(np.array(d2), 9.21, amb)
        got = nn_decision(d2.tolist(), 9.21, amb)
        assert got == ref, (d2, amb)
        assert got[0] is None or type(got[0]) is int
        seen.add(got[1])
    assert seen == {"match", "ambiguous", "new"}
