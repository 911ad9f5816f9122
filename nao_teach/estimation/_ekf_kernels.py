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

from nao_teach.estimation._ekf_fast import robot_block
from nao_teach.geometry import wrap_angle_scalar
from nao_teach.kernels import njit

#: the readable robot block of ``_ekf_fast.predict_inplace``, compiled (one source for both)
_robot_block = njit(robot_block)


#: :func:`nao_teach.geometry.wrap_angle_scalar`, compiled (one source for both)
_wrap = njit(wrap_angle_scalar)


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


@njit
def predict_inplace(P, c, s, f02, f12, Q):  # pragma: no cover - compiled
    """``_ekf_fast.predict_inplace``: ``P ← F P Fᵀ + F_u Q F_uᵀ`` in place (eq. 2; the map
    stays), ``F_x = I`` plus ``f02``, ``f12`` in column 2, ``F_u = rot(θ) ⊕ 1`` at the prior
    heading (``c, s = cos θ, sin θ``); Q (3, 3) read from its upper triangle."""
    n = P.shape[0]
    p00, p01, p02, p11, p12, p22 = P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2]
    q00, q01, q02, q11, q12, q22 = Q[0, 0], Q[0, 1], Q[0, 2], Q[1, 1], Q[1, 2], Q[2, 2]
    for j in range(3, n):  # (F P)[0] = P[0] + f02 P[2], then the transpose beyond the robot
        P[0, j] += f02 * P[2, j]
        P[1, j] += f12 * P[2, j]
        P[j, 0], P[j, 1] = P[0, j], P[1, j]
    n00, n01, n02, n11, n12, n22 = _robot_block(
        c, s, f02, f12, (p00, p01, p02, p11, p12, p22), (q00, q01, q02, q11, q12, q22)
    )
    P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2] = n00, n01, n02, n11, n12, n22
    P[1, 0], P[2, 0], P[2, 1] = n01, n02, n12


@njit
def extra_states_transform(P, c, s, B, o):  # pragma: no cover - compiled
    """The extra-states step of ``EKFSLAM._predict``: ``P ← T P Tᵀ`` with
    ``T = I + E_r (F_u B) E_bᵀ`` (the pose's dependence on the extra states ``b = x[3:o]``),
    then ``(P + Pᵀ) / 2``, in place; ``F_u = rot(θ) ⊕ 1`` (``c, s``), B (3, o − 3)."""
    n = P.shape[0]
    kb = o - 3
    Mb = np.empty((3, kb))
    for k in range(kb):  # rot @ B
        Mb[0, k] = c * B[0, k] - s * B[1, k]
        Mb[1, k] = s * B[0, k] + c * B[1, k]
        Mb[2, k] = B[2, k]
    for i in range(3):  # P[:3] += Mb @ P[b]
        for j in range(n):
            acc = 0.0
            for k in range(kb):
                acc += Mb[i, k] * P[3 + k, j]
            P[i, j] += acc
    for i in range(n):  # P[:, :3] += P[:, b] @ Mbᵀ (reads the columns b: not written here)
        for j in range(3):
            acc = 0.0
            for k in range(kb):
                acc += P[i, 3 + k] * Mb[j, k]
            P[i, j] += acc
    for i in range(n):
        for j in range(i + 1, n):
            v = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = v
            P[j, i] = v


@njit
def gate_all(x, P, R, o, z0, z1, fej, lpx, lpy, lin_m):  # pragma: no cover - compiled
    """``_ekf_fast.landmark_terms``' squared Mahalanobis distance of one measurement
    ``[z0, z1]`` to each of the L landmarks (L,) (inf where S is not positive definite), H at
    the first estimates (the propagated position ``lpx, lpy``, ``lin_m`` (L, 2)) when ``fej``."""
    L = (x.shape[0] - o) // 2
    out = np.empty(L)
    px, py, th = x[0], x[1], x[2]
    r00, r01, r11 = R[0, 0], R[0, 1], R[1, 1]
    Pxx, Pxy, Pxt, Pyy, Pyt, Ptt = P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2]
    if not fej:
        lpx, lpy = px, py
    for j in range(L):
        lj = o + 2 * j
        dx, dy = x[lj] - px, x[lj + 1] - py
        r_hat = math.sqrt(dx * dx + dy * dy)
        b_hat = math.atan2(dy, dx) - th
        if fej:
            dx, dy = lin_m[j, 0] - lpx, lin_m[j, 1] - lpy
        u, v, t = dx * dx, dy * dy, dx * dy
        q = u + v
        r = math.sqrt(q)
        cxx = Pxx - 2 * P[lj, 0] + P[lj, lj]
        cyy = Pyy - 2 * P[lj + 1, 1] + P[lj + 1, lj + 1]
        cxy = Pxy - P[lj + 1, 0] - P[lj, 1] + P[lj, lj + 1]
        cxt, cyt = Pxt - P[lj, 2], Pyt - P[lj + 1, 2]
        s00 = (u * cxx + 2 * t * cxy + v * cyy) / q + r00
        s11 = (v * cxx - 2 * t * cxy + u * cyy) / (q * q) - 2 * (dy * cxt - dx * cyt) / q
        s11 += Ptt + r11
        s01 = (dx * cxt + dy * cyt - (t * (cxx - cyy) + (v - u) * cxy) / q) / r + r01
        det = s00 * s11 - s01 * s01
        if not (s00 > 0.0 and det > 0.0):
            out[j] = math.inf
            continue
        w00, w01, w11 = s11 / det, -2.0 * s01 / det, s00 / det
        n0 = z0 - r_hat
        n1 = z1 - b_hat
        if not -math.pi <= n1 < math.pi:
            n1 = _wrap(n1)
        out[j] = n0 * (w00 * n0 + w01 * n1) + w11 * n1 * n1
    return out


@njit
def heading_update(x, P, nu, l11):  # pragma: no cover - compiled
    """The correction of ``EKFSLAM.update_heading`` (``H = e_θ``, ``S = l11²``) in place:
    ``U = P[:, 2] / l11``, ``x += U ν / l11`` (θ wrapped), ``P −= U Uᵀ`` (exactly symmetric)."""
    n = x.shape[0]
    U = np.empty(n)
    for i in range(n):
        U[i] = P[i, 2] / l11
    w = nu / l11
    for i in range(n):
        x[i] += U[i] * w
    x[2] = _wrap(x[2])
    for i in range(n):
        for j in range(n):
            P[i, j] -= U[i] * U[j]
