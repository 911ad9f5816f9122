"""A cluster of laser points → one object: centre, range, bearing and their covariance in R.

The points of a round object (a landmark post, a bin) lie on the arc the laser sees, the half
facing the robot, so their centroid is *in front of* the object's centre. With beams evenly
spread in bearing, a small circle of radius ρ far away is hit evenly across its width, and the
centroid sits ``ρ·π/4 ≈ 0.79 ρ`` closer to the robot than the centre (:func:`arc_centroid_bias`)
— 4.7 cm for the paper's 6 cm landmarks, as much as the laser's whole noise budget. The centre is
therefore fitted: a circle of known radius when it is known (landmarks), else Kåsa's algebraic
circle fit when the arc supports it, else the centroid (flat faces). Pure numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import kernels
from .scan import URG_STEP

__all__ = [
    "LaserObject",
    "ObjectConfig",
    "arc_centroid_bias",
    "fit_circle_kasa",
    "fit_circle_known_radius",
    "known_radius_center_cov",
    "range_bearing_cov",
    "object_from_points",
    "objects_from_clusters",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LaserObject:
    """One object seen by the laser, in the robot frame R.

    Attributes
    ----------
    center : (2,) estimated centre in R [m]
    range, bearing : of the centre [m], [rad] (bearing positive left)
    cov : (2, 2) covariance of ``[range, bearing]`` [m², m·rad, rad²]
    radius : fitted or known radius [m], None when the centre is the centroid
    width : angle the points span, seen from the robot [rad] (one beam step added)
    n_points : number of laser points
    method : ``"known_radius"``, ``"circle"`` or ``"centroid"``
    points : (n, 2) the points [m]
    """

    center: Array
    range: float
    bearing: float
    cov: Array
    radius: float | None
    width: float
    n_points: int
    method: str
    points: Array

    @property
    def z(self) -> Array:
        """``[range, bearing]`` (2,) — the measurement an EKF update takes."""
        return np.array([self.range, self.bearing])


@dataclass(frozen=True)
class ObjectConfig:
    """Settings of object extraction.

    Attributes
    ----------
    sigma_r_min : range noise floor [m] (URG-04LX: ±10 mm below 1 m) ...
    sigma_r_rel : ... and 1 % of the range beyond
    sigma_phi : bearing noise floor [rad] (one beam step, 2π/1024)
    min_radius, max_radius : a free circle fit is kept only with a radius in this range [m]
    min_points_circle : fewest points for a free circle fit
    max_fit_rms : a fit whose residual rms exceeds this [m] is rejected
    """

    sigma_r_min: float = 0.01
    sigma_r_rel: float = 0.01
    sigma_phi: float = URG_STEP
    min_radius: float = 0.02
    max_radius: float = 0.3
    min_points_circle: int = 6
    max_fit_rms: float = 0.015


def arc_centroid_bias(radius: float, distance: float, n: int = 2001) -> float:
    """How much closer to the robot the centroid of a circle's laser points is than its centre.

    Beams evenly spaced in bearing from the origin hit a circle of ``radius`` ρ whose centre is
    at ``distance`` d; the hit points' centroid lies ``bias`` metres nearer along the line of
    sight. Far away (d ≫ ρ) hits are even across the circle's width and ``bias → ρ π / 4``.

    Returns
    -------
    float, bias [m] (> 0).
    """
    if not (0 < radius < distance):
        raise ValueError(f"arc_centroid_bias: need 0 < radius < distance, got {radius}, {distance}")
    half = np.arcsin(radius / distance)
    phi = np.linspace(-half, half, n)[1:-1]
    # beam along (cos φ, sin φ) meets |p − (d, 0)| = ρ first at t = d cos φ − sqrt(ρ² − d² sin² φ)
    t = distance * np.cos(phi) - np.sqrt(radius**2 - (distance * np.sin(phi)) ** 2)
    pts = t[:, None] * np.c_[np.cos(phi), np.sin(phi)]
    return float(distance - pts[:, 0].mean())


def fit_circle_kasa(points: ArrayLike) -> tuple[Array, float, float]:
    """Kåsa's algebraic circle fit (1976): least squares on ``x² + y² = 2ax + 2by + c``.

    Linear, so fast and without a start point; slightly biased toward small radii on short noisy
    arcs (hence the plausibility checks in :func:`object_from_points`).

    Returns
    -------
    center (2,) [m], radius [m], rms geometric residual [m].

    Raises
    ------
    ValueError
        Fewer than 3 points, or points on a line (no circle).
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[0] < 3:
        raise ValueError(f"fit_circle_kasa: need at least 3 points (n, 2), got {p.shape}")
    return _kasa(p, p.mean(axis=0))


def _kasa(p: Array, mu: Array) -> tuple[Array, float, float]:
    """:func:`fit_circle_kasa` of valid points ``p`` (n >= 3, 2) with their mean ``mu`` (2,)."""
    cx, cy, rho, rms = _kasa_centred(p - mu)  # centred: better conditioned
    return np.array([cx, cy]) + mu, rho, rms


def _kasa_centred(q: Array) -> tuple[float, float, float, float]:
    """Kåsa's fit of centred points ``q`` (n >= 3, 2): centre ``(cx, cy)`` relative to their
    mean [m], radius [m], rms geometric residual [m]."""
    # Normal equations of min ‖[2q 1] s − ‖q‖²‖ (3 × 3, solved directly: fast on small sets).
    x, y = q[:, 0], q[:, 1]
    qq = q * q
    z = qq[:, 0] + qq[:, 1]  # x² + y², squared in one call
    n = float(q.shape[0])
    sxx, sxy, syy = float(x @ x), float(x @ y), float(y @ y)
    # centred data: Σx = Σy = 0, so the system splits into a 2 × 2 for the centre and c = mean z
    det = sxx * syy - sxy * sxy
    if not det > 1e-12 * max(sxx * syy, 1e-300):
        raise ValueError("fit_circle_kasa: points are collinear, no circle")
    bx, by = float(x @ z) / 2.0, float(y @ z) / 2.0
    cx, cy = (syy * bx - sxy * by) / det, (sxx * by - sxy * bx) / det
    r2 = float(z.sum()) / n + (cx * cx + cy * cy)
    if not math.isfinite(r2) or r2 <= 0:
        raise ValueError("fit_circle_kasa: degenerate fit")
    rho = math.sqrt(r2)
    d = q - (cx, cy)
    np.multiply(d, d, out=d)  # (x − cx)², (y − cy)² in one call each step
    e = np.sqrt(d[:, 0] + d[:, 1]) - rho
    rms = math.sqrt(float(e @ e) / n)
    return cx, cy, rho, rms


def fit_circle_known_radius(
    points: ArrayLike, radius: float, iterations: int = 8
) -> tuple[Array, float]:
    """Centre of a circle of known ``radius`` through the points, seen from the origin.

    Gauss–Newton on ``Σ (‖p_i − c‖ − ρ)²`` from the centroid pushed ρ away from the robot (the
    centre is behind the visible arc).

    Returns
    -------
    center (2,) [m], rms residual [m].
    """
    p = np.asarray(points, dtype=float)
    XY = _known_radius_points(p, radius)
    cx, cy = _known_radius_center(p, XY, radius, iterations)
    res = np.hypot(XY[0] - cx, XY[1] - cy) - radius
    return np.array([cx, cy]), math.sqrt(float(res @ res) / p.shape[0])


def _known_radius_points(p: Array, radius: float) -> Array:
    """The checks of :func:`fit_circle_known_radius`; returns the points as rows (2, n)."""
    if p.ndim != 2 or p.shape[0] < 1:
        raise ValueError(f"fit_circle_known_radius: need (n, 2) points, got {p.shape}")
    if not radius > 0:
        raise ValueError(f"fit_circle_known_radius: radius must be > 0, got {radius}")
    return np.ascontiguousarray(p.T)


def _known_radius_center(
    p: Array, XY: Array, radius: float, iterations: int
) -> tuple[float, float]:
    """Gauss–Newton of :func:`fit_circle_known_radius` on checked points ``p`` (n, 2), also
    given as rows ``XY`` (2, n): the centre ``(cx, cy)`` [m]."""
    n = p.shape[0]
    mx, my = (p.sum(axis=0) / n).tolist()  # .mean's value without its call overhead
    # the centroid pushed radius away from the robot: m + radius m / max(‖m‖, 1e-9), in floats
    h = max(float(np.hypot(mx, my)), 1e-9)
    cx, cy = mx + radius * mx / h, my + radius * my / h
    # The 2 × 2 normal equations JᵀJ s = −Jᵀres in closed form (J rows: −(p_i − c)/‖p_i − c‖):
    # numpy's det/solve cost more in call overhead than the arithmetic of a few beams. The
    # iteration works on one (3, n) block [Jx; Jy; res] so that one product gives JᵀJ and
    # Jᵀres together (per-call overhead, not arithmetic, is the cost at a few beams).
    JR = np.empty((3, n))
    D = np.empty((2, n))
    C = np.empty((2, 1))  # the centre as a column (set in place: no array built per round)
    # the views each round works on, made once (a view costs as much as a small ufunc call),
    # and its two constants as 0-d float64 arrays (a Python float is converted at every call)
    dist, J, JRT, D0, D1 = JR[2], JR[:2], JR.T, D[0], D[1]
    tiny, rho = np.array(1e-12), np.array(float(radius))
    for _ in range(iterations if n >= 2 else 0):
        C[0, 0], C[1, 0] = cx, cy
        np.subtract(XY, C, out=D)
        np.hypot(D0, D1, out=dist)
        np.maximum(dist, tiny, out=dist)
        np.divide(D, dist, out=J)  # −J: the sign cancels in JᵀJ and in s
        np.subtract(dist, rho, out=dist)  # JR[2] is now the residual
        (a, b, gx), (_, d, gy) = (J @ JRT).tolist()
        det = a * d - b * b
        if abs(det) < 1e-18:
            break  # one point or all on one ray: keep the start
        sx, sy = (d * gx - b * gy) / det, (a * gy - b * gx) / det
        cx, cy = cx + sx, cy + sy
        if sx * sx + sy * sy < 1e-16:
            break
    return cx, cy


def known_radius_center_cov(points: ArrayLike, center: ArrayLike, sigma_r: ArrayLike) -> Array:
    """Covariance (2, 2) [m²] of the known-radius centre fit from the beams' range noise.

    The least-squares fit of :func:`fit_circle_known_radius` minimises ``Σ (‖p_i − c‖ − ρ)²``;
    its Jacobian rows are ``−n_iᵀ``, with ``n_i`` the outward normal of the circle at point i.
    A beam's range error ``ε_i`` (std ``σ_i``, along its ray ``u_i``) moves its residual by
    ``(n_i·u_i) ε_i``, so the first-order (sandwich) covariance is::

        A = Σ n_i n_iᵀ,   W = Σ σ_i² (n_i·u_i)² n_i n_iᵀ,   cov(c) = A⁻¹ W A⁻¹

    The spread of the points over n (the standard error of a mean) would instead read the
    arc's own extent as noise: for a 6 cm landmark at 1–2 m it overstates the centre's
    variance several times over (tested against a Monte Carlo of noisy fits).

    Parameters
    ----------
    points : (n, 2) laser points in R [m]; center : (2,) the fitted centre [m]
    sigma_r : range noise std of each beam [m], a scalar or (n,)

    Returns
    -------
    (2, 2) covariance in R; ``inf`` on the diagonal when the points cannot fix the centre
    (fewer than two distinct normals).
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    cx, cy = (float(v) for v in np.asarray(center, dtype=float))
    x, y = p[:, 0], p[:, 1]
    dx, dy = x - cx, y - cy
    s2 = np.broadcast_to(np.asarray(sigma_r, dtype=float) ** 2, (p.shape[0],))
    cov = _center_cov(x, y, dx, dy, np.hypot(dx, dy), np.hypot(x, y), s2)
    if cov is None:
        return np.diag([np.inf, np.inf])
    c00, c01, c11 = cov
    return np.array([[c00, c01], [c01, c11]])


def _center_cov(
    x: Array, y: Array, dx: Array, dy: Array, dist: Array, rng: Array, s2: Array
) -> tuple[float, float, float] | None:
    """:func:`known_radius_center_cov` as its entries ``(c00, c01, c11)`` [m²], from the points
    ``x, y`` (n,), their offsets ``dx, dy`` from the centre and ``dist`` to it, their ranges
    ``rng`` and the beams' variances ``s2`` (n,); None when the centre is not fixed."""
    if dist.size and not (dist.min() > 1e-12 and rng.min() > 1e-12):
        ok = (dist > 1e-12) & (rng > 1e-12)
        x, y, dx, dy, dist, rng, s2 = x[ok], y[ok], dx[ok], dy[ok], dist[ok], rng[ok], s2[ok]
    nx, ny = dx / dist, dy / dist
    cos_i = (nx * x + ny * y) / rng
    # A = Σ n nᵀ and W = Σ w n nᵀ as their three distinct entries (2 × 2 in closed form)
    a, b, d = float(nx @ nx), float(nx @ ny), float(ny @ ny)
    det = a * d - b * b
    if nx.shape[0] < 2 or det < 1e-12:
        return None
    w = s2 * cos_i**2
    wnx = w * nx
    wa, wb, wd = float(wnx @ nx), float(wnx @ ny), float((w * ny) @ ny)
    # A⁻¹ = [[d, −b], [−b, a]] / det;  cov = A⁻¹ W A⁻¹ (symmetric by construction)
    ia, ib, idd = d / det, -b / det, a / det
    ua, ub = ia * wa + ib * wb, ia * wb + ib * wd  # first row of A⁻¹ W
    va, vb = ib * wa + idd * wb, ib * wb + idd * wd  # second row
    c00 = ua * ia + ub * ib
    c01 = 0.5 * ((ua * ib + ub * idd) + (va * ia + vb * ib))
    c11 = va * ib + vb * idd
    return c00, c01, c11


def range_bearing_cov(center: ArrayLike, cov_xy: ArrayLike, cfg: ObjectConfig) -> Array:
    """Covariance (2, 2) of ``[range, bearing]`` of a centre with Cartesian covariance ``cov_xy``.

    First-order propagation ``J Σ Jᵀ`` with ``J = ∂(r, φ)/∂(x, y)``, plus the sensor's noise
    floor ``diag(σ_r², σ_φ²)`` — the spread of a few points can be tiny, the laser is not.
    """
    x, y = (float(v) for v in np.asarray(center, dtype=float))
    (sxx, sxy), (syx, syy) = np.asarray(cov_xy, dtype=float).tolist()
    return _range_bearing_cov(x, y, sxx, sxy, syx, syy, cfg)


def _range_bearing_cov(
    x: float, y: float, sxx: float, sxy: float, syx: float, syy: float, cfg: ObjectConfig
) -> Array:
    """:func:`range_bearing_cov` of a centre ``(x, y)`` and ``cov_xy = [[sxx, sxy], [syx, syy]]``
    given as floats (the hot path's objects: no arrays to unpack)."""
    r2 = max(x * x + y * y, 1e-12)
    r = math.sqrt(r2)
    sr = max(cfg.sigma_r_min, cfg.sigma_r_rel * r)
    # J Σ Jᵀ with J = [[x/r, y/r], [−y/r², x/r²]], written out (2 × 2)
    j00, j01, j10, j11 = x / r, y / r, -y / r2, x / r2
    t00, t01 = j00 * sxx + j01 * syx, j00 * sxy + j01 * syy
    t10, t11 = j10 * sxx + j11 * syx, j10 * sxy + j11 * syy
    return np.array(
        [
            [t00 * j00 + t01 * j01 + sr * sr, t00 * j10 + t01 * j11],
            [t10 * j00 + t11 * j01, t10 * j10 + t11 * j11 + cfg.sigma_phi**2],
        ]
    )


def object_from_points(
    points: ArrayLike, *, radius: float | None = None, cfg: ObjectConfig | None = None
) -> LaserObject:
    """One cluster of laser points (n, 2) in R → :class:`LaserObject`.

    Parameters
    ----------
    points : (n, 2) [m], n >= 1
    radius : the object's radius when known [m] (a recognised landmark); else a free circle fit
        is tried and kept when plausible (radius within the config's range, small residual,
        centre behind the points), else the centroid is used.

    Notes
    -----
    The covariance is the spread of the points about the centre estimate divided by n (the
    standard error of a mean), propagated to range–bearing, plus the sensor noise floor.
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] == 0:
        raise ValueError(f"object_from_points: need (n, 2) points with n >= 1, got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("object_from_points: points contain NaN/inf")
    return _object_from_points(p, radius, cfg or ObjectConfig())


def _object_from_points(
    p: Array,
    radius: float | None,
    cfg: ObjectConfig,
    centroid: Array | None = None,
    span: tuple[float, float] | None = None,
) -> LaserObject:
    """:func:`object_from_points` of points already checked: (n >= 1, 2) finite floats.

    ``centroid``: ``p.sum(axis=0) / n`` when the caller has it; ``span``: the least and the
    largest of ``arctan2(p[:, 1], p[:, 0])`` when the caller has them (a scan's own angles).
    """
    if kernels.enabled():
        return _object_from_points_compiled(p, radius, cfg, centroid, span)
    n = p.shape[0]
    if centroid is None:
        centroid = p.sum(axis=0) / n  # .mean's value without its call overhead
    q = p - centroid
    mx, my = centroid.tolist()
    (cx, cy), rho, method = (mx, my), None, "centroid"
    if radius is not None:
        cx, cy = fit_circle_known_radius(p, radius)[0].tolist()
        rho, method = float(radius), "known_radius"
    elif n >= cfg.min_points_circle:
        try:
            kx, ky, r, rms = _kasa_centred(q)
        except ValueError:
            r = math.nan
        else:
            kx, ky = kx + mx, ky + my  # np.array([kx, ky]) + mu, as floats
        if (
            cfg.min_radius <= r <= cfg.max_radius
            and rms <= cfg.max_fit_rms
            and math.hypot(kx, ky) > math.hypot(mx, my)
        ):
            (cx, cy), rho, method = (kx, ky), r, "circle"
    if n >= 2:
        # the spread of the points over n: (qᵀq / (n − 1)) / n, entry by entry
        (sxx, sxy), (syx, syy) = (q.T @ q).tolist()
        m = n - 1
        cov = _range_bearing_cov(cx, cy, sxx / m / n, sxy / m / n, syx / m / n, syy / m / n, cfg)
    else:
        cov = _range_bearing_cov(cx, cy, 0.0, 0.0, 0.0, 0.0, cfg)
    if span is None:
        ang = np.arctan2(p[:, 1], p[:, 0])
        span = (ang.min(), ang.max())
    return _laser_object(p, cx, cy, cov, rho, method, span, cfg)


def _laser_object(
    p: Array,
    cx: float,
    cy: float,
    cov: Array,
    rho: float | None,
    method: str,
    span: tuple[float, float],
    cfg: ObjectConfig,
) -> LaserObject:
    """The :class:`LaserObject` of points ``p`` with centre ``(cx, cy)``, ``[range, bearing]``
    covariance ``cov`` and the least and largest bearing of the points ``span``."""
    return LaserObject(
        center=np.array([cx, cy]),
        range=math.hypot(cx, cy),
        bearing=math.atan2(cy, cx),
        cov=cov,
        radius=rho,
        width=float(span[1] - span[0] + cfg.sigma_phi),
        n_points=p.shape[0],
        method=method,
        points=p,
    )


def _object_from_points_compiled(
    p: Array,
    radius: float | None,
    cfg: ObjectConfig,
    centroid: Array | None,
    span: tuple[float, float] | None,
) -> LaserObject:
    """:func:`_object_from_points` by its compiled kernel (``_objects_kernels.object_fit``)."""
    from . import _objects_kernels  # noqa: PLC0415 - imports numba: only when turned on

    if radius is not None:
        _known_radius_points(p, radius)  # its checks
    if centroid is None:
        centroid = p.sum(axis=0) / p.shape[0]
    mx, my = centroid.tolist()
    R, cx, cy, rho, code, lo, hi = _objects_kernels.object_fit(
        np.ascontiguousarray(p), math.nan if radius is None else float(radius), mx, my,
        int(cfg.min_points_circle), float(cfg.min_radius), float(cfg.max_radius),
        float(cfg.max_fit_rms), float(cfg.sigma_r_min), float(cfg.sigma_r_rel),
        float(cfg.sigma_phi), span is None,
    )  # fmt: skip
    rho = None if code == 0 else rho
    return _laser_object(p, cx, cy, R, rho, _objects_kernels.METHODS[code], span or (lo, hi), cfg)


def objects_from_clusters(
    points: ArrayLike, labels: ArrayLike, n_clusters: int, *, cfg: ObjectConfig | None = None
) -> list[LaserObject]:
    """k-means clusters → objects, sorted by bearing (right to left); empty clusters skipped."""
    p = np.asarray(points, dtype=float)
    lab = np.asarray(labels)
    objs = [object_from_points(p[lab == i], cfg=cfg) for i in range(n_clusters) if np.any(lab == i)]
    return sorted(objs, key=lambda o: o.bearing)
