"""Compiled kernels (numba) of two small steps of :mod:`nao_teach.perception.fusion`.

``segments_are_the_clusters`` mirrors ``fusion._segments_are_the_clusters`` and
``polar_of_points`` the ranges and bearings of ``fusion._scan_of_points``: the same arithmetic
in one compiled call each, without numpy's per-call cost on a scan's few hundred points.
Imported only when the kernels are on (:mod:`nao_teach.kernels`); held to the readable code by
``tests/unit/test_kernels_perception.py``.
"""

from __future__ import annotations

import math

import numpy as np

from nao_teach.kernels import njit


@njit
def segments_are_the_clusters(pts, means, seg_of, margin):  # noqa: ANN001, ANN201
    """``fusion._segments_are_the_clusters``: True when every point of ``pts`` (N, 2) [m] is
    nearer its own segment's mean (``means`` (k, 2), ``seg_of`` (N,)) than any other, by
    ``margin`` [m²]."""
    k = means.shape[0]
    if k == 1:
        return True
    for i in range(pts.shape[0]):
        x, y = pts[i, 0], pts[i, 1]
        s = seg_of[i]
        dx, dy = x - means[s, 0], y - means[s, 1]
        own = dx * dx + dy * dy
        other = math.inf
        for j in range(k):
            if j != s:
                dx, dy = x - means[j, 0], y - means[j, 1]
                other = min(other, dx * dx + dy * dy)
        if not other > own + margin:
            return False
    return True


@njit
def polar_of_points(P):  # noqa: ANN001, ANN201
    """The ranges ``hypot`` and bearings ``arctan2`` (N,) of points ``P`` (N, 2) [m] and
    whether the bearings never decrease (``fusion._scan_of_points``' test)."""
    n = P.shape[0]
    ranges = np.empty(n)
    angles = np.empty(n)
    in_order = True
    for i in range(n):
        ranges[i] = math.hypot(P[i, 0], P[i, 1])
        angles[i] = math.atan2(P[i, 1], P[i, 0])
        if i and not angles[i] - angles[i - 1] >= 0.0:
            in_order = False
    return ranges, angles, in_order


@njit
def segment_means(pts, lengths):  # noqa: ANN001, ANN201
    """The means (k, 2) [m] of the consecutive runs of ``lengths`` (k,) points of ``pts``
    (N, 2): ``fusion._scan_objects``' ``g.sum(axis=0) / len(g)`` of each, the rows added one
    after the other as numpy does."""
    out = np.empty((lengths.shape[0], 2))
    a = 0
    for j in range(lengths.shape[0]):
        sx = 0.0
        sy = 0.0
        for i in range(a, a + lengths[j]):
            sx += pts[i, 0]
            sy += pts[i, 1]
        out[j, 0], out[j, 1] = sx / lengths[j], sy / lengths[j]
        a += lengths[j]
    return out
