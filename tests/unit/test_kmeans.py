"""k-means (paper eqs. 7–8): hand-worked steps, scikit-learn parity, edge cases."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from nao_teach.perception import KMeans, _kmeans_batch
from nao_teach.perception.kmeans import (
    ALGORITHMS,
    EmptyClusterWarning,
    assign_to_nearest_mean,
    choose_k,
    inertia,
    kmeans_plus_plus,
    lloyd,
    silhouette_score,
    update_means,
)

pytestmark = pytest.mark.timeout(60)


def laser_like(rng: np.random.Generator, centres, radius=0.06, n=30, noise=0.005):
    """Points on the visible arcs of round objects seen from the origin, plus range noise."""
    pts = []
    for c in centres:
        c = np.asarray(c, float)
        phi = np.arctan2(-c[1], -c[0]) + np.linspace(-1.2, 1.2, n)
        arc = c + radius * np.c_[np.cos(phi), np.sin(phi)]
        pts.append(arc + rng.normal(0, noise, arc.shape))
    return np.vstack(pts)


def test_eq7_assignment_hand_worked():
    X = np.array([[0.0, 0.0], [0.4, 0.0], [0.6, 0.0], [1.0, 1.0], [0.5, 0.0]])
    m = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    # distances to m0, m1, m2: p0 -> 0; p1 0.4 vs 0.6; p2 0.6 vs 0.4; p3 on m2; p4 tie 0.5/0.5
    assert assign_to_nearest_mean(X, m).tolist() == [0, 0, 1, 2, 0]


def test_eq8_update_hand_worked():
    X = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 3.0], [5.0, 5.0], [7.0, 5.0]])
    means, counts = update_means(X, [0, 0, 0, 1, 1], 3)
    np.testing.assert_allclose(means[0], [1.0, 1.0])
    np.testing.assert_allclose(means[1], [6.0, 5.0])
    assert np.all(np.isnan(means[2])) and counts.tolist() == [3, 2, 0]


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_one_lloyd_round_by_hand(algorithm):
    X = np.array([[0.0, 0.0], [1.0, 0.0], [4.0, 0.0], [5.0, 0.0]])
    init = np.array([[0.0, 0.0], [1.0, 0.0]])
    km = KMeans(2, init=init, n_init=1, algorithm=algorithm).fit(X)
    # round 1: S0={0}, S1={1,4,5} -> m=(0, 3.33); round 2: S0={0,1}, S1={4,5} -> (0.5, 4.5)
    np.testing.assert_allclose(np.sort(km.cluster_centers_[:, 0]), [0.5, 4.5])
    assert km.inertia_ == pytest.approx(4 * 0.25)
    assert km.labels_.tolist() == [0, 0, 1, 1]


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("k", [2, 3, 4, 5])
def test_inertia_matches_sklearn(seed, k, algorithm):
    sklearn = pytest.importorskip("sklearn.cluster")
    rng = np.random.default_rng(seed)
    centres = rng.uniform([0.3, -1.0], [1.5, 1.0], size=(4, 2))
    wall = np.c_[np.full(60, 1.8), np.linspace(-1, 1, 60)] + rng.normal(0, 0.005, (60, 2))
    X = np.vstack([laser_like(rng, centres), wall])
    ours = KMeans(k, n_init=10, random_state=seed, algorithm=algorithm).fit(X)
    ref = sklearn.KMeans(k, n_init=10, random_state=seed).fit(X)
    assert ours.inertia_ <= ref.inertia_ * 1.01
    assert ref.inertia_ <= ours.inertia_ * 1.01


def test_sklearn_api_and_determinism():
    rng = np.random.default_rng(3)
    X = laser_like(rng, [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0)])
    a = KMeans(3, random_state=7)
    assert a.fit(X) is a
    b = KMeans(3, random_state=7).fit(X)
    np.testing.assert_array_equal(a.cluster_centers_, b.cluster_centers_)
    np.testing.assert_array_equal(a.labels_, b.labels_)
    assert a.inertia_ == b.inertia_ and a.n_iter_ >= 1
    np.testing.assert_array_equal(a.predict(X), a.labels_)
    np.testing.assert_array_equal(KMeans(3, random_state=7).fit_predict(X), a.labels_)
    # the labels are the nearest means (eq. 7) and the means the centroids (eq. 8)
    means, _ = update_means(X, a.labels_, 3)
    np.testing.assert_allclose(means, a.cluster_centers_, atol=2e-3)


def test_generator_random_state():
    X = laser_like(np.random.default_rng(0), [(1.0, 0.3), (0.8, -0.4)])
    a = KMeans(2, random_state=np.random.default_rng(5)).fit(X)
    b = KMeans(2, random_state=np.random.default_rng(5)).fit(X)
    np.testing.assert_array_equal(a.cluster_centers_, b.cluster_centers_)


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_empty_cluster_reseeded_with_warning(algorithm):
    X = np.array([[0.0, 0.0], [0.1, 0.0], [3.0, 0.0], [3.1, 0.0], [6.0, 0.0]])
    init = np.array([[0.0, 0.0], [100.0, 100.0], [3.0, 0.0]])  # mean 1 wins no point
    with pytest.warns(EmptyClusterWarning, match="cluster 1 became empty"):
        km = KMeans(3, init=init, n_init=1, algorithm=algorithm).fit(X)
    assert np.all(np.isfinite(km.cluster_centers_))
    assert sorted(np.bincount(km.labels_, minlength=3).tolist()) == [1, 2, 2]
    assert km.inertia_ == pytest.approx(2 * 2 * 0.05**2)


def test_too_many_clusters():
    X = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="more than the 2 distinct points"):
        KMeans(3, random_state=0).fit(X)
    with pytest.raises(ValueError, match="distinct points"):
        KMeans(4, random_state=0).fit(X)
    # the same with explicit initial means (same x, different y: the row-wise count is needed)
    with pytest.raises(ValueError, match="more than the 2 distinct points"):
        KMeans(3, init=np.eye(3, 2), n_init=1).fit(X)
    Y = np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 2.0]])
    assert KMeans(3, init=Y, n_init=1).fit(Y).inertia_ == 0.0


@pytest.mark.parametrize(
    "X, match",
    [
        (np.zeros((0, 2)), "no points"),
        (np.array([[0.0, np.nan], [1.0, 1.0]]), r"NaN/inf in rows \[0\]"),
        (np.zeros(3), "2-D"),
    ],
)
def test_bad_input(X, match):
    with pytest.raises(ValueError, match=match):
        KMeans(1).fit(X)


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"n_clusters": 2.5}, TypeError, r"n_clusters must be an integer >= 1, got 2\.5"),
        ({"n_clusters": True}, TypeError, r"n_clusters must be an integer >= 1, got True"),
        ({"n_clusters": 0}, ValueError, r"n_clusters must be >= 1, got 0"),
        ({"n_clusters": 2, "n_init": 1.0}, TypeError, r"n_init must be an integer"),
        ({"n_clusters": 2, "n_init": 0}, ValueError, r"n_init must be >= 1, got 0"),
        ({"n_clusters": 2, "max_iter": False}, TypeError, r"max_iter must be an integer"),
        ({"n_clusters": 2, "max_iter": -3}, ValueError, r"max_iter must be >= 1, got -3"),
        ({"n_clusters": 2, "tol": -1e-3}, ValueError, r"tol must be finite and >= 0"),
        (
            {"n_clusters": 2, "tol": float("nan")},
            ValueError,
            r"tol must be finite and >= 0, got nan",
        ),
        ({"n_clusters": 2, "tol": "0.1"}, TypeError, r"tol must be a finite number"),
    ],
)
def test_bad_parameters(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        KMeans(**kwargs)
    # reassigning an attribute after construction is caught by fit as well
    km = KMeans(2)
    for name, value in kwargs.items():
        setattr(km, name, value)
    with pytest.raises(exc, match=match):
        km.fit([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])


def test_numpy_integer_parameters_accepted():
    km = KMeans(np.int64(2), n_init=np.int32(2), max_iter=np.int64(10), tol=np.float32(0.0))
    km.fit([[0.0, 0.0], [0.1, 0.0], [3.0, 0.0]])
    assert km.cluster_centers_.shape == (2, 2)


@pytest.mark.parametrize("which", ["X", "means"])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_assign_rejects_non_finite(which, bad):
    X = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    means = np.array([[0.0, 0.0], [2.0, 0.0]])
    (X if which == "X" else means)[1, 1] = bad
    with pytest.raises(
        ValueError, match=rf"assign_to_nearest_mean: {which} has NaN/inf in rows \[1\]"
    ):
        assign_to_nearest_mean(X, means)


def test_single_point_single_cluster():
    km = KMeans(1, random_state=0).fit([[1.0, 2.0]])
    np.testing.assert_allclose(km.cluster_centers_, [[1.0, 2.0]])
    assert km.inertia_ == 0.0


def test_no_warning_on_normal_data():
    X = laser_like(np.random.default_rng(1), [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        KMeans(3, random_state=0).fit(X)


def test_silhouette_matches_sklearn():
    metrics = pytest.importorskip("sklearn.metrics")
    rng = np.random.default_rng(2)
    X = laser_like(rng, [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0)])
    labels = KMeans(3, random_state=0).fit_predict(X)
    assert silhouette_score(X, labels) == pytest.approx(metrics.silhouette_score(X, labels))


def test_silhouette_of_any_label_values_is_that_of_their_codes():
    """Labels 0 … k−1, all used, are taken as they are; any other values (gaps, negative,
    strings) through np.unique: the same score, bit for bit, for the same partition."""
    rng = np.random.default_rng(4)
    X = laser_like(rng, [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0)])
    labels = KMeans(3, random_state=0).fit_predict(X)
    s = silhouette_score(X, labels)
    assert silhouette_score(X, 3 * labels + 7) == s
    assert silhouette_score(X, labels - 1) == s
    assert silhouette_score(X, np.array(["a", "b", "c"])[labels]) == s
    two = np.where(labels == 2, 1, labels)  # codes 0, 1: a different partition
    assert silhouette_score(X, two) == silhouette_score(X, 5 * two)
    assert silhouette_score(X, two) != s


@pytest.mark.parametrize("n_objects", [1, 2, 3, 4, 5])
def test_choose_k_finds_number_of_objects(n_objects):
    rng = np.random.default_rng(n_objects)
    centres = [(1.0, -0.8 + 0.4 * i) for i in range(n_objects)]
    X = laser_like(rng, centres)
    assert choose_k(X, random_state=0) == n_objects
    assert choose_k(X, camera_count=2) == 2  # the camera's count wins


def test_choose_k_counts_distinct_points_not_rows():
    """Four objects each seen as one point twice over (eight rows, four distinct points, two
    sharing an x): k = 4 (four perfect pairs, silhouette 1 if it were tried) needs k < the
    distinct count, so 3 wins; the camera's count is clipped to the distinct points."""
    X = np.array([[1.0, 0.0], [1.0, 1.0], [3.0, 0.5], [5.0, 0.5]]).repeat(2, axis=0)
    assert choose_k(X, range(2, 7), random_state=0) == 3
    X = X[:6]
    assert choose_k(X, camera_count=5) == 3
    assert choose_k(X[::2], camera_count=5) == 3


def plain_lloyd(X, means, max_iter=100):
    """Reference: eqs. 7 and 8 by the public one-step functions, until no label changes."""
    labels = None
    for it in range(1, max_iter + 1):
        new_labels = assign_to_nearest_mean(X, means)
        means, _ = update_means(X, new_labels, means.shape[0])
        if labels is not None and np.array_equal(new_labels, labels):
            return means, new_labels, it
        labels = new_labels
    return means, labels, max_iter


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("k", [2, 3, 5])
def test_batched_lloyd_matches_plain_lloyd(k, algorithm):
    # The batch (one-hot products, the k = 2 linear test) must give the plain algorithm's rounds,
    # and so must the readable loop (which stops on the means' shift, not on the labels).
    rng = np.random.default_rng(10 + k)
    X = laser_like(rng, [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0), (0.6, 0.1)])
    init = X[rng.choice(X.shape[0], k, replace=False)]
    km = KMeans(k, init=init, n_init=1, tol=0.0, algorithm=algorithm).fit(X)
    means, labels, n_iter = plain_lloyd(X, init.copy())
    np.testing.assert_allclose(km.cluster_centers_, means, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(km.labels_, labels)
    assert km.n_iter_ == n_iter


@pytest.mark.parametrize(
    "X, init, expected",
    [
        # (1, 0) is exactly halfway between the first two means: it joins the first (eq. 7).
        ([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], [[0.0, 0.0], [2.0, 0.0]], [[0.5, 0.0], [2.0, 0.0]]),
        (
            [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [5.0, 5.0]],
            [[0.0, 0.0], [2.0, 0.0], [5.0, 5.0]],
            [[0.5, 0.0], [2.0, 0.0], [5.0, 5.0]],
        ),
    ],
)
def test_tie_goes_to_lowest_index_in_the_batch(X, init, expected):
    km = KMeans(len(init), init=np.array(init), n_init=1, max_iter=1).fit(np.array(X))
    np.testing.assert_allclose(km.cluster_centers_, expected)


def test_kmeans_plus_plus_seeds_are_distinct_points():
    X = laser_like(np.random.default_rng(4), [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0)])
    seeds = kmeans_plus_plus(X, 5, np.random.default_rng(0), n_init=7)
    assert seeds.shape == (7, 5, 2)
    for s in seeds:
        # every seed is a point of X, and the 5 seeds of one restart are different points
        idx = [int(np.flatnonzero(np.all(X == c, axis=1))[0]) for c in s]
        assert len(set(idx)) == 5
    again = kmeans_plus_plus(X, 5, np.random.default_rng(0), n_init=7)
    np.testing.assert_array_equal(seeds, again)


def _seeds_of(k, n_init, seed, X):
    """The k-means++ seeds ``KMeans(k, n_init=n_init, random_state=seed).fit(X)`` starts from."""
    XaT32 = np.vstack([(X - X.mean(axis=0)).T, np.ones(X.shape[0])]).astype(np.float32)
    return _kmeans_batch.kmeans_plus_plus(X, XaT32, k, n_init, np.random.default_rng(seed))


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("k", [2, 3, 5])
def test_batched_restarts_match_one_at_a_time(k, seed):
    # The n_init restarts run as one batch; each must end where it ends alone from the same seed,
    # and the batch must keep the best of them.
    rng = np.random.default_rng(20 + seed)
    X = laser_like(rng, [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0), (0.6, 0.1), (1.6, -0.5)])
    batched = KMeans(k, n_init=8, random_state=seed).fit(X)
    seeds = _seeds_of(k, 8, seed, X)
    assert seeds.shape == (8, k, 2)
    singles = [KMeans(k, init=s, n_init=1).fit(X) for s in seeds]
    best = min(m.inertia_ for m in singles)
    assert batched.inertia_ == pytest.approx(best, rel=1e-6)
    same = [
        m
        for m in singles
        if np.array_equal(m.labels_, batched.labels_)
        and np.allclose(m.cluster_centers_, batched.cluster_centers_, rtol=0, atol=1e-12)
    ]
    assert same, "the batch's result is none of the restarts' own results"
    assert batched.inertia_ == pytest.approx(same[0].inertia_, rel=1e-12)
    assert batched.n_iter_ in [m.n_iter_ for m in same]


def test_restart_converging_early_while_others_continue():
    from nao_teach.perception._kmeans_batch import _lloyd

    rng = np.random.default_rng(7)
    X = laser_like(rng, [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0)])
    truth = KMeans(3, n_init=10, random_state=0).fit(X)
    init = np.stack(
        [
            truth.cluster_centers_,  # already converged: leaves the batch after round 1
            X[[0, 1, 2]],  # three points of one arc: several rounds
            X[[0, 30, 31]],
        ]
    )
    XaT32 = np.vstack([X.T, np.ones(X.shape[0])]).astype(np.float32)
    Xa32 = XaT32.T.copy()
    limit = 1e-4 * X.var(axis=0).mean()
    means, prev, n_iter = _lloyd(X, Xa32, XaT32, init, 100, limit)
    assert n_iter[0] == 1 and n_iter[1] > 2 and n_iter[2] > 1
    for b in range(3):  # the same rounds and means as the restart alone
        m1, p1, i1 = _lloyd(X, Xa32, XaT32, init[b : b + 1], 100, limit)
        assert i1[0] == n_iter[b]
        np.testing.assert_allclose(m1[0], means[b], rtol=0, atol=1e-6)
        np.testing.assert_allclose(p1[0], prev[b], rtol=0, atol=1e-6)
    # and through the public class: each restart alone reports the batch's rounds
    for b in range(3):
        assert KMeans(3, init=init[b], n_init=1).fit(X).n_iter_ == n_iter[b]
    # a restart stopped by max_iter reports its last means and the ones before them
    means2, prev2, n_iter2 = _lloyd(X, Xa32, XaT32, init, 2, limit)
    assert n_iter2.tolist() == [1, 2, 2]
    np.testing.assert_allclose(means2[0], means[0], rtol=0, atol=1e-6)
    one, _, _ = _lloyd(X, Xa32, XaT32, init, 1, limit)
    np.testing.assert_allclose(prev2[1:], one[1:], rtol=0, atol=1e-6)


def test_float32_rounds_finish_in_float64():
    # The rounds run in float32; the returned means are still the float64 centroids of the
    # final assignment (eq. 8), far off the origin too (where float32 has ~1e-6 m resolution).
    rng = np.random.default_rng(3)
    X = laser_like(rng, [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0)]) + [40.0, -25.0]
    km = KMeans(3, n_init=4, random_state=1).fit(X)
    means, counts = update_means(X, km.labels_, 3)
    assert counts.min() > 0
    np.testing.assert_allclose(km.cluster_centers_, means, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(km.labels_, assign_to_nearest_mean(X, km.cluster_centers_))
    sk = pytest.importorskip("sklearn.cluster")
    ref = sk.KMeans(3, n_init=4, random_state=1).fit(X)
    assert km.inertia_ <= ref.inertia_ * 1.001


def test_seeding_close_points_is_not_too_few_distinct():
    # Points 1e-4 m apart are distinct: the float32 seeding gives them weight 0 (within its
    # rounding guard) but the float64 retry must still seed them rather than raise.
    X = np.array([[3.0, 4.0], [3.0001, 4.0], [3.0, 4.0001], [3.0001, 4.0001]])
    km = KMeans(4, n_init=2, random_state=0).fit(X)
    assert sorted(map(tuple, km.cluster_centers_.round(6).tolist())) == sorted(
        map(tuple, X.round(6).tolist())
    )
    assert km.inertia_ == pytest.approx(0.0, abs=1e-20)


def _one_at_a_time(X, ks, n_init, seed):
    return [KMeans(k, n_init=n_init, random_state=seed).fit(X) for k in ks]


@pytest.mark.parametrize("seed", [0, 3])
def test_fits_of_several_k_sharing_seeds_are_the_fits_one_at_a_time(seed):
    """choose_k's fits (_kmeans_batch.fit_ks: one set-up, one k-means++ seeding for the k that
    draw as many candidates) give each fit's means, labels, inertia and rounds bit for bit."""
    rng = np.random.default_rng(seed)
    n_compared = 0
    for trial in range(12):
        X = laser_like(rng, rng.uniform(-2.0, 2.0, (int(rng.integers(1, 6)), 2)), n=25)
        ks = [2, 3, 4, 5, 6] if trial % 2 else [3, 4, 5]
        got = _kmeans_batch.fit_ks(X, ks, 3, 100, 1e-4, seed)
        for k, km, (mean, labels, inertia_, n_iter) in zip(
            ks, _one_at_a_time(X, ks, 3, seed), got, strict=True
        ):
            assert np.array_equal(labels, km.labels_), (trial, k)
            assert np.array_equal(mean, km.cluster_centers_), (trial, k)
            assert inertia_ == km.inertia_ and n_iter == km.n_iter_, (trial, k)
            n_compared += 1
    assert n_compared == 6 * 5 + 6 * 3


def test_fits_of_several_k_when_the_points_run_out():
    """Six distinct points, k up to 6: the shared seeding of k = 3 … 6 runs out of points in
    float32 (each fit then seeds itself, with its float64 retry) and still gives each fit's
    numbers."""
    X = np.array([[3.0, 4.0], [3.0001, 4.0], [3.0, 4.0001], [3.0001, 4.0001], [1, 1], [1, 1.2]])
    ks = [2, 3, 4, 5, 6]
    with warnings.catch_warnings():  # a cluster re-seeded on so few points
        warnings.simplefilter("ignore", EmptyClusterWarning)
        got = _kmeans_batch.fit_ks(X, ks, 2, 100, 1e-4, 0)
        one = _one_at_a_time(X, ks, 2, 0)
    for km, (mean, labels, inertia_, _) in zip(one, got, strict=True):
        assert np.array_equal(labels, km.labels_) and np.array_equal(mean, km.cluster_centers_)
        assert inertia_ == km.inertia_


def test_choose_k_with_a_generator_fits_one_k_after_the_other():
    """A Generator's stream goes on from fit to fit: choose_k then fits k after k as before
    (the same answer as the loop over KMeans from that Generator)."""
    X = laser_like(np.random.default_rng(4), [(1.0, 0.2), (1.05, 0.35), (2.0, -1.0)], n=20)
    rng_a, rng_b = np.random.default_rng(9), np.random.default_rng(9)
    want = [
        silhouette_score(X, KMeans(k, n_init=3, random_state=rng_a).fit(X).labels_)
        for k in (2, 3, 4)
    ]
    best = 2 + int(np.argmax(want))
    got = choose_k(X, range(2, 5), object_size=0.0, n_init=3, random_state=rng_b)
    assert got == (best if max(want) >= 0.5 else 1)


# ------------------------------------------------ the readable loop beside the batched kernel


def _canonical(labels):
    """Labels renumbered in order of first appearance: equal for the same partition."""
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    rank = np.empty(first.size, dtype=np.intp)
    rank[np.argsort(first)] = np.arange(first.size)
    return rank[inverse]


def _intel_scans(step):
    from nao_teach.datasets import intel

    path = intel.intel_path()
    if not path.is_file():
        pytest.skip(f"Intel lab data not found at {path} (set NAO_TEACH_DATA)")
    return [s.points for s in intel.scans(intel.load(path))[::step]]


def _hold_algorithms_equal(scans, ks, n_init):
    """Fit every scan with both algorithms from the same random_state; count the fits."""
    n = 0
    for i, X in enumerate(scans):
        for k in ks:
            if np.unique(X, axis=0).shape[0] < k:
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", EmptyClusterWarning)
                a, b = (
                    KMeans(k, n_init=n_init, random_state=i, algorithm=alg).fit(X)
                    for alg in ("lloyd", "batch")
                )
            where = f"scan {i}, k = {k}"
            # the same partition: restarts that reach the same clustering may be ranked in
            # another order (float32 vs float64 inertia), which only renumbers the clusters
            np.testing.assert_array_equal(_canonical(a.labels_), _canonical(b.labels_), where)
            assert a.inertia_ == pytest.approx(b.inertia_, rel=1e-9, abs=1e-12), where
            perm = [int(b.labels_[np.flatnonzero(a.labels_ == j)[0]]) for j in range(k)]
            np.testing.assert_allclose(
                a.cluster_centers_, b.cluster_centers_[perm], rtol=0, atol=1e-9, err_msg=where
            )
            n += 1
    return n


def test_lloyd_and_batch_agree_on_intel_scans():
    # every 20th of the 910 real scans (SICK, 1° beams), 3 restarts each
    assert _hold_algorithms_equal(_intel_scans(20), (2, 3, 5), n_init=3) > 100


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_lloyd_and_batch_agree_on_more_intel_scans():
    # (every scan with k = 2…6 and 10 restarts agrees too, but takes minutes)
    assert _hold_algorithms_equal(_intel_scans(5), (2, 4, 6), n_init=3) > 400


@pytest.mark.parametrize("k", [2, 3, 5])
def test_readable_and_batched_seeding_draw_the_same_seeds(k):
    X = laser_like(np.random.default_rng(30 + k), [(1.0, 0.3), (0.8, -0.4), (1.3, 0.0)])
    readable = kmeans_plus_plus(X, k, np.random.default_rng(k), n_init=6)
    np.testing.assert_array_equal(readable, _seeds_of(k, 6, k, X))


def test_lloyd_function_by_hand():
    X = np.array([[0.0, 0.0], [1.0, 0.0], [4.0, 0.0], [5.0, 0.0]])
    means, labels, sse, n_iter = lloyd(X, [[0.0, 0.0], [1.0, 0.0]])
    # round 1 -> (0, 3.33), round 2 -> (0.5, 4.5), round 3 moves nothing: the paper's stop
    np.testing.assert_allclose(means, [[0.5, 0.0], [4.5, 0.0]])
    assert labels.tolist() == [0, 0, 1, 1] and n_iter == 3
    assert sse == pytest.approx(1.0) and inertia(X, means, labels) == sse
    assert lloyd(X, [[0.0, 0.0], [1.0, 0.0]], max_iter=1)[3] == 1


def test_unknown_algorithm_is_named():
    with pytest.raises(ValueError, match=r"algorithm must be one of 'lloyd', 'batch'; got 'fast'"):
        KMeans(2, algorithm="fast")
