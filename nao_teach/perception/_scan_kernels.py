"""Compiled kernel (numba) of :func:`nao_teach.perception.scan._wall_directions`.

The readable code is in :mod:`nao_teach.perception.scan`: the straightness test
(``_tls_line``), the end trim (``_straight_wall``), the corner split (:func:`split_at_corners`)
and σ. This kernel does the same arithmetic for a whole scan's segment list in one call; only
the sums run in another order than numpy's (``c.T @ c`` is BLAS), so the numbers may differ in
the last bits. Imported only when the kernels are on (:mod:`nao_teach.kernels`); held to the
readable code by ``tests/unit/test_kernels_perception.py``.
"""

from __future__ import annotations

import math

import numpy as np

from nao_teach.kernels import njit

#: fewest points of a wall (``scan.wall_directions``) and of a corner-split piece
_MIN_WALL_POINTS = 15


@njit
def _py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``a`` unless ``b > a`` (so ``max(nan, 0.0)`` is nan)."""
    return b if b > a else a


@njit
def _select(w, k):  # noqa: ANN001, ANN202
    """The k-th smallest of ``w`` (1-D, no NaN), by Hoare's selection in place: afterwards
    ``w[:k]`` holds the k smallest (np.partition's numbers, without its compile time)."""
    lo, hi = 0, w.shape[0] - 1
    while lo < hi:
        pivot = w[(lo + hi) // 2]
        i, j = lo, hi
        while i <= j:
            while w[i] < pivot:
                i += 1
            while w[j] > pivot:
                j -= 1
            if i <= j:
                w[i], w[j] = w[j], w[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            break  # w[j + 1:i] all equal the pivot, k among them
    return w[k]


@njit
def _median(v):  # noqa: ANN001, ANN202
    """``scan._median`` (``np.median``) of a 1-D array (n >= 1): NaN if any NaN."""
    n = v.shape[0]
    for i in range(n):
        if math.isnan(v[i]):
            return math.nan
    k = n // 2
    w = v.copy()
    mid = _select(w, k)
    if n % 2:
        return mid
    below = w[0]  # the (k − 1)-th smallest: the largest of the k smallest
    for i in range(1, k):
        if w[i] > below:
            below = w[i]
    return (below + mid) / 2


@njit
def _tls_line(P, a, b, out_c):  # noqa: ANN001, ANN202
    """``scan._tls_line`` of ``P[a:b]``: ``(ok, direction, λ₀, λ₁)``; the centred points go
    to ``out_c[:b - a]``. ``ok`` False where ``_tls_line`` returns None (not straight)."""
    n = b - a
    sx = 0.0
    sy = 0.0
    for i in range(a, b):  # p.sum(axis=0): the rows added one after the other
        sx += P[i, 0]
        sy += P[i, 1]
    mx = sx / n
    my = sy / n
    sa = 0.0
    sb = 0.0
    sd = 0.0
    for i in range(n):
        x = P[a + i, 0] - mx
        y = P[a + i, 1] - my
        out_c[i, 0] = x
        out_c[i, 1] = y
        sa += x * x
        sb += x * y
        sd += y * y
    sa, sb, sd = sa / n, sb / n, sd / n
    half = math.hypot(0.5 * (sa - sd), sb)
    w0 = _py_max(0.5 * (sa + sd) - half, 0.0)
    if math.sqrt(w0) > 0.01:
        return False, 0.0, 0.0, 0.0
    return True, 0.5 * math.atan2(2.0 * sb, sa - sd), w0, 0.5 * (sa + sd) + half


@njit
def _straight_wall(P, a, b, length, c, dist, out, k):  # noqa: ANN001, ANN202
    """``scan._straight_wall`` of ``P[a:b]``: writes ``[angle mod π, length, σ]`` to
    ``out[k]`` and returns True when the points are straight (scratch ``c``, ``dist``)."""
    ok, ang, w0, w1 = _tls_line(P, a, b, c)
    if not ok:
        return False
    n = b - a
    s, co = -math.sin(ang), math.cos(ang)
    for i in range(n):
        dist[i] = abs(c[i, 0] * s + c[i, 1] * co)
    thr = 3.0 * 1.4826 * _median(dist[:n])
    if not (dist[0] <= thr and dist[n - 1] <= thr):  # else both ends are on the line
        i0 = 0  # np.argmax(on): the first point on the line (0 if none)
        for i in range(n):
            if dist[i] <= thr:
                i0 = i
                break
        i1 = n  # n − np.argmax(on[::-1]): after the last point on the line (n if none)
        for i in range(n - 1, -1, -1):
            if dist[i] <= thr:
                i1 = i + 1
                break
        if i0 > n // 4 or n - i1 > n // 4 or i1 - i0 < _MIN_WALL_POINTS:
            return False
        ok, ang, w0, w1 = _tls_line(P, a + i0, a + i1, c)
        if not ok:
            return False
        n = i1 - i0
    out[k, 0] = (ang + math.pi / 2) % math.pi - math.pi / 2
    out[k, 1] = length
    out[k, 2] = math.sqrt(w0 / ((n - 2) * w1))
    return True


@njit
def _split_at_corners(P, a0, b0, tol, min_points, max_depth, pieces):  # noqa: ANN001, ANN202
    """``scan.split_at_corners(P[a0:b0])`` as absolute bounds in ``pieces`` (m, 2), sorted;
    returns m. The same stack, popped in the same order."""
    cap = 4 * (max_depth + 2)
    st_a = np.empty(cap, np.int64)
    st_b = np.empty(cap, np.int64)
    st_d = np.empty(cap, np.int64)
    st_a[0], st_b[0], st_d[0] = a0, b0, 0
    top = 1
    m = 0
    while top:
        top -= 1
        a, b, depth = st_a[top], st_b[top], st_d[top]
        if b - a < min_points:
            continue
        x0, y0 = P[a, 0], P[a, 1]
        dx, dy = P[b - 1, 0] - x0, P[b - 1, 1] - y0
        chord = math.hypot(dx, dy)
        if chord == 0.0:
            continue
        best = abs((P[a, 0] - x0) * dy - (P[a, 1] - y0) * dx)
        i = 0
        for j in range(1, b - a):  # np.argmax: the first largest, or the first NaN
            d = abs((P[a + j, 0] - x0) * dy - (P[a + j, 1] - y0) * dx)
            if d > best or (math.isnan(d) and not math.isnan(best)):
                best, i = d, j
        if depth < max_depth and best > tol * chord and 0 < i < b - a - 1:
            st_a[top], st_b[top], st_d[top] = a + i, b, depth + 1
            st_a[top + 1], st_b[top + 1], st_d[top + 1] = a, a + i + 1, depth + 1
            top += 2
        else:
            pieces[m, 0], pieces[m, 1] = a, b
            m += 1
    for i in range(1, m):  # sorted(): by start (two pieces never share one)
        j = i
        while j > 0 and pieces[j - 1, 0] > pieces[j, 0]:
            t0, t1 = pieces[j, 0], pieces[j, 1]
            pieces[j, 0], pieces[j, 1] = pieces[j - 1, 0], pieces[j - 1, 1]
            pieces[j - 1, 0], pieces[j - 1, 1] = t0, t1
            j -= 1
    return m


@njit
def wall_directions(P, bounds, min_length):  # noqa: ANN001, ANN201
    """``scan._wall_directions(P, bounds, ends, min_length)``: (K, 3) rows ``[angle mod π,
    length, σ]`` of the straight wall pieces of the segments ``P[a:b]``.

    Parameters
    ----------
    P : (N, 2) float64 C-contiguous scan points in R [m]
    bounds : (S, 2) int64 ``[start, stop)`` of each segment
    min_length : shortest wall piece [m]
    """
    n_max = 0
    for s in range(bounds.shape[0]):
        n_max = max(n_max, bounds[s, 1] - bounds[s, 0])
    c = np.empty((n_max, 2))
    dist = np.empty(n_max)
    pieces = np.empty((16, 2), np.int64)
    out = np.empty((4 * bounds.shape[0], 3))  # a segment gives at most 4 pieces
    k = 0
    for s in range(bounds.shape[0]):
        a, b = bounds[s, 0], bounds[s, 1]
        if b - a < _MIN_WALL_POINTS:
            continue
        length = math.hypot(P[b - 1, 0] - P[a, 0], P[b - 1, 1] - P[a, 1])
        if length < min_length:
            continue
        if _straight_wall(P, a, b, length, c, dist, out, k):
            k += 1
            continue
        m = _split_at_corners(P, a, b, 0.05, _MIN_WALL_POINTS, 2, pieces)
        if m == 1 and pieces[0, 0] == a and pieces[0, 1] == b:
            continue  # no corner: the segment itself, already found not straight
        for i in range(m):
            pa, pb = pieces[i, 0], pieces[i, 1]
            piece = math.hypot(P[pb - 1, 0] - P[pa, 0], P[pb - 1, 1] - P[pa, 1])
            if not piece < min_length and _straight_wall(P, pa, pb, piece, c, dist, out, k):
                k += 1
    return out[:k].copy()


@njit
def breakpoints(P, ranges, angles, incidence_deg, sigma_r, max_gap_steps, urg_step):  # noqa: ANN001, ANN201, PLR0913
    """``scan.breakpoints``: (max(N − 1, 0),) bool, True where beams i and i + 1 belong to
    different objects (points ``P`` (N, 2) [m], their ``ranges`` and ``angles`` (N,), sorted
    by angle, and the :class:`~nao_teach.perception.scan.SegmentConfig` as floats)."""
    n = P.shape[0]
    if n < 2:
        return np.zeros(0, np.bool_)
    dphi = np.empty(n - 1)
    least = math.inf
    for i in range(n - 1):
        dphi[i] = angles[i + 1] - angles[i]
        if dphi[i] < least:  # (with a NaN Δφ, the median's test below is taken either way)
            least = dphi[i]
    # the step of the gap test: the least Δφ when no Δφ exceeds max_gap_steps × it (then
    # none exceeds it × the median either), else the median Δφ (URG_STEP if not positive)
    step = least
    if not (n > 2 and least > 0.0 and np.all(dphi <= max_gap_steps * least)):
        step = _median(dphi) if n > 2 else dphi[0]
        step = step if step > 0 else urg_step
    lam = math.radians(incidence_deg)
    floor = 3.0 * sigma_r
    # every Δφ >= 0: D_max >= 3σ_r, so only the pairs further apart than that can break
    # (found by the squared gap, with scan.breakpoints' margin)
    near2 = (0.999 * floor) ** 2 if least >= 0.0 else -1.0
    out = np.empty(n - 1, np.bool_)
    for i in range(n - 1):
        out[i] = dphi[i] > max_gap_steps * step
        gx, gy = P[i + 1, 0] - P[i, 0], P[i + 1, 1] - P[i, 1]
        if out[i] or not gx * gx + gy * gy > near2:
            continue
        gap = math.hypot(gx, gy)
        d = dphi[i] if not dphi[i] > 0.5 * lam else 0.5 * lam  # np.minimum: NaN stays
        d_max = ranges[i] * math.sin(d) / math.sin(lam - d) + floor
        out[i] = gap > d_max
    return out


@njit
def segment_bounds(P, ranges, angles, incidence_deg, sigma_r, max_gap_steps, urg_step, min_points):  # noqa: ANN001, ANN201, PLR0913
    """``scan._segment_bounds``: (S, 2) int64 ``[start, stop)`` of the segments between
    :func:`breakpoints` with at least ``min_points`` points."""
    n = P.shape[0]
    cut = breakpoints(P, ranges, angles, incidence_deg, sigma_r, max_gap_steps, urg_step)
    out = np.empty((n, 2), np.int64)
    k = 0
    a = 0
    for i in range(n):
        if i == n - 1 or cut[i]:
            if i + 1 - a >= min_points:
                out[k, 0], out[k, 1] = a, i + 1
                k += 1
            a = i + 1
    return out[:k].copy()
