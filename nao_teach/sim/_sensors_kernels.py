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
