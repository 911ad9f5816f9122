"""Perception layer (DESIGN.md §2): laser scans → objects, camera → landmarks or obstacles.

* :mod:`.scan` — NAOqi laser rows → points in R, filters, breakpoint segmentation.
* :mod:`.kmeans` — k-means (paper eqs. 7–8) with scikit-learn's API; choosing k.
* :mod:`.objects` — a cluster of points → object centre, range, bearing, covariance.
* :mod:`.vision` — learn and recognise objects in camera images; NAOmark detections.
* :mod:`.fusion` — landmark or obstacle? (paper Fig. 7) and the whole perception step.

Pure numpy/scipy: no matplotlib, pymunk, qi, files or sockets (``vision.save_db``/``load_db``
are the only two functions that touch a file).
"""

from .kmeans import KMeans, assign_to_nearest_mean, choose_k, update_means
from .scan import Scan, SegmentConfig, rows_to_scan, segment

__all__ = [
    "KMeans",
    "assign_to_nearest_mean",
    "update_means",
    "choose_k",
    "Scan",
    "SegmentConfig",
    "rows_to_scan",
    "segment",
]
