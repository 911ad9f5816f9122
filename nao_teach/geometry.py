"""SE(2) poses, angle wrapping, frame changes and vectorised 2-D ray casting (numpy only).

Conventions (DESIGN.md §3): a pose ``X_WR = [x, y, theta]`` is the pose of frame R in frame W,
metres and radians, theta counter-clockwise and wrapped to [-pi, pi). Points are ``(2,)`` or
``(N, 2)`` arrays named by their frame, e.g. ``p_RL`` is landmark L in R.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_teach import kernels

__all__ = [
    "wrap_angle",
    "wrap_angle_scalar",
    "rot2",
    "compose",
    "inverse",
    "between",
    "transform_points",
    "to_frame",
    "range_bearing",
    "from_range_bearing",
    "ray_cast",
    "ray_hits",
    "ray_hits_dirs",
    "ray_cast_dirs",
    "ray_cast_fan",
    "RayFan",
]

Array = NDArray[np.float64]


_TWO_PI = 2.0 * math.pi


def wrap_angle(a: ArrayLike) -> Array:
    """Wrap angles to [-pi, pi): ``(a + pi) mod 2 pi - pi``.

    The one angle wrapping of the package; :func:`wrap_angle_scalar` is its twin for one
    Python float (same numbers, no array overhead).

    Parameters
    ----------
    a : float or array_like, rad

    Returns
    -------
    ndarray
        Same shape as ``a`` (0-d for a scalar), rad, in [-pi, pi): ``pi`` wraps to ``-pi``.
        NaN stays NaN and ±inf becomes NaN.

    Notes
    -----
    An angle just below ``-pi`` (by less than half a rounding step of ``2 pi``) has
    ``(a + pi) mod 2 pi`` rounded up to ``2 pi``; it is returned as ``-pi`` so that the
    interval stays half-open.

    Examples
    --------
    >>> float(wrap_angle(3 * np.pi / 2))
    -1.5707963267948966
    >>> float(wrap_angle(np.pi))
    -3.141592653589793
    """
    if isinstance(a, float):  # one number (np.float64 too): the same value, without 4 ufuncs
        return np.asarray(wrap_angle_scalar(a))
    w = np.asarray(a, dtype=float) + np.pi  # a new array: ``a`` is never modified
    w %= _TWO_PI
    w -= np.pi
    if w.ndim:
        w[w >= np.pi] = -np.pi
    elif w >= np.pi:
        w = np.asarray(-np.pi)
    return w


def wrap_angle_scalar(a: float) -> float:
    """Wrap one angle to [-pi, pi): :func:`wrap_angle` for a Python float, without numpy.

    For the per-tick loops of the simulator and the filters, where a 0-d numpy array costs more
    than the arithmetic. Equal to ``float(wrap_angle(a))`` for every float.

    Parameters
    ----------
    a : float, rad

    Returns
    -------
    float, rad, in [-pi, pi) (NaN stays NaN, ±inf becomes NaN).

    Examples
    --------
    >>> wrap_angle_scalar(math.pi)
    -3.141592653589793
    >>> wrap_angle_scalar(7.0)
    0.7168146928204138
    """
    w = (a + math.pi) % _TWO_PI - math.pi
    return -math.pi if w >= math.pi else w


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
    ax, ay, at = _pose(X_AB)
    bx, by, bt = _pose(X_BC)
    return np.array(_compose(ax, ay, at, bx, by, bt))


def _pose(X: ArrayLike) -> tuple[float, float, float]:
    """The first three entries of a pose as floats (``np.asarray(X, dtype=float)[:3]``)."""
    v = np.asarray(X, dtype=float).tolist()
    return v[0], v[1], v[2]


def _compose(
    ax: float, ay: float, at: float, bx: float, by: float, bt: float
) -> tuple[float, float, float]:
    """:func:`compose` of two poses given as floats. Python floats and ``math`` give numpy's
    numbers here (IEEE arithmetic; libm's cos and sin, tested) without its per-call cost on
    three numbers."""
    c, s = _cos_sin(at)
    return ax + c * bx - s * by, ay + s * bx + c * by, wrap_angle_scalar(at + bt)


def _cos_sin(a: float) -> tuple[float, float]:
    """``cos a, sin a`` by ``math``; a non-finite angle as numpy gives it (NaN), not a
    ``math domain error``."""
    if math.isfinite(a):
        return math.cos(a), math.sin(a)
    return float(np.cos(a)), float(np.sin(a))


def _inverse(ax: float, ay: float, at: float) -> tuple[float, float, float]:
    """:func:`inverse` of a pose given as floats."""
    c, s = _cos_sin(at)
    return -c * ax - s * ay, s * ax - c * ay, wrap_angle_scalar(-at)


def inverse(X_AB: ArrayLike) -> Array:
    """Inverse pose ``X_BA`` of ``X_AB`` (3,)."""
    return np.array(_inverse(*_pose(X_AB)))


def between(X_WA: ArrayLike, X_WB: ArrayLike) -> Array:
    """Relative pose ``X_AB = X_WA⁻¹ ⊕ X_WB`` (3,), e.g. the odometry increment between poses."""
    return np.array(_compose(*_inverse(*_pose(X_WA)), *_pose(X_WB)))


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


def ray_hits(
    origin: ArrayLike,
    angles: ArrayLike,
    segments: ArrayLike | None = None,
    circles: ArrayLike | None = None,
) -> Array:
    """Distances from one origin along many rays to every segment and circle (vectorised).

    Parameters
    ----------
    origin : (2,) ray origin in W [m]
    angles : (n,) ray directions in W [rad]
    segments : (m, 2, 2) segment end points in W [m], or None
    circles : (k, 3) rows ``[cx, cy, radius]`` in W [m], or None

    Returns
    -------
    t : (n, m + k) distance [m] along ray i to primitive j (segments first, then circles),
        ``inf`` where ray i misses j. For a circle it is the entry point (the visible surface).

    Notes
    -----
    A ray starting inside a circle does not hit that circle (the sensor's own body is never
    seen); rays parallel to a segment miss it.
    """
    ang = np.asarray(angles, dtype=float).reshape(-1)
    return ray_hits_dirs(origin, np.cos(ang), np.sin(ang), segments, circles)


def ray_hits_dirs(
    origin: ArrayLike,
    dx: Array,
    dy: Array,
    segments: ArrayLike | None = None,
    circles: ArrayLike | None = None,
) -> Array:
    """:func:`ray_hits` for rays given by unit direction components ``dx``, ``dy`` (n,) each.

    For callers that cast the same fan many times (the laser): they precompute the directions.
    """
    parts = _ray_parts(origin, dx, dy, segments, circles)
    if not parts:
        return np.full((dx.shape[0], 0), np.inf)
    return parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)


def _ray_parts(origin, dx, dy, segments, circles) -> list[Array]:
    """[t_segments (n, m), t_circles (n, k)] (each only if present); see :func:`ray_hits`."""
    o = np.asarray(origin, dtype=float).reshape(2)
    parts = []
    # One errstate for the whole cast: parallel rays divide by 0 (-> inf/nan, rejected below),
    # rays missing a circle take sqrt of a negative (-> nan, rejected below).
    with np.errstate(divide="ignore", invalid="ignore"):
        if segments is not None and len(segments):
            seg = np.asarray(segments, dtype=float).reshape(-1, 2, 2)
            ax, ay = seg[:, 0, 0] - o[0], seg[:, 0, 1] - o[1]  # a - o, (m,)
            ex, ey = seg[:, 1, 0] - seg[:, 0, 0], seg[:, 1, 1] - seg[:, 0, 1]
            # o + t d = a + u e  ->  t = cross(a-o, e)/cross(d, e), u = cross(a-o, d)/cross(d, e)
            inv = 1.0 / (dx[:, None] * ey - dy[:, None] * ex)  # (n, m)
            t = (ax * ey - ay * ex) * inv
            u = (ax * dy[:, None] - ay * dx[:, None]) * inv
            # nan/inf from parallel rays fail these comparisons; tiny den gives t > any range
            parts.append(np.where((t > 1e-9) & (u >= 0.0) & (u <= 1.0), t, np.inf))
        if circles is not None and len(circles):
            cir = np.asarray(circles, dtype=float).reshape(-1, 3)
            ocx, ocy = o[0] - cir[:, 0], o[1] - cir[:, 1]  # (k,)
            b = dx[:, None] * ocx + dy[:, None] * ocy  # (n, k)  d·(o-c)
            c = ocx * ocx + ocy * ocy - cir[:, 2] ** 2  # (k,) > 0 when o is outside
            t = -b - np.sqrt(b * b - c)  # nan where the ray's line misses the circle
            # a ray starting inside a circle (c <= 0) never hits it: the sensor's own body
            parts.append(np.where((t > 1e-9) & (c > 0.0), t, np.inf))
    return parts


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
    seen); rays parallel to a segment miss it. See :func:`ray_hits` for every hit of every ray.
    """
    ang = np.asarray(angles, dtype=float).reshape(-1)
    return ray_cast_dirs(origin, np.cos(ang), np.sin(ang), max_range, segments, circles)


def ray_cast_dirs(
    origin: ArrayLike,
    dx: Array,
    dy: Array,
    max_range: float,
    segments: ArrayLike | None = None,
    circles: ArrayLike | None = None,
) -> tuple[Array, NDArray[np.int64]]:
    """:func:`ray_cast` for rays given by unit direction components ``dx``, ``dy`` (n,) each."""
    n = dx.shape[0]
    best = np.full(n, np.inf)
    hit = np.full(n, -1, dtype=np.int64)
    offset = 0
    rows = np.arange(n)
    for t in _ray_parts(origin, dx, dy, segments, circles):
        j = np.argmin(t, axis=1)
        tj = t[rows, j]
        better = tj < best
        best = np.where(better, tj, best)
        hit = np.where(better, j + offset, hit)
        offset += t.shape[1]
    far = ~(best <= max_range)
    best[far] = np.inf
    hit[far] = -1
    return best, hit


def ray_cast_fan(
    angles: ArrayLike,
    dx: Array,
    dy: Array,
    max_range: float,
    segments: ArrayLike | None = None,
    circles: ArrayLike | None = None,
) -> tuple[Array, NDArray[np.int64]]:
    """:func:`ray_cast` from the origin for a fan of rays sorted by angle (a laser scan).

    Same results as ``ray_cast(zeros(2), angles, ...)``, but each primitive is tested only
    against the rays inside the angle it subtends (found by binary search), so the work grows
    with the (ray, primitive) pairs that can hit rather than with rays × primitives. Inside its
    arc a ray always meets the primitive, so no hit tests are needed: ``t = cross(a, e) /
    cross(d, e)`` for a segment from ``a`` along ``e``, ``t = d·c − sqrt((d·c)² − |c|² + r²)``
    for a circle. Where two primitives tie (a box corner) either index may be reported.

    Parameters
    ----------
    angles : (n,) ray angles [rad], ascending, in [-π, π], in the frame of the primitives
    dx, dy : (n,) ``cos(angles)``, ``sin(angles)`` (precomputed by the caller)
    max_range, segments, circles : as :func:`ray_cast`, in the rays' frame (origin at 0)
    """
    return RayFan(angles, dx, dy).cast(max_range, segments, circles)


def _arcs(points: Array, m: int, radii: Array, eps: float) -> tuple[Array, Array, Array]:
    """The arcs ``[lo, hi]`` (q,) [rad] that the primitives of :meth:`RayFan.cast_points`
    subtend from the origin, widened by ``eps``, and the circles' centre distances (k,) [m].

    In floats (a few primitives: numpy's per-call cost would dominate; math's atan2 and asin
    give numpy's numbers, tested). A segment passing behind, across ±π, spans hi .. lo + 2π
    (hi may exceed π: one contiguous run in ``_ext``); from inside a circle (r >= |c|) its
    arc is taken as a half turn: every t found there is <= 0 (|c|² − r² <= 0), so it is never
    hit, as ray_cast has it.
    """
    m2 = 2 * m
    ang = [math.atan2(y, x) for x, y in points.tolist()]
    lo, hi = [], []
    for ap, aq in zip(ang[:m], ang[m:m2], strict=True):
        lo_s, hi_s = (ap, aq) if ap <= aq else (aq, ap)
        if hi_s - lo_s > math.pi:
            lo.append(hi_s - eps)
            hi.append(lo_s + _TWO_PI + eps)
        else:
            lo.append(lo_s - eps)
            hi.append(hi_s + eps)
    dc = np.hypot(points[m2:, 0], points[m2:, 1])  # numpy's hypot (math's rounds otherwise)
    for ac, r, d in zip(ang[m2:], radii.tolist(), dc.tolist(), strict=True):
        half = math.asin(min(r / max(d, 1e-300), 1.0))
        lo.append(ac - half - eps)
        hi.append(ac + half + eps)
    return np.array(lo), np.array(hi), dc


class RayFan:
    """A fixed fan of rays from the origin, sorted by angle (a laser scan), ready to cast.

    Holds what :func:`ray_cast_fan` would otherwise redo at every call: the directions, and the
    angles repeated over three turns (``A - 2π, A, A + 2π``), so that the rays inside any arc —
    even one crossing ±π — are one contiguous run found by two binary searches.

    Parameters
    ----------
    angles : (n,) ray angles [rad], ascending, in [-π, π]
    dx, dy : (n,) ``cos(angles)``, ``sin(angles)``, or None to compute them
    """

    def __init__(self, angles: ArrayLike, dx: Array | None = None, dy: Array | None = None):
        A = np.array(angles, dtype=float).reshape(-1)
        n = A.shape[0]
        self.n = n
        self.angles = A
        self.dx = np.cos(A) if dx is None else np.asarray(dx, dtype=float)
        self.dy = np.sin(A) if dy is None else np.asarray(dy, dtype=float)
        two_pi = 2.0 * np.pi
        self._ext = np.concatenate([A - two_pi, A, A + two_pi])
        self._beam = np.tile(np.arange(n), 3)  # ray of each entry of _ext
        # templates and index ranges sliced or copied at each cast (cheaper than building them)
        self._iota = np.arange(max(4 * n, 64))
        self._inf = np.full(n, np.inf)
        self._none = np.full(n, -1, dtype=np.int64)
        for a in (self.angles, self.dx, self.dy, self._ext, self._beam, self._iota, self._inf):
            a.flags.writeable = False
        self._none.flags.writeable = False

    def cast(
        self, max_range: float, segments: ArrayLike | None = None, circles: ArrayLike | None = None
    ) -> tuple[Array, NDArray[np.int64]]:
        """:func:`ray_cast_fan` of this fan: (ranges (n,), hit (n,)); see there."""
        seg = np.zeros((0, 2, 2)) if segments is None else np.asarray(segments, float)
        seg = seg.reshape(-1, 2, 2)
        cir = np.zeros((0, 3)) if circles is None else np.asarray(circles, float).reshape(-1, 3)
        pts = np.concatenate([seg[:, 0], seg[:, 1], cir[:, :2]])
        return self.cast_points(max_range, pts, seg.shape[0], cir[:, 2])

    def cast_points(
        self, max_range: float, points: Array, m: int, radii: Array
    ) -> tuple[Array, NDArray[np.int64]]:
        """:meth:`cast` with the primitives given as one stack of points (fewer arrays to build).

        Parameters
        ----------
        max_range : float [m]
        points : (2m + k, 2) segment start points, then segment end points, then circle centres,
            in the fan's frame [m]
        m : number of segments
        radii : (k,) circle radii [m]
        """
        if kernels.enabled():  # the same arithmetic in one compiled call (nao_teach.kernels)
            from nao_teach import _geometry_kernels as K  # noqa: PLC0415 - only when on

            return K.cast_points(self._ext, self.dx, self.dy, float(max_range), points, m, radii)
        k = radii.shape[0]
        q = m + k
        best = self._inf.copy()
        if q == 0:
            return best, self._none.copy()
        px, py = points[:, 0], points[:, 1]
        m2 = 2 * m
        eps = 1e-9  # rays exactly through an end point or tangent count as hits
        # No np.errstate below (it costs as much as several array operations): the operands are
        # kept valid instead, and a zero divisor (degenerate) is handled apart.
        lo, hi, dc = _arcs(points, m, radii, eps)
        if k:
            cx, cy = px[m2:], py[m2:]
        ext = self._ext
        i0 = ext.searchsorted(lo, "left")
        cnt = ext.searchsorted(hi, "right")
        cnt -= i0
        cs = cnt.cumsum()
        tot = int(cs[-1])
        if tot == 0:
            return best, self._none.copy()
        # (ray, primitive) pairs, grouped by primitive (segments first)
        iota = self._iota if tot <= self._iota.shape[0] and q <= self._iota.shape[0] else None
        if iota is None:
            iota = np.arange(max(tot, q))
        prim = iota[:q].repeat(cnt)
        i0 -= cs
        i0 += cnt
        beam = self._beam[iota[:tot] + i0.repeat(cnt)]
        bx, by = self.dx[beam], self.dy[beam]
        t = np.empty(tot)
        ns = int(cs[m - 1]) if m else 0
        if ns:
            ax, ay = px[:m], py[:m]
            ex, ey = px[m:m2] - ax, py[m:m2] - ay
            num = ax * ey - ay * ex  # cross(a, e); t = cross(a, e) / cross(d, e)
            ps = prim[:ns]
            den = bx[:ns] * ey[ps] - by[:ns] * ex[ps]
            if den.all():
                np.divide(num[ps], den, out=t[:ns])
            else:  # a ray along the segment's line (or a zero-length one): inf/nan, rejected
                with np.errstate(divide="ignore", invalid="ignore"):
                    np.divide(num[ps], den, out=t[:ns])
        if tot > ns:
            pc = prim[ns:] - m
            dcp = bx[ns:] * cx[pc] + by[ns:] * cy[pc]  # d·c
            c2 = (dc * dc - radii**2)[pc]  # |c|² − r²
            np.subtract(dcp, np.sqrt(np.maximum(dcp * dcp - c2, 0.0)), out=t[ns:])
        t[~(t > 1e-9)] = np.inf  # nan (degenerate) or behind
        # nearest per ray; where two primitives tie the lowest index wins, as in ray_cast
        # (assignment with repeated indices keeps the last: hence the reversed order)
        np.minimum.at(best, beam, t)
        hit = self._none.copy()
        win = (t == best[beam]) & (t < np.inf)
        hit[beam[win][::-1]] = prim[win][::-1]
        far = ~(best <= max_range)
        best[far] = np.inf
        hit[far] = -1
        return best, hit


class Polyline:
    """A reference path in W: K >= 2 points ``(K, 2)`` [m] joined by straight segments.

    The one path geometry of the package (the controller's errors, the mission's look-ahead
    point and its tracking error all use it): arc length ``s`` [m] from the first point,
    :meth:`project` (nearest point of the path, optionally only beyond an arc length),
    :meth:`point_at` (the look-ahead point), :meth:`direction_at` (the path's heading) and
    :meth:`distance` (vectorised over many points). Segments shorter than 1 nm are dropped.

    Parameters
    ----------
    points : (K, 2) array-like [m], finite, K >= 2, not all the same point

    Raises
    ------
    ValueError
        If the shape is not (K >= 2, 2), a point is not finite, or the path has zero length.

    Examples
    --------
    >>> line = Polyline([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    >>> line.length
    2.0
    >>> line.point_at(1.5).tolist()
    [1.0, 0.5]
    >>> s, seg, t, foot, dist = line.project([0.5, 0.2])
    >>> round(s, 6), seg, round(dist, 6)
    (0.5, 0, 0.2)
    """

    def __init__(self, points: ArrayLike) -> None:
        P = np.asarray(points, dtype=float)
        if P.ndim != 2 or P.shape[1] != 2 or len(P) < 2:
            raise ValueError(f"path must be (K>=2, 2) points, got shape {P.shape}")
        if not np.all(np.isfinite(P)):
            raise ValueError("path has non-finite points")
        d = P[1:] - P[:-1]
        seg_len = np.hypot(d[:, 0], d[:, 1])
        keep = seg_len > 1e-9
        if not np.any(keep):
            raise ValueError("path has zero length")
        self.points = P
        #: kept segments: start points a (M, 2), directions d = b − a (M, 2), lengths (M,)
        self.a, self.d, self.seg_len = P[:-1][keep], d[keep], seg_len[keep]
        #: arc length at the start of each kept segment (M,) [m]
        self.s0 = np.concatenate([[0.0], np.cumsum(self.seg_len)[:-1]])
        #: total arc length [m]
        self.length = float(np.sum(self.seg_len))
        self._len2 = self.seg_len**2
        self._psi = np.arctan2(self.d[:, 1], self.d[:, 0])
        self._s0_list = self.s0.tolist()  # for segment_at's bisect
        #: per kept segment, as floats for :meth:`project`: a, d, |d|², s0, |d|, s0 + |d|
        self._rows = list(
            zip(
                *self.a.T.tolist(),
                *self.d.T.tolist(),
                self._len2.tolist(),
                self.s0.tolist(),
                self.seg_len.tolist(),
                (self.s0 + self.seg_len).tolist(),
                strict=True,
            )
        )

    @property
    def end(self) -> Array:
        """The last point (2,) [m] (the goal of a reference path)."""
        return self.points[-1]

    def segment_at(self, s: float) -> int:
        """Index of the kept segment that holds arc length ``s`` (clamped to the path)."""
        k = bisect.bisect_right(self._s0_list, s) - 1  # np.searchsorted(side="right")'s index
        return min(max(k, 0), len(self.seg_len) - 1)

    def point_at(self, s: float) -> Array:
        """The point (2,) [m] at arc length ``s`` [m], ``s`` clamped to ``[0, length]``."""
        s = min(max(float(s), 0.0), self.length)
        k = self.segment_at(s)
        return self.a[k] + ((s - self.s0[k]) / self.seg_len[k]) * self.d[k]

    def direction_at(self, s: float) -> float:
        """The path's direction [rad] in W at arc length ``s`` [m] (clamped to the path)."""
        return float(self._psi[self.segment_at(min(float(s), self.length))])

    def project(self, p: ArrayLike, s_min: float = 0.0) -> tuple[float, int, float, Array, float]:
        """The nearest point of the path to ``p`` (2,) [m], only beyond arc length ``s_min``.

        Every segment's foot of the perpendicular is clamped to the segment and then to
        ``s >= s_min`` (monotone progress: a path that comes back on itself is not
        short-cut); the nearest of those feet wins.

        Returns
        -------
        s : arc length of the projection [m]
        segment : index of its kept segment
        t : its position along that segment, 0…1
        foot : the projected point (2,) [m]
        distance : ``‖p − foot‖`` [m]
        """
        qx, qy = np.asarray(p, dtype=float)[:2].tolist()
        s_min = float(s_min)
        # Segment by segment in floats (a path has a few): t = clip((q − a)·d / |d|², 0, 1),
        # s = max(s0 + t |d|, min(s_min, s0 + |d|)), t = (s − s0) / |d|, foot = a + t d
        out = []
        for ax, ay, dx, dy, len2, s0, L, s1 in self._rows:
            t = min(max(((qx - ax) * dx + (qy - ay) * dy) / len2, 0.0), 1.0)
            s = max(s0 + t * L, min(s_min, s1))
            t = (s - s0) / L
            out.append((s, t, ax + t * dx, ay + t * dy))
        s, t, fx, fy = zip(*out, strict=True)
        # numpy's hypot (math.hypot rounds differently); the first of equal distances wins
        dist = np.hypot(qx - np.array(fx), qy - np.array(fy))
        j = int(dist.argmin())
        return s[j], j, t[j], np.array([fx[j], fy[j]]), float(dist[j])

    def distance(self, p: ArrayLike) -> Array:
        """Distances (N,) [m] of points ``p`` (N, 2) [m] to the path (no progress rule)."""
        q = np.asarray(p, dtype=float).reshape(-1, 2)
        rel = q[:, None, :] - self.a[None]
        t = np.clip(np.einsum("nij,ij->ni", rel, self.d) / self._len2, 0.0, 1.0)
        off = rel - t[..., None] * self.d[None]
        return np.min(np.hypot(off[..., 0], off[..., 1]), axis=1)


__all__.append("Polyline")  # appended here, with the class, rather than in the list above
