"""Compiled kernel (numba) of the laser's table: :func:`nao_teach.sim.sensors.laser_table_count`
after its noise draw (``_noisy``, the rounding, the detecting-length filter and the rows).

Imported only when the compiled kernels are on (:mod:`nao_teach.kernels`); the readable numpy
code is what runs by default. The normal draws stay numpy's (the same stream). Held to the
readable code by ``tests/unit/test_kernels_sense.py``.
"""

from __future__ import annotations

import numpy as np

from nao_teach.kernels import njit


@njit
def laser_table(  # pragma: no cover - compiled
    r, noise, noisy, sigma_near, sigma_far_frac, lo_mm, hi_mm, angles, dxy, n_beams
):
    """``(T, k)`` of :func:`nao_teach.sim.sensors.laser_table_count` in one compiled pass.

    Parameters
    ----------
    r : (w,) true ranges of the beams inside the opening angle [m] (inf: no hit)
    noise : (w,) their standard normals (read only when ``noisy``)
    sigma_near, sigma_far_frac : ``LaserConfig``'s noise (``_noisy``)
    lo_mm, hi_mm : the detecting length [mm]
    angles : (w,) the beams' angles [rad]; dxy : (w, 2) their ``(cos, sin)``
    n_beams : rows of the table

    Returns
    -------
    T : (n_beams, 4) rows ``[length_mm, angle, x_mm, y_mm]`` of the passing beams first, zeros
    after; k : how many passed
    """
    T = np.zeros((n_beams, 4))
    k = 0
    for i in range(r.shape[0]):
        ri = r[i]
        if noisy:  # _noisy: a miss gets a huge finite sigma (inf · noise < 0 would be nan)
            s = sigma_near if ri < 1.0 else sigma_far_frac * min(ri, 1e300)
            s = s * noise[i] + ri
            ri = 0.0 if s < 0.0 else s
        mm = np.rint(ri * 1000.0)
        if mm >= lo_mm and mm <= hi_mm:
            T[k, 0] = mm
            T[k, 1] = angles[i]
            T[k, 2] = np.rint(mm * dxy[i, 0])
            T[k, 3] = np.rint(mm * dxy[i, 1])
            k += 1
    return T, k


@njit
def cone_near(r, beams, cx, cy2, split):  # pragma: no cover - compiled
    """The nearest squared distance (left, right) of :func:`nao_teach.sim.sensors.sonar`:
    ``_cone_d2`` (``(r − c_x)² + c_y²`` per cone beam, from the chest transducer) and the
    minimum of each cone (beams ``[0, split)`` left, the rest right), in one pass."""
    left = np.inf
    right = np.inf
    for i in range(beams.shape[0]):
        d = r[beams[i]] - cx[i]
        d = d * d + cy2[i]
        if i < split:
            left = min(left, d)
        else:
            right = min(right, d)
    return left, right


@njit
def centre_ray_visible(  # pragma: no cover - compiled
    segments, circles, prim_lm, prim_h, ox, oy, dx, dy, lid, cam_h, k, dj
):
    """Whether :func:`nao_teach.sim.sensors.landmark_detections` sees landmark ``lid`` along
    its centre ray (origin ``o``, unit direction ``d``): ``_centre_ray_hits`` of every primitive
    (segments (m, 2, 2), circles (k, 3)), the landmark's own nearest hit ``t_self`` (finite),
    and no nearer primitive of another owner rising to ``cam_h + k t / dj`` (the line of sight
    to the landmark's mid-height)."""
    m = segments.shape[0]
    q = m + circles.shape[0]
    t_row = np.empty(q)
    for p in range(m):
        x0, y0 = segments[p, 0, 0], segments[p, 0, 1]
        ex, ey = segments[p, 1, 0] - x0, segments[p, 1, 1] - y0
        ax, ay = x0 - ox, y0 - oy
        den = dx * ey - dy * ex
        t_row[p] = np.inf
        if den == 0.0:
            continue
        inv = 1.0 / den
        t = (ax * ey - ay * ex) * inv
        u = (ax * dy - ay * dx) * inv
        if t > 1e-9 and 0.0 <= u <= 1.0:
            t_row[p] = t
    for p in range(m, q):
        cx, cy, r = circles[p - m, 0], circles[p - m, 1], circles[p - m, 2]
        ocx, ocy = ox - cx, oy - cy
        b = dx * ocx + dy * ocy
        c = ocx * ocx + ocy * ocy - r * r
        disc = b * b - c
        t_row[p] = np.inf
        if disc >= 0.0:
            t = -b - np.sqrt(disc)
            if t > 1e-9 and c > 0.0:
                t_row[p] = t
    t_self = np.inf
    for p in range(q):
        if prim_lm[p] == lid and t_row[p] < t_self:
            t_self = t_row[p]
    if not t_self < np.inf:
        return False
    for p in range(q):
        if prim_lm[p] != lid and t_row[p] < t_self and prim_h[p] >= cam_h + k * t_row[p] / dj:
            return False
    return True
