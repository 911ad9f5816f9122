"""Compiled kernels (numba) of the batched float32 k-means (:mod:`._kmeans_batch`): the
k-means++ seeding (``_kmeans_plus_plus``) and Lloyd's rounds (``_lloyd``) of all restarts.

Imported only when the compiled kernels are on (:mod:`nao_teach.kernels`); the numpy code is
what runs by default and what the readable :mod:`~nao_teach.perception.kmeans` is held to.
Each kernel runs the same float32 arithmetic restart by restart and point by point: the
3-term products of the expanded form as BLAS computes them (fused multiply-adds, done here in
float64 and rounded once, which is exact for float32 operands), numpy's pairwise sum where
numpy reduces a row and sequential sums where it accumulates. Only the cluster sums of eq. 8
(a BLAS product over all points, whose blocking is the library's) add in another order, so
the means may differ in the last bits; the assignments, and so the labels, are the same
except for a point within float32 rounding of a bisector, which the readable code already
leaves to rounding. The random numbers are numpy's: drawn in Python, exactly as the numpy
code draws them, and passed in. Held to the numpy code by ``tests/unit/test_kernels_kmeans.py``.
"""

from __future__ import annotations

import numpy as np

from nao_teach._geometry_kernels import _search  # np.searchsorted's binary search
from nao_teach.kernels import njit


def kmeans_plus_plus(X, XaT, XaM, k: int, B: int, rng: np.random.Generator, L: int, tau: float):
    """``_kmeans_batch._kmeans_plus_plus`` of float32 ``XaT``/``XaM``: the seeds (B, k, d), or
    None where a restart runs out of points (``rng`` is then put back as it was, for the numpy
    code to draw the same numbers and raise). The draws are the numpy code's, in its order:
    the B first means, then (B, L) uniforms for each further mean."""
    state = rng.bit_generator.state
    first = rng.integers(0, X.shape[0], size=B)
    U = rng.random((k - 1, B, L))
    picks, failed = seed_picks(XaT, XaM, k, L, float(tau), first, U)
    if failed:
        rng.bit_generator.state = state
        return None
    return X[picks]


@njit
def _dot3(a0, a1, a2, b0, b1, b2):  # pragma: no cover - compiled
    """``a · b`` of float32 3-vectors as sgemm computes it: ``fma(a2, b2, fma(a1, b1, a0 b0))``
    (each product exact in float64, each sum rounded once to float32)."""
    t = np.float32(np.float64(a0) * np.float64(b0))
    t = np.float32(np.float64(t) + np.float64(a1) * np.float64(b1))
    return np.float32(np.float64(t) + np.float64(a2) * np.float64(b2))


@njit
def _block_sum(a, lo, n):  # pragma: no cover - compiled
    """numpy's float32 sum of ``a[lo:lo + n]``, n ≤ 128: sequential below 8, else 8 running
    sums combined pairwise, then the remainder."""
    if n < 8:
        res = np.float32(0.0)
        for i in range(lo, lo + n):
            res = np.float32(res + a[i])
        return res
    r = np.empty(8, dtype=np.float32)
    for j in range(8):
        r[j] = a[lo + j]
    i = 8
    while i < n - (n % 8):
        for j in range(8):
            r[j] = np.float32(r[j] + a[lo + i + j])
        i += 8
    res = np.float32(
        np.float32(np.float32(r[0] + r[1]) + np.float32(r[2] + r[3]))
        + np.float32(np.float32(r[4] + r[5]) + np.float32(r[6] + r[7]))
    )
    while i < n:
        res = np.float32(res + a[lo + i])
        i += 1
    return res


@njit
def _pairwise_sum(a, lo, n):  # pragma: no cover - compiled
    """numpy's float32 pairwise sum of ``a[lo:lo + n]`` (``np.add.reduce`` of a row): above 128
    the halves (the first a multiple of 8) are summed apart and added. numpy recurses; this
    walks the same tree with a stack (numba's cache does not keep recursive functions)."""
    if n <= 128:
        return _block_sum(a, lo, n)
    t_lo = np.empty(64, dtype=np.int64)
    t_n = np.empty(64, dtype=np.int64)
    t_join = np.empty(64, dtype=np.bool_)
    vals = np.empty(64, dtype=np.float32)
    nt, nv = 1, 0
    t_lo[0], t_n[0], t_join[0] = lo, n, False
    while nt:
        nt -= 1
        lo_, n_, join = t_lo[nt], t_n[nt], t_join[nt]
        if join:  # both halves done: left + right
            nv -= 1
            vals[nv - 1] = np.float32(vals[nv - 1] + vals[nv])
        elif n_ <= 128:
            vals[nv] = _block_sum(a, lo_, n_)
            nv += 1
        else:
            n2 = n_ // 2
            n2 -= n2 % 8
            # popped in the order: left half, right half, then their sum
            t_lo[nt], t_n[nt], t_join[nt] = lo_, n_, True
            t_lo[nt + 1], t_n[nt + 1], t_join[nt + 1] = lo_ + n2, n_ - n2, False
            t_lo[nt + 2], t_n[nt + 2], t_join[nt + 2] = lo_, n2, False
            nt += 3
    return vals[0]


@njit
def seed_picks(XaT, XaM, k, L, tau, first, U):  # pragma: no cover - compiled
    """The picks of ``_kmeans_batch._kmeans_plus_plus`` (float32), all B restarts.

    Parameters
    ----------
    XaT : (3, n) float32 ``[X − c, 1]ᵀ``; XaM : (n, 3) float32 ``[−2(X − c), ‖X − c‖²]``
    k : means; L : candidates a mean; tau : the D² allowance against rounding
    first : (B,) the first means (``rng.integers(0, n, size=B)``)
    U : (k − 1, B, L) float64 the candidates' uniforms (``rng.random((B, L))`` per mean)

    Returns
    -------
    (B, k) int64 point indices, and 0; or the mean c (≥ 1) at which some restart ran out of
    points of non-zero weight (the numpy code then raises)
    """
    n = XaT.shape[1]
    B = first.shape[0]
    picks = np.empty((B, k), dtype=np.int64)
    Dm = np.empty((B, n), dtype=np.float32)
    D2 = np.empty(B * n, dtype=np.float32)
    x2B = np.empty(n, dtype=np.float32)
    t32 = np.float32(tau)
    for i in range(n):
        x2B[i] = np.float32(XaM[i, 2] - t32)
    for b in range(B):
        f = first[b]
        picks[b, 0] = f
        for i in range(n):
            d = _dot3(XaM[f, 0], XaM[f, 1], XaM[f, 2], XaT[0, i], XaT[1, i], XaT[2, i])
            Dm[b, i] = d
            s = np.float32(d + x2B[i])
            D2[b * n + i] = np.float32(0.0) if s < 0.0 else s  # np.maximum(D2, 0)
    cum = np.empty(B * n, dtype=np.float32)
    dc = np.empty((L, n), dtype=np.float32)
    best_row = np.empty(n, dtype=np.float32)
    cand = np.empty(L, dtype=np.int64)
    for c in range(1, k):
        acc = np.float32(0.0)
        for i in range(B * n):  # one cumulative sum over all restarts' rows
            acc = np.float32(acc + D2[i])
            cum[i] = acc
        for b in range(B):
            start = np.float32(0.0) if b == 0 else cum[b * n - 1]
            width = np.float32(cum[(b + 1) * n - 1] - start)
            if not width > 0.0:
                return picks, c
        for b in range(B):
            start = np.float32(0.0) if b == 0 else cum[b * n - 1]
            width = np.float32(cum[(b + 1) * n - 1] - start)
            best_pot = np.float32(np.inf)
            best_l = 0
            for t in range(L):
                u = np.float32(np.float32(U[c - 1, b, t] * np.float64(width)) + start)
                j = min(_search(cum, u, True), b * n + n - 1) - b * n
                cand[t] = j
                for i in range(n):
                    d = _dot3(XaM[j, 0], XaM[j, 1], XaM[j, 2], XaT[0, i], XaT[1, i], XaT[2, i])
                    dc[t, i] = d if d <= Dm[b, i] else Dm[b, i]  # np.minimum (no NaN here)
                if L > 1:
                    pot = _pairwise_sum(dc[t], 0, n)
                    if pot < best_pot:  # argmin: the first least
                        best_pot = pot
                        best_l = t
            for i in range(n):
                best_row[i] = dc[best_l, i]
            picks[b, c] = cand[best_l]
            for i in range(n):
                Dm[b, i] = best_row[i]
                s = np.float32(best_row[i] + x2B[i])
                D2[b * n + i] = np.float32(0.0) if s < 0.0 else s  # np.maximum(D2, 0)
    return picks, 0


@njit
def _copy2(src, dst):  # pragma: no cover - compiled
    """``dst[...] = src`` of two (k, d) arrays."""
    for i in range(src.shape[0]):
        for e in range(src.shape[1]):
            dst[i, e] = src[i, e]


@njit
def lloyd(Xa, XaT, means0, max_iter, limit):  # pragma: no cover - compiled
    """``_kmeans_batch._lloyd`` (float32) of all restarts, from ``means0`` (B, k, d) float32
    in Xa's frame; ``limit`` the convergence bound of the squared shift (compared in float32,
    as numpy compares a float32 array with a Python float).

    Returns
    -------
    out (B, k, d), prev (B, k, d) float32, n_iter (B,) int64, and False; or True where a
    cluster emptied (the numpy code then re-seeds it: the caller runs it instead)
    """
    B, k, d = means0.shape
    n = Xa.shape[0]
    lim = np.float32(limit)
    out = np.empty((B, k, d), dtype=np.float32)
    prev = np.empty((B, k, d), dtype=np.float32)
    n_iter = np.full(B, max_iter, dtype=np.int64)
    xsum = np.zeros(d + 1, dtype=np.float32)
    for i in range(n):
        for e in range(d + 1):
            xsum[e] = np.float32(xsum[e] + Xa[i, e])
    Ma = np.empty((k, d + 1), dtype=np.float32)
    sums = np.empty((k, d + 1), dtype=np.float32)
    m = np.empty((k, d), dtype=np.float32)
    new = np.empty((k, d), dtype=np.float32)
    for b in range(B):  # restarts are independent: one at a time
        _copy2(means0[b], m)
        done = False
        for it in range(1, max_iter + 1):
            for i in range(k):
                Ma[i, 0] = np.float32(m[i, 0] * np.float32(-2.0))
                Ma[i, 1] = np.float32(m[i, 1] * np.float32(-2.0))
                Ma[i, 2] = np.float32(np.float32(m[i, 0] * m[i, 0]) + np.float32(m[i, 1] * m[i, 1]))
            sums.fill(0.0)
            if k == 2:  # x is nearer m0 iff s0 − s1 ≤ 0; S_1's sums: all minus S_0's
                g0 = np.float32(Ma[0, 0] - Ma[1, 0])
                g1 = np.float32(Ma[0, 1] - Ma[1, 1])
                g2 = np.float32(Ma[0, 2] - Ma[1, 2])
                for j in range(n):
                    if _dot3(g0, g1, g2, XaT[0, j], XaT[1, j], XaT[2, j]) <= 0.0:
                        for e in range(d + 1):
                            sums[0, e] = np.float32(sums[0, e] + Xa[j, e])
                for e in range(d + 1):
                    sums[1, e] = np.float32(xsum[e] - sums[0, e])
            else:
                for j in range(n):
                    x0, x1, x2 = XaT[0, j], XaT[1, j], XaT[2, j]
                    best = _dot3(Ma[0, 0], Ma[0, 1], Ma[0, 2], x0, x1, x2)
                    lab = 0
                    for i in range(1, k):
                        s = _dot3(Ma[i, 0], Ma[i, 1], Ma[i, 2], x0, x1, x2)
                        if s < best:  # a tie goes to the lowest index
                            best = s
                            lab = i
                    for e in range(d + 1):
                        sums[lab, e] = np.float32(sums[lab, e] + Xa[j, e])
            shift = np.float32(0.0)
            for i in range(k):
                if not sums[i, d] > 0.0:
                    return out, prev, n_iter, True
                q = np.float32(0.0)
                for e in range(d):
                    new[i, e] = np.float32(sums[i, e] / sums[i, d])
                    df = np.float32(new[i, e] - m[i, e])
                    q = np.float32(q + np.float32(df * df)) if e else np.float32(df * df)
                shift = np.float32(shift + q)
            if it == max_iter:
                _copy2(m, prev[b])
            if shift <= lim:
                _copy2(new, out[b])
                _copy2(m, prev[b])
                n_iter[b] = it
                done = True
                break
            _copy2(new, m)
        if not done:
            _copy2(m, out[b])
    return out, prev, n_iter, False
