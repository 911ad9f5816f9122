"""Compiled kernels (numba) of the EKF-SLAM steps that run once or twice per control period.

Imported only when the compiled kernels are on (:mod:`nao_teach.kernels`); the readable code
(``ekf_slam.py``, ``_ekf_fast.py``) is what runs by default. Each kernel does the same
arithmetic as the functions it names, in one compiled call, and is held to them by
``tests/unit/test_kernels_ekf.py``. The kernels trust their inputs (validated at the public
boundary, ``EKFSLAM``'s methods) and report a case they do not handle by a status, so that
the readable code handles it (and raises its own error message) instead.
"""

from __future__ import annotations

import math

import numpy as np

from nao_teach.kernels import njit

_TWO_PI = 2.0 * math.pi


@njit
def _wrap(a):  # pragma: no cover - compiled
    """:func:`nao_teach.geometry.wrap_angle_scalar` (Python's float ``%``, as numba's)."""
    w = (a + math.pi) % _TWO_PI - math.pi
    return -math.pi if w >= math.pi else w


@njit
def landmark_update(x, P, z0, z1, lj, R, fej, ldx, ldy, gate):  # pragma: no cover
    """One range-bearing measurement of the landmark at ``x[lj:lj+2]``: innovation, χ² gate
    and correction, x and P written in place.

    Mirrors ``_ekf_fast.sparse_innovation`` (ν, S and P Hᵀ from H's five columns), then
    ``_ekf_fast.chol2`` and the gate of ``EKFSLAM._update_valid`` (``d2 = |L⁻¹ν|²``), then
    ``_ekf_fast._correct`` for m = 2 in place (``x += U w``, θ wrapped, ``P −= U Uᵀ`` with
    ``U = P Hᵀ L⁻ᵀ``, exactly symmetric).

    Parameters
    ----------
    x : (n,) state, P : (n, n) covariance (C-contiguous), both changed in place on success
    z0, z1 : the measurement [m], [rad]
    lj : index of the landmark's x in the state
    R : (2, 2) measurement covariance
    fej, ldx, ldy : H at ``(dx, dy) = (ldx, ldy)`` (first-estimates Jacobian) when ``fej``
    gate : χ² bound of ``d2``; above it nothing is changed

    Returns
    -------
    status : 0 updated; 1 outside the gate; 2 degenerate (landmark on the robot, S not
        positive definite): the readable code raises
    d2 : the gate's Mahalanobis distance² (0 where status 2)
    nis : ``wᵀw`` as ``_correct`` computes it (0 unless status 0)
    """
    n = x.shape[0]
    xr, yr, th = x[0], x[1], x[2]
    dx, dy = x[lj] - xr, x[lj + 1] - yr
    q = dx * dx + dy * dy
    if q < 1e-18:
        return 2, 0.0, 0.0
    r = math.sqrt(q)
    nu0, nu1 = z0 - r, _wrap(z1 - math.atan2(dy, dx) + th)
    if fej:
        dx, dy = ldx, ldy
        q = dx * dx + dy * dy
        if q < 1e-18:
            return 2, 0.0, 0.0
        r = math.sqrt(q)
    a0, a1 = -dx / r, -dy / r  # range row
    b0, b1 = dy / q, -dx / q  # bearing row (and −1 on θ)
    PHt = np.empty((n, 2))
    for i in range(n):
        c0 = P[i, 0] - P[i, lj]
        c1 = P[i, 1] - P[i, lj + 1]
        PHt[i, 0] = a0 * c0 + a1 * c1
        PHt[i, 1] = b0 * c0 + b1 * c1 - P[i, 2]
    g00, g01 = PHt[0, 0] - PHt[lj, 0], PHt[0, 1] - PHt[lj, 1]
    g10, g11 = PHt[1, 0] - PHt[lj + 1, 0], PHt[1, 1] - PHt[lj + 1, 1]
    s00 = a0 * g00 + a1 * g10 + R[0, 0]
    s11 = b0 * g01 + b1 * g11 - PHt[2, 1] + R[1, 1]
    s01 = 0.5 * (a0 * g01 + a1 * g11 + b0 * g00 + b1 * g10 - PHt[2, 0]) + R[0, 1]
    # chol2
    if not (s00 > 0.0 and s00 * s11 - s01 * s01 > 0.0):
        return 2, 0.0, 0.0
    l11 = math.sqrt(s00)
    l21 = s01 / l11
    l22 = math.sqrt(s11 - l21 * l21)
    w0 = nu0 / l11
    w1 = (nu1 - l21 * w0) / l22
    d2 = w0 * w0 + w1 * w1
    if not d2 <= gate:
        return 1, d2, 0.0
    # _correct, m = 2: U = P Hᵀ L⁻ᵀ, w = L⁻¹ ν
    i11, i22 = 1.0 / l11, 1.0 / l22
    i21 = -l21 * i11 * i22
    v0, v1 = nu0 * i11, i21 * nu0 + i22 * nu1
    for i in range(n):  # PHt becomes U
        p0, p1 = PHt[i, 0], PHt[i, 1]
        u0 = p0 * i11
        u1 = p0 * i21 + p1 * i22
        PHt[i, 0], PHt[i, 1] = u0, u1
        x[i] += u0 * v0 + u1 * v1
    x[2] = _wrap(x[2])
    for i in range(n):
        u0, u1 = PHt[i, 0], PHt[i, 1]
        for j in range(i, n):
            d = u0 * PHt[j, 0] + u1 * PHt[j, 1]
            P[i, j] -= d
            if j != i:
                P[j, i] -= d
    return 0, d2, v0 * v0 + v1 * v1
