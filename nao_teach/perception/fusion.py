"""Landmark or obstacle? Camera detections matched to laser objects (paper Fig. 7).

The camera knows *what* an object is but not how far; the laser knows *where* it is but not what.
:func:`match_by_bearing` pairs each camera detection with a laser object one to one (Hungarian
assignment on the bearing difference, within a gate); a laser object paired with a recognised
landmark becomes a landmark measurement ``(id, range, bearing, covariance)`` for the EKF, every
other laser object is an obstacle. :func:`perceive` is the whole step: laser rows + camera
detections → (landmark measurements, obstacles). Pure numpy + scipy.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

from .. import kernels
from ..checks import is_finite_real
from ..estimation.ekf_slam import LandmarkMeasurement
from ..geometry import wrap_angle, wrap_angle_scalar
from ..hardware import URG_STEP
from .kmeans import KMeans, choose_k
from .objects import (
    LaserObject,
    ObjectConfig,
    _center_cov,
    _known_radius_center,
    _known_radius_points,
    _object_from_points,
    _range_bearing_cov,
    object_from_points,
)
from .scan import (
    Scan,
    SegmentConfig,
    _extents,
    _segment_bounds,
    _segment_ends,
    _wall_directions,
    filter_angle,
    filter_range,
    rows_to_scan,
)
from .vision import NAO_HFOV, Detection

__all__ = [
    "LandmarkMeasurement",
    "FusionConfig",
    "PerceptionConfig",
    "match_by_bearing",
    "fuse",
    "laser_objects",
    "scan_objects",
    "perceive",
    "LaserSettings",
    "LASER_EDGE",
    "ScanPerception",
    "known_radius_measurement",
    "perceive_points",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FusionConfig:
    """Matching camera detections to laser objects.

    Attributes
    ----------
    max_bearing_diff : gate on |bearing difference| [rad] (0.1 rad ≈ 6°: the camera's bearing
        is good to a pixel or two, a laser object's to a beam or two; the margin covers a blob
        cut by an occluder)
    landmark_radius : known radius of round landmarks [m] (one for all or per id); the matched
        object's centre is then refitted with it (removes the arc-centroid bias)
    camera_only : also report recognised landmarks the laser does not see (beyond its range)
        when the detection carries a range (from a NAOmark's size or a learnt width)
    camera_range_rel_sigma : relative range std of such camera-only measurements
    camera_bearing_sigma : bearing std of camera-only measurements [rad]
    range_gate : ``(abs [m], rel)``: a detection with a range matches only laser objects within
        ``abs + rel * range`` of it
    """

    max_bearing_diff: float = 0.1
    range_gate: tuple[float, float] = (0.15, 0.25)
    landmark_radius: float | Mapping[int, float] | None = None
    camera_only: bool = False
    camera_range_rel_sigma: float = 0.1
    camera_bearing_sigma: float = 0.01


def match_by_bearing(
    det_bearings: ArrayLike,
    obj_bearings: ArrayLike,
    max_diff: float,
    det_ranges: ArrayLike | None = None,
    obj_ranges: ArrayLike | None = None,
    range_gate: tuple[float, float] = (0.15, 0.25),
) -> list[tuple[int, int]]:
    """One-to-one pairs ``(i_detection, j_object)`` minimising the total |bearing difference|.

    Hungarian assignment (``scipy.optimize.linear_sum_assignment``) on the wrapped bearing
    differences; pairs farther apart than ``max_diff`` [rad] are not matched (a gated-out pair
    costs more than any admissible one, so the gate never forces a worse admissible match).
    When a detection knows its range (NaN where not), a pair whose ranges differ by more than
    ``range_gate[0] + range_gate[1] * range`` [m] is gated out too: a landmark beyond the laser's
    reach must not take the obstacle in front of it.
    """
    a = np.asarray(det_bearings, dtype=float).reshape(-1)
    b = np.asarray(obj_bearings, dtype=float).reshape(-1)
    if a.size == 0 or b.size == 0:
        return []
    cost = np.abs(wrap_angle(a[:, None] - b[None, :]))
    ok = cost <= max_diff
    if det_ranges is not None and obj_ranges is not None:
        dr = np.asarray(det_ranges, dtype=float).reshape(-1)
        orr = np.asarray(obj_ranges, dtype=float).reshape(-1)
        with np.errstate(invalid="ignore"):
            far = np.abs(dr[:, None] - orr[None, :]) > range_gate[0] + range_gate[1] * dr[:, None]
        ok &= ~(far & np.isfinite(dr)[:, None])
    return _assign(cost, ok)


def _assign(cost: Array, ok: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """The admissible pairs ``(i, j)`` (``ok``) of a least-``cost`` one-to-one assignment."""
    big = 1e6 + cost.max()
    rows, cols = linear_sum_assignment(np.where(ok, cost, big))
    return [(int(i), int(j)) for i, j in zip(rows, cols, strict=True) if ok[i, j]]


def _match_by_bearing_floats(
    det_bearings: list[float],
    obj_bearings: list[float],
    max_diff: float,
    det_ranges: list[float],
    obj_ranges: list[float],
    range_gate: tuple[float, float],
) -> list[tuple[int, int]]:
    """:func:`match_by_bearing` of a few detections and objects given as float lists (the
    mission's every period: numpy's per-call cost dominates at this size).

    The cost and gate are the same numbers, worked out in floats
    (:func:`~nao_teach.geometry.wrap_angle_scalar`); when the admissible pairs are already one
    to one (each detection and object in at most one), they are the answer: an assignment
    that dropped one of them would pay the gated-out cost instead, more than all admissible
    costs together. Otherwise the Hungarian assignment of :func:`match_by_bearing` decides.
    """
    if not det_bearings or not obj_bearings:
        return []
    g0, g1 = range_gate
    cost = [[abs(wrap_angle_scalar(a - b)) for b in obj_bearings] for a in det_bearings]
    ok = []
    for ci, dr in zip(cost, det_ranges, strict=True):
        okr = [c <= max_diff for c in ci]
        if math.isfinite(dr):  # a detection with a range: gate the objects' ranges too
            lim = g0 + g1 * dr
            okr = [o and not abs(dr - r) > lim for o, r in zip(okr, obj_ranges, strict=True)]
        ok.append(okr)
    pairs = [(i, j) for i, okr in enumerate(ok) for j, o in enumerate(okr) if o]
    if len({i for i, _ in pairs}) == len(pairs) == len({j for _, j in pairs}):
        return pairs
    return _assign(np.array(cost), np.array(ok))


def _radius_of(cfg: FusionConfig, lid: int) -> float | None:
    r = cfg.landmark_radius
    return r.get(lid) if isinstance(r, Mapping) else r


def fuse(
    detections: Sequence[Detection],
    objects: Sequence[LaserObject],
    cfg: FusionConfig | None = None,
    object_cfg: ObjectConfig | None = None,
) -> tuple[list[LandmarkMeasurement], list[LaserObject]]:
    """Landmark or obstacle? (paper Fig. 7).

    Parameters
    ----------
    detections : camera detections (recognised landmarks have an ``id``; ``id=None`` are
        unknown objects)
    objects : laser objects in R

    Returns
    -------
    measurements : one per recognised landmark matched to a laser object, sorted by id
    obstacles : the laser objects not matched to a recognised landmark
    """
    cfg = cfg or FusionConfig()
    dets = list(detections)
    objs = list(objects)
    pairs = _match_by_bearing_floats(
        [float(d.bearing) for d in dets],
        [float(o.bearing) for o in objs],
        cfg.max_bearing_diff,
        [math.nan if d.range is None else float(d.range) for d in dets],
        [float(o.range) for o in objs],
        cfg.range_gate,
    )
    meas: list[LandmarkMeasurement] = []
    used: set[int] = set()
    matched_dets: set[int] = set()
    for i, j in pairs:
        d = dets[i]
        matched_dets.add(i)
        if d.id is None:
            continue  # an unknown blob: its laser object stays an obstacle
        o = objs[j]
        rad = _radius_of(cfg, d.id)
        if rad is not None:
            o = object_from_points(o.points, radius=rad, cfg=object_cfg)
        meas.append(LandmarkMeasurement(np.array([o.range, o.bearing]), o.cov, int(d.id), "laser"))
        used.add(j)
    if cfg.camera_only:
        for i, d in enumerate(dets):
            if i in matched_dets or d.id is None or d.range is None or d.truncated:
                continue
            sr = cfg.camera_range_rel_sigma * d.range
            cov = np.diag([sr * sr, cfg.camera_bearing_sigma**2])
            z = np.array([float(d.range), d.bearing])
            meas.append(LandmarkMeasurement(z, cov, int(d.id), "camera"))
    obstacles = [o for j, o in enumerate(objs) if j not in used]
    # one measurement per id: keep the laser one, else the first
    best: dict[int, LandmarkMeasurement] = {}
    for m in meas:
        if m.id not in best or (best[m.id].source == "camera" and m.source == "laser"):
            best[m.id] = m
    return [best[k] for k in sorted(best)], obstacles


@dataclass(frozen=True)
class PerceptionConfig:
    """Settings of the whole perception step (:func:`perceive`).

    Attributes
    ----------
    min_range, max_range : laser range filter [m] (paper Table 3: 0.02–1.5 m)
    min_angle, max_angle : laser angle filter [rad] (paper Table 3: −90°…90°)
    segment : breakpoint detector settings
    max_object_size : segments longer than this [m] are walls, not objects
    single_object_size : without a camera count, a segment no longer than this [m] is one
        object (k is only searched when a segment could hold two)
    camera_hfov : the camera's horizontal field of view [rad]
    k_max : largest k tried by the automatic choice (silhouette)
    k_search_n_init : k-means restarts per candidate k in that search
    n_init : k-means restarts
    seed : k-means seed (every call with the same input gives the same output)
    objects, fusion : object extraction and matching settings
    """

    min_range: float = 0.02
    max_range: float = 1.5
    min_angle: float = -math.pi / 2
    max_angle: float = math.pi / 2
    segment: SegmentConfig = field(default_factory=SegmentConfig)
    max_object_size: float = 0.5
    single_object_size: float = 0.3
    camera_hfov: float = NAO_HFOV
    k_max: int = 6
    k_search_n_init: int = 3
    n_init: int = 10
    seed: int = 0
    objects: ObjectConfig = field(default_factory=ObjectConfig)
    fusion: FusionConfig = field(default_factory=FusionConfig)


def laser_objects(
    rows: ArrayLike,
    camera_bearings: Sequence[float] | None = None,
    cfg: PerceptionConfig | None = None,
) -> list[LaserObject]:
    """Laser rows → objects: filter, segment, drop walls, k-means, one object per cluster.

    See :func:`scan_objects` for how k is chosen.
    """
    cfg = cfg or PerceptionConfig()
    scan = rows_to_scan(rows)
    scan = filter_angle(
        filter_range(scan, cfg.min_range, cfg.max_range), cfg.min_angle, cfg.max_angle
    )
    return scan_objects(scan, camera_bearings, cfg)


def scan_objects(
    scan: Scan,
    camera_bearings: Sequence[float] | None = None,
    cfg: PerceptionConfig | None = None,
    segments: list[NDArray[np.int64]] | None = None,
) -> list[LaserObject]:
    """A (filtered) :class:`~nao_teach.perception.scan.Scan` → objects, sorted by bearing.

    Segments at breakpoints, drops segments longer than ``max_object_size`` (walls), clusters
    the remaining points with k-means (eqs. 7–8) and turns each cluster into a
    :class:`~nao_teach.perception.objects.LaserObject`.

    Choosing k: when the camera sees objects, k is the camera's count *per laser segment*
    (each segment holds at least one object, and as many as the camera sees within its bearing
    span), so a detection beyond the laser's range or outside its view does not split a laser
    object in two, while two objects that touch in the laser's view are told apart. Without
    camera detections k is chosen automatically: one object per segment when no segment is
    longer than ``single_object_size``, else by silhouette (:func:`choose_k`) over
    ``n_segments … n_segments + 2`` (objects the laser sees apart are apart).

    ``segments``: the scan's :func:`~nao_teach.perception.scan.segment` when the caller has
    them already (the same result, one segmentation fewer).
    """
    cfg = cfg or PerceptionConfig()
    if segments is None:
        bounds = _segment_bounds(scan, cfg.segment)
    else:  # the segments' points, in their order, as one scan of contiguous segments
        idx = np.concatenate(segments) if segments else np.zeros(0, dtype=np.intp)
        scan = Scan(scan.points[idx], scan.ranges[idx], scan.angles[idx], scan.n_dropped)
        stops = np.cumsum([len(s) for s in segments]).tolist()
        bounds = list(zip([0, *stops[:-1]], stops, strict=True))
    ends = _segment_ends(scan.points, bounds)
    return _scan_objects(scan, camera_bearings, cfg, bounds, ends)[0]


def _scan_objects(
    scan: Scan,
    camera_bearings: Sequence[float] | None,
    cfg: PerceptionConfig,
    bounds: list[tuple[int, int]],
    ends: list[list[float]],
    exact_angles: bool = False,
    window: tuple[float, float] | None = None,
) -> tuple[list[LaserObject], list[tuple[float, float]]]:
    """:func:`scan_objects` of the segments ``scan[a:b]`` of ``bounds`` (their
    :func:`~nao_teach.perception.scan._segment_ends` given), with each object's least and
    largest point bearing [rad] when ``exact_angles``: the scan's angles are then ``arctan2``
    of its points (:func:`_scan_of_points`), so they are read, not computed again.

    ``window = (lo, hi)`` (with ``exact_angles``): only the objects whose points' bearings
    all lie strictly between ``lo`` and ``hi`` [rad] are made and returned (the others are
    dropped by the caller: their centres and covariances are not worked out).
    """
    extents = _extents(ends, [b - a for a, b in bounds])
    keep = [i for i, e in enumerate(extents) if e <= cfg.max_object_size]
    segs = [bounds[i] for i in keep]
    if not segs:
        return [], []
    P = scan.points
    parts = [P[a:b] for a, b in segs]
    pts = np.concatenate(parts) if len(parts) > 1 else parts[0].copy()
    n_pts = pts.shape[0]  # the points of one scan are distinct (one per bearing)
    if not np.isfinite(pts).all():  # checked once here, not again for each object
        raise ValueError("scan_objects: the scan's points contain NaN/inf")
    lengths = [b - a for a, b in segs]
    if camera_bearings is not None or exact_angles:
        # a few detections and segments: counted in floats (numpy's per-call cost dominates)
        a_ends = scan.angles[[i for a, b in segs for i in (a, b - 1)]].tolist()
        spans = list(zip(a_ends[::2], a_ends[1::2], strict=True))
    if camera_bearings is not None:
        cam = np.asarray(camera_bearings, dtype=float).reshape(-1).tolist()
        gate = cfg.fusion.max_bearing_diff
        k = sum(max(1, sum(lo - gate <= c <= hi + gate for c in cam)) for lo, hi in spans)
    elif all(extents[i] <= cfg.single_object_size for i in keep):
        k = len(segs)  # every segment is too small to hold two objects: nothing to choose
    else:
        # Some segment may hold touching objects: silhouette over k = n_segs … n_segs + 2
        # (never fewer clusters than segments), capped by k_max.
        lo = len(segs)
        ks = range(max(lo, 2), max(lo, min(cfg.k_max, lo + 2)) + 1)
        if any(c > lo for c in ks):
            k = choose_k(
                pts, ks, object_size=0.0, n_init=cfg.k_search_n_init, random_state=cfg.seed
            )
        else:
            # choose_k can only answer lo or 1, and k is raised to lo below: its fits would
            # not change k, and skipping them draws from no shared stream (its rng is per call)
            k = lo
    k = min(max(k, len(segs)), n_pts)
    seg_of = None
    means: list[Array | None] | None = None
    if k == len(segs):
        # The segments are the clusters' starting means: k-means (eqs. 7–8) only polishes them.
        # sum / n: what .mean gives, bit for bit, without its per-call overhead (hot path)
        if kernels.enabled():  # the same sums in one compiled call (_fusion_kernels)
            from . import _fusion_kernels  # noqa: PLC0415 - imports numba: only when turned on

            init = _fusion_kernels.segment_means(pts, np.array(lengths, dtype=np.int64))
            means = list(init)
        else:
            means = [g.sum(axis=0) / len(g) for g in parts]
            init = np.array(means)
        seg_of = np.repeat(np.arange(k), lengths)
        if _segments_are_the_clusters(pts, init, seg_of):
            labels = seg_of  # what k-means converges to from there, at its first assignment
        else:
            labels = KMeans(k, init=init, n_init=1, random_state=cfg.seed).fit(pts).labels_
    else:
        labels = KMeans(k, n_init=cfg.n_init, random_state=cfg.seed).fit(pts).labels_
    if labels is seg_of:  # the clusters are the segments: contiguous runs of pts (checked)
        stops = list(itertools.accumulate(lengths))  # a few ints: no array round trip
        groups = [pts[a:b] for a, b in zip([0, *stops[:-1]], stops, strict=True)]
    else:
        means = None
        sel = [m for m in (labels == i for i in range(k)) if m.any()]
        groups = [pts[m] for m in sel]
        if exact_angles:  # a cluster's points keep the scan's order: its bearings increase
            ang = scan.angles[np.concatenate([np.arange(a, b) for a, b in segs])]
            spans = [(float(g[0]), float(g[-1])) for g in (ang[m] for m in sel)]
    if not exact_angles:
        spans = [None] * len(groups)
    made = zip(groups, means or [None] * len(groups), spans, strict=True)
    if window is not None:
        lo, hi = window
        made = [(g, mu, sp) for g, mu, sp in made if sp[0] > lo and sp[1] < hi]
        spans = [sp for _, _, sp in made]
    objs = [_object_from_points(g, None, cfg.objects, mu, sp) for g, mu, sp in made]
    order = sorted(range(len(objs)), key=lambda i: objs[i].bearing)
    return [objs[i] for i in order], [spans[i] for i in order] if exact_angles else []


def _segments_are_the_clusters(
    pts: Array, means: Array, seg_of: NDArray[np.int64], margin: float = 1e-4
) -> bool:
    """True when every point is nearer its own segment's mean than any other, by ``margin`` [m²].

    Lloyd's loop started at the segment means then assigns each point to its own segment, the
    means of that assignment are the segment means again, and the loop has converged: its
    labels are the segments, so the fit can be skipped (the same answer, not an approximation).
    The margin is far above the rounding of a float32 distance kernel (~1e-5 m² at 4 m), so
    the kernel cannot see a tie that this test missed.
    """
    if kernels.enabled():  # the same test in one compiled call (_fusion_kernels)
        from . import _fusion_kernels  # noqa: PLC0415 - imports numba: only when turned on

        return _fusion_kernels.segments_are_the_clusters(pts, means, seg_of, float(margin))
    if means.shape[0] == 1:
        return True
    d = np.square(pts[:, None, :] - means[None])
    d2 = d[..., 0] + d[..., 1]  # (N, k): the sum over x, y (a 2-term sum is one addition)
    rows = np.arange(pts.shape[0])
    own = d2[rows, seg_of].copy()
    d2[rows, seg_of] = np.inf
    return bool(np.all(d2.min(axis=1) > own + margin))


def perceive(
    rows: ArrayLike,
    detections: Sequence[Detection] = (),
    cfg: PerceptionConfig | None = None,
) -> tuple[list[LandmarkMeasurement], list[LaserObject]]:
    """The whole perception step: laser rows + camera detections → (landmarks, obstacles).

    Parameters
    ----------
    rows : ``ALMemory.getData("Device/Laser/Value")`` rows (DESIGN.md §4)
    detections : from :func:`~nao_teach.perception.vision.recognise` or
        :func:`~nao_teach.perception.vision.detections_from_landmark_detected`

    Returns
    -------
    landmark measurements (id, range, bearing, cov) sorted by id, and obstacles (laser objects
    not recognised as landmarks).
    """
    cfg = cfg or PerceptionConfig()
    dets = list(detections)
    # The camera's count applies only to what the laser can also see: detections whose range
    # is known to be beyond the laser's are left out of it.
    cam = [d.bearing for d in dets if d.range is None or d.range <= 1.2 * cfg.max_range]
    objs = laser_objects(rows, cam if dets else None, cfg)
    return fuse(dets, objs, cfg.fusion, cfg.objects)


# ------------------------------------------------------------------- points in R → SLAM input


#: |angle| [rad] of the default opening, just inside the URG-04LX's steps 44…725 (±2.09 rad);
#: an object nearer than 3 beams to the opening's edge is cut by it (its centre is biased)
LASER_EDGE = 2.09


@dataclass(frozen=True)
class LaserSettings:
    """The laser head's settings and how its points become landmark measurements
    (:func:`perceive_points`; the mission's ``laser`` group).

    Attributes
    ----------
    laser_range_mm, laser_angle : ALLaser settings; default the URG-04LX's rated 4 m over
        ±2.09 rad. Paper Table 3's 20–1500 mm over ±90° also runs, but in aisl_lab the second
        landmark is then first ranged only after the pose has drifted, and the map inherits it
    objects : object settings. A landmark's R is the least-squares covariance of its
        known-radius centre fit (:func:`known_radius_measurement`) plus this noise floor: by
        default 1 mm, 0.1 % and 0.5 mrad, what is left after the fit in the simulator, whose
        URG errors are independent from beam to beam. A real URG-04LX errs by surface (colour,
        incidence) too, the same way on all the beams of one object: on a robot use the spec
        as the floor, ``ObjectConfig()``
    max_object_size : laser segments longer than this [m] are walls, not objects
    shape_residual_in_r : add the residual of the points about the landmark's assumed circle,
        beyond the beams' noise, to R as a position variance (a box taken for a circle is
        biased by about as much, the same way in every scan)
    laser_sigma : the beams' range noise std ``(σ_min [m], σ_rel)``: ``max(σ_min, σ_rel r)``,
        the URG-04LX's ±10 mm / ±1 % read as ±2σ (the simulator's ``LaserConfig``)
    camera_bearing_sigma : bearing noise of camera-only measurements [rad] (no laser head)
    camera_range_frac : camera-only range noise as a fraction of the range
    """

    laser_range_mm: tuple[int, int] = (20, 4000)
    laser_angle: tuple[float, float] = (-LASER_EDGE, LASER_EDGE)
    objects: ObjectConfig = ObjectConfig(sigma_r_min=0.001, sigma_r_rel=0.001, sigma_phi=0.0005)
    max_object_size: float = 0.6
    shape_residual_in_r: bool = True
    laser_sigma: tuple[float, float] = (0.005, 0.005)
    camera_bearing_sigma: float = 0.01
    camera_range_frac: float = 0.05

    def __post_init__(self) -> None:
        v = self.laser_sigma
        ok = len(v) == 2 if isinstance(v, tuple | list) else False
        if not (ok and all(is_finite_real(a) and a >= 0 for a in v)):
            raise ValueError(f"LaserSettings.laser_sigma: must be 2 finite numbers >= 0, got {v!r}")
        for name in ("camera_bearing_sigma", "camera_range_frac"):
            a = getattr(self, name)
            if not (is_finite_real(a) and a >= 0):
                raise ValueError(f"LaserSettings.{name}: must be a finite number >= 0, got {a!r}")


@dataclass(frozen=True)
class ScanPerception:
    """What one period's perception gives (:func:`perceive_points`).

    ``landmarks``: :class:`LandmarkMeasurement` list (labelled ones, then ``id=None`` laser
    objects); ``obstacles`` (K, 2) [m, R] centres with ``obstacle_radii`` (K,) [m]; ``points``
    (N, 2) the laser points used; ``walls`` (K, 3) rows ``[direction mod π [rad], length [m],
    σ of the direction [rad]]`` of straight wall pieces in R
    (:func:`~nao_teach.perception.scan.wall_directions`).
    """

    landmarks: list[LandmarkMeasurement]
    obstacles: Array
    obstacle_radii: Array
    points: Array
    walls: Array = field(default_factory=lambda: np.zeros((0, 3)))


def known_radius_measurement(
    points: Array, radius: float, cfg: LaserSettings | None = None
) -> tuple[Array, Array]:
    """A landmark's ``z = [r, φ]`` (2,) and ``R`` (2, 2) from its laser points (n, 2) in R.

    The centre is fitted with the landmark's known ``radius`` [m]
    (:func:`~nao_teach.perception.objects.fit_circle_known_radius`: neither the arc-centroid
    bias nor a free fit's noise bias, which pulls the centre toward the robot), and ``R`` is
    that fit's least-squares covariance from the beams' range noise ``σ_b`` (``laser_sigma``;
    :func:`~nao_teach.perception.objects.known_radius_center_cov`), propagated to
    range–bearing, plus the noise floor of ``cfg.objects``.

    With ``shape_residual_in_r``, a landmark that is not the assumed circle (a box) leaves
    residuals about the fitted circle beyond the beams' own noise ``σ_b``:
    ``e² = max(0, rms² − σ_b² (n − 2)/n)``. Its centre is then off by up to about twice that
    (measured on the office's two boxes: 1–1.8 e), in the same direction scan after scan, so
    ``(2e)²`` enters ``R`` as a position variance: on range, and over r² on bearing. A circle
    adds about nothing.
    """
    cfg = cfg or LaserSettings()
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    # fit_circle_known_radius and known_radius_center_cov, sharing the offsets of the points
    # from the fitted centre and their ranges (the same numbers, computed once)
    XY = _known_radius_points(p, radius)
    if kernels.enabled():  # the same arithmetic in one compiled call (_objects_kernels)
        from . import _objects_kernels  # noqa: PLC0415 - imports numba: only when turned on

        o = cfg.objects
        s_min, s_rel = (float(v) for v in cfg.laser_sigma)
        return _objects_kernels.known_radius_measurement(
            np.ascontiguousarray(p), float(radius), s_min, s_rel, float(o.sigma_r_min),
            float(o.sigma_r_rel), float(o.sigma_phi), bool(cfg.shape_residual_in_r), 8,
        )  # fmt: skip
    cx, cy = _known_radius_center(p, XY, radius, 8)
    x, y = XY
    dx, dy = x - cx, y - cy
    dist = np.hypot(dx, dy)
    res = dist - radius
    n = p.shape[0]
    rms = math.sqrt(float(res @ res) / n)
    r = float(np.hypot(cx, cy))
    z = np.array([r, math.atan2(cy, cx)])
    ranges = np.hypot(x, y)
    s_b = np.maximum(cfg.laser_sigma[0], cfg.laser_sigma[1] * ranges)
    cov = _center_cov(x, y, dx, dy, dist, ranges, s_b**2)
    if cov is None or not all(math.isfinite(v) for v in cov):
        # one point: the spread of a beam around the rim
        v = radius**2 + float(s_b.max()) ** 2
        cov = (v, 0.0, v)
    c00, c01, c11 = cov
    R = _range_bearing_cov(cx, cy, c00, c01, c01, c11, cfg.objects)
    if cfg.shape_residual_in_r and n > 2:
        excess2 = max(0.0, rms**2 - float((s_b @ s_b) / n) * (n - 2) / n)
        R[0, 0] += 4.0 * excess2
        R[1, 1] += 4.0 * excess2 / max(r, 1e-3) ** 2
    return z, R


def _chord(pts: Array) -> float:
    """Distance between a point run's first and last points [m]."""
    return float(np.hypot(*(pts[-1] - pts[0]))) if len(pts) >= 2 else 0.0


def _scan_of_points(P: Array) -> Scan:
    """Points in R (N, 2), in any order → a :class:`Scan` sorted by bearing."""
    if kernels.enabled():  # the ranges, bearings and order test in one compiled call
        from . import _fusion_kernels  # noqa: PLC0415 - imports numba: only when turned on

        ranges, angles, in_order = _fusion_kernels.polar_of_points(np.ascontiguousarray(P))
        if in_order:
            return Scan(P, ranges, angles)
    else:
        ranges = np.hypot(P[:, 0], P[:, 1])
        angles = np.arctan2(P[:, 1], P[:, 0])
    if P.shape[0] < 2 or (angles[1:] - angles[:-1]).min() >= 0.0:
        return Scan(P, ranges, angles)  # a laser's points come in order: the sort is the same
    order = np.argsort(angles, kind="stable")
    return Scan(P[order], ranges[order], angles[order])


def _nearest_in_bearing(objs: Sequence[LaserObject], bearing: float) -> LaserObject:
    """The first of ``objs`` nearest ``bearing`` [rad] (the first with exactly that bearing)."""
    b = float(bearing)
    for o in objs:
        if o.bearing == b:
            return o
    return min(objs, key=lambda o: abs(wrap_angle_scalar(o.bearing - b)))


#: ``(settings, their PerceptionConfig)`` of the last call: a mission passes the same frozen
#: settings object every period, so the config is made once, not every period
_LAST_PERCEPTION_CONFIG: tuple[LaserSettings | None, PerceptionConfig | None] = (None, None)


def _perception_config_of(cfg: LaserSettings) -> PerceptionConfig:
    """The :class:`PerceptionConfig` of :func:`perceive_points` for ``cfg``, the same object
    again for the same settings object. No landmark radii for :func:`fuse`:
    :func:`known_radius_measurement` fits each match once."""
    global _LAST_PERCEPTION_CONFIG
    last, pcfg = _LAST_PERCEPTION_CONFIG
    if last is not cfg or pcfg is None:
        pcfg = PerceptionConfig(max_object_size=cfg.max_object_size, objects=cfg.objects)
        _LAST_PERCEPTION_CONFIG = (cfg, pcfg)
    return pcfg


def _camera_only(detections: Sequence[Detection], cfg: LaserSettings) -> list[LandmarkMeasurement]:
    """No laser: a measurement per detection that knows its range (from the mark's size)."""
    out = []
    for d in detections:
        if d.range is None:
            continue
        s_r = cfg.camera_range_frac * d.range
        R_cam = np.diag([s_r**2, cfg.camera_bearing_sigma**2])
        z = np.array([d.range, d.bearing])
        out.append(LandmarkMeasurement(z, R_cam, d.id, "camera"))
    return out


def perceive_points(
    points_R: ArrayLike,
    detections: Sequence[Detection],
    mark_radius: Callable[[int], float],
    cfg: LaserSettings | None = None,
) -> ScanPerception:
    """Camera + laser points → landmark measurements and obstacles (the decision of Fig. 7).

    The points become a :class:`~nao_teach.perception.scan.Scan`, which :func:`scan_objects`
    cuts at breakpoints and groups by k-means (eqs. 7–8, k from the camera's count per
    segment) into objects; objects cut by the edge of the opening angle (their centre is
    biased) are dropped; :func:`fuse` matches the rest to the camera's detections by bearing,
    and each matched object's centre is fitted with the mark's known radius
    (:func:`known_radius_measurement`, no arc-centroid bias).

    Parameters
    ----------
    points_R : (N, 2) laser points in R [m] (after ALLaser's filters)
    detections : camera detections of this period (:class:`~nao_teach.perception.vision.Detection`)
    mark_radius : ``mark_radius(id) -> radius`` [m] of a landmark
    cfg : LaserSettings

    Returns
    -------
    ScanPerception
        One measurement per labelled landmark; objects no mark labelled are ``obstacles`` and
        also ``id=None`` measurements carrying their points; with no laser points at all,
        camera-only measurements (range from the mark's size).
    """
    cfg = cfg or LaserSettings()
    P = np.asarray(points_R, dtype=float).reshape(-1, 2)
    dets = list(detections)
    if not len(P):
        return ScanPerception(_camera_only(dets, cfg), np.zeros((0, 2)), np.zeros(0), P)
    scan = _scan_of_points(P)
    pcfg = _perception_config_of(cfg)
    bounds = _segment_bounds(scan, pcfg.segment)
    ends = _segment_ends(scan.points, bounds)
    walls = _wall_directions(scan.points, bounds, ends)
    cam = [d.bearing for d in dets] if dets else None
    lo = max(float(cfg.laser_angle[0]), -LASER_EDGE) + 3 * URG_STEP
    hi = min(float(cfg.laser_angle[1]), LASER_EDGE) - 3 * URG_STEP
    # an object cut by the edge of the opening (its points' bearings reach it) is dropped
    candidates = _scan_objects(scan, cam, pcfg, bounds, ends, exact_angles=True, window=(lo, hi))[0]
    meas, rest = fuse(dets, candidates, pcfg.fusion, cfg.objects)
    out: list[LandmarkMeasurement] = []
    for m in meas:  # m carries its object's bearing exactly: the first such candidate
        o = _nearest_in_bearing(candidates, m.bearing)
        z, R = known_radius_measurement(o.points, mark_radius(m.id), cfg)
        out.append(LandmarkMeasurement(z, R, m.id))
    obs, radii = [], []
    for o in rest:
        obs.append(o.center)
        radii.append(o.radius if o.radius is not None else 0.5 * _chord(o.points))
        z = np.array([o.range, o.bearing])
        out.append(LandmarkMeasurement(z, o.cov, None, points=o.points))
    return ScanPerception(out, np.array(obs).reshape(-1, 2), np.array(radii), P, walls)
