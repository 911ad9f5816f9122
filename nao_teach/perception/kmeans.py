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
measures it beside scikit-learn). At this size a pass over the batch costs about as much as a
numpy call, so the seeding and the rounds run in float32 (half the bytes a pass) on the points
relative to their mean; the winning restart is finished in float64 (its means are recomputed as
the exact centroids of its last assignment, its labels and inertia in float64).
"""

from __future__ import annotations

import numbers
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

_EPS32 = float(np.finfo(np.float32).eps)

try:  # np.einsum without its Python wrapper (~1 µs a call, in loops of µs): same signature
    from numpy._core.multiarray import c_einsum as _c_einsum
except ImportError:  # pragma: no cover - other numpy layouts
    _c_einsum = np.einsum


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
# The means of B restarts are stacked cluster-major: row i*B + b of a (k*B, ...) array is mean i
# of restart b. With the points augmented to [x, 1] and the means to [−2m, ‖m‖²], one matrix
# product gives s = ‖x − m‖² − ‖x‖² for every point, mean and restart; ‖x‖² does not depend on
# the mean, so eq. 7's nearest mean is the one with the least s, and the minimum over the k means
# is k − 1 element-wise minima of (B*n,) rows (axis 0 of a (k, B*n) view). Eq. 8 needs no label
# array: the one-hot membership (s equal to that minimum), as 0/1 floats, times [x, 1] gives
# every cluster's coordinate sums and count in a second product; the one-hot is written over the
# scores, so one (k*B, n) buffer serves the whole round. With two means the test is one linear
# function per point (s0 − s1 ≤ 0) and the second cluster's sums are the total minus the first's.
# A Lloyd round for all restarts is thus two BLAS calls, one reduction and one comparison, about
# a dozen numpy calls whatever k and B. At n ≈ 700 both the calls (~1 µs each) and the passes
# over the k*B*n scores count, so neither a loop over restarts or clusters (more calls) nor
# labels with argmin and bincount (numpy's argmin over a short axis alone costs more than the
# whole round) pays.


def _prepare(X: Array) -> tuple[Array, Array, Array, Array]:
    """The point arrays the products need, from X (n, d).

    Returns
    -------
    XT : (d, n) the points, transposed
    XaT : (d+1, n) ``[X, 1]ᵀ``; the row of ones counts points in eq. 8's sums
    Xa : (n, d+1) ``[X, 1]``, C-contiguous (a transposed view would miss BLAS)
    XaM : (n, d+1) ``[−2X, ‖X‖²]``, the points as k-means++ candidate means

    Built in the transposed layout: numpy's loops over a short last axis (d = 2) cost several
    times more than over n.
    """
    n, d = X.shape
    XaT = np.empty((d + 1, n))
    XT = XaT[:d]
    XT[...] = X.T
    XaT[d] = 1.0
    XaMT = np.empty((d + 1, n))
    np.multiply(XT, -2.0, out=XaMT[:d])
    _c_einsum("ij,ij->j", XT, XT, out=XaMT[d])
    return XT, XaT, XaT.T.copy(), XaMT.T.copy()


def _augment_means(M: Array, out: Array | None = None) -> Array:
    """``[−2M, ‖M‖²]`` (r, d+1), so that ``_augment_means(M) @ [X, 1]ᵀ`` = ‖x − m‖² − ‖x‖²."""
    if out is None:
        out = np.empty((M.shape[0], M.shape[1] + 1))
    np.multiply(M, -2.0, out=out[:, :-1])
    _c_einsum("ij,ij->i", M, M, out=out[:, -1])
    return out


def _first_nearest(H: Array) -> None:
    """Keep only the first 1 of each column of a (k, m) 0/1 one-hot, in place.

    A point at exactly equal distance from several means goes to the lowest index (eq. 7 puts
    it in one S_i only). Rare: called only when the counts show a tie.
    """
    H[np.cumsum(H, axis=0) > 1.0] = 0.0


def _one_hot(S: Array) -> Array:
    """(k, n) scores of one restart → (k, n) 0/1 membership of the least, in place (eq. 7).

    A tie goes to the lowest index, so each column has exactly one 1.
    """
    np.equal(S, np.minimum.reduce(S, axis=0), out=S, casting="unsafe")
    if np.add.reduce(S, axis=None) != S.shape[1]:
        _first_nearest(S)
    return S


def _labels_from_scores(S: Array) -> NDArray[np.intp]:
    """(k, n) scores of one restart → (n,) index of the least, the lowest on ties (eq. 7)."""
    # argmin along a contiguous last axis: ~5× faster than along axis 0.
    return np.ascontiguousarray(S.T).argmin(axis=1)


def assign_to_nearest_mean(X: ArrayLike, means: ArrayLike) -> NDArray[np.intp]:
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
    # A NaN score compares false with everything, so NaN means or points would silently all go
    # to mean 0: one finiteness check of each array (a hot path: no per-row work unless bad).
    for what, arr in (("X", X), ("means", m)):
        if not np.isfinite(arr).all():
            bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
            raise ValueError(
                f"assign_to_nearest_mean: {what} has NaN/inf in rows {bad[:10].tolist()}"
            )
    return _labels_from_scores(_augment_means(m) @ _prepare(X)[1])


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
    lab = lab.astype(np.intp)
    counts = np.bincount(lab, minlength=k)
    sums = np.stack([np.bincount(lab, weights=X[:, j], minlength=k) for j in range(X.shape[1])], 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        means = sums.reshape(k, X.shape[1]) / counts[:, None]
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
    X = np.asarray(X, dtype=float)
    _, XaT, _, XaM = _prepare(X)
    return _kmeans_plus_plus(X, XaT, XaM, int(n_clusters), int(n_init), rng, n_trials)


def _kmeans_plus_plus(
    X: Array,
    XaT: Array,
    XaM: Array,
    k: int,
    B: int,
    rng: np.random.Generator,
    n_trials: int | None = None,
    tau: float = 0.0,
) -> Array:
    """:func:`kmeans_plus_plus` on precomputed ``XaT = [X, 1]ᵀ`` and ``XaM = [−2X, ‖X‖²]``.

    The arithmetic runs in the dtype of ``XaT``/``XaM``. ``tau`` [m²] is subtracted from every
    D² before it is clipped at 0 and sampled: in float32 the expanded form leaves a rounding
    residue (~1e-7 ‖x‖²) where D² is 0, and a point on a chosen mean must keep weight 0.
    """
    n = X.shape[0]
    L = int(n_trials) if n_trials is not None else 2 + int(np.log(k))
    x2 = XaM[:, -1]
    dt = XaT.dtype
    rows = np.arange(B)
    rowsL = rows * L
    hi = np.repeat(rows * n + (n - 1), L)  # restart b's points are b*n … b*n + n − 1 (flat)
    XaMB = np.tile(XaM, (B, 1))  # (B*n, d+1): candidates gathered by their flat index
    picks = np.empty((k, B), dtype=np.intp)  # flat indices b*n + j
    picks[0] = rng.integers(0, n, size=B) + rows * n
    # Dm = D² − ‖x‖² (B, n): squared distance to the nearest chosen mean, in the expanded form the
    # matrix product gives; D2 (clipped at 0 against rounding) is what gets sampled.
    Dm = XaMB[picks[0]] @ XaT
    Dm3 = Dm[:, None, :]
    x2B = np.broadcast_to(x2 - x2.dtype.type(tau), (B, n)).copy()  # same-shape adds: ~2× faster
    D2 = np.add(Dm, x2B)
    np.maximum(D2, 0.0, out=D2)
    cum = np.empty(B * n + 1, dtype=dt)  # [0, cumulative sums of all restarts' D2 rows]
    cum[0] = 0.0
    cum1 = cum[1:]
    starts = cum[0 : B * n : n]
    ends = cum[n::n]
    width = np.empty(B, dtype=dt)
    width1, starts1 = width[:, None], starts[:, None]
    dc = np.empty((B * L, n), dtype=dt)
    dc3 = dc.reshape(B, L, n)
    pot = np.empty((B, L), dtype=dt)
    u32 = np.empty((B, L), dtype=dt)
    for c in range(1, k):
        # One cumulative sum over all restarts' rows; restart b draws in its own stretch.
        np.cumsum(D2, out=cum1)
        np.subtract(ends, starts, out=width)
        if not np.minimum.reduce(width) > 0.0:
            raise ValueError(f"KMeans: n_clusters={k} is more than the {c} distinct points in X")
        u = np.multiply(rng.random((B, L)), width1, out=u32, casting="same_kind")
        np.add(u, starts1, out=u)
        # cum[j] ≤ u < cum[j+1] picks flat point j: never one with D2 = 0 (a chosen mean); the
        # bound only guards against rounding past restart b's end.
        cand = np.searchsorted(cum1, u.ravel(), side="right")
        np.minimum(cand, hi, out=cand)
        np.matmul(XaMB[cand], XaT, out=dc)  # (B*L, n) candidates' d² − ‖x‖²
        if L > 1:
            np.minimum(dc3, Dm3, out=dc3)
            best = np.add.reduce(dc3, axis=2, out=pot).argmin(axis=1)  # least Σ min(D², d²)
            best += rowsL
            np.take(dc, best, axis=0, out=Dm)
            picks[c] = cand[best]
        else:
            np.minimum(Dm, dc, out=Dm)
            picks[c] = cand
        np.add(Dm, x2B, out=D2)
        np.maximum(D2, 0.0, out=D2)
    picks -= rows * n
    return X[picks.T]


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


def _lloyd(
    X: Array,
    Xa: Array,
    XaT: Array,
    init: Array,
    max_iter: int,
    limit: float,
    offset: Array | None = None,
) -> tuple[Array, Array, NDArray[np.int64]]:
    """Alternate eq. 7 and eq. 8 for all restarts until each converges.

    Parameters
    ----------
    X : (n, d) points (float64, for re-seeding only)
    Xa : (n, d+1) and XaT : (d+1, n) the augmented points ``[X, 1]`` and their transpose, in the
        precision the rounds run in (float32 from :meth:`KMeans.fit`: see there)
    init : (B, k, d) initial means of the B restarts
    offset : (d,) the origin of ``Xa``/``XaT`` in X's frame (they hold X − offset), or None
    limit : a restart has converged when the squared shift of its means is ≤ this. When no
        assignment changes, eq. 8 gives the very same means (shift 0): the paper's rule is
        included.

    Returns
    -------
    means (B, k, d) of every restart, the means its last assignment used (B, k, d), and the
    rounds run (B,); the means in the dtype and frame of ``Xa`` (X − offset).
    """
    B, k, d = init.shape
    n = X.shape[0]
    dt = Xa.dtype
    # Buffers for the whole batch; with A restarts still running, rows [0, k*A) are used.
    Ma = np.empty((k * B, d + 1), dtype=dt)
    S = np.empty((k * B, n), dtype=dt)
    sums = np.empty((k * B, d + 1), dtype=dt)
    mn = np.empty(B * n, dtype=dt)
    off = np.zeros(d) if offset is None else np.asarray(offset, dtype=float)
    means = (init.transpose(1, 0, 2) - off).astype(dt).reshape(k * B, d)
    out = np.empty((B, k, d), dtype=dt)
    prev = np.empty((B, k, d), dtype=dt)
    n_iter = np.full(B, max_iter, dtype=np.int64)
    active = np.arange(B)
    A = B
    minimum, equal, matmul, einsum = np.minimum.reduce, np.equal, np.matmul, _c_einsum
    xsum = Xa.sum(axis=0)  # (d+1,) Σ [x, 1] over all points
    views_for = -1
    for it in range(1, max_iter + 1):
        if views_for != A:  # the buffers' views for A restarts (rebuilt when restarts leave)
            views_for, r = A, k * A
            Ma_, S_, sums_ = Ma[:r], S[:r], sums[:r]
            Mm, Mn = Ma_[:, :d], Ma_[:, d]
            S2, mn_ = S_.reshape(k, A * n), mn[: A * n]
            counts, sxy, cnt = sums_[:, d], sums_[:, :d], sums_[:, d:]
            Ma0, Ma1, S0, sums0, sums1 = Ma_[:A], Ma_[A:], S_[:A], sums_[:A], sums_[A:]
        np.multiply(means, -2.0, out=Mm)
        einsum("ij,ij->i", means, means, out=Mn)
        if k == 2:
            # Two means: x is nearer m0 iff s0 − s1 ≤ 0 (a tie goes to 0), one (A, n) product
            # and one comparison; S_1's sums are all the points' sums minus S_0's.
            np.subtract(Ma0, Ma1, out=Ma1)
            matmul(Ma1, XaT, out=S0)
            np.less_equal(S0, 0.0, out=S0, casting="unsafe")
            matmul(S0, Xa, out=sums0)
            np.subtract(xsum, sums0, out=sums1)
        else:
            matmul(Ma_, XaT, out=S_)  # eq. 7's scores (k*A, n)
            # The one-hot membership overwrites the scores (one buffer: less memory traffic).
            equal(S2, minimum(S2, axis=0, out=mn_), out=S2, casting="unsafe")
            matmul(S_, Xa, out=sums_)  # eq. 8's sums and counts
            if np.add.reduce(counts) != A * n:  # exact ties: one S_i per point
                _first_nearest(S2)
                matmul(S_, Xa, out=sums_)
        if minimum(counts) > 0.0:
            new = sxy / cnt
        else:
            s64 = sums_.astype(float)
            s64[:, :d] += s64[:, d:] * off  # the sums in X's frame
            new = (_reseed_empty(X, means.astype(float) + off, s64) - off).astype(dt)
        diff = np.subtract(new, means).reshape(k, A, d)
        shift = einsum("iad,iad->a", diff, diff)  # (A,) squared shift of each restart
        if it == max_iter:  # the restarts still running stop here
            prev[active] = means.reshape(k, A, d).transpose(1, 0, 2)
        if minimum(shift) <= limit:  # some restarts converged: they leave the batch
            keep = shift > limit
            gone = ~keep
            m3 = new.reshape(k, A, d)
            out[active[gone]] = m3[:, gone].transpose(1, 0, 2)
            prev[active[gone]] = means.reshape(k, A, d)[:, gone].transpose(1, 0, 2)
            n_iter[active[gone]] = it
            active = active[keep]
            A = active.size
            if A == 0:
                break
            means = m3[:, keep].reshape(k * A, d)
        else:
            means = new
    else:
        out[active] = means.reshape(k, A, d).transpose(1, 0, 2)
    return out, prev, n_iter


def _reseed_empty(X: Array, old: Array, sums: Array) -> Array:
    """Eq. 8's means, with each empty cluster's mean put on the point farthest from its mean.

    ``old`` (k*A, d) the means of the assignment, ``sums`` (k*A, d+1) eq. 8's sums and counts
    (cluster-major). Points nearest to the other means are not eligible, so that the new mean
    takes a point of its own.
    """
    d = X.shape[1]
    A = int(round(float(sums[:, d].sum()))) // X.shape[0]
    k = old.shape[0] // A
    counts = sums[:, -1]
    with np.errstate(invalid="ignore", divide="ignore"):
        new = sums[:, :-1] / counts[:, None]
    for row in np.flatnonzero(counts == 0):
        i, b = divmod(int(row), A)
        mine = old[b::A]  # (k, d) the means restart b's assignment used
        own = mine[np.argmin(squared_distances(X, mine), axis=1)]  # ties: lowest index
        d2 = ((X - own) ** 2).sum(axis=1)
        for j in range(k):
            t = new[j * A + b]
            if j != i and np.all(np.isfinite(t)):
                d2[int(np.argmin(((X - t) ** 2).sum(axis=1)))] = -1.0
        far = int(np.argmax(d2))
        warnings.warn(
            f"KMeans: cluster {i} became empty; re-seeded at the farthest point {X[far].tolist()}",
            EmptyClusterWarning,
            stacklevel=4,
        )
        new[row] = X[far]
    return new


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
    The restarts are ranked by the inertia of their final means (one more assignment step for
    all of them), as scikit-learn does.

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
        self._check_params()

    # -- validation -------------------------------------------------------------------------
    def _check_params(self) -> None:
        """Reject a non-integer or < 1 ``n_clusters``/``n_init``/``max_iter`` and a bad ``tol``.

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

    def _initial_means(self, X: Array, XaT32: Array, rng: np.random.Generator) -> Array:
        """(B, k, d) initial means in X's frame; ``XaT32`` = [X − c, 1]ᵀ in float32 (any c)."""
        k = int(self.n_clusters)
        if isinstance(self.init, str):
            if self.init == "k-means++":
                # Seeding in float32 (half-width candidate passes), with points within
                # tau = 8 ε₃₂ max ‖x‖² (in D²) of a chosen mean given weight 0 against rounding.
                # Running out of such points is checked again in float64 before it is an error.
                XaM32 = np.empty_like(XaT32)
                d = X.shape[1]
                np.multiply(XaT32[:d], -2.0, out=XaM32[:d])
                _c_einsum("ij,ij->j", XaT32[:d], XaT32[:d], out=XaM32[d])
                tau = 8.0 * _EPS32 * float(np.maximum.reduce(XaM32[d]))
                try:
                    return _kmeans_plus_plus(
                        X, XaT32, XaM32.T.copy(), k, int(self.n_init), rng, tau=tau
                    )
                except ValueError:
                    _, XaT, _, XaM = _prepare(X)
                    return _kmeans_plus_plus(X, XaT, XaM, k, int(self.n_init), rng)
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
            If X is empty, has NaN/inf, or has fewer distinct points than ``n_clusters``; if
            ``n_clusters``, ``n_init`` or ``max_iter`` is < 1 or ``tol`` is negative or not finite.
        TypeError
            If ``n_clusters``, ``n_init`` or ``max_iter`` is not an integer (bool included).
        """
        self._check_params()
        X = self._check_X(X)
        k = int(self.n_clusters)
        if k > X.shape[0] or (k > 1 and not isinstance(self.init, str)):
            # (k-means++ finds out by itself, at no cost, when points run out: see there.)
            n_distinct = _n_distinct(X, at_least=k)
            if k > n_distinct:
                raise ValueError(
                    f"KMeans: n_clusters={k} is more than the {n_distinct} distinct points in X:"
                    " k-means cannot make more clusters than there are distinct points"
                )
        rng = np.random.default_rng(self.random_state)
        n, d = X.shape
        XaT = np.empty((d + 1, n))  # [X, 1]ᵀ
        XT = XaT[:d]
        XT[...] = X.T
        XaT[d] = 1.0
        Xa = XaT.T
        # Σ[x, 1][x, 1]ᵀ: the mean variance of the coordinates (scikit-learn's tol scale) from
        # the sums and sums of squares, in one product.
        G = XaT @ Xa
        mu = G[d, :d] / n
        scale = max(float(np.trace(G[:d, :d]) / n - mu @ mu) / d, 0.0)
        limit = max(self.tol, 1e-15) * scale
        # The rounds run in float32, on the points relative to their mean (so that rounding is
        # relative to the extent of the data, not to its distance from the origin): they only
        # compare distances (eq. 7) and average points (eq. 8), and half-width arrays halve the
        # time of every pass of the batch. A point within ~1e-7 × extent² (in ‖x − m‖²) of the
        # bisector of two means may go to either. The winner is finished in float64 below.
        XcT32 = np.empty((d + 1, n), dtype=np.float32)
        np.subtract(XT, mu[:, None], out=XcT32[:d], casting="same_kind")
        XcT32[d] = 1.0
        Xc32 = XcT32.T.copy()
        init = self._initial_means(X, XcT32, rng)  # (B, k, d)
        means, prev, n_iter = _lloyd(X, Xc32, XcT32, init, int(self.max_iter), limit, mu)
        B = means.shape[0]
        if B > 1:
            # Rank the restarts by the inertia of their final means (one assignment step).
            S = (_augment_means(means.reshape(B * k, d)) @ XcT32).reshape(B, k, n)
            best = int(np.argmin(np.add.reduce(np.minimum.reduce(S, axis=1), axis=1, dtype=float)))
        else:
            best = 0
        # Eq. 8 again in float64 on the winner's last assignment (the one its means came from),
        # so the means are the exact centroids of their points; a cluster re-seeded in that
        # round (no points) keeps its seed.
        mean = means[best].astype(float) + mu
        sums = _one_hot(_augment_means(prev[best].astype(float) + mu) @ XaT) @ Xa  # (k, d+1)
        full = sums[:, d] > 0.0
        mean[full] = sums[full, :d] / sums[full, d:]
        H = _one_hot(_augment_means(mean) @ XaT)  # eq. 7 for the final means
        self.cluster_centers_ = mean
        self.labels_ = (np.arange(k, dtype=float) @ H).astype(np.intp)
        diff = XT - mean.T @ H  # (d, n) each point minus its mean
        self.inertia_ = float(_c_einsum("ij,ij->", diff, diff))  # exact, not the expanded form
        self.n_iter_ = int(n_iter[best])
        self.n_features_in_ = d
        return self

    def predict(self, X: ArrayLike) -> NDArray[np.intp]:
        """Index of the nearest learnt mean of each point of ``X`` (n, d) (eq. 7)."""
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
