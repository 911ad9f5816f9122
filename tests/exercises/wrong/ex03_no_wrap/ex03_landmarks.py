# WRONG ON PURPOSE (tests/unit/test_grading.py): bearing differences are not wrapped.
"""Exercise 03 — landmark or obstacle? Laser clusters meet the camera (paper Fig. 7).

The camera recognises landmarks and reports their *bearing* (the angle from R's x-axis,
counter-clockwise); it measures range poorly. The laser measures range well but cannot tell what
it sees. So: turn each laser cluster into a range and a bearing, and pair each camera detection
with the laser cluster at the nearest bearing. A paired cluster is a landmark measurement
``z = [r, φ]`` for the EKF; an unpaired cluster is an obstacle.
"""

from __future__ import annotations

import numpy as np


def cluster_range_bearing(points: np.ndarray) -> tuple[float, float]:
    """Range and bearing of a cluster's centroid, seen from the robot.

    ``c = mean of the points``; ``r = ‖c‖``; ``φ = atan2(c_y, c_x)``.

    Parameters
    ----------
    points : (N, 2) points of one cluster in R [m], N ≥ 1

    Returns
    -------
    r : float, range [m]
    phi : float, bearing in R [rad], in [-π, π]
    """
    c = np.asarray(points, dtype=float).reshape(-1, 2).mean(axis=0)
    return float(np.hypot(c[0], c[1])), float(np.arctan2(c[1], c[0]))


def match_detections(
    camera_bearings, cluster_bearings, max_diff: float = 0.1
) -> list[tuple[int, int]]:
    """Pair camera detections with laser clusters by bearing, one to one.

    Take the pairs ``(i, j)`` in order of increasing bearing difference ``|wrap(b_i − c_j)|``
    (wrapped, so that 3.1 and −3.1 rad are 0.08 rad apart); accept a pair when neither ``i`` nor
    ``j`` has a partner yet and the difference is at most ``max_diff``.

    Parameters
    ----------
    camera_bearings : (n,) bearings of the camera's detections in R [rad]
    cluster_bearings : (m,) bearings of the laser clusters in R [rad]
    max_diff : largest accepted difference [rad]

    Returns
    -------
    pairs : list of ``(i, j)`` — camera detection i is laser cluster j — sorted by i.
    """
    cam = np.asarray(camera_bearings, dtype=float).reshape(-1)
    clu = np.asarray(cluster_bearings, dtype=float).reshape(-1)
    diff = np.abs(cam[:, None] - clu[None, :])
    pairs = []
    used_i, used_j = set(), set()
    for flat in np.argsort(diff, axis=None, kind="stable"):
        i, j = np.unravel_index(flat, diff.shape)
        if diff[i, j] > max_diff:
            break
        if i not in used_i and j not in used_j:
            used_i.add(i)
            used_j.add(j)
            pairs.append((int(i), int(j)))
    return sorted(pairs)
