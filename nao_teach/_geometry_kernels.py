"""Compiled kernel of the laser ray cast (numba): :meth:`nao_teach.geometry.RayFan.cast_points`.

Imported only when the compiled kernels are on (:mod:`nao_teach.kernels`): the readable numpy
code of :mod:`nao_teach.geometry` is what students read and what runs by default; this does
the same arithmetic primitive by primitive in one compiled call, and is held to it by
``tests/unit/test_kernels_sense.py``.
"""

from __future__ import annotations

import math

import numpy as np

from nao_teach.kernels import njit

_TWO_PI = 2.0 * math.pi


@njit
def _search(a, v, right):  # pragma: no cover - compiled
    """``np.searchsorted(a, v, 'right' if right else 'left')`` (``a`` ascending; a NaN ``v``
    sorts last, as in numpy)."""
    lo, hi = 0, a.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if (not v < a[mid]) if right else (a[mid] < v or v != v):
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit
def cast_points(ext, dx, dy, max_range, points, m, radii):  # pragma: no cover - compiled
    """:meth:`nao_teach.geometry.RayFan.cast_points` in one compiled loop.

    Mirrors it (and its ``_arcs``): each primitive's arc ``[lo, hi]`` seen from the origin,
    widened by 1e-9, selects a run of the fan's angles over three turns ``ext`` (3n,) by two
    binary searches; each ray of the run is intersected (segments: ``t = cross(a, e) /
    cross(d, e)``; circles: ``t = d·c − sqrt((d·c)² − |c|² + r²)``); ``t > 1e-9`` counts, the
    nearest wins, on a tie the lowest primitive index; beyond ``max_range`` inf and -1.

    Parameters
    ----------
    ext : (3n,) the fan's angles repeated ``A − 2π, A, A + 2π`` [rad], ascending
    dx, dy : (n,) the rays' directions
    max_range : float [m]
    points : (2m + k, 2) segment starts, segment ends, circle centres, in the fan's frame [m]
    m : number of segments
    radii : (k,) circle radii [m]

    Returns
    -------
    ranges (n,) [m] (inf: no hit), hit (n,) int64 primitive index (-1: none)
    """
    n = dx.shape[0]
    best = np.full(n, np.inf)
    hit = np.full(n, -1, dtype=np.int64)
    eps = 1e-9
    m2 = 2 * m
    for p in range(m + radii.shape[0]):
        num = 0.0
        ex = 0.0
        ey = 0.0
        cx = 0.0
        cy = 0.0
        c2 = 0.0
        if p < m:
            ax, ay = points[p, 0], points[p, 1]
            bx, by = points[m + p, 0], points[m + p, 1]
            ap, aq = math.atan2(ay, ax), math.atan2(by, bx)
            lo_s, hi_s = (ap, aq) if ap <= aq else (aq, ap)
            if hi_s - lo_s > math.pi:
                lo, hi = hi_s - eps, lo_s + _TWO_PI + eps
            else:
                lo, hi = lo_s - eps, hi_s + eps
            ex, ey = bx - ax, by - ay
            num = ax * ey - ay * ex
        else:
            cx, cy = points[m2 + p - m, 0], points[m2 + p - m, 1]
            r = radii[p - m]
            d = math.hypot(cx, cy)
            half = math.asin(min(r / max(d, 1e-300), 1.0))
            ac = math.atan2(cy, cx)
            lo, hi = ac - half - eps, ac + half + eps
            c2 = d * d - r * r
        i0 = _search(ext, lo, False)
        i1 = _search(ext, hi, True)
        for e in range(i0, i1):
            i = e % n
            if p < m:
                den = dx[i] * ey - dy[i] * ex
                if den == 0.0:  # along the segment's line: never hit
                    continue
                t = num / den
            else:
                dcp = dx[i] * cx + dy[i] * cy
                t = dcp - math.sqrt(max(dcp * dcp - c2, 0.0))
            if t > 1e-9 and t < best[i]:  # strict: on a tie the lower index stays
                best[i] = t
                hit[i] = p
    for i in range(n):
        if not best[i] <= max_range:
            best[i] = np.inf
            hit[i] = -1
    return best, hit
