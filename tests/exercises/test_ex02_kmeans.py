"""Graded: exercise 02, laser rows to points and k-means (paper eqs. 7–8), against scikit-learn."""

from __future__ import annotations

import numpy as np
import pytest
from gradelib import as_array, check_close, diagnose, fmt

pytestmark = pytest.mark.timeout(20)


def laser_like_rows(rng, n_pad=30):
    """NAOqi-shaped rows of three round objects in front of the robot, then padding."""
    rows = []
    for cx, cy, rad in [(0.8, 0.4, 0.06), (1.2, -0.5, 0.08), (0.5, -0.1, 0.05)]:
        bearing = np.arctan2(cy, cx)
        for a in np.linspace(-1.2, 1.2, 25):
            px = cx - rad * np.cos(bearing + a)
            py = cy - rad * np.sin(bearing + a)
            px, py = px + rng.normal(0, 0.003), py + rng.normal(0, 0.003)
            ang = float(np.arctan2(py, px))
            rows.append(
                [
                    int(round(1000 * np.hypot(px, py))),
                    ang,
                    int(round(1000 * px)),
                    int(round(1000 * py)),
                ]
            )
    rows.sort(key=lambda r: r[1])
    rows += [[0, 0.0, 0, 0]] * n_pad
    return rows


def laser_points(seed):
    """The points in metres of :func:`laser_like_rows` (three objects of 25 beams)."""
    rows = laser_like_rows(np.random.default_rng(seed))
    return np.array([[r[2], r[3]] for r in rows if r[0] > 0]) / 1000.0


def blobs(seed=3):
    rng = np.random.default_rng(seed)
    centres = np.array([[0.8, 0.4], [1.2, -0.5], [0.5, -0.1], [1.5, 0.6]])
    return np.concatenate([c + rng.normal(0, 0.04, (40, 2)) for c in centres])


def inertia(points, means, labels):
    return float(((points - means[labels]) ** 2).sum())


@pytest.mark.points(2)
def test_laser_rows_to_points(ex):
    rows = laser_like_rows(np.random.default_rng(0))
    pts = ex.laser_rows_to_points(rows)
    n_real = sum(1 for r in rows if r[0] > 0)
    pts = as_array(pts, (n_real, 2), f"laser_rows_to_points of {n_real} beams + 30 padding rows")
    ref = np.array([[r[2], r[3]] for r in rows if r[0] > 0]) / 1000.0
    check_close(pts, ref, "points in metres (x_mm/1000, y_mm/1000)", atol=2e-3)
    # NAOqi hands over a list of lists; an all-padding scan has no points at all.
    empty = ex.laser_rows_to_points([[0, 0.0, 0, 0]] * 5)
    assert np.asarray(empty).reshape(-1, 2).shape == (0, 2), (
        f"a scan of padding rows only should give 0 points, got {fmt(empty)}"
    )


@pytest.mark.points(2)
def test_assign_nearest_mean(ex):
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.9, 0.1], [5.0, 5.0], [0.4, 0.0]])
    means = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 5.0]])
    got = np.asarray(ex.assign(pts, means))
    assert got.shape == (5,), f"assign should return one label per point (5,), got {got.shape}"
    assert got.tolist() == [0, 1, 1, 2, 0], f"assign gave {got.tolist()}, expected [0, 1, 1, 2, 0]"
    rng = np.random.default_rng(1)
    P, M = rng.normal(size=(200, 2)), rng.normal(size=(5, 2))
    ref = np.argmin(((P[:, None] - M[None]) ** 2).sum(-1), axis=1)
    got = np.asarray(ex.assign(P, M))
    assert got.shape == (200,), f"assign of 200 points should return (200,), got {got.shape}"
    wrong = np.flatnonzero(got != ref)
    assert len(wrong) == 0, (
        f"assign: {len(wrong)} of 200 random points not given to their nearest mean, e.g. point "
        f"{wrong[0]} at {fmt(P[wrong[0]])}: expected mean {ref[wrong[0]]}, got {got[wrong[0]]}"
    )


@pytest.mark.points(2)
def test_update_means_centroids(ex):
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [10.0, 10.0], [12.0, 10.0], [11.0, 13.0]])
    labels = np.array([0, 0, 1, 1, 1])
    got = ex.update_means(pts, labels, 2, np.random.default_rng(0))
    check_close(got, [[1.0, 0.0], [11.0, 11.0]], "update_means (eq. 8) on a hand-worked case")


@pytest.mark.points(2)
def test_update_means_empty_cluster_is_reseeded(ex):
    # no point at the origin: a mean left at 0 (not re-seeded) is not one of the points
    pts = np.array([[1.0, 1.0], [3.0, 1.0], [10.0, 10.0], [12.0, 10.0]])
    labels = np.array([0, 0, 2, 2])  # cluster 1 has no points
    with np.errstate(all="ignore"):
        got = np.asarray(ex.update_means(pts, labels, 3, np.random.default_rng(0)), dtype=float)
    assert got.shape == (3, 2), f"update_means with k=3 should return (3, 2), got {got.shape}"
    assert np.all(np.isfinite(got)), (
        f"an empty cluster gave NaN means {fmt(got)}: re-seed it from one of the points"
    )
    assert any(np.allclose(got[1], p) for p in pts), (
        f"the empty cluster's new mean {fmt(got[1])} should be one of the points"
    )
    check_close(got[[0, 2]], [[2.0, 1.0], [11.0, 10.0]], "the non-empty clusters' means")


def reference_kmeans():
    """scikit-learn's KMeans when installed (the ``test`` extra), else the package's own.

    pytest is a runtime dependency so that students can grade themselves; scikit-learn is not,
    and a student must never lose points because of their install. Both are fitted the same way
    and give the same reference inertia on :func:`blobs` (tests/unit checks the package's against
    scikit-learn's).
    """
    try:
        from sklearn.cluster import KMeans
    except ImportError:
        from nao_teach.perception import KMeans
    return KMeans


@pytest.mark.points(3)
def test_kmeans_matches_scikit_learn(ex):
    pts = blobs()
    ref = reference_kmeans()(n_clusters=4, n_init=10, random_state=0).fit(pts).inertia_
    best, runs = np.inf, []
    for seed in range(5):
        means, labels = ex.kmeans(pts, 4, np.random.default_rng(seed))
        means = as_array(means, (4, 2), "kmeans means")
        labels = np.asarray(labels)
        assert labels.shape == (len(pts),), (
            f"kmeans labels: shape {labels.shape}, want ({len(pts)},)"
        )
        assert np.array_equal(labels, ex.assign(pts, means)), (
            "kmeans returned labels that are not the assignment of its own means: iterate on"
        )
        best = min(best, inertia(pts, means, labels))
        runs.append((seed, means, labels))
    assert best <= 1.01 * ref, (
        f"best inertia over 5 seeds {best:.4f} is above scikit-learn's {ref:.4f} by more than 1 % "
        "(start with k-means++?)"
    )
    # converged: each mean is the centroid of its own cluster (a fixed point of eq. 8)
    for seed, means, labels in runs:
        for i in range(4):
            if np.any(labels == i):
                check_close(
                    means[i], pts[labels == i].mean(axis=0),
                    f"kmeans (seed {seed}): mean {i} is not the centroid of its cluster, so the "
                    "iterations stopped early: repeat assign / update until the labels stop "
                    "changing",
                )  # fmt: skip


@pytest.mark.points(1)
def test_kmeans_is_deterministic_and_finds_objects(ex):
    pts = laser_points(5)
    m1, l1 = ex.kmeans(pts, 3, np.random.default_rng(42))
    m2, l2 = ex.kmeans(pts, 3, np.random.default_rng(42))
    assert np.array_equal(np.asarray(l1), np.asarray(l2)) and np.allclose(m1, m2), (
        "kmeans with the same seed gave different results: draw randomness only from rng"
    )
    sizes = np.sort(np.bincount(np.asarray(l1), minlength=3))
    assert sizes.tolist() == [25, 25, 25], (
        f"three objects of 25 laser points each should give clusters of 25, got {sizes.tolist()}"
    )


def d2_nearest(points, means):
    """The grader's D(p)²: squared distance of each point to its nearest chosen mean."""
    return ((points[:, None, :] - means[None, :, :]) ** 2).sum(axis=2).min(axis=1)


@pytest.mark.points(2)
def test_kmeanspp_probabilities_from_the_definition(ex):
    # Hand-worked: means at the origin; points at distances 0, 1, 2, 1 -> D² = 0, 1, 4, 1.
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [0.0, -1.0]])
    got = ex.kmeanspp_probabilities(pts, np.array([[0.0, 0.0]]))
    expected = [0.0, 1 / 6, 4 / 6, 1 / 6]
    hint = diagnose(
        got,
        {
            "the chance is proportional to D, not D²": [0.0, 0.25, 0.5, 0.25],
            "the probabilities are not normalised to sum to 1": [0.0, 1.0, 4.0, 1.0],
            "every point gets the same chance": [0.25] * 4,
        },
    )
    check_close(got, expected, "kmeanspp_probabilities(4 points, mean at 0)", hint=hint)
    # Two means: D is the distance to the NEAREST one.
    rng = np.random.default_rng(4)
    pts, means = rng.normal(size=(30, 2)), rng.normal(size=(3, 2))
    d2 = d2_nearest(pts, means)
    got = ex.kmeanspp_probabilities(pts, means)
    hint = diagnose(
        got,
        {
            "D is the distance to the first mean, not the nearest": (
                ((pts - means[0]) ** 2).sum(1) / ((pts - means[0]) ** 2).sum()
            ),
            "D is the distance to the farthest mean, not the nearest": (
                ((pts[:, None] - means[None]) ** 2).sum(2).max(1)
                / ((pts[:, None] - means[None]) ** 2).sum(2).max(1).sum()
            ),
        },
    )
    check_close(got, d2 / d2.sum(), "kmeanspp_probabilities(30 points, 3 means)", hint=hint)
    # All points on the chosen mean: no point is better than another.
    same = np.ones((5, 2))
    with np.errstate(all="ignore"):
        got = ex.kmeanspp_probabilities(same, same[:1])
    check_close(got, [0.2] * 5, "kmeanspp_probabilities when every D is 0 (all points alike)")


@pytest.mark.points(2)
def test_kmeanspp_init_samples_by_the_rule(ex):
    """Over 400 seeds the (first, second) picks follow k-means++'s law: a χ² goodness of fit."""
    from scipy.stats import chi2

    pts = np.array([[0.0, 0.0], [0.3, 0.0], [0.0, 1.0], [2.0, 0.0]])
    n, seeds = len(pts), 400
    counts = np.zeros((n, n))
    for seed in range(seeds):
        means = as_array(ex.kmeanspp_init(pts, 2, np.random.default_rng(seed)), (2, 2), "means")
        idx = [int(np.argmin(((pts - m) ** 2).sum(1))) for m in means]
        assert all(np.allclose(pts[i], m) for i, m in zip(idx, means, strict=True)), (
            f"kmeanspp_init returned {fmt(means)}: each mean must be one of the points"
        )
        counts[idx[0], idx[1]] += 1
    expected = np.zeros((n, n))
    for i in range(n):
        d2 = d2_nearest(pts, pts[i : i + 1])
        expected[i] = seeds / n * d2 / d2.sum()
    cells = expected > 0
    assert counts[~cells].sum() == 0, (
        f"kmeanspp_init picked the same point twice in {int(counts[~cells].sum())} of {seeds} "
        "seeds: a point on a chosen mean has D = 0, so no chance at all"
    )
    stat = float(((counts[cells] - expected[cells]) ** 2 / expected[cells]).sum())
    bound = float(chi2.ppf(0.999, cells.sum() - 1))
    worst = np.unravel_index(np.argmax(np.abs(counts - expected)), counts.shape)
    assert stat <= bound, (
        f"over {seeds} seeds the picks of kmeanspp_init do not follow the k-means++ rule "
        f"(χ² = {stat:.1f} > {bound:.1f}): e.g. first {worst[0]}, second {worst[1]} was picked "
        f"{int(counts[worst])} times, expected about {expected[worst]:.0f}. The first pick is "
        "uniform; the second by kmeanspp_probabilities"
    )


def random_start_kmeans(points, k, rng, max_iter=100):
    """The grader's Lloyd iterations from a plain uniform start (what k-means++ improves on)."""
    means = points[rng.choice(len(points), k, replace=False)]
    labels = np.argmin(((points[:, None] - means[None]) ** 2).sum(-1), axis=1)
    for _ in range(max_iter):
        means = np.array(
            [points[labels == i].mean(0) if np.any(labels == i) else means[i] for i in range(k)]
        )
        new = np.argmin(((points[:, None] - means[None]) ** 2).sum(-1), axis=1)
        if (new == labels).all():  # converged
            break
        labels = new
    return means, labels


@pytest.mark.points(3)
def test_kmeans_start_beats_a_random_start_over_many_seeds(ex):
    """k-means++ ends in a poor local minimum far less often than a uniform start.

    Over 60 seeds on each of two scenes (three laser objects, k = 3; four blobs, k = 4), count
    the runs whose inertia is more than 1 % above the best known; the grader's own uniform start
    is counted on the same seeds. k-means++ must have at most a quarter of its poor runs.
    """
    scenes = [
        (laser_points(5), 3),
        (blobs(), 4),
    ]
    seeds = range(60)
    mine = theirs = 0
    for pts, k in scenes:
        ref = reference_kmeans()(n_clusters=k, n_init=10, random_state=0).fit(pts).inertia_
        for seed in seeds:
            means, labels = ex.kmeans(pts, k, np.random.default_rng(seed))
            means = as_array(means, (k, 2), "kmeans means")
            mine += inertia(pts, means, np.asarray(labels)) > 1.01 * ref
            m, lab = random_start_kmeans(pts, k, np.random.default_rng(seed))
            theirs += inertia(pts, m, lab) > 1.01 * ref
    runs = len(scenes) * len(seeds)
    assert mine <= theirs / 4, (
        f"kmeans ended more than 1 % above the best inertia in {mine} of {runs} runs; a plain "
        f"uniform start does so in {theirs}: start with kmeanspp_init (k-means++), not with k "
        "points drawn uniformly"
    )
