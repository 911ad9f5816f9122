"""Compiled kernel (numba) of :func:`nao_teach.perception.fusion.known_radius_measurement`.

The readable code is in :mod:`nao_teach.perception.objects` (the Gauss–Newton centre of
``_known_radius_center``, the sandwich covariance of ``_center_cov``, the propagation to
range–bearing of ``_range_bearing_cov``) and :mod:`nao_teach.perception.fusion` (the noise
floor and the shape residual). This kernel does the same arithmetic in one call, with its sums
in order where numpy's dot products use BLAS (the numbers may differ in the last bits).
Imported only when the kernels are on (:mod:`nao_teach.kernels`); held to the readable code by
``tests/unit/test_kernels_perception.py``.
"""

from __future__ import annotations

import math

import numpy as np

from nao_teach.kernels import njit


@njit
def _py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``a`` unless ``b > a``."""
    return b if b > a else a


@njit
def _known_radius_center(p, radius, iterations):  # noqa: ANN001, ANN202
    """``objects._known_radius_center``: Gauss–Newton centre ``(cx, cy)`` [m] of (n, 2)."""
    n = p.shape[0]
    sx = 0.0
    sy = 0.0
    for i in range(n):  # p.sum(axis=0): the rows one after the other
        sx += p[i, 0]
        sy += p[i, 1]
    mx, my = sx / n, sy / n
    h = _py_max(math.hypot(mx, my), 1e-9)
    cx, cy = mx + radius * mx / h, my + radius * my / h
    for _ in range(iterations if n >= 2 else 0):
        a = b = d = gx = gy = 0.0
        for i in range(n):
            dx, dy = p[i, 0] - cx, p[i, 1] - cy
            dist = math.hypot(dx, dy)
            if not dist >= 1e-12:  # np.maximum(dist, 1e-12): NaN stays NaN
                dist = dist if math.isnan(dist) else 1e-12
            jx, jy = dx / dist, dy / dist
            res = dist - radius
            a += jx * jx
            b += jx * jy
            d += jy * jy
            gx += jx * res
            gy += jy * res
        det = a * d - b * b
        if abs(det) < 1e-18:
            break
        ux, uy = (d * gx - b * gy) / det, (a * gy - b * gx) / det
        cx, cy = cx + ux, cy + uy
        if ux * ux + uy * uy < 1e-16:
            break
    return cx, cy


@njit
def _center_cov(p, cx, cy, s_b):  # noqa: ANN001, ANN202
    """``objects._center_cov``: ``(ok, c00, c01, c11)`` [m²]; ``ok`` False where it gives None.
    The points with a distance to the centre or a range not above 1e-12 are left out."""
    a = b = d = wa = wb = wd = 0.0
    m = 0
    for i in range(p.shape[0]):
        x, y = p[i, 0], p[i, 1]
        dx, dy = x - cx, y - cy
        dist, rng = math.hypot(dx, dy), math.hypot(x, y)
        if not (dist > 1e-12 and rng > 1e-12):
            continue
        m += 1
        nx, ny = dx / dist, dy / dist
        cos_i = (nx * x + ny * y) / rng
        a += nx * nx
        b += nx * ny
        d += ny * ny
        w = s_b[i] * s_b[i] * cos_i**2
        wnx = w * nx
        wa += wnx * nx
        wb += wnx * ny
        wd += w * ny * ny
    det = a * d - b * b
    if m < 2 or det < 1e-12:
        return False, 0.0, 0.0, 0.0
    ia, ib, idd = d / det, -b / det, a / det
    ua, ub = ia * wa + ib * wb, ia * wb + ib * wd
    va, vb = ib * wa + idd * wb, ib * wb + idd * wd
    c00 = ua * ia + ub * ib
    c01 = 0.5 * ((ua * ib + ub * idd) + (va * ia + vb * ib))
    c11 = va * ib + vb * idd
    return True, c00, c01, c11


@njit
def _range_bearing_cov(x, y, sxx, sxy, syx, syy, sr_min, sr_rel, sigma_phi, R):  # noqa: ANN001, ANN202
    """``objects._range_bearing_cov`` into ``R`` (2, 2)."""
    r2 = _py_max(x * x + y * y, 1e-12)
    r = math.sqrt(r2)
    sr = _py_max(sr_min, sr_rel * r)
    j00, j01, j10, j11 = x / r, y / r, -y / r2, x / r2
    t00, t01 = j00 * sxx + j01 * syx, j00 * sxy + j01 * syy
    t10, t11 = j10 * sxx + j11 * syx, j10 * sxy + j11 * syy
    R[0, 0] = t00 * j00 + t01 * j01 + sr * sr
    R[0, 1] = t00 * j10 + t01 * j11
    R[1, 0] = t10 * j00 + t11 * j01
    R[1, 1] = t10 * j10 + t11 * j11 + sigma_phi**2


@njit
def known_radius_measurement(  # noqa: ANN201, PLR0913
    p,  # noqa: ANN001
    radius: float,
    sigma_min: float,
    sigma_rel: float,
    sr_min: float,
    sr_rel: float,
    sigma_phi: float,
    shape_residual: bool,
    iterations: int,
):
    """``fusion.known_radius_measurement`` of checked points ``p`` (n >= 1, 2) float64 [m]:
    ``(z (2,), R (2, 2))``. ``sigma_min, sigma_rel``: ``LaserSettings.laser_sigma``;
    ``sr_min, sr_rel, sigma_phi``: the noise floor of its ``objects``; ``shape_residual``:
    ``shape_residual_in_r``."""
    n = p.shape[0]
    cx, cy = _known_radius_center(p, radius, iterations)
    s_b = np.empty(n)
    ss = 0.0  # Σ res², Σ s_b² and max s_b (NaN if any, as numpy's max)
    sb2 = 0.0
    sb_max = -math.inf
    for i in range(n):
        x, y = p[i, 0], p[i, 1]
        res = math.hypot(x - cx, y - cy) - radius
        ss += res * res
        t = sigma_rel * math.hypot(x, y)
        s = t if (t > sigma_min or math.isnan(t)) else sigma_min  # np.maximum: NaN stays
        s_b[i] = s
        sb2 += s * s
        if not math.isnan(sb_max) and (s > sb_max or math.isnan(s)):
            sb_max = s
    rms = math.sqrt(ss / n)
    r = math.hypot(cx, cy)
    z = np.empty(2)
    z[0], z[1] = r, math.atan2(cy, cx)
    ok, c00, c01, c11 = _center_cov(p, cx, cy, s_b)
    if not (ok and math.isfinite(c00) and math.isfinite(c01) and math.isfinite(c11)):
        v = radius**2 + sb_max**2  # one point: the spread of a beam around the rim
        c00, c01, c11 = v, 0.0, v
    R = np.empty((2, 2))
    _range_bearing_cov(cx, cy, c00, c01, c01, c11, sr_min, sr_rel, sigma_phi, R)
    if shape_residual and n > 2:
        excess2 = _py_max(0.0, rms**2 - sb2 / n * (n - 2) / n)
        R[0, 0] += 4.0 * excess2
        R[1, 1] += 4.0 * excess2 / _py_max(r, 1e-3) ** 2
    return z, R


#: ``objects._object_from_points``' methods, by the code :func:`object_fit` returns
METHODS = ("centroid", "circle", "known_radius")


@njit
def _kasa_centred(p, mx, my):  # noqa: ANN001, ANN202
    """``objects._kasa_centred`` of ``p − (mx, my)``: ``(ok, cx, cy, ρ, rms)``, the centre
    relative to the mean; ``ok`` False where it raises (collinear or degenerate)."""
    n = p.shape[0]
    sxx = sxy = syy = bx = by = sz = 0.0
    for i in range(n):
        x, y = p[i, 0] - mx, p[i, 1] - my
        z = x * x + y * y
        sxx += x * x
        sxy += x * y
        syy += y * y
        bx += x * z
        by += y * z
        sz += z
    det = sxx * syy - sxy * sxy
    if not det > 1e-12 * _py_max(sxx * syy, 1e-300):
        return False, 0.0, 0.0, 0.0, 0.0
    bx, by = bx / 2.0, by / 2.0
    cx, cy = (syy * bx - sxy * by) / det, (sxx * by - sxy * bx) / det
    r2 = sz / n + (cx * cx + cy * cy)
    if not math.isfinite(r2) or r2 <= 0:
        return False, 0.0, 0.0, 0.0, 0.0
    rho = math.sqrt(r2)
    ee = 0.0
    for i in range(n):
        dx, dy = (p[i, 0] - mx) - cx, (p[i, 1] - my) - cy
        e = math.sqrt(dx * dx + dy * dy) - rho
        ee += e * e
    return True, cx, cy, rho, math.sqrt(ee / n)


@njit
def object_fit(  # noqa: ANN201, PLR0913
    p,  # noqa: ANN001
    radius: float,
    mx: float,
    my: float,
    min_points_circle: int,
    min_radius: float,
    max_radius: float,
    max_fit_rms: float,
    sr_min: float,
    sr_rel: float,
    sigma_phi: float,
    want_span: bool,
):
    """``objects._object_from_points``' numbers for checked points ``p`` (n >= 1, 2, finite) with
    their centroid ``(mx, my)`` [m] and a known ``radius`` (NaN: none): ``(R (2, 2), cx, cy,
    ρ (NaN: none), method code (:data:`METHODS`), least and largest bearing of the points
    [rad] (when ``want_span``, else 0))``."""
    n = p.shape[0]
    cx, cy, rho, method = mx, my, math.nan, 0
    if not math.isnan(radius):
        cx, cy = _known_radius_center(p, radius, 8)
        rho, method = radius, 2
    elif n >= min_points_circle:
        ok, kx, ky, r, rms = _kasa_centred(p, mx, my)
        kx, ky = kx + mx, ky + my
        if (
            ok
            and min_radius <= r <= max_radius
            and rms <= max_fit_rms
            and math.hypot(kx, ky) > math.hypot(mx, my)
        ):
            cx, cy, rho, method = kx, ky, r, 1
    R = np.empty((2, 2))
    if n >= 2:  # the spread of the points over n: (qᵀq / (n − 1)) / n
        sxx = sxy = syy = 0.0
        for i in range(n):
            x, y = p[i, 0] - mx, p[i, 1] - my
            sxx += x * x
            sxy += x * y
            syy += y * y
        m = n - 1
        sxx, sxy, syy = sxx / m / n, sxy / m / n, syy / m / n
        _range_bearing_cov(cx, cy, sxx, sxy, sxy, syy, sr_min, sr_rel, sigma_phi, R)
    else:
        _range_bearing_cov(cx, cy, 0.0, 0.0, 0.0, 0.0, sr_min, sr_rel, sigma_phi, R)
    lo = hi = 0.0
    if want_span:  # the least and largest arctan2 of the (finite) points
        lo, hi = math.inf, -math.inf
        for i in range(n):
            a = math.atan2(p[i, 1], p[i, 0])
            lo, hi = min(lo, a), max(hi, a)
    return R, cx, cy, rho, method, lo, hi
