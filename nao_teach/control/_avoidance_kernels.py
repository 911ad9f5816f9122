"""Compiled kernel (numba) of :func:`nao_teach.control.avoidance.side_ranges`.

Imported only when the compiled kernels are on (:mod:`nao_teach.kernels`); the readable numpy
function is what runs by default. Held to it by ``tests/unit/test_kernels_sense.py``.
"""

from __future__ import annotations

import math

from nao_teach.kernels import njit


@njit
def side_ranges(p, cover, rear):  # pragma: no cover - compiled
    """:func:`nao_teach.control.avoidance.side_ranges` of checked points ``p`` (N, 2) in R [m]:
    the least range with bearing in ``(cover, rear]`` (left) and in ``[-rear, -cover)``
    (right), inf where none; one pass, no temporaries.

    With ``0 < cover < rear < π`` (the sonar cones and the rear limit) a point's side is read
    from the signs of ``x − |y| cot(cover)`` and ``x − |y| cot(rear)`` (a bearing φ in (0, π)
    is beyond ψ iff ``x < y cot ψ``), and ``atan2`` is computed only within 1e-9 (relative) of
    an edge, where rounding could decide: the same answer as the bearing test for every point.
    """
    left = math.inf
    right = math.inf
    fast = 0.0 < cover < rear < math.pi
    cot_c = math.cos(cover) / math.sin(cover) if fast else 0.0
    cot_r = math.cos(rear) / math.sin(rear) if fast else 0.0
    for i in range(p.shape[0]):
        x, y = p[i, 0], p[i, 1]
        if fast:
            ay = abs(y)
            s1, s2 = x - ay * cot_c, x - ay * cot_r
            tol = 1e-9 * (abs(x) + ay)
            if not (abs(s1) <= tol or abs(s2) <= tol):  # clear of both edges (or NaN)
                if ay > 0.0 and s1 < 0.0 and s2 > 0.0:
                    if y > 0.0:
                        left = min(left, math.hypot(x, y))
                    else:
                        right = min(right, math.hypot(x, y))
                continue
        a = math.atan2(y, x)
        if a > cover and a <= rear:
            left = min(left, math.hypot(x, y))
        if a < -cover and a >= -rear:  # (not elif: a negative cover makes both sides overlap)
            right = min(right, math.hypot(x, y))
    return left, right
