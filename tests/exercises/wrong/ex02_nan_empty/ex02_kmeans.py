# WRONG ON PURPOSE (tests/unit/test_grading.py): an empty cluster's mean becomes NaN (0/0).
"""Exercise 02 — from NAO's laser rows to objects: k-means (paper eqs. 7–8).

NAO's laser head (Hokuyo URG-04LX) is read from ``ALMemory.getData("Device/Laser/Value")``: a list
of rows ``[length_mm:int, angle_rad:float, x_mm:int, y_mm:int]``, one per beam, in the robot frame
R (x forward, y left). The rows that passed the range and angle filters are packed at the front,
and the rest are padding ``[0, 0, 0, 0]``.

k-means groups the points into k objects by alternating two steps until the assignment stops
changing (the paper's stopping rule):

* eq. 7, assignment: ``S_i = { p : ‖p − m_i‖ ≤ ‖p − m_j‖ for all j }`` — each point joins its
  nearest mean;
* eq. 8, update: ``m_i = (1/|S_i|) Σ_{p ∈ S_i} p`` — each mean moves to the centroid of its
  points.

Randomness comes only from the ``rng`` argument (a ``numpy.random.Generator``): the same seed
gives the same clusters.
"""

from __future__ import annotations

import numpy as np


def laser_rows_to_points(rows) -> np.ndarray:
    """NAOqi laser rows → points in R, in metres, padding rows skipped.

    Parameters
    ----------
    rows : (n, 4) sequence of ``[length_mm, angle_rad, x_mm, y_mm]`` (a list of lists, as NAOqi
        returns it, or an array). Padding rows are ``[0, 0, 0, 0]`` (a zero length).

    Returns
    -------
    points : (N, 2) float array ``[x, y]`` in R [m], one row per real beam (N ≤ n; N = 0 gives
        an array of shape (0, 2)).
    """
    arr = np.asarray(rows, dtype=float).reshape(-1, 4)
    keep = arr[:, 0] > 0
    return arr[keep][:, 2:4] / 1000.0


def assign(points: np.ndarray, means: np.ndarray) -> np.ndarray:
    """Assignment step (paper eq. 7): the index of the nearest mean of each point.

    Parameters
    ----------
    points : (N, 2) points [m]
    means : (k, 2) cluster means [m]

    Returns
    -------
    labels : (N,) int array in 0..k-1; a tie goes to the lowest index.
    """
    d2 = ((points[:, None, :] - means[None, :, :]) ** 2).sum(axis=2)
    return np.argmin(d2, axis=1)


def update_means(
    points: np.ndarray, labels: np.ndarray, k: int, rng: np.random.Generator
) -> np.ndarray:
    """Update step (paper eq. 8): each mean becomes the centroid of its points.

    A cluster that lost all its points would give 0/0 = NaN: re-seed it instead with one of the
    points (chosen with ``rng``), so that k clusters remain.

    Parameters
    ----------
    points : (N, 2) points [m], N ≥ 1
    labels : (N,) int, the cluster of each point, in 0..k-1
    k : number of clusters
    rng : numpy.random.Generator, used only for re-seeding empty clusters

    Returns
    -------
    means : (k, 2) float array, no NaN.
    """
    means = np.empty((k, 2))
    for i in range(k):
        members = points[labels == i]
        means[i] = members.sum(axis=0) / len(members)
    return means


def kmeans(
    points: np.ndarray, k: int, rng: np.random.Generator, max_iter: int = 100
) -> tuple[np.ndarray, np.ndarray]:
    """k-means: start from k of the points, then alternate eqs. 7 and 8 until nothing changes.

    Start well, or Lloyd's iterations get stuck with two means in one object: the k-means++
    start (Arthur & Vassilvitskii, 2007) picks the first mean at random among the points, and
    each next one among the points with probability proportional to the squared distance to
    the nearest mean already chosen.

    Parameters
    ----------
    points : (N, 2) points [m], N ≥ k
    k : number of clusters, 1 ≤ k ≤ N
    rng : numpy.random.Generator (the same seed gives the same result)
    max_iter : at most this many assignment/update rounds

    Returns
    -------
    means : (k, 2) float array [m]
    labels : (N,) int array, ``labels == assign(points, means)``
    """
    points = np.asarray(points, dtype=float)
    means = [points[rng.integers(len(points))]]
    for _ in range(1, k):
        d2 = ((points[:, None, :] - np.array(means)[None]) ** 2).sum(axis=2).min(axis=1)
        total = d2.sum()
        idx = rng.choice(len(points), p=d2 / total) if total > 0 else rng.integers(len(points))
        means.append(points[idx])
    means = np.array(means)
    labels = assign(points, means)
    for _ in range(max_iter):
        means = update_means(points, labels, k, rng)
        new = assign(points, means)
        if np.array_equal(new, labels):
            break
        labels = new
    return means, labels
