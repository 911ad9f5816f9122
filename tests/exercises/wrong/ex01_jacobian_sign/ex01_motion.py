# WRONG ON PURPOSE (tests/unit/test_grading.py): F_x has a sign error in d x'/d theta.
"""Exercise 01 — the odometry motion model of a walking NAO.

NAO reports where it thinks it is (``ALMotion.getRobotPosition``); between two control steps the
difference of these readings is a small *robot-frame* increment ``delta_R = [dx, dy, dθ]``:
``dx`` metres forward, ``dy`` metres to the left, ``dθ`` radians counter-clockwise, all measured
in the robot frame R at the start of the step. The EKF of paper eqs. 1–6 needs

* the motion model ``X_WR_new = X_WR ⊕ delta_R`` (pose composition), and
* its Jacobians ``F_x = ∂X_WR_new/∂X_WR`` and ``F_u = ∂X_WR_new/∂delta_R`` that carry the pose
  covariance and the odometry noise forward (eq. 2: ``P = F_x P F_xᵀ + F_u Q F_uᵀ``).

Frames and units (DESIGN §3): the world frame W has x, y in metres and θ counter-clockwise in
radians, wrapped to [-π, π). A pose ``X_WR = [x, y, θ]`` is the pose of R in W.
"""

from __future__ import annotations

import numpy as np


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-π, π).

    Parameters
    ----------
    a : float, rad

    Returns
    -------
    float, rad, the same direction as ``a`` in [-π, π). E.g. ``wrap_angle(3π/2) = -π/2``.
    """
    return float((a + np.pi) % (2.0 * np.pi) - np.pi)


def compose(X_WR: np.ndarray, delta_R: np.ndarray) -> np.ndarray:
    """Apply a robot-frame increment to a pose: ``X_WR_new = X_WR ⊕ delta_R``.

    The increment is expressed in R, so rotate its translation into W by θ first::

        x' = x + cos θ · dx − sin θ · dy
        y' = y + sin θ · dx + cos θ · dy
        θ' = wrap(θ + dθ)

    Parameters
    ----------
    X_WR : (3,) array, pose ``[x, y, θ]`` of R in W [m, m, rad]
    delta_R : (3,) array, increment ``[dx, dy, dθ]`` in R [m, m, rad]

    Returns
    -------
    X_WR_new : (3,) float array, the new pose in W, θ wrapped to [-π, π).
        The inputs are not modified.

    Examples
    --------
    Facing +y (θ = π/2), one metre forward moves the robot along +y:

    >>> compose(np.array([0.0, 0.0, np.pi / 2]), np.array([1.0, 0.0, 0.0])).round(6)
    array([0.      , 1.      , 1.570796])
    """
    x, y, th = (float(v) for v in X_WR)
    dx, dy, dth = (float(v) for v in delta_R)
    c, s = np.cos(th), np.sin(th)
    return np.array([x + c * dx - s * dy, y + s * dx + c * dy, wrap_angle(th + dth)])


def motion_jacobians(X_WR: np.ndarray, delta_R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Jacobians of :func:`compose` with respect to the pose and to the increment.

    Differentiating the three lines of :func:`compose`::

        F_x = ∂X'/∂X = [[1, 0, −sin θ · dx − cos θ · dy],
                        [0, 1,  cos θ · dx − sin θ · dy],
                        [0, 0,  1                      ]]

        F_u = ∂X'/∂δ = [[cos θ, −sin θ, 0],
                        [sin θ,  cos θ, 0],
                        [0,      0,     1]]

    Parameters
    ----------
    X_WR : (3,) array, pose ``[x, y, θ]`` of R in W [m, m, rad]
    delta_R : (3,) array, increment ``[dx, dy, dθ]`` in R [m, m, rad]

    Returns
    -------
    F_x : (3, 3) array, ∂X_WR_new/∂X_WR
    F_u : (3, 3) array, ∂X_WR_new/∂delta_R
    """
    th = float(X_WR[2])
    dx, dy = float(delta_R[0]), float(delta_R[1])
    c, s = np.cos(th), np.sin(th)
    F_x = np.array([[1.0, 0.0, s * dx + c * dy], [0.0, 1.0, c * dx - s * dy], [0.0, 0.0, 1.0]])
    F_u = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return F_x, F_u
