"""SE(2) poses, angle wrapping, frame changes and vectorised 2-D ray casting (numpy only).

Conventions (DESIGN.md §3): a pose ``X_WR = [x, y, theta]`` is the pose of frame R in frame W,
metres and radians, theta counter-clockwise and wrapped to [-pi, pi). Points are ``(2,)`` or
``(N, 2)`` arrays named by their frame, e.g. ``p_RL`` is landmark L in R.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "wrap_angle",
    "rot2",
    "compose",
    "inverse",
    "between",
    "transform_points",
    "to_frame",
    "range_bearing",
    "from_range_bearing",
    "ray_cast",
]

Array = NDArray[np.float64]


def wrap_angle(a: ArrayLike) -> Array:
    """Wrap angles to [-pi, pi).

    Parameters
    ----------
    a : float or array, rad

    Returns
    -------
    ndarray (same shape), rad, in [-pi, pi).

    Examples
    --------
    >>> float(wrap_angle(3 * np.pi / 2))
    -1.5707963267948966
    """
    a = np.asarray(a, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def rot2(theta: float) -> Array:
    """2x2 rotation matrix of angle ``theta`` (rad)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def compose(X_AB: ArrayLike, X_BC: ArrayLike) -> Array:
    """Pose composition ``X_AC = X_AB ⊕ X_BC`` (the odometry motion model).

    Parameters
    ----------
    X_AB : (3,) pose of B in A [m, m, rad]
    X_BC : (3,) pose of C in B, e.g. a robot-frame increment ``[dx, dy, dtheta]``

    Returns
    -------
    X_AC : (3,) pose of C in A, angle wrapped.
    """
    a = np.asarray(X_AB, dtype=float)
    b = np.asarray(X_BC, dtype=float)
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array(
        [a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], float(wrap_angle(a[2] + b[2]))]
    )


def inverse(X_AB: ArrayLike) -> Array:
    """Inverse pose ``X_BA`` of ``X_AB`` (3,)."""
    a = np.asarray(X_AB, dtype=float)
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array(
        [-c * a[0] - s * a[1], s * a[0] - c * a[1], float(wrap_angle(-a[2]))]
    )


def between(X_WA: ArrayLike, X_WB: ArrayLike) -> Array:
    """Relative pose ``X_AB = X_WA⁻¹ ⊕ X_WB`` (3,), e.g. the odometry increment between poses."""
    return compose(inverse(X_WA), X_WB)


def transform_points(X_AB: ArrayLike, p_B: ArrayLike) -> Array:
    """Points in B → points in A: ``p_A = R(θ) p_B + t``. ``p_B`` is (2,) or (N, 2)."""
    a = np.asarray(X_AB, dtype=float)
    p = np.asarray(p_B, dtype=float)
    return p @ rot2(a[2]).T + a[:2]


def to_frame(X_AB: ArrayLike, p_A: ArrayLike) -> Array:
    """Points in A → points in B (inverse of :func:`transform_points`). (2,) or (N, 2)."""
    a = np.asarray(X_AB, dtype=float)
    p = np.asarray(p_A, dtype=float)
    return (p - a[:2]) @ rot2(a[2])


def range_bearing(X_WR: ArrayLike, p_W: ArrayLike) -> Array:
    """Range and bearing ``[r, phi]`` of world point(s) seen from pose ``X_WR`` (paper eq. 2's h).

    ``p_W`` is (2,) → (2,) or (N, 2) → (N, 2); phi in R, wrapped.
    """
    p_R = to_frame(X_WR, p_W)
    r = np.hypot(p_R[..., 0], p_R[..., 1])
    phi = np.arctan2(p_R[..., 1], p_R[..., 0])
    return np.stack([r, phi], axis=-1)


def from_range_bearing(X_WR: ArrayLike, z: ArrayLike) -> Array:
    """World point(s) from range-bearing ``z = [r, phi]`` (2,) or (N, 2) seen at ``X_WR``."""
    X = np.asarray(X_WR, dtype=float)
    z = np.asarray(z, dtype=float)
    ang = X[2] + z[..., 1]
    return np.stack([X[0] + z[..., 0] * np.cos(ang), X[1] + z[..., 0] * np.sin(ang)], axis=-1)


def ray_cast(
    origin: ArrayLike,
    angles: ArrayLike,
    max_range: float,
    segments: ArrayLike | None = None,
    circles: ArrayLike | None = None,
) -> tuple[Array, NDArray[np.int64]]:
    """Cast all rays against all segments and circles at once (vectorised, no loop over beams).

    Parameters
    ----------
    origin : (2,) ray origin in W [m]
    angles : (n,) ray directions in W [rad]
    max_range : float, rays longer than this report ``inf``
    segments : (m, 2, 2) segment end points in W [m] (walls, box edges), or None
    circles : (k, 3) rows ``[cx, cy, radius]`` in W [m], or None

    Returns
    -------
    ranges : (n,) distance to the first hit [m], ``inf`` where nothing is hit within max_range
    hit : (n,) index of the hit primitive: segments are ``0..m-1``, circles ``m..m+k-1``, -1 none

    Notes
    -----
    A ray starting inside a circle does not hit that circle (the sensor's own body is never
    seen); rays parallel to a segment miss it.
    """
    o = np.asarray(origin, dtype=float)
    ang = np.asarray(angles, dtype=float)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)  # (n, 2)
    n = d.shape[0]
    best = np.full(n, np.inf)
    hit = np.full(n, -1, dtype=np.int64)
    m = 0
    if segments is not None and len(segments):
        seg = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
        m = seg.shape[0]
        a = seg[:, 0, :]  # (m, 2)
        e = seg[:, 1, :] - a  # (m, 2)
        ao = a - o  # (m, 2)
        # Solve o + t d = a + u e  ->  t = cross(ao, e)/cross(d, e), u = cross(ao, d)/cross(d, e)
        den = d[:, 0, None] * e[None, :, 1] - d[:, 1, None] * e[None, :, 0]  # (n, m)
        num_t = ao[None, :, 0] * e[None, :, 1] - ao[None, :, 1] * e[None, :, 0]  # (1, m)
        num_u = ao[None, :, 0] * d[:, 1, None] - ao[None, :, 1] * d[:, 0, None]  # (n, m)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = num_t / den
            u = num_u / den
        ok = (np.abs(den) > 1e-12) & (t > 1e-9) & (u >= 0.0) & (u <= 1.0)
        t = np.where(ok, t, np.inf)
        j = np.argmin(t, axis=1)
        tj = t[np.arange(n), j]
        better = tj < best
        best[better] = tj[better]
        hit[better] = j[better]
    if circles is not None and len(circles):
        cir = np.asarray(circles, dtype=float).reshape(-1, 3)
        oc = o - cir[:, :2]  # (k, 2)
        b = d @ oc.T  # (n, k)  d·(o-c)
        c = np.sum(oc * oc, axis=1) - cir[:, 2] ** 2  # (k,)
        disc = b * b - c[None, :]
        with np.errstate(invalid="ignore"):
            t = -b - np.sqrt(disc)
        ok = (disc >= 0.0) & (c[None, :] > 0.0) & (t > 1e-9)
        t = np.where(ok, t, np.inf)
        j = np.argmin(t, axis=1)
        tj = t[np.arange(n), j]
        better = tj < best
        best[better] = tj[better]
        hit[better] = m + j[better]
    far = best > max_range
    best[far] = np.inf
    hit[far] = -1
    return best, hit
