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
    (right), inf where none; one pass, no temporaries."""
    left = math.inf
    right = math.inf
    for i in range(p.shape[0]):
        x, y = p[i, 0], p[i, 1]
        a = math.atan2(y, x)
        if a > cover and a <= rear:
            left = min(left, math.hypot(x, y))
        if a < -cover and a >= -rear:  # (not elif: a negative cover makes both sides overlap)
            right = min(right, math.hypot(x, y))
    return left, right
