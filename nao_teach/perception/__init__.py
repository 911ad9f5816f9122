"""Perception layer (DESIGN.md §2): laser scans → objects, camera → landmarks or obstacles.

* :mod:`.scan` — NAOqi laser rows → points in R, filters, breakpoint segmentation.
* :mod:`.kmeans` — k-means (paper eqs. 7–8) with scikit-learn's API; choosing k.
* :mod:`.objects` — a cluster of points → object centre, range, bearing, covariance.
* :mod:`.vision` — learn and recognise objects in camera images; NAOmark detections.
* :mod:`.fusion` — landmark or obstacle? (paper Fig. 7) and the whole perception step.

Pure numpy/scipy: no matplotlib, pymunk, qi, files or sockets (the recognition database's JSON
file is read and written by :mod:`nao_teach.datasets.recognition_db`).
"""

from .fusion import (
    FusionConfig,
    LandmarkMeasurement,
    PerceptionConfig,
    fuse,
    laser_objects,
    match_by_bearing,
    perceive,
)
from .kmeans import KMeans, assign_to_nearest_mean, choose_k, update_means
from .objects import LaserObject, ObjectConfig, object_from_points
from .scan import Scan, SegmentConfig, rows_to_scan, segment
from .vision import (
    Detection,
    RecognitionDB,
    VisionConfig,
    detections_from_landmark_detected,
    learn,
    learn_background,
    recognise,
)

__all__ = [
    "perceive",
    "PerceptionConfig",
    "FusionConfig",
    "LandmarkMeasurement",
    "fuse",
    "laser_objects",
    "match_by_bearing",
    "LaserObject",
    "ObjectConfig",
    "object_from_points",
    "Detection",
    "RecognitionDB",
    "VisionConfig",
    "learn",
    "learn_background",
    "recognise",
    "detections_from_landmark_detected",
    "KMeans",
    "assign_to_nearest_mean",
    "update_means",
    "choose_k",
    "Scan",
    "SegmentConfig",
    "rows_to_scan",
    "segment",
]
