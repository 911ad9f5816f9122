"""Landmark or obstacle? Camera detections matched to laser objects (paper Fig. 7).

The camera knows *what* an object is but not how far; the laser knows *where* it is but not what.
:func:`match_by_bearing` pairs each camera detection with a laser object one to one (Hungarian
assignment on the bearing difference, within a gate); a laser object paired with a recognised
landmark becomes a landmark measurement ``(id, range, bearing, covariance)`` for the EKF, every
other laser object is an obstacle. :func:`perceive` is the whole step: laser rows + camera
detections → (landmark measurements, obstacles). Pure numpy + scipy.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

from ..geometry import wrap_angle
from .kmeans import KMeans, choose_k
from .objects import LaserObject, ObjectConfig, object_from_points
from .scan import (
    Scan,
    SegmentConfig,
    filter_angle,
    filter_range,
    rows_to_scan,
    segment,
    segment_extent,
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
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class LandmarkMeasurement:
    """A recognised landmark measured by the laser, in R.

    Attributes
    ----------
    id : landmark id (from the camera)
    range, bearing : [m], [rad] (bearing positive left)
    cov : (2, 2) covariance R of ``[range, bearing]``
    source : ``"laser"`` (range from the laser) or ``"camera"`` (range from the apparent size)
    """

    id: int
    range: float
    bearing: float
    cov: Array
    source: str = "laser"

    @property
    def z(self) -> Array:
        """``[range, bearing]`` (2,), as ``EKFSLAM.update_landmark(id, z, R)`` takes it."""
        return np.array([self.range, self.bearing])

    @property
    def R(self) -> Array:
        """The measurement noise covariance (2, 2) (filterpy's name)."""
        return self.cov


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
    big = 1e6 + cost.max()
    rows, cols = linear_sum_assignment(np.where(ok, cost, big))
    return [(int(i), int(j)) for i, j in zip(rows, cols, strict=True) if ok[i, j]]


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
    pairs = match_by_bearing(
        [d.bearing for d in dets],
        [o.bearing for o in objs],
        cfg.max_bearing_diff,
        [np.nan if d.range is None else d.range for d in dets],
        [o.range for o in objs],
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
        meas.append(LandmarkMeasurement(int(d.id), o.range, o.bearing, o.cov, "laser"))
        used.add(j)
    if cfg.camera_only:
        for i, d in enumerate(dets):
            if i in matched_dets or d.id is None or d.range is None or d.truncated:
                continue
            sr = cfg.camera_range_rel_sigma * d.range
            cov = np.diag([sr * sr, cfg.camera_bearing_sigma**2])
            meas.append(LandmarkMeasurement(int(d.id), float(d.range), d.bearing, cov, "camera"))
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
    scan: Scan, camera_bearings: Sequence[float] | None = None, cfg: PerceptionConfig | None = None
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
    """
    cfg = cfg or PerceptionConfig()
    segs = [
        s
        for s in segment(scan, cfg.segment)
        if segment_extent(scan.points[s]) <= cfg.max_object_size
    ]
    if not segs:
        return []
    pts = scan.points[np.concatenate(segs)]
    n_pts = pts.shape[0]  # the points of one scan are distinct (one per bearing)
    if camera_bearings is not None:
        cam = np.asarray(camera_bearings, dtype=float)
        gate = cfg.fusion.max_bearing_diff
        k = sum(
            max(
                1,
                int(
                    np.count_nonzero(
                        (cam >= scan.angles[s[0]] - gate) & (cam <= scan.angles[s[-1]] + gate)
                    )
                ),
            )
            for s in segs
        )
    elif all(segment_extent(scan.points[s]) <= cfg.single_object_size for s in segs):
        k = len(segs)  # every segment is too small to hold two objects: nothing to choose
    else:
        # Some segment may hold touching objects: silhouette over k = n_segs … n_segs + 2
        # (never fewer clusters than segments), capped by k_max.
        lo = len(segs)
        k = choose_k(
            pts,
            range(max(lo, 2), max(lo, min(cfg.k_max, lo + 2)) + 1),
            object_size=0.0,
            n_init=cfg.k_search_n_init,
            random_state=cfg.seed,
        )
    k = min(max(k, len(segs)), n_pts)
    if k == len(segs):
        # The segments are the clusters' starting means: k-means (eqs. 7–8) only polishes them.
        init = np.array([scan.points[s].mean(axis=0) for s in segs])
        km = KMeans(k, init=init, n_init=1, random_state=cfg.seed).fit(pts)
    else:
        km = KMeans(k, n_init=cfg.n_init, random_state=cfg.seed).fit(pts)
    objs = [
        object_from_points(pts[km.labels_ == i], cfg=cfg.objects)
        for i in range(k)
        if np.any(km.labels_ == i)
    ]
    return sorted(objs, key=lambda o: o.bearing)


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
