"""The batched float32 k-means kernel behind ``KMeans(algorithm="batch")`` (private).

:mod:`nao_teach.perception.kmeans` holds the readable algorithm (paper eqs. 7–8, one restart at
a time, float64); this module runs the same algorithm for all ``n_init`` restarts *together*, as
one batch of arrays, and a test holds the two to the same labels and inertia on real laser scans
(``tests/unit/test_kmeans.py``).

Why a kernel of its own: one scan has a few hundred points and a handful of objects, where any
fixed cost per call dominates (scikit-learn's validation and thread pools; numpy's ~1 µs per
call). Here the assignment of every point of every restart is one matrix product and one
element-wise minimum, the sums of eq. 8 another product, and restarts leave the batch as soon as
they converge (``benchmarks/bench_perception.py`` measures it beside scikit-learn). At this size
a pass over the batch costs about as much as a numpy call, so the seeding and the rounds run in
float32 (half the bytes a pass) on the points relative to their mean; the winning restart is
finished in float64 (its means are recomputed as the exact centroids of its last assignment, its
labels and inertia in float64).

Only public numpy (no ``numpy._core``): the sums of squares of every round are ``np.vecdot``
(numpy >= 2, a C loop without a Python wrapper; at d = 2 the same numbers as einsum's), the
rest ``np.einsum(..., optimize=False)``, numpy's C einsum behind one Python call.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from nao_teach import kernels

__all__ = ["fit", "kmeans_plus_plus"]

Array = NDArray[np.float64]

_EPS32 = float(np.finfo(np.float32).eps)


def _row_norms2_einsum(M: Array, M2: Array, out: Array | None = None) -> Array:
    return np.einsum("...j,...j->...", M, M2, out=out, optimize=False)


#: ``_row_norms2(M, M, out=o)``: ``o[...] = Σ_j M[..., j]²`` (numpy < 2 has no vecdot).
_row_norms2 = getattr(np, "vecdot", _row_norms2_einsum)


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
    np.einsum("ij,ij->j", XT, XT, out=XaMT[d], optimize=False)
    return XT, XaT, XaT.T.copy(), XaMT.T.copy()


def _augment_means(M: Array, out: Array | None = None) -> Array:
    """``[−2M, ‖M‖²]`` (r, d+1), so that ``_augment_means(M) @ [X, 1]ᵀ`` = ‖x − m‖² − ‖x‖²."""
    if out is None:
        out = np.empty((M.shape[0], M.shape[1] + 1))
    np.multiply(M, -2.0, out=out[:, :-1])
    if M.dtype == out.dtype:
        _row_norms2(M, M, out=out[:, -1])
    else:  # einsum computes in out's dtype, as the rest of the expanded form
        np.einsum("ij,ij->i", M, M, out=out[:, -1], optimize=False)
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
    L = int(n_trials) if n_trials is not None else 2 + int(math.log(k))
    if kernels.enabled() and XaT.dtype == np.float32:  # compiled (nao_teach.kernels)
        from . import _kmeans_kernels as K  # noqa: PLC0415 - only when on

        seeds = K.kmeans_plus_plus(X, XaT, XaM, k, B, rng, L, tau)
        if seeds is not None:
            return seeds
    x2 = XaM[:, -1]
    dt = XaT.dtype
    rows = np.arange(B)
    rowsL = rows * L
    hi = np.repeat(rows * n + (n - 1), L)  # restart b's points are b*n … b*n + n − 1 (flat)
    picks = np.empty((k, B), dtype=np.intp)  # flat indices b*n + j
    first = rng.integers(0, n, size=B)
    picks[0] = first + rows * n
    # Dm = D² − ‖x‖² (B, n): squared distance to the nearest chosen mean, in the expanded form the
    # matrix product gives; D2 (clipped at 0 against rounding) is what gets sampled.
    Dm = XaM[first] @ XaT
    Dm3 = Dm[:, None, :]
    x2B = np.empty((B, n), dtype=x2.dtype)
    x2B[...] = x2 - x2.dtype.type(tau)  # (B, n): same-shape adds are ~2× faster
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
        D2.cumsum(out=cum1)
        np.subtract(ends, starts, out=width)
        if not np.minimum.reduce(width) > 0.0:
            raise ValueError(f"KMeans: n_clusters={k} is more than the {c} distinct points in X")
        u = np.multiply(rng.random((B, L)), width1, out=u32, casting="same_kind")
        np.add(u, starts1, out=u)
        # cum[j] ≤ u < cum[j+1] picks flat point j: never one with D2 = 0 (a chosen mean); the
        # bound only guards against rounding past restart b's end.
        cand = np.searchsorted(cum1, u.ravel(), side="right")
        np.minimum(cand, hi, out=cand)
        # a flat index b*n + j is point j of restart b's stretch (j = index mod n)
        np.matmul(XaM[cand % n], XaT, out=dc)  # (B*L, n) candidates' d² − ‖x‖²
        if L > 1:
            np.minimum(dc3, Dm3, out=dc3)
            best = np.add.reduce(dc3, axis=2, out=pot).argmin(axis=1)  # least Σ min(D², d²)
            best += rowsL
            dc.take(best, axis=0, out=Dm)
            picks[c] = cand[best]
        else:
            np.minimum(Dm, dc, out=Dm)
            picks[c] = cand
        np.add(Dm, x2B, out=D2)
        np.maximum(D2, 0.0, out=D2)
    picks -= rows * n
    return X[picks.T]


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
    if kernels.enabled() and Xa.dtype == np.float32 and d == 2:  # compiled (nao_teach.kernels)
        from . import _kmeans_kernels as K  # noqa: PLC0415 - only when on

        m0 = (init if offset is None else init - offset).astype(np.float32)
        *done, emptied = K.lloyd(Xa, XaT, m0, max_iter, float(limit))
        if not emptied:  # (an emptied cluster: the numpy code re-seeds it)
            return tuple(done)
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
    minimum, equal, matmul, row_norms2 = np.minimum.reduce, np.equal, np.matmul, _row_norms2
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
        row_norms2(means, means, out=Mn)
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
        shift = np.add.reduce(row_norms2(diff, diff), axis=0)  # (A,) squared shift of each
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
    """Eq. 8's means of the batch, each empty cluster re-seeded by the readable rule.

    ``old`` (k*A, d) the means of the assignment, ``sums`` (k*A, d+1) eq. 8's sums and counts
    (cluster-major), both in X's frame and float64. Each restart with an empty cluster goes
    through :func:`nao_teach.perception.kmeans.reseed_empty_clusters` (a rare path).
    """
    from .kmeans import reseed_empty_clusters  # (kmeans imports this module)

    d = X.shape[1]
    A = int(round(float(sums[:, d].sum()))) // X.shape[0]
    k = old.shape[0] // A
    counts = sums[:, -1]
    with np.errstate(invalid="ignore", divide="ignore"):
        new = sums[:, :-1] / counts[:, None]
    for b in np.unique(np.flatnonzero(counts == 0) % A):
        rows = np.arange(k) * A + b  # restart b's clusters
        new[rows] = reseed_empty_clusters(X, old[rows], new[rows], counts[rows])
    return new


def _seeding_terms(XcT32: Array) -> tuple[Array, float]:
    """``XaM32 = [−2(X − c), ‖X − c‖²]`` (n, d+1) from ``XcT32`` and the rounding allowance tau
    of :func:`kmeans_plus_plus` (they depend on the points only)."""
    XaM32 = np.empty_like(XcT32)
    d = XcT32.shape[0] - 1
    np.multiply(XcT32[:d], -2.0, out=XaM32[:d])
    np.einsum("ij,ij->j", XcT32[:d], XcT32[:d], out=XaM32[d], optimize=False)
    tau = 8.0 * _EPS32 * float(np.maximum.reduce(XaM32[d]))
    return XaM32.T.copy(), tau


def kmeans_plus_plus(X: Array, XcT32: Array, k: int, B: int, rng: np.random.Generator) -> Array:
    """Greedy k-means++ seeds (B, k, d) of B restarts in X's frame, drawn in float32.

    ``XcT32`` = [X − c, 1]ᵀ in float32 (any centre c). The draws are those of
    :func:`nao_teach.perception.kmeans.kmeans_plus_plus` (the first means of all restarts, then
    the candidates of the second mean of all restarts, ...). Points within
    tau = 8 ε₃₂ max ‖x − c‖² (in D²) of a chosen mean get weight 0 against rounding; running
    out of other points is checked again in float64 before it is an error.
    """
    XaM32, tau = _seeding_terms(XcT32)
    try:
        return _kmeans_plus_plus(X, XcT32, XaM32, k, B, rng, tau=tau)
    except ValueError:
        _, XaT, _, XaM = _prepare(X)
        return _kmeans_plus_plus(X, XaT, XaM, k, B, rng)


def _setup(X: Array) -> tuple[Array, Array, Array, float, Array, Array]:
    """What every fit of the points X (n, d) starts from, whatever k and the seeds.

    Returns
    -------
    XaT : (d+1, n) ``[X, 1]ᵀ``; Xa : its transpose (a view)
    mu : (d,) the mean of X; scale : the mean variance of the coordinates (scikit-learn's tol
    scale); XcT32 : (d+1, n) ``[X − mu, 1]ᵀ`` in float32; Xc32 : (n, d+1) its transpose, C order
    """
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
    # The rounds run in float32, on the points relative to their mean (so that rounding is
    # relative to the extent of the data, not to its distance from the origin): they only
    # compare distances (eq. 7) and average points (eq. 8), and half-width arrays halve the
    # time of every pass of the batch. A point within ~1e-7 × extent² (in ‖x − m‖²) of the
    # bisector of two means may go to either. The winner is finished in float64 (_fit_from).
    XcT32 = np.empty((d + 1, n), dtype=np.float32)
    np.subtract(XT, mu[:, None], out=XcT32[:d], casting="same_kind")
    XcT32[d] = 1.0
    return XaT, Xa, mu, scale, XcT32, XcT32.T.copy()


def fit(
    X: Array,
    k: int,
    init: Array | None,
    n_init: int,
    max_iter: int,
    tol: float,
    rng: np.random.Generator,
) -> tuple[Array, NDArray[np.intp], float, int]:
    """k-means of checked points X (n, d), all restarts in one batch.

    Parameters
    ----------
    init : (B, k, d) initial means, or None for ``n_init`` k-means++ restarts
    tol : scikit-learn's tolerance: converged when the squared shift of the means is ≤
        ``tol`` × the mean variance of the coordinates (at least 1e-15 of it)

    Returns
    -------
    means (k, d), labels (n,), inertia, n_iter of the restart with the least inertia.
    """
    prep = _setup(X)
    if init is None:
        init = kmeans_plus_plus(X, prep[4], k, n_init, rng)  # (B, k, d)
    return _fit_from(X, prep, k, init, max_iter, tol)


def fit_ks(
    X: Array, ks: list[int], n_init: int, max_iter: int, tol: float, seed: int
) -> list[tuple[Array, NDArray[np.intp], float, int]]:
    """``[fit(X, k, None, n_init, max_iter, tol, np.random.default_rng(seed)) for k in ks]``,
    the same numbers, with the work the fits share done once (choosing k tries several).

    The fits share their set-up (:func:`_setup`) and their k-means++ seeds: from the same seed,
    the seeds of k means are the first k of those of more means whenever both draw the same
    number of candidates a mean (``2 + int(ln k)``: the same for k = 3 … 7): seeding is greedy,
    each mean chosen from the ones before it and the same random numbers, so one seeding for
    the largest k of such a group serves them all. When it runs out of distinct points (the
    float32 check that the float64 one then confirms or not), every fit of the group draws
    its own seeds, as :func:`fit` does.
    """
    prep = _setup(X)
    XcT32 = prep[4]
    XaM32, tau = _seeding_terms(XcT32)
    seeds: dict[int, Array | None] = {}
    groups: dict[int, list[int]] = {}
    for k in ks:
        groups.setdefault(2 + int(math.log(k)), []).append(k)
    for L, group in groups.items():
        rng = np.random.default_rng(seed)
        try:
            big = _kmeans_plus_plus(X, XcT32, XaM32, max(group), n_init, rng, L, tau)
        except ValueError:  # out of distinct points: each fit finds out (or not) by itself
            big = None
        for k in group:
            seeds[k] = None if big is None else big[:, :k]
    out = []
    for k in ks:
        init = seeds[k]
        if init is None:
            init = kmeans_plus_plus(X, XcT32, k, n_init, np.random.default_rng(seed))
        out.append(_fit_from(X, prep, k, init, max_iter, tol))
    return out


def _fit_from(
    X: Array, prep: tuple, k: int, init: Array, max_iter: int, tol: float
) -> tuple[Array, NDArray[np.intp], float, int]:
    """:func:`fit` from its set-up ``prep`` (:func:`_setup`) and the starting means ``init``
    (B, k, d): Lloyd's rounds in float32, the best restart finished in float64."""
    XaT, Xa, mu, scale, XcT32, Xc32 = prep
    d = X.shape[1]
    n = X.shape[0]
    XT = XaT[:d]
    limit = max(tol, 1e-15) * scale
    means, prev, n_iter = _lloyd(X, Xc32, XcT32, init, max_iter, limit, mu)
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
    labels = (np.arange(k, dtype=float) @ H).astype(np.intp)
    diff = XT - mean.T @ H  # (d, n) each point minus its mean
    inertia = float(np.einsum("ij,ij->", diff, diff, optimize=False))  # exact, not expanded
    return mean, labels, inertia, int(n_iter[best])
