"""Laser scans: NAOqi ``Device/Laser/Value`` rows → points in R → candidate objects.

The URG-04LX on the NAO's head reports a scan as rows ``[length_mm, angle_rad, x_mm, y_mm]``
(floats, whole millimetres); rows that passed ALLaser's range and angle filters are packed at the
front and the rest are ``[0, 0, 0, 0]`` padding (DESIGN.md §4). This module turns them into a
:class:`Scan` (metres, radians, robot frame R), filters it, and cuts it into candidate objects at
range jumps (:func:`breakpoints`, :func:`segment`). Pure numpy; no files, no sockets.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import kernels

__all__ = [
    "split_at_corners",
    "wall_directions",
    "Scan",
    "SegmentConfig",
    "rows_to_scan",
    "scan_from_ranges",
    "filter_range",
    "filter_angle",
    "breakpoint_threshold",
    "breakpoints",
    "segment",
    "segment_extent",
    "segment_extents",
]

Array = NDArray[np.float64]

#: URG-04LX angular step, 2π/1024 rad (DESIGN.md §4).
URG_STEP = 2.0 * np.pi / 1024.0


@dataclass(frozen=True)
class Scan:
    """One laser scan in the robot frame R, beams sorted by angle.

    Attributes
    ----------
    points : (N, 2) beam end points in R [m] (x forward, y left)
    ranges : (N,) beam lengths [m]
    angles : (N,) beam angles from R's x-axis [rad], increasing
    n_dropped : number of rows dropped as invalid (NaN/inf, non-positive length);
        the ``[0, 0, 0, 0]`` padding is not counted.
    """

    points: Array
    ranges: Array
    angles: Array
    n_dropped: int = 0

    def __len__(self) -> int:
        return int(self.ranges.shape[0])

    def subset(self, mask: NDArray[np.bool_]) -> Scan:
        """The scan restricted to the beams where ``mask`` (N,) is true."""
        return Scan(self.points[mask], self.ranges[mask], self.angles[mask], self.n_dropped)


def _from_polar(ranges: Array, angles: Array, n_dropped: int) -> Scan:
    order = np.argsort(angles, kind="stable")
    r, a = ranges[order], angles[order]
    pts = np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)
    return Scan(pts, r, a, n_dropped)


def rows_to_scan(rows: ArrayLike) -> Scan:
    """NAOqi laser rows → :class:`Scan` in R (millimetres → metres).

    Parameters
    ----------
    rows : (M, 4) ``[length_mm, angle_rad, x_mm, y_mm]`` as ``ALMemory.getData
        ("Device/Laser/Value")`` returns them (a nested list or an array). ``M`` may be 0.

    Returns
    -------
    Scan
        The valid beams. Ranges and angles come from ``length_mm`` and ``angle_rad`` (the
        ``x_mm``/``y_mm`` columns are rounded to whole millimetres, so they are not used).
        Padding rows (``length_mm == 0``) are skipped; rows with NaN/inf or a negative length
        are dropped and counted in ``n_dropped``. An all-padding scan gives an empty Scan (a
        clear "nothing in range", not an error).

    Raises
    ------
    ValueError
        If ``rows`` is not an (M, 4) table of numbers.

    Examples
    --------
    >>> s = rows_to_scan([[1000, 0.0, 1000, 0], [0, 0, 0, 0]])
    >>> s.points.tolist(), len(s)
    ([[1.0, 0.0]], 1)
    """
    if isinstance(rows, list) and rows:
        rows = rows[: _packed_length(rows)]  # skip the padding without converting it
    try:
        arr = np.asarray(rows, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"laser rows: expected an (M, 4) table of numbers ({exc})") from None
    if arr.size == 0:
        return _from_polar(np.zeros(0), np.zeros(0), 0)
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise ValueError(
            f"laser rows: expected shape (M, 4) [length_mm, angle_rad, x_mm, y_mm], got {arr.shape}"
        )
    length, angle = arr[:, 0], arr[:, 1]
    finite = np.isfinite(length) & np.isfinite(angle)
    # Padding rows are exactly [0, 0, 0, 0]; a NaN row is never padding.
    padding = finite & (length == 0.0)
    valid = finite & (length > 0.0)
    n_dropped = int(arr.shape[0] - padding.sum() - valid.sum())
    return _from_polar(length[valid] * 1e-3, angle[valid], n_dropped)


def _is_padding(row: object) -> bool:
    try:
        return row[0] == 0 and row[1] == 0 and row[2] == 0 and row[3] == 0  # type: ignore[index]
    except (TypeError, IndexError, KeyError):
        return False


def _packed_length(rows: list) -> int:
    """Number of rows before the ``[0, 0, 0, 0]`` padding of a packed NAOqi scan.

    ALLaser packs the passing rows first, so the padding is a suffix: find where it starts by
    bisection, then check the suffix really is all padding (else keep every row). Converting
    only the passing rows saves most of the cost of a 682-row nested list.
    """
    lo, hi = 0, len(rows)
    while lo < hi:  # first index of the padding suffix, if the layout is packed
        mid = (lo + hi) // 2
        if _is_padding(rows[mid]):
            hi = mid
        else:
            lo = mid + 1
    if all(_is_padding(r) for r in rows[lo:]):
        return lo
    return len(rows)


def scan_from_ranges(
    ranges: ArrayLike, angles: ArrayLike, *, max_range: float = np.inf, min_range: float = 0.0
) -> Scan:
    """A :class:`Scan` from plain range/angle arrays (e.g. a CARMEN ``FLASER`` line).

    Parameters
    ----------
    ranges : (N,) beam lengths [m]; NaN/inf, ``<= min_range`` or ``> max_range`` (no return,
        e.g. the Intel log's 80+ m readings) are dropped and counted in ``n_dropped``.
    angles : (N,) beam angles in R [rad]
    """
    r = np.asarray(ranges, dtype=float)
    a = np.asarray(angles, dtype=float)
    if r.shape != a.shape or r.ndim != 1:
        raise ValueError(f"ranges {r.shape} and angles {a.shape} must be equal 1-D shapes")
    ok = np.isfinite(r) & np.isfinite(a) & (r > min_range) & (r <= max_range)
    return _from_polar(r[ok], a[ok], int((~ok).sum()))


def filter_range(scan: Scan, min_m: float = 0.02, max_m: float = 1.5) -> Scan:
    """Keep beams with ``min_m <= range <= max_m`` [m] (paper Table 3: 0.02–1.5 m)."""
    if min_m > max_m:
        raise ValueError(f"filter_range: min_m={min_m} > max_m={max_m}")
    return scan.subset((scan.ranges >= min_m) & (scan.ranges <= max_m))


def filter_angle(scan: Scan, min_rad: float = -np.pi / 2, max_rad: float = np.pi / 2) -> Scan:
    """Keep beams with ``min_rad <= angle <= max_rad`` (paper Table 3: −90°…90°)."""
    if min_rad > max_rad:
        raise ValueError(f"filter_angle: min_rad={min_rad} > max_rad={max_rad}")
    return scan.subset((scan.angles >= min_rad) & (scan.angles <= max_rad))


@dataclass(frozen=True)
class SegmentConfig:
    """Settings of the breakpoint detector and of candidate objects.

    Attributes
    ----------
    incidence_deg : λ of Borges & Aldon's detector [deg]: the shallowest angle between a beam
        and a surface that still counts as the *same* surface (10° is their value).
    sigma_r : range noise σ_r [m] (URG-04LX: ±10 mm below 1 m); 3σ_r is added to the threshold.
    max_gap_steps : consecutive valid beams further apart than this many angular steps (beams
        with no return between them) also break a segment.
    min_points : segments with fewer points are dropped as noise (spurious returns).
    """

    incidence_deg: float = 10.0
    sigma_r: float = 0.01
    max_gap_steps: float = 2.5
    min_points: int = 3


def breakpoint_threshold(r_prev: ArrayLike, dphi: ArrayLike, cfg: SegmentConfig) -> Array:
    """Adaptive breakpoint distance of Borges & Aldon (2004), ``D_max`` [m].

    ``D_max = r_{n-1} · sin(Δφ) / sin(λ − Δφ) + 3 σ_r``.

    Why adaptive: consecutive points on one surface get further apart with range (≈ r Δφ) and
    with grazing incidence, so a fixed threshold either splits far objects or merges near ones.
    ``D_max`` is the largest gap two points on the same line could have when the beam meets it
    at the incidence angle λ, plus range noise — the detector of Lee (2001) with a fixed threshold
    made range-aware. It needs no tuning per range: λ = 10°, σ_r from the sensor sheet.

    Parameters
    ----------
    r_prev : (N,) range of the earlier point of each pair [m]
    dphi : (N,) angle between the two beams [rad] (> 0)
    """
    lam = math.radians(cfg.incidence_deg)  # np.deg2rad's product, without its call
    d = np.asarray(dphi, dtype=float)
    # Cap Δφ below λ so the denominator stays positive (wide gaps are caught by max_gap_steps).
    d = np.minimum(d, 0.5 * lam)
    return np.asarray(r_prev, dtype=float) * np.sin(d) / np.sin(lam - d) + 3.0 * cfg.sigma_r


def _median(v: Array) -> float:
    """``np.median`` of a 1-D float array (n >= 1), as it computes it (one partition about the
    middle, NaN if any), without its per-call overhead: ``breakpoints`` runs every scan."""
    k = v.size // 2
    part = np.partition(v, [k - 1, k, -1] if v.size % 2 == 0 else [k, -1])
    if math.isnan(part[-1]):
        return math.nan
    return float(part[k]) if v.size % 2 else float((part[k - 1] + part[k]) / 2)


def breakpoints(scan: Scan, cfg: SegmentConfig | None = None) -> NDArray[np.bool_]:
    """Where a scan breaks between consecutive beams.

    Returns
    -------
    (max(N-1, 0),) bool: ``True`` at ``i`` when beams ``i`` and ``i+1`` belong to different
    objects: their end points are further apart than :func:`breakpoint_threshold`, or beams
    without return lie between them (angle gap > ``max_gap_steps`` nominal steps).
    """
    cfg = cfg or SegmentConfig()
    if kernels.enabled():  # the same numbers in one compiled call (_scan_kernels)
        from . import _scan_kernels  # noqa: PLC0415 - imports numba: only when turned on

        return _scan_kernels.breakpoints(*_kernel_args(scan, cfg))
    n = len(scan)
    if n < 2:
        return np.zeros(0, dtype=bool)
    a, p = scan.angles, scan.points
    dphi = a[1:] - a[:-1]  # np.diff's numbers, without its call overhead (every scan)
    least = float(dphi.min())
    out = dphi > cfg.max_gap_steps * least if n > 2 and least > 0.0 else None
    if out is None or out.any():
        step = _median(dphi) if n > 2 else float(dphi[0])
        step = step if step > 0 else URG_STEP
        out = dphi > cfg.max_gap_steps * step
    # else: no Δφ exceeds max_gap_steps × the least, so none exceeds it × the median either
    d = p[1:] - p[:-1]
    floor = 3.0 * cfg.sigma_r
    if least >= 0.0:
        # Beams in order of angle: every Δφ >= 0, so D_max >= 3σ_r and only the pairs further
        # apart than that can break; their gaps and D_max are the same numbers, computed on
        # fewer pairs (found by the squared gap, with a margin far above its rounding).
        d *= d
        i = np.flatnonzero(d[:, 0] + d[:, 1] > (0.999 * floor) ** 2)
        di = p[i + 1] - p[i]
        gap = np.hypot(di[:, 0], di[:, 1])
        out[i] |= gap > breakpoint_threshold(scan.ranges[i], dphi[i], cfg)
        return out
    gap = np.hypot(d[:, 0], d[:, 1])
    return (gap > breakpoint_threshold(scan.ranges[:-1], dphi, cfg)) | out


def _kernel_args(scan: Scan, cfg: SegmentConfig) -> tuple:
    """A scan and its settings as :mod:`._scan_kernels`' breakpoint kernels take them."""
    P, r, a = (
        np.ascontiguousarray(v, dtype=float) for v in (scan.points, scan.ranges, scan.angles)
    )
    if not (P.shape == (len(r), 2) and r.shape == a.shape == (len(r),)):  # the kernels index
        raise ValueError(
            f"Scan: points {P.shape}, ranges {r.shape}, angles {a.shape}: need (N, 2), (N,), (N,)"
        )
    c = (cfg.incidence_deg, cfg.sigma_r, cfg.max_gap_steps)
    return (P, r, a, *(float(v) for v in c), URG_STEP)


def segment(scan: Scan, cfg: SegmentConfig | None = None) -> list[NDArray[np.int64]]:
    """Cut a scan into candidate objects at breakpoints.

    Returns
    -------
    list of (n_i,) int arrays: indices into ``scan`` of each segment with at least
    ``cfg.min_points`` points, in order of increasing angle (right to left). Empty for an empty
    scan or when nothing is large enough.
    """
    return [np.arange(a, b) for a, b in _segment_bounds(scan, cfg or SegmentConfig())]


def _segment_bounds(scan: Scan, cfg: SegmentConfig) -> list[tuple[int, int]]:
    """:func:`segment` as ``(start, stop)`` index bounds: segment i is ``scan[start:stop]``."""
    if kernels.enabled():  # the same numbers in one compiled call (_scan_kernels)
        from . import _scan_kernels  # noqa: PLC0415 - imports numba: only when turned on

        args = (*_kernel_args(scan, cfg), int(cfg.min_points))
        return [(a, b) for a, b in _scan_kernels.segment_bounds(*args).tolist()]
    n = len(scan)
    if n == 0:
        return []
    cuts = (np.flatnonzero(breakpoints(scan, cfg)) + 1).tolist()
    return [(a, b) for a, b in zip([0, *cuts], [*cuts, n], strict=True) if b - a >= cfg.min_points]


def segment_extent(points: ArrayLike) -> float:
    """Largest distance between the first, last and middle points of a segment [m].

    A cheap size measure (a segment is ordered by angle): walls come out long, landmarks short.
    """
    p = np.asarray(points, dtype=float)
    if p.shape[0] < 2:
        return 0.0
    return _extent3(*p[[0, -1, p.shape[0] // 2]].tolist())


def _extent3(a: list[float], b: list[float], c: list[float]) -> float:
    """Largest distance between three points ``[x, y]`` [m]."""
    (ax, ay), (bx, by), (cx, cy) = a, b, c
    return max(
        math.hypot(ax - bx, ay - by), math.hypot(ax - cx, ay - cy), math.hypot(bx - cx, by - cy)
    )


def segment_extents(points: ArrayLike, segs: list[NDArray[np.int64]]) -> list[float]:
    """:func:`segment_extent` of every segment of a scan [m], in one gather.

    Parameters
    ----------
    points : (N, 2) scan points [m], ordered by bearing
    segs : index arrays of the scan's segments (:func:`segment`)
    """
    if not segs:
        return []
    q = np.asarray(points, dtype=float)[[i for s in segs for i in (s[0], s[-1], s[len(s) // 2])]]
    return _extents(q.tolist(), [len(s) for s in segs])


def _extents(q: list[list[float]], lengths: list[int]) -> list[float]:
    """Extents [m] of segments of ``lengths`` points from their first, last and middle points
    ``q`` (3 rows a segment, as :func:`_segment_ends` gives them)."""
    return [_extent3(*q[3 * j : 3 * j + 3]) if n >= 2 else 0.0 for j, n in enumerate(lengths)]


def _segment_ends(points: Array, bounds: list[tuple[int, int]]) -> list[list[float]]:
    """The first, last and middle points ``[x, y]`` [m] of each segment ``points[a:b]`` of
    ``bounds``, 3 rows a segment (one gather for the extents and the walls)."""
    return points[[i for a, b in bounds for i in (a, b - 1, a + (b - a) // 2)]].tolist()


def wall_directions(
    points: ArrayLike, segs: list[NDArray[np.int64]], min_length: float = 0.8
) -> Array:
    """Directions of straight wall pieces in a scan: ``(K, 3)`` rows ``[angle mod π, length, σ]``.

    Parameters
    ----------
    points : (N, 2) scan points in R [m], ordered by bearing
    segs : index arrays of the scan's segments (:func:`segment`)
    min_length : shortest wall piece [m] (first-to-last point)

    A segment counts when it has at least 15 points, is at least ``min_length`` long and is
    straight (RMS distance of its points from their principal line below 1 cm, so a rounded
    corner is not a wall). One that is not straight is cut at its corners
    (:func:`split_at_corners`) and each piece is tried the same way: in a room larger than
    aisl_lab two walls and their corner come as one unbroken segment. The angle is in R,
    wrapped to [-π/2, π/2) (a line has no sense).

    ``σ`` [rad] is the angle's standard error from the fit itself (total least squares):
    ``σ² = λ₀ / ((n − 2) λ₁)``, the scatter's eigenvalues across (λ₀) and along (λ₁) the line,
    i.e. the residual variance ``n λ₀ / (n − 2)`` over ``Σ (t_i − t̄)² = n λ₁`` (Deriche, Vaillant
    & Faugeras 1992; Arras & Siegwart 1997). A long, close wall is sharp, a short, far or
    foreshortened one is not: at 300 random poses of the simulator the sharpest wall's error
    over this σ has rms 0.96 in aisl_lab and in office (0.95 and 0.92 with their obstacles),
    where the σ themselves spread 0.3–0.9 mrad.
    """
    P = np.asarray(points, dtype=float)
    segs = [s for s in segs if len(s) >= 15]  # a wall has 15 points or more
    # the segments' points, one after the other: one scan of contiguous segments
    Q = P[np.concatenate(segs)] if segs else np.zeros((0, 2))
    bounds = list(itertools.pairwise(itertools.accumulate((len(s) for s in segs), initial=0)))
    return _wall_directions(Q, bounds, _segment_ends(Q, bounds), min_length)


def _walls_of_segment(
    P: Array, a: int, b: int, length: float, min_length: float
) -> list[tuple[float, float, float]]:
    """The walls of one segment ``P[a:b]`` (its ends ``length`` apart, at least ``min_length``):
    itself when straight, else its straight pieces (:func:`split_at_corners`)."""
    wall = _straight_wall(P[a:b], length)
    if wall is not None:
        return [wall]
    pieces = split_at_corners(P[a:b])
    if pieces == [(0, b - a)]:  # no corner: the segment itself, already found not straight
        return []
    out = []
    for i, k in pieces:
        (x0, y0), (x1, y1) = P[[a + i, a + k - 1]].tolist()
        piece = math.hypot(x1 - x0, y1 - y0)
        if not piece < min_length and (wall := _straight_wall(P[a + i : a + k], piece)) is not None:
            out.append(wall)
    return out


def _wall_directions(
    P: Array, bounds: list[tuple[int, int]], ends: list[list[float]], min_length: float = 0.8
) -> Array:
    """:func:`wall_directions` of the segments ``P[a:b]`` of ``bounds``, their
    :func:`_segment_ends` given."""
    if kernels.enabled() and P.ndim == 2 and P.shape[1] == 2:  # one compiled call
        from . import _scan_kernels  # noqa: PLC0415 - imports numba: only when turned on

        B = np.array(bounds, dtype=np.int64).reshape(-1, 2)
        return _scan_kernels.wall_directions(np.ascontiguousarray(P, dtype=float), B, min_length)
    out = []
    for j, (a, b) in enumerate(bounds):
        if b - a < 15:
            continue
        (x0, y0), (x1, y1) = ends[3 * j], ends[3 * j + 1]
        length = math.hypot(x1 - x0, y1 - y0)
        if not length < min_length:
            out += _walls_of_segment(P, a, b, length, min_length)
    return np.array(out).reshape(-1, 3)


def _sum_rows(p: Array) -> Array:
    """``p.sum(axis=0)`` of (n, d) points: the same numbers (both add the rows one after the
    other, tested), by einsum's loop from 128 rows on (a few times faster there, slower below).
    """
    return np.einsum("ij->j", p) if p.shape[0] >= 128 else p.sum(axis=0)


def _straight_wall(pts: Array, length: float) -> tuple[float, float, float] | None:
    """``(angle mod π, length, σ of the angle)`` of a long enough segment's points (n >= 3, 2)
    [m] when they are straight (:func:`wall_directions`), else None.

    Points at either end that lie off the fitted line by more than three robust standard
    deviations (1.4826 × the median absolute distance) are left out and the line is fitted
    again: seen obliquely, a corner's first points of the next wall stay in a piece that the
    corner split (:func:`split_at_corners`) cut only where a point lies 5 cm off the chord, and
    bias its direction (in the obstacle runs 48 % of the pieces used after a stop-and-turn held
    such points). At most a quarter of the points go from each end.
    """
    fit = _tls_line(pts)
    if fit is None:
        return None
    n = len(pts)
    ang, w0, w1, c = fit
    dist = np.abs(c[:, 0] * -math.sin(ang) + c[:, 1] * math.cos(ang))
    thr = 3.0 * 1.4826 * _median(dist)
    if not (dist[0] <= thr and dist[-1] <= thr):  # else both ends are on the line: keep all
        on = dist <= thr
        i0 = int(np.argmax(on))  # the first point on the line, from each end
        i1 = n - int(np.argmax(on[::-1]))
        if i0 > n // 4 or n - i1 > n // 4 or i1 - i0 < 15:
            return None  # more than a corner's few points off the line: not one wall
        fit = _tls_line(pts[i0:i1])
        if fit is None:
            return None
        ang, w0, w1, _ = fit
        n = i1 - i0
    sigma = math.sqrt(w0 / ((n - 2) * w1))
    return ((ang + math.pi / 2) % math.pi - math.pi / 2, length, sigma)


def _tls_line(pts: Array) -> tuple[float, float, float, Array] | None:
    """Total-least-squares line of points (n >= 3, 2) [m]: ``(direction [rad], variance
    across it λ₀, variance along it λ₁ [m²], the points less their mean (n, 2))``, or None when
    they are not straight (rms distance from the line above 1 cm, so a rounded corner is not a
    wall)."""
    n = len(pts)
    mean = _sum_rows(pts) / n  # .mean's value, without its call overhead
    c = pts - mean
    (a, b), (_, d) = (c.T @ c).tolist()
    a, b, d = a / n, b / n, d / n  # the scatter over n, as floats (the same divisions)
    # the 2 × 2 scatter's eigen-decomposition in closed form: the eigenvalues across (w0) and
    # along (w1) the principal line, and its direction ½ atan2(2b, a − d)
    half = math.hypot(0.5 * (a - d), b)
    w0 = max(0.5 * (a + d) - half, 0.0)
    if math.sqrt(w0) > 0.01:
        return None
    return 0.5 * math.atan2(2.0 * b, a - d), w0, 0.5 * (a + d) + half, c


def split_at_corners(
    points: ArrayLike, tol: float = 0.05, min_points: int = 15, max_depth: int = 2
) -> list[tuple[int, int]]:
    """Cut a run of scan points at its corners: the iterative end-point fit.

    The textbook split step of line extraction (Duda & Hart 1973; Ramer 1972, Douglas &
    Peucker 1973; compared with other line extractors by Nguyen et al., IROS 2005): while the
    point farthest from the chord of a piece is more than ``tol`` away, cut the piece there (the
    corner point goes to both sides). A straight wall is one piece, a corner two.

    Parameters
    ----------
    points : (N, 2) consecutive scan points [m], in bearing order
    tol : largest distance from the chord of a straight piece [m]: 5 cm, five times the
        URG-04LX's 1 cm range noise below 1 m, far below what a corner of two walls gives
    min_points : pieces with fewer points are dropped
    max_depth : cuts of a cut at most this deep (2: up to four pieces, a U of walls and more):
        a far wall's range noise (1 % of the range) must not cut it into crumbs

    Returns
    -------
    ``[(start, stop), ...]`` in order: piece i is ``points[start:stop]``
    """
    P = np.asarray(points, dtype=float)
    out: list[tuple[int, int]] = []
    todo = [(0, len(P), 0)]
    while todo:
        a, b, depth = todo.pop()
        if b - a < min_points:
            continue
        (x0, y0), (x1, y1) = P[a].tolist(), P[b - 1].tolist()
        dx, dy = x1 - x0, y1 - y0
        chord = math.hypot(dx, dy)
        if chord == 0.0:
            continue
        q = P[a:b]
        dist = np.abs((q[:, 0] - x0) * dy - (q[:, 1] - y0) * dx)  # × chord
        i = int(dist.argmax())
        if depth < max_depth and dist[i] > tol * chord and 0 < i < b - a - 1:
            todo += [(a + i, b, depth + 1), (a, a + i + 1, depth + 1)]
        else:
            out.append((a, b))
    return sorted(out)
