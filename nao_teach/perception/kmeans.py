"""k-means clustering of laser points into objects (paper eqs. 7–8), scikit-learn's API.

The paper groups the laser points of a scan into objects with k-means. Start from k means
``m_1 … m_k`` and repeat until no point changes cluster:

* **eq. 7, assignment**: ``S_i = {x_p : ‖x_p − m_i‖ ≤ ‖x_p − m_j‖ ∀ j}``, every point goes to
  its nearest mean (:func:`assign_to_nearest_mean`);
* **eq. 8, update**: ``m_i = (1/|S_i|) Σ_{x_j ∈ S_i} x_j``, every mean moves to the centroid of
  its points (:func:`update_means`).

:func:`lloyd` is that loop, written as a student writes it; :func:`kmeans_plus_plus` chooses the
starting means (each next one far from those already chosen), and :class:`KMeans` wraps them
with restarts and scikit-learn's interface (``fit``/``predict``/``fit_predict``,
``cluster_centers_``, ``labels_``, ``inertia_``, ``n_iter_``). Its ``fit`` is an orchestrator of
named phases, as scikit-learn's: validate → initialise → iterate → keep the best.

``KMeans(algorithm="lloyd")`` runs this module's readable loop, one restart after the other, in
float64. ``algorithm="batch"`` (the default) runs the same algorithm with the same random draws
in the private kernel :mod:`nao_teach.perception._kmeans_batch`: all restarts at once as a few
float32 matrix products a round, several times faster on a scan of a few hundred points. A test
holds the two to the same labels and inertia on the Intel-lab laser scans.
"""

from __future__ import annotations

import numbers
import warnings
from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kmeans_batch

__all__ = [
    "KMeans",
    "EmptyClusterWarning",
    "ALGORITHMS",
    "squared_distances",
    "assign_to_nearest_mean",
    "update_means",
    "inertia",
    "reseed_empty_clusters",
    "kmeans_plus_plus",
    "lloyd",
    "silhouette_score",
    "choose_k",
]

Array = NDArray[np.float64]
Seed = int | np.random.Generator | None

#: ``KMeans(algorithm=...)``: the readable loop of this module, or the batched kernel.
ALGORITHMS = ("lloyd", "batch")


class EmptyClusterWarning(UserWarning):
    """A cluster lost all its points and was re-seeded at the farthest point."""


def squared_distances(X: ArrayLike, means: ArrayLike) -> Array:
    """Squared Euclidean distances ``‖x_p − m_i‖²`` by exact differences.

    Parameters
    ----------
    X : (n, d) array_like
        Points.
    means : (k, d) array_like
        Means.

    Returns
    -------
    (n, k) ndarray
    """
    X = np.asarray(X, dtype=float)
    m = np.asarray(means, dtype=float)
    d2 = np.zeros((X.shape[0], m.shape[0]))
    for j in range(X.shape[1]):  # one dimension at a time: no (n, k, d) temporary
        diff = X[:, None, j] - m[None, :, j]
        d2 += diff * diff
    return d2


# ----------------------------------------------------------------- the two steps of the paper


def assign_to_nearest_mean(X: ArrayLike, means: ArrayLike) -> NDArray[np.intp]:
    """Assignment step, paper eq. 7: ``S_i = {x_p : ‖x_p − m_i‖ ≤ ‖x_p − m_j‖ ∀ j}``.

    Parameters
    ----------
    X : (n, d) array_like
        Points [m].
    means : (k, d) array_like
        Means m_i.

    Returns
    -------
    labels : (n,) ndarray of int
        Index i of the nearest mean of each point; a tie goes to the lowest i, so each point
        lies in exactly one S_i.

    Examples
    --------
    >>> assign_to_nearest_mean([[0.0, 0.0], [0.9, 0.0], [2.0, 0.0]], [[0.0, 0.0], [2.0, 0.0]])
    array([0, 0, 1])
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    m = np.atleast_2d(np.asarray(means, dtype=float))
    if X.shape[1] != m.shape[1]:
        raise ValueError(f"assign_to_nearest_mean: X has {X.shape[1]} dims, means {m.shape[1]}")
    # A NaN distance compares false with everything, so NaN means or points would silently all
    # go to mean 0: refuse them.
    for what, arr in (("X", X), ("means", m)):
        if not np.isfinite(arr).all():
            bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
            raise ValueError(
                f"assign_to_nearest_mean: {what} has NaN/inf in rows {bad[:10].tolist()}"
            )
    return np.argmin(squared_distances(X, m), axis=1)  # argmin: the first of equal minima


def update_means(
    X: ArrayLike, labels: ArrayLike, n_clusters: int
) -> tuple[Array, NDArray[np.int64]]:
    """Update step, paper eq. 8: ``m_i = (1/|S_i|) Σ_{x_j ∈ S_i} x_j``.

    Parameters
    ----------
    X : (n, d) array_like
        Points.
    labels : (n,) array_like of int
        Cluster index of each point (as from :func:`assign_to_nearest_mean`).
    n_clusters : int
        k.

    Returns
    -------
    means : (k, d) ndarray
        The centroids; the row of an empty cluster (|S_i| = 0, no mean) is NaN:
        :func:`reseed_empty_clusters` gives it a point before it is used.
    counts : (k,) ndarray of int
        |S_i|.

    Examples
    --------
    >>> m, c = update_means([[0.0, 0.0], [2.0, 0.0], [4.0, 4.0]], [0, 0, 1], 2)
    >>> m.tolist(), c.tolist()
    ([[1.0, 0.0], [4.0, 4.0]], [2, 1])
    """
    X = np.asarray(X, dtype=float)
    lab = np.asarray(labels)
    k = int(n_clusters)
    if lab.shape != (X.shape[0],):
        raise ValueError(f"update_means: labels shape {lab.shape}, expected ({X.shape[0]},)")
    if lab.size and (lab.min() < 0 or lab.max() >= k):
        raise ValueError(
            f"update_means: labels must be in 0..{k - 1}, got {lab.min()}..{lab.max()}"
        )
    lab = lab.astype(np.intp)
    counts = np.bincount(lab, minlength=k)
    sums = np.stack([np.bincount(lab, weights=X[:, j], minlength=k) for j in range(X.shape[1])], 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        means = sums.reshape(k, X.shape[1]) / counts[:, None]
    return means, counts.astype(np.int64)


def inertia(X: ArrayLike, means: ArrayLike, labels: ArrayLike) -> float:
    """What k-means minimises: ``Σ_i Σ_{x_p ∈ S_i} ‖x_p − m_i‖²`` [m²].

    Parameters
    ----------
    X : (n, d) array_like
        Points.
    means : (k, d) array_like
        Means.
    labels : (n,) array_like of int
        Cluster of each point.

    Returns
    -------
    float
    """
    X = np.asarray(X, dtype=float)
    diff = X - np.asarray(means, dtype=float)[np.asarray(labels)]
    return float(np.sum(diff * diff))


def reseed_empty_clusters(
    X: ArrayLike, means: ArrayLike, new_means: ArrayLike, counts: ArrayLike
) -> Array:
    """Eq. 8's means, each empty cluster's mean moved to the point farthest from its mean.

    A cluster that won no point in eq. 7 has no centroid (eq. 8 divides by |S_i| = 0). As
    scikit-learn does, it restarts on the point worst served by the current means, with an
    :class:`EmptyClusterWarning`, so no NaN reaches the results. The points that are the
    nearest to another cluster's new mean are not eligible, so that the re-seeded mean takes a
    point of its own.

    Parameters
    ----------
    X : (n, d) array_like
        Points.
    means : (k, d) array_like
        The means the assignment used.
    new_means : (k, d) array_like
        Eq. 8's means (NaN rows for the empty clusters), as from :func:`update_means`.
    counts : (k,) array_like of int
        |S_i|.

    Returns
    -------
    (k, d) ndarray
        A new array: ``new_means`` with the empty clusters re-seeded.
    """
    X = np.asarray(X, dtype=float)
    means = np.asarray(means, dtype=float)
    new = np.array(new_means, dtype=float)
    own = means[np.argmin(squared_distances(X, means), axis=1)]  # each point's mean (eq. 7)
    for i in np.flatnonzero(np.asarray(counts) == 0):
        d2 = ((X - own) ** 2).sum(axis=1)  # how badly each point is served
        for j in range(new.shape[0]):
            if j != i and np.all(np.isfinite(new[j])):
                d2[int(np.argmin(((X - new[j]) ** 2).sum(axis=1)))] = -1.0  # stays with j
        far = int(np.argmax(d2))
        warnings.warn(
            f"KMeans: cluster {i} became empty; re-seeded at the farthest point {X[far].tolist()}",
            EmptyClusterWarning,
            stacklevel=2,
        )
        new[i] = X[far]
    return new


# ------------------------------------------------------------- initialisation and the loop


def _next_seed(X: Array, D2: Array, u: Array) -> tuple[int, Array]:
    """One greedy k-means++ step: the index of the next mean and the updated ``D2``.

    ``D2`` (n,) is each point's squared distance to its nearest chosen mean and ``u`` (L,)
    uniform draws in [0, 1): candidate ``j`` is drawn with probability ``D2[j] / Σ D2`` (the
    inverse of the cumulative sum at ``u Σ D2``), and the candidate that leaves the least total
    ``Σ min(D2, d²)`` is kept.
    """
    cum = np.cumsum(D2)
    cand = np.minimum(np.searchsorted(cum, u * cum[-1], side="right"), X.shape[0] - 1)
    d2 = np.minimum(squared_distances(X, X[cand]), D2[:, None])  # (n, L)
    best = int(np.argmin(d2.sum(axis=0)))
    return int(cand[best]), d2[:, best]


def kmeans_plus_plus(
    X: ArrayLike,
    n_clusters: int,
    rng: np.random.Generator,
    *,
    n_init: int = 1,
    n_trials: int | None = None,
) -> Array:
    """Greedy k-means++ starting means (Arthur & Vassilvitskii 2007) of ``n_init`` restarts.

    The first mean is a uniformly drawn point; for each next one, ``n_trials`` candidates are
    drawn with probability proportional to their squared distance to the nearest mean chosen so
    far, and the candidate that lowers the total squared distance most is kept (the "greedy"
    variant scikit-learn uses, with its ``2 + ln k`` trials): better seeds, fewer Lloyd rounds.

    Parameters
    ----------
    X : (n, d) array_like
        Points.
    n_clusters : int
        k.
    rng : numpy.random.Generator
        The only source of randomness. The restarts draw together, mean by mean (the first
        means of all restarts, then the candidates of the second mean of all restarts, ...):
        the order in which the batched kernel draws, so both pick the same seeds.
    n_init : int
        Number of restarts.
    n_trials : int, optional
        Candidates per mean (default ``2 + int(ln k)``).

    Returns
    -------
    (n_init, n_clusters, d) ndarray
        The starting means of each restart.

    Raises
    ------
    ValueError
        When every point already coincides with a chosen mean: fewer distinct points than
        ``n_clusters``.
    """
    X = np.asarray(X, dtype=float)
    k, n = int(n_clusters), X.shape[0]
    L = int(n_trials) if n_trials is not None else 2 + int(np.log(k))
    picks = np.empty((n_init, k), dtype=np.intp)
    picks[:, 0] = rng.integers(0, n, size=n_init)
    D2 = [squared_distances(X, X[[p]])[:, 0] for p in picks[:, 0]]
    for c in range(1, k):
        u = rng.random((n_init, L))
        for b in range(n_init):
            if not D2[b].sum() > 0.0:
                raise ValueError(
                    f"KMeans: n_clusters={k} is more than the {c} distinct points in X"
                )
            picks[b, c], D2[b] = _next_seed(X, D2[b], u[b])
    return X[picks]


def lloyd(
    X: ArrayLike, init: ArrayLike, max_iter: int = 100, tol: float = 0.0
) -> tuple[Array, NDArray[np.intp], float, int]:
    """Lloyd's algorithm: alternate eq. 7 and eq. 8 from ``init`` until the means stop.

    Parameters
    ----------
    X : (n, d) array_like
        Points.
    init : (k, d) array_like
        Starting means.
    max_iter : int
        At most this many rounds.
    tol : float
        Stop when the squared shift of the means ``Σ_i ‖m_i' − m_i‖²`` is ≤ ``tol``. With
        ``tol = 0`` this is the paper's rule: no assignment changed, so eq. 8 gave the very
        same means.

    Returns
    -------
    means : (k, d) ndarray
        The centroids of the last assignment.
    labels : (n,) ndarray of int
        Eq. 7 for those means.
    inertia : float
        See :func:`inertia`.
    n_iter : int
        Rounds run.
    """
    X = np.asarray(X, dtype=float)
    means = np.array(init, dtype=float)
    k = means.shape[0]
    n_iter = 0
    while n_iter < max_iter:
        n_iter += 1
        labels = assign_to_nearest_mean(X, means)  # eq. 7
        new, counts = update_means(X, labels, k)  # eq. 8
        if np.any(counts == 0):
            new = reseed_empty_clusters(X, means, new, counts)
        shift = float(np.sum((new - means) ** 2))
        means = new
        if shift <= tol:
            break
    labels = assign_to_nearest_mean(X, means)
    return means, labels, inertia(X, means, labels), n_iter


def _n_distinct(X: Array, at_least: int | None = None) -> int:
    """Number of distinct rows of X (n, d), or just ``at_least`` once that many are certain.

    Distinct values in one column already mean distinct rows: a cheap 1-D check first (laser
    points rarely share an x), the row-wise ``np.unique`` only when it is not enough.
    """
    if at_least is not None:
        n1 = int(np.unique(X[:, 0]).shape[0])
        if n1 >= at_least:
            return n1
    return int(np.unique(X, axis=0).shape[0])


def _tolerance(X: Array, tol: float) -> float:
    """scikit-learn's tolerance: ``tol`` × the mean variance of the coordinates (tol ≥ 1e-15)."""
    return max(tol, 1e-15) * float(np.mean(np.var(X, axis=0)))


# -------------------------------------------------------------------------------- the estimator


class KMeans:
    """k-means (paper eqs. 7–8) with scikit-learn's interface.

    Parameters
    ----------
    n_clusters : int
        k, the number of objects.
    init : {"k-means++", "random"} or (k, d) array_like
        Starting means: greedy k-means++ (default), k distinct points drawn at random, or the
        given means (then one run).
    n_init : int
        Restarts; the one with the lowest inertia wins.
    max_iter : int
        At most this many assignment/update rounds per restart.
    tol : float
        Converged when no assignment changed (the paper's rule) or when the squared shift of
        the means is ≤ ``tol`` × the mean variance of the data (scikit-learn's rule).
    random_state : int, numpy.random.Generator or None
        Seed of the only randomness (the starting means).
    algorithm : {"batch", "lloyd"}
        ``"lloyd"``: this module's readable :func:`lloyd`, one restart after the other, in
        float64. ``"batch"`` (default): the same algorithm and random draws, all restarts at
        once in float32 (:mod:`nao_teach.perception._kmeans_batch`), finished in float64.

    Attributes
    ----------
    cluster_centers_ : (k, d) ndarray
        Means.
    labels_ : (n,) ndarray of int
        Cluster of each point.
    inertia_ : float
        Sum of squared distances of the points to their means.
    n_iter_ : int
        Rounds run by the winning restart.
    n_features_in_ : int
        d.

    Notes
    -----
    A cluster left empty by the assignment step is re-seeded (:func:`reseed_empty_clusters`),
    so no NaN ever reaches the results. The restarts are ranked by the inertia of their final
    means, as scikit-learn does. The batch kernel's float32 rounds may send a point within
    ~1e-7 × extent² of the bisector of two means to the other one; its final means, labels and
    inertia are then computed in float64 like the readable loop's.

    Examples
    --------
    >>> X = [[0.0, 0.0], [0.1, 0.0], [3.0, 0.0], [3.1, 0.0]]
    >>> km = KMeans(2, random_state=0).fit(X)
    >>> sorted(km.cluster_centers_[:, 0].round(2).tolist())
    [0.05, 3.05]
    """

    def __init__(
        self,
        n_clusters: int = 8,
        *,
        init: str | ArrayLike = "k-means++",
        n_init: int = 10,
        max_iter: int = 100,
        tol: float = 1e-4,
        random_state: Seed = None,
        algorithm: str = "batch",
    ) -> None:
        self.n_clusters = n_clusters
        self.init = init
        self.n_init = n_init
        self.max_iter = max_iter
        self.tol = tol
        self.random_state = random_state
        self.algorithm = algorithm
        self._check_params()

    # -- validate ---------------------------------------------------------------------------
    def _check_params(self) -> None:
        """Reject a non-integer or < 1 ``n_clusters``/``n_init``/``max_iter``, a bad ``tol`` and
        an unknown ``algorithm``.

        Checked at construction and again in :meth:`fit` (the attributes may be reassigned):
        ``int(2.5)`` or ``int(True)`` would otherwise run silently with k = 2 or k = 1.
        """
        if (
            type(self.n_clusters) is int
            and type(self.n_init) is int
            and type(self.max_iter) is int
            and type(self.tol) is float
            and min(self.n_clusters, self.n_init, self.max_iter) >= 1
            and 0.0 <= self.tol < np.inf
            and (self.algorithm == "batch" or self.algorithm == "lloyd")
        ):
            return  # the common case, without the slower abstract-base-class checks
        for name in ("n_clusters", "n_init", "max_iter"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Integral):
                raise TypeError(f"KMeans: {name} must be an integer >= 1, got {v!r}")
            if v < 1:
                raise ValueError(f"KMeans: {name} must be >= 1, got {v!r}")
        tol = self.tol
        if isinstance(tol, bool) or not isinstance(tol, numbers.Real):
            raise TypeError(f"KMeans: tol must be a finite number >= 0, got {tol!r}")
        if not (np.isfinite(tol) and tol >= 0):
            raise ValueError(f"KMeans: tol must be finite and >= 0, got {tol!r}")
        if not (isinstance(self.algorithm, str) and self.algorithm in ALGORITHMS):
            raise ValueError(
                f"KMeans: algorithm must be one of {', '.join(map(repr, ALGORITHMS))}; "
                f"got {self.algorithm!r}"
            )

    @staticmethod
    def _check_X(X: ArrayLike, what: str = "X") -> Array:
        try:
            X = np.asarray(X, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"KMeans: {what} must be an (n, d) array of numbers ({exc})") from None
        if X.ndim != 2:
            raise ValueError(f"KMeans: {what} must be 2-D (n_points, n_dims), got shape {X.shape}")
        if X.shape[0] == 0:
            raise ValueError(f"KMeans: {what} has no points (shape {X.shape})")
        if not np.isfinite(X).all():
            bad = np.flatnonzero(~np.all(np.isfinite(X), axis=1))
            raise ValueError(f"KMeans: {what} has NaN/inf in rows {bad[:10].tolist()}")
        return X

    def _check_enough_points(self, X: Array) -> None:
        """k distinct points at least (k-means++ finds out by itself, at no cost: see there)."""
        k = int(self.n_clusters)
        if k > X.shape[0] or (k > 1 and not isinstance(self.init, str)):
            n_distinct = _n_distinct(X, at_least=k)
            if k > n_distinct:
                raise ValueError(
                    f"KMeans: n_clusters={k} is more than the {n_distinct} distinct points in X:"
                    " k-means cannot make more clusters than there are distinct points"
                )

    # -- initialise -------------------------------------------------------------------------
    def _given_means(self, X: Array, rng: np.random.Generator) -> Array | None:
        """(B, k, d) starting means of ``init="random"`` or an array; None for k-means++ (which
        each algorithm draws its own way, from the same random numbers)."""
        k = int(self.n_clusters)
        if isinstance(self.init, str):
            if self.init == "k-means++":
                return None
            if self.init == "random":
                uniq = np.unique(X, axis=0)
                picks = [rng.choice(uniq.shape[0], k, replace=False) for _ in range(self.n_init)]
                return np.stack([uniq[p] for p in picks])
            raise ValueError(
                f"KMeans: init must be 'k-means++', 'random' or an array, got {self.init!r}"
            )
        init = np.asarray(self.init, dtype=float)
        if init.shape != (k, X.shape[1]) or not np.all(np.isfinite(init)):
            raise ValueError(
                f"KMeans: init array must be finite with shape {(k, X.shape[1])}, got {init.shape}"
            )
        return init[None].copy()

    # -- iterate and keep the best ----------------------------------------------------------
    def _fit_lloyd(
        self, X: Array, init: Array | None, rng: np.random.Generator
    ) -> tuple[Array, NDArray[np.intp], float, int]:
        """The readable path: :func:`lloyd` from each restart's means; the least inertia wins
        (the first of equal ones)."""
        if init is None:
            init = kmeans_plus_plus(X, self.n_clusters, rng, n_init=self.n_init)
        limit = _tolerance(X, float(self.tol))
        runs = [lloyd(X, means, int(self.max_iter), limit) for means in init]
        return min(runs, key=lambda run: run[2])

    def fit(self, X: ArrayLike, y: object = None) -> KMeans:
        """Cluster ``X``; returns ``self``.

        Parameters
        ----------
        X : (n, d) array_like
            Points.
        y : ignored
            (scikit-learn's signature.)

        Returns
        -------
        KMeans
            ``self``, with ``cluster_centers_``, ``labels_``, ``inertia_`` and ``n_iter_``.

        Raises
        ------
        ValueError
            If X is empty, has NaN/inf, or has fewer distinct points than ``n_clusters``; if
            ``n_clusters``, ``n_init`` or ``max_iter`` is < 1 or ``tol`` is negative or not
            finite; if ``algorithm`` is unknown.
        TypeError
            If ``n_clusters``, ``n_init`` or ``max_iter`` is not an integer (bool included).
        """
        self._check_params()  # validate
        X = self._check_X(X)
        self._check_enough_points(X)
        rng = np.random.default_rng(self.random_state)
        init = self._given_means(X, rng)  # initialise (k-means++: inside each algorithm)
        if self.algorithm == "lloyd":  # iterate, keep the best
            result = self._fit_lloyd(X, init, rng)
        else:
            k, n_init, max_iter = int(self.n_clusters), int(self.n_init), int(self.max_iter)
            result = _kmeans_batch.fit(X, k, init, n_init, max_iter, float(self.tol), rng)
        self.cluster_centers_, self.labels_, self.inertia_, self.n_iter_ = result
        self.n_features_in_ = X.shape[1]
        return self

    def predict(self, X: ArrayLike) -> NDArray[np.intp]:
        """Index of the nearest learnt mean of each point (eq. 7).

        Parameters
        ----------
        X : (n, d) array_like

        Returns
        -------
        (n,) ndarray of int
        """
        if not hasattr(self, "cluster_centers_"):
            raise ValueError("KMeans: call fit before predict")
        X = self._check_X(X)
        if X.shape[1] != self.n_features_in_:
            raise ValueError(f"KMeans: X has {X.shape[1]} dims, fitted on {self.n_features_in_}")
        return assign_to_nearest_mean(X, self.cluster_centers_)

    def fit_predict(self, X: ArrayLike, y: object = None) -> NDArray[np.intp]:
        """``fit(X).labels_``."""
        return self.fit(X).labels_

    def __repr__(self) -> str:
        return (
            f"KMeans(n_clusters={self.n_clusters}, n_init={self.n_init}, "
            f"algorithm={self.algorithm!r})"
        )


# ---------------------------------------------------------------------------------- choosing k


def silhouette_score(X: ArrayLike, labels: ArrayLike, D: Array | None = None) -> float:
    """Mean silhouette ``s = (b − a) / max(a, b)`` of a clustering (Rousseeuw 1987).

    ``a`` is a point's mean distance to the other points of its cluster, ``b`` its mean distance
    to the points of the nearest other cluster; a point alone in its cluster scores 0 (as
    scikit-learn). ``D`` (n, n) pairwise distances may be passed to reuse them across k.
    """
    X = np.asarray(X, dtype=float)
    lab = np.asarray(labels)
    if D is None:
        D = np.sqrt(squared_distances(X, X))
    if lab.dtype.kind in "iu" and lab.ndim == 1 and lab.size and lab.min() >= 0:
        used = np.bincount(lab)
    else:
        used = np.zeros(0)
    if used.size and used.all():
        k = used.shape[0]  # labels 0 … k−1, all used: they are np.unique's codes already
    else:
        ks, lab = np.unique(lab, return_inverse=True)
        k = ks.shape[0]
    if k < 2 or k >= X.shape[0]:
        raise ValueError(
            f"silhouette_score: needs 2 <= n_labels < n_points, got {k} and {X.shape[0]}"
        )
    onehot = np.zeros((X.shape[0], k))
    rows = np.arange(X.shape[0])
    onehot[rows, lab] = 1.0
    sums = D @ onehot  # (n, k) distance sums to each cluster
    counts = onehot.sum(axis=0)
    own = counts[lab]
    a = sums[rows, lab] / np.maximum(own - 1, 1)
    other = sums / counts
    other[rows, lab] = np.inf
    b = other.min(axis=1)
    s = np.where(own > 1, (b - a) / np.maximum(np.maximum(a, b), 1e-300), 0.0)
    return float(s.mean())


def choose_k(
    X: ArrayLike,
    k_range: Iterable[int] = range(2, 7),
    *,
    camera_count: int | None = None,
    min_silhouette: float = 0.5,
    object_size: float = 0.3,
    n_init: int = 10,
    random_state: Seed = None,
) -> int:
    """The number of objects k in a set of laser points.

    * When the camera sees objects, ``camera_count`` is the answer (clipped to the number of
      distinct points): the camera counts objects, which the laser alone cannot do reliably.
    * Otherwise the **silhouette** method: fit k-means for each k in ``k_range`` and keep the k
      with the largest mean silhouette. Why silhouette: laser objects are compact, well-separated
      arcs, exactly the case silhouette rewards; it needs no knee threshold (elbow) and no
      reference data sets (gap statistic, which costs B× more fits); its values are bounded and
      comparable across k. It cannot score k = 1 (splitting one arc scores well), so k = 1 is
      returned when all points fit in one object (diameter ≤ ``object_size``) or when no k
      reaches ``min_silhouette`` (0.5, "reasonable structure" in Kaufman & Rousseeuw's scale).

    Parameters
    ----------
    X : (n, d) points [m]
    object_size : largest object [m]; a set of points no wider than this is one object.

    Returns
    -------
    int, k >= 1.
    """
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[0] == 0:
        raise ValueError(f"choose_k: X must be a non-empty (n, d) array, got shape {X.shape}")
    ks = list(k_range)
    # The exact count matters only below the largest k it is compared with (_n_distinct's
    # cheap 1-D bound is enough above it: the same skips, the same answer).
    if camera_count is not None and camera_count >= 1:
        return int(min(camera_count, _n_distinct(X, at_least=int(camera_count))))
    n_distinct = _n_distinct(X, at_least=int(max(ks, default=0)) + 1)
    D = np.sqrt(squared_distances(X, X))
    if D.max() <= object_size:
        return 1
    best_k, best_s = 1, -np.inf
    tried = [k for k in ks if 2 <= k < n_distinct]
    with warnings.catch_warnings():  # a re-seeded cluster is fine while exploring k
        warnings.simplefilter("ignore", EmptyClusterWarning)
        for k, labels in zip(tried, _labels_of_each_k(X, tried, n_init, random_state), strict=True):
            s = silhouette_score(X, labels, D)
            if s > best_s:
                best_k, best_s = k, s
    return best_k if best_s >= min_silhouette else 1


def _labels_of_each_k(X: Array, ks: list[int], n_init: int, random_state: Seed) -> list:
    """``KMeans(k, n_init=n_init, random_state=random_state).fit(X).labels_`` for each k of
    ``ks`` (each fit from its own ``default_rng(random_state)``).

    With an integer seed and finite points, the batch kernel's :func:`_kmeans_batch.fit_ks`
    gives the same labels with the work the fits share done once (their set-up and k-means++
    seeds); otherwise (a Generator's stream goes on from fit to fit, bad input must meet
    ``fit``'s checks) the estimator fits one k after the other.
    """
    fast = (
        type(random_state) is int
        and type(n_init) is int
        and n_init >= 1
        and len(ks) > 1
        and bool(np.isfinite(X).all())
    )
    if not fast:
        return [KMeans(k, n_init=n_init, random_state=random_state).fit(X).labels_ for k in ks]
    km = KMeans(ks[0], n_init=n_init, random_state=random_state)  # the defaults it would use
    runs = _kmeans_batch.fit_ks(X, ks, n_init, int(km.max_iter), float(km.tol), random_state)
    return [labels for _, labels, _, _ in runs]
