"""k-means clustering of laser points into objects (paper eqs. 7–8), scikit-learn's API.

The paper groups the laser points of a scan into objects with k-means: assign every point to its
nearest mean (eq. 7), move every mean to the centroid of its points (eq. 8), repeat until the
assignments stop changing. :func:`assign_to_nearest_mean` and :func:`update_means` are those two
steps; :class:`KMeans` wraps them with k-means++ seeding, restarts and scikit-learn's interface.

Why not scikit-learn itself: one scan has a few hundred points and a handful of objects, where
scikit-learn's fixed cost per call and per restart (validation, thread pools) dominates. Here the
``n_init`` restarts run *together* as one batch of arrays — the assignment of every point of
every restart is one matrix product and one element-wise minimum, the sums of eq. 8 another
product — and restarts leave the batch as soon as they converge (benchmarks/bench_perception.py
measures it beside scikit-learn).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "KMeans",
    "EmptyClusterWarning",
    "assign_to_nearest_mean",
    "update_means",
    "squared_distances",
    "kmeans_plus_plus",
    "silhouette_score",
    "choose_k",
]

Array = NDArray[np.float64]
Seed = int | np.random.Generator | None


class EmptyClusterWarning(UserWarning):
    """A cluster lost all its points and was re-seeded at the farthest point."""


def squared_distances(X: ArrayLike, means: ArrayLike) -> Array:
    """Squared Euclidean distances ``‖x_p − m_i‖²`` by exact differences.

    Parameters
    ----------
    X : (n, d) points
    means : (k, d) means

    Returns
    -------
    (n, k)
    """
    X = np.asarray(X, dtype=float)
    m = np.asarray(means, dtype=float)
    d2 = np.zeros((X.shape[0], m.shape[0]))
    for j in range(X.shape[1]):  # one dimension at a time: no (n, k, d) temporary
        diff = X[:, None, j] - m[None, :, j]
        d2 += diff * diff
    return d2


# -- the two steps of the paper, vectorised over B restarts ------------------------------------
#
# Internally the means of B restarts are stacked "cluster-major": row i*B + b of a (k*B, ...)
# array is mean i of restart b. Then the nearest mean is a minimum over the *first* axis of a
# (k, B*n) array — k-1 element-wise np.minimum calls — instead of numpy's slow argmin over a
# short last axis, and eq. 8's sums for every cluster of every restart are one matrix product.


def _augment(X: Array) -> Array:
    """``[X, 1]`` (n, d+1): the last column counts points in eq. 8's sums."""
    return np.concatenate([X, np.ones((X.shape[0], 1))], axis=1)


def _nearest_onehot(
    XaT: Array, means_kB: Array, k: int, return_score: bool = False
) -> NDArray[np.bool_] | tuple[NDArray[np.bool_], Array]:
    """Eq. 7 for B restarts: (k, B, n) one-hot membership, ``[i, b, p]`` = x_p ∈ S_i of restart b.

    Parameters
    ----------
    XaT : (d+1, n) augmented points, transposed
    means_kB : (k*B, d) means, cluster-major

    Notes
    -----
    ``‖x − m‖² = ‖x‖² − 2 x·m + ‖m‖²`` and ``‖x‖²`` does not depend on the mean, so the nearest
    mean minimises ``[−2m, ‖m‖²] · [x, 1]``: one matrix product for all points, means and
    restarts. A point at equal distance from several means goes to the lowest index i.
    """
    d = means_kB.shape[1]
    Ma = np.empty((means_kB.shape[0], d + 1))
    Ma[:, :d] = -2.0 * means_kB
    Ma[:, d] = np.einsum("ij,ij->i", means_kB, means_kB)
    n = XaT.shape[1]
    score = (Ma @ XaT).reshape(k, -1)  # (k, B*n)
    best = np.minimum.reduce(score, axis=0)
    onehot = score == best
    if k > 1 and np.count_nonzero(onehot) != onehot.shape[1]:
        # Exact ties: keep the first i only, so that each point is in exactly one S_i.
        seen = np.logical_or.accumulate(onehot, axis=0)
        onehot[1:] &= ~seen[:-1]
    onehot = onehot.reshape(k, -1, n)
    return (onehot, best) if return_score else onehot


def _labels_from_onehot(onehot: NDArray[np.bool_]) -> NDArray[np.int64]:
    """(k, B, n) one-hot → (B, n) cluster indices."""
    k = onehot.shape[0]
    return np.tensordot(np.arange(k), onehot, axes=(0, 0)).astype(np.intp)


def _sums(Xa: Array, onehot: NDArray[np.bool_]) -> Array:
    """Eq. 8's sums: (k*B, d+1) rows ``[Σ_{x ∈ S_i} x, |S_i|]`` (cluster-major)."""
    k, B, n = onehot.shape
    # (bool → uint8 view → float is about twice as fast as bool → float.)
    return onehot.reshape(k * B, n).view(np.uint8).astype(float) @ Xa


def _means(S: Array) -> tuple[Array, Array]:
    """(k*B, d+1) sums → means (k*B, d) (NaN where a cluster is empty) and counts (k*B,)."""
    counts = S[:, -1]
    with np.errstate(invalid="ignore", divide="ignore"):
        return S[:, :-1] / counts[:, None], counts


def assign_to_nearest_mean(X: ArrayLike, means: ArrayLike) -> NDArray[np.int64]:
    """Assignment step, paper eq. 7: ``S_i = {x_p : ‖x_p − m_i‖ ≤ ‖x_p − m_j‖ ∀ j}``.

    Parameters
    ----------
    X : (n, d) points [m]
    means : (k, d) means m_i

    Returns
    -------
    labels : (n,) index i of the nearest mean of each point; a tie goes to the lowest i, so each
        point lies in exactly one S_i.

    Examples
    --------
    >>> assign_to_nearest_mean([[0.0, 0.0], [0.9, 0.0], [2.0, 0.0]], [[0.0, 0.0], [2.0, 0.0]])
    array([0, 0, 1])
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    m = np.atleast_2d(np.asarray(means, dtype=float))
    if X.shape[1] != m.shape[1]:
        raise ValueError(f"assign_to_nearest_mean: X has {X.shape[1]} dims, means {m.shape[1]}")
    onehot = _nearest_onehot(_augment(X).T, m, m.shape[0])
    return _labels_from_onehot(onehot)[0]


def update_means(
    X: ArrayLike, labels: ArrayLike, n_clusters: int
) -> tuple[Array, NDArray[np.int64]]:
    """Update step, paper eq. 8: ``m_i = (1/|S_i|) Σ_{x_j ∈ S_i} x_j``.

    Parameters
    ----------
    X : (n, d) points
    labels : (n,) cluster index of each point (as from :func:`assign_to_nearest_mean`)
    n_clusters : k

    Returns
    -------
    means : (k, d); the row of an empty cluster (|S_i| = 0, no mean) is NaN — :class:`KMeans`
        re-seeds such clusters before they are used.
    counts : (k,) |S_i|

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
    onehot = lab[None, None, :] == np.arange(k)[:, None, None]  # (k, 1, n)
    means, counts = _means(_sums(_augment(X), onehot))
    return means, counts.astype(np.int64)


def kmeans_plus_plus(
    X: Array, n_clusters: int, n_init: int, rng: np.random.Generator, n_trials: int | None = None
) -> Array:
    """Greedy k-means++ seeding (Arthur & Vassilvitskii 2007) for ``n_init`` restarts at once.

    The first mean is a uniformly drawn point; for each next one, ``n_trials`` candidates are
    drawn with probability proportional to their squared distance to the nearest mean chosen so
    far, and the candidate that lowers the total squared distance most is kept (the "greedy"
    variant scikit-learn uses, with its ``2 + ln k`` trials): better seeds, fewer Lloyd rounds.

    Returns
    -------
    (n_init, n_clusters, d) initial means.

    Raises
    ------
    ValueError
        When every point already coincides with a chosen mean: fewer distinct points than
        ``n_clusters``.
    """
    n, d = X.shape
    B = int(n_init)
    L = int(n_trials) if n_trials is not None else 2 + int(np.log(n_clusters))
    XaT = np.ascontiguousarray(_augment(X).T)  # (d+1, n)
    x2 = (X * X).sum(axis=1)
    centers = np.empty((B, n_clusters, d))
    offsets = np.arange(B) * n

    def dist2(pick: NDArray[np.int64]) -> Array:
        """Squared distances (len(pick), n) of all points to the points ``pick``."""
        Ca = np.empty((pick.size, d + 1))
        Ca[:, :d] = -2.0 * X[pick]
        Ca[:, d] = x2[pick]
        dc = Ca @ XaT  # ‖x − c‖² − ‖x‖²
        dc += x2
        return np.maximum(dc, 0.0, out=dc)  # rounding can make a coincident point negative

    pick = rng.integers(0, n, size=B)
    centers[:, 0] = X[pick]
    D2 = dist2(pick)  # (B, n) squared distance of each point to its nearest chosen mean
    for c in range(1, n_clusters):
        # One cumulative sum over all restarts' rows; restart b draws in its own stretch.
        cum = np.cumsum(D2.ravel())
        ends = cum[offsets + n - 1]
        starts = ends - D2.sum(axis=1)
        if np.any(ends - starts <= 0.0):
            raise ValueError(
                f"KMeans: n_clusters={n_clusters} is more than the {c} distinct points in X"
            )
        u = starts[:, None] + rng.random((B, L)) * (ends - starts)[:, None]  # (B, L)
        cand = np.searchsorted(cum, u.ravel(), side="right") - np.repeat(offsets, L)
        cand = np.clip(cand, 0, n - 1)
        dc = dist2(cand).reshape(B, L, n)
        pot = np.minimum(dc, D2[:, None, :]).sum(axis=2)  # (B, L) potential after each candidate
        best = np.argmin(pot, axis=1)
        pick = cand.reshape(B, L)[np.arange(B), best]
        centers[:, c] = X[pick]
        np.minimum(D2, dc[np.arange(B), best], out=D2)
    return centers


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


def _first_of_duplicates(means_kB: Array, k: int) -> NDArray[np.bool_]:
    """(B,) True for the first restart of each group with equal sets of means (in any order).

    Equal sets of means give the same partition, hence identical rounds from then on.
    """
    m = means_kB.reshape(k, -1, means_kB.shape[1])
    key = np.sort(m[..., 0] + 1e6 * m[..., -1], axis=0).T  # (B, k)
    seen: set[bytes] = set()
    first = np.ones(key.shape[0], dtype=bool)
    for b in range(key.shape[0]):
        h = key[b].tobytes()
        first[b] = h not in seen
        seen.add(h)
    return first


class KMeans:
    """k-means (paper eqs. 7–8) with scikit-learn's interface.

    Parameters
    ----------
    n_clusters : k, number of objects
    init : ``"k-means++"`` (default), ``"random"`` (k distinct points) or a (k, d) array of initial
        means (then one run).
    n_init : restarts; the one with the lowest inertia wins (all run as one batch).
    max_iter : at most this many assignment/update rounds per restart.
    tol : converged when no assignment changed (the paper's rule) or when the squared shift of
        the means is ≤ ``tol`` × mean variance of the data (scikit-learn's rule).
    random_state : int seed, ``numpy.random.Generator`` or None.

    Attributes
    ----------
    cluster_centers_ : (k, d) means; labels_ : (n,); inertia_ : sum of squared distances of the
    points to their means; n_iter_ : rounds run by the winning restart.

    Notes
    -----
    A cluster left empty by the assignment step has no mean (eq. 8 divides by |S_i| = 0); it is
    re-seeded at the point farthest from its current mean, with an :class:`EmptyClusterWarning`,
    so no NaN ever reaches the results. Restarts that converge, or that reach the same set of
    means as another restart, leave the batch; later rounds only pay for those still moving.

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
    ) -> None:
        self.n_clusters = n_clusters
        self.init = init
        self.n_init = n_init
        self.max_iter = max_iter
        self.tol = tol
        self.random_state = random_state

    # -- validation -------------------------------------------------------------------------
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
        if not np.all(np.isfinite(X)):
            bad = np.flatnonzero(~np.all(np.isfinite(X), axis=1))
            raise ValueError(f"KMeans: {what} has NaN/inf in rows {bad[:10].tolist()}")
        return X

    def _initial_means(self, X: Array, rng: np.random.Generator) -> Array:
        k = int(self.n_clusters)
        if isinstance(self.init, str):
            if self.init == "k-means++":
                return kmeans_plus_plus(X, k, int(self.n_init), rng)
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

    # -- fitting ----------------------------------------------------------------------------
    def fit(self, X: ArrayLike, y: object = None) -> KMeans:
        """Cluster ``X`` (n, d); returns ``self``.

        Raises
        ------
        ValueError
            If X is empty, has NaN/inf, or has fewer distinct points than ``n_clusters``.
        """
        X = self._check_X(X)
        k = int(self.n_clusters)
        if k < 1:
            raise ValueError(f"KMeans: n_clusters must be >= 1, got {self.n_clusters}")
        if int(self.n_init) < 1 or int(self.max_iter) < 1:
            raise ValueError(
                f"KMeans: n_init and max_iter must be >= 1, got {self.n_init}, {self.max_iter}"
            )
        if k > X.shape[0] or (k > 1 and not isinstance(self.init, str)):
            # (k-means++ finds out by itself, at no cost, when points run out: see there.)
            n_distinct = _n_distinct(X, at_least=k)
            if k > n_distinct:
                raise ValueError(
                    f"KMeans: n_clusters={k} is more than the {n_distinct} distinct points in X:"
                    " k-means cannot make more clusters than there are distinct points"
                )
        rng = np.random.default_rng(self.random_state)
        init = self._initial_means(X, rng)  # (B, k, d)
        means_kB = init.transpose(1, 0, 2).reshape(-1, X.shape[1])
        scale = float(np.mean(X.var(axis=0)))
        means, n_iter, inertia = self._lloyd(X, means_kB, k, float(self.tol) * scale, 1e-15 * scale)
        best = int(np.argmin(inertia))
        self.cluster_centers_ = means[best]
        self.labels_ = assign_to_nearest_mean(X, means[best])
        diff = X - self.cluster_centers_[self.labels_]
        self.inertia_ = float((diff * diff).sum())  # exact, not from the expanded form
        self.n_iter_ = int(n_iter[best])
        self.n_features_in_ = X.shape[1]
        return self

    def _lloyd(
        self, X: Array, means_kB: Array, k: int, tol: float, floor: float
    ) -> tuple[Array, NDArray[np.int64], Array]:
        """Alternate eq. 7 and eq. 8 for all restarts until each converges.

        Convergence: the means stop moving (squared shift ≤ ``tol``). When no assignment
        changes, eq. 8 gives the very same means, so the paper's rule is included; ``floor``
        (≈ 1e-15 of the data's variance) absorbs last-bit rounding of the matrix products.

        Returns
        -------
        means (B, k, d), rounds run (B,) and inertia (B,) of every restart (the inertia from the
        expanded distances of the last assignment, good for ranking the restarts).
        """
        n, d = X.shape
        Xa = _augment(X)
        XaT = np.ascontiguousarray(Xa.T)
        x2sum = float((X * X).sum())
        B = means_kB.shape[0] // k
        out = np.empty((B, k, d))
        inertia = np.empty(B)
        n_iter = np.full(B, int(self.max_iter))
        active = np.arange(B)
        limit = max(tol, floor)
        for it in range(1, int(self.max_iter) + 1):
            onehot, best = _nearest_onehot(XaT, means_kB, k, return_score=True)  # eq. 7
            S = _sums(Xa, onehot)  # eq. 8's sums and counts
            counts = S[:, d]
            if counts.min() > 0:
                new = S[:, :d] / counts[:, None]
            else:
                new = self._reseed_empty(X, onehot, means_kB, _means(S)[0], counts, k)
            diff = new - means_kB
            shift = np.einsum("ij,ij->i", diff, diff).reshape(k, -1).sum(axis=0)  # (B,)
            means_kB = new
            keep = shift > limit
            if it % 3 == 0 and active.size > 1:
                keep &= _first_of_duplicates(means_kB, k)
            if not keep.all():
                gone = ~keep
                m = means_kB.reshape(k, -1, d)
                out[active[gone]] = m[:, gone].transpose(1, 0, 2)
                n_iter[active[gone]] = it
                # Inertia of the assignment that produced these means (a hair above the final).
                inertia[active[gone]] = best.reshape(-1, n)[gone].sum(axis=1) + x2sum
                active = active[keep]
                if active.size == 0:
                    break
                means_kB = m[:, keep].reshape(-1, d)
        else:
            out[active] = means_kB.reshape(k, -1, d).transpose(1, 0, 2)
            inertia[active] = best.reshape(-1, n)[keep].sum(axis=1) + x2sum
        return out, n_iter, inertia

    @staticmethod
    def _reseed_empty(
        X: Array, onehot: NDArray, old: Array, new: Array, counts: Array, k: int
    ) -> Array:
        """Put each empty cluster's mean on the point farthest from its current mean."""
        new = new.copy()
        B = onehot.shape[1]
        for row in np.flatnonzero(counts == 0):
            i, b = divmod(int(row), B)
            labels = _labels_from_onehot(onehot[:, b : b + 1])[0]
            own = old.reshape(k, B, -1)[labels, b]
            d2 = ((X - own) ** 2).sum(axis=1)
            taken = [new[j * B + b] for j in range(k) if j != i]
            d2[[int(np.argmin(((X - t) ** 2).sum(axis=1))) for t in taken]] = -1.0
            far = int(np.argmax(d2))
            warnings.warn(
                f"KMeans: cluster {i} became empty; re-seeded at the farthest point "
                f"{X[far].tolist()}",
                EmptyClusterWarning,
                stacklevel=4,
            )
            new[row] = X[far]
        return new

    def predict(self, X: ArrayLike) -> NDArray[np.int64]:
        """Index of the nearest learnt mean of each point of ``X`` (n, d) (eq. 7)."""
        if not hasattr(self, "cluster_centers_"):
            raise ValueError("KMeans: call fit before predict")
        X = self._check_X(X)
        if X.shape[1] != self.n_features_in_:
            raise ValueError(f"KMeans: X has {X.shape[1]} dims, fitted on {self.n_features_in_}")
        return assign_to_nearest_mean(X, self.cluster_centers_)

    def fit_predict(self, X: ArrayLike, y: object = None) -> NDArray[np.int64]:
        """``fit(X).labels_``."""
        return self.fit(X).labels_

    def __repr__(self) -> str:
        return f"KMeans(n_clusters={self.n_clusters}, n_init={self.n_init})"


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
    ks, lab = np.unique(lab, return_inverse=True)
    k = ks.shape[0]
    if k < 2 or k >= X.shape[0]:
        raise ValueError(
            f"silhouette_score: needs 2 <= n_labels < n_points, got {k} and {X.shape[0]}"
        )
    onehot = np.zeros((X.shape[0], k))
    onehot[np.arange(X.shape[0]), lab] = 1.0
    sums = D @ onehot  # (n, k) distance sums to each cluster
    counts = onehot.sum(axis=0)
    own = counts[lab]
    a = sums[np.arange(X.shape[0]), lab] / np.maximum(own - 1, 1)
    other = sums / counts
    other[np.arange(X.shape[0]), lab] = np.inf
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
    n_distinct = np.unique(X, axis=0).shape[0]
    if camera_count is not None and camera_count >= 1:
        return int(min(camera_count, n_distinct))
    D = np.sqrt(squared_distances(X, X))
    if D.max() <= object_size:
        return 1
    best_k, best_s = 1, -np.inf
    for k in k_range:
        if k < 2 or k >= n_distinct:
            continue
        with warnings.catch_warnings():  # a re-seeded cluster is fine while exploring k
            warnings.simplefilter("ignore", EmptyClusterWarning)
            km = KMeans(k, n_init=n_init, random_state=random_state).fit(X)
        s = silhouette_score(X, km.labels_, D)
        if s > best_s:
            best_k, best_s = k, s
    return best_k if best_s >= min_silhouette else 1
