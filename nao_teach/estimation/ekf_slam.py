"""EKF-SLAM with range-bearing landmarks (paper §2.2, eqs. 1–6), numpy only.

State ``x = [x, y, θ, m1x, m1y, m2x, m2y, ...]`` in the world frame W (m, m, rad, m, ...):
the robot pose ``X_WR`` then the landmark positions ``p_W``; landmark ``j`` (0-based) sits at
``x[3 + 2j : 5 + 2j]``. A measurement is ``z = [r, φ]``: range (m) and bearing (rad, in R,
counter-clockwise), eq. 1 ``z = h(x) + v``, ``v ~ N(0, R)``.

Two motion models:

* odometry increment ``delta_R = [dx, dy, dθ]`` in the robot frame at the start of the step —
  what NAO's ``getRobotPosition`` deltas give (``geometry.between(odo_prev, odo_now)``);
  ``Q`` (3, 3) is its covariance, propagated through ``F_u = ∂f/∂delta_R``;
* velocity ``(v, w)`` held for ``dt`` (arc model, Probabilistic Robotics §5.3) — what MRCLAM
  gives; ``M`` (2, 2) is the covariance of (v, w).

The functions are the textbook steps, written as the paper and a student write them (full
Jacobians, ``F P Fᵀ + G Q Gᵀ``, ``K = P Hᵀ S⁻¹``); they are pure (they return new arrays).
:class:`EKFSLAM` is the stateful layer with gating, association, confirmation and outlier
counting; it runs the same steps through the sparse kernels of
:mod:`nao_teach.estimation._ekf_fast` (only the robot rows change in a prediction, H has five
non-zero columns), which tests hold equal to these functions.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_teach import kernels
from nao_teach.checks import covariance, finite_real, finite_vector, one_of
from nao_teach.estimation import _ekf_fast as fast
from nao_teach.estimation.association import (
    jcbb_scan,
    nn_decision,
    nn_exclusive,
    nn_exclusive_rows,
    nn_plain_rows,
)
from nao_teach.estimation.stats import gate_threshold
from nao_teach.geometry import wrap_angle, wrap_angle_scalar

__all__ = [
    "n_landmarks",
    "landmark_slice",
    "motion_odometry",
    "jacobians_odometry",
    "predict_odometry",
    "arc_increment",
    "motion_velocity",
    "jacobians_velocity",
    "predict_velocity",
    "preintegrate_velocity",
    "ArcPreintegrator",
    "observe_point",
    "observe",
    "innovation",
    "add_landmark",
    "fej_anchor",
    "update",
    "update_batch",
    "update_known",
    "kalman_correct",
    "SLAMSettings",
    "RobotExtraStates",
    "FilterSteps",
    "LandmarkMeasurement",
    "UNKNOWN_ID0",
    "EKFSLAM",
]

Array = NDArray[np.float64]


def _wrap(a: float) -> float:
    """:func:`~nao_teach.geometry.wrap_angle` of one angle, as a float (no 0-d array)."""
    return wrap_angle_scalar(float(a))


def n_landmarks(x: ArrayLike) -> int:
    """Number of landmarks in a SLAM state of length ``3 + 2L``."""
    n = np.asarray(x).shape[0]
    if n < 3 or (n - 3) % 2:
        raise ValueError(f"x: a SLAM state has length 3 + 2L, got {n}")
    return (n - 3) // 2


def landmark_slice(j: int) -> slice:
    """Slice of landmark ``j`` (0-based) in the state: ``3 + 2j : 5 + 2j``."""
    return slice(3 + 2 * j, 5 + 2 * j)


def _state(x: ArrayLike, P: ArrayLike) -> tuple[Array, Array]:
    """``x`` (3 + 2L,) and ``P`` as float arrays, with O(n²) guards (NaN, shape, symmetry)."""
    return fast.state_guards(x, P)


# ------------------------------------------------------------------------------------- motion
def motion_odometry(pose: ArrayLike, delta_R: ArrayLike) -> Array:
    """Odometry motion model ``X_WR' = X_WR ⊕ delta_R`` (3,), angle wrapped."""
    p = np.asarray(pose, dtype=float)
    d = np.asarray(delta_R, dtype=float)
    c, s = math.cos(p[2]), math.sin(p[2])
    return np.array([p[0] + c * d[0] - s * d[1], p[1] + s * d[0] + c * d[1], _wrap(p[2] + d[2])])


def jacobians_odometry(pose: ArrayLike, delta_R: ArrayLike) -> tuple[Array, Array]:
    """Jacobians of :func:`motion_odometry`.

    Returns
    -------
    F_x : (3, 3) ∂X_WR'/∂X_WR
    F_u : (3, 3) ∂X_WR'/∂delta_R (the rotation of the increment into W)
    """
    p = np.asarray(pose, dtype=float)
    d = np.asarray(delta_R, dtype=float)
    c, s = math.cos(p[2]), math.sin(p[2])
    F_x = np.array([[1.0, 0.0, -s * d[0] - c * d[1]], [0.0, 1.0, c * d[0] - s * d[1]], [0, 0, 1.0]])
    F_u = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return F_x, F_u


def predict_odometry(
    x: ArrayLike, P: ArrayLike, delta_R: ArrayLike, Q: ArrayLike
) -> tuple[Array, Array]:
    """EKF-SLAM prediction with a robot-frame odometry increment (paper eq. 2).

    Parameters
    ----------
    x : (3 + 2L,) state; P : (3 + 2L, 3 + 2L) covariance
    delta_R : (3,) increment ``[dx, dy, dθ]`` (m, m, rad) in the robot frame at the start
    Q : (3, 3) covariance of the increment (in that robot frame)

    Returns
    -------
    x, P : predicted; ``P_rr = F_x P_rr F_xᵀ + F_u Q F_uᵀ``, ``P_rm = F_x P_rm``.
    """
    x, P = _state(x, P)
    delta_R = finite_vector(delta_R, "delta_R", 3)
    F_x, F_u = jacobians_odometry(x[:3], delta_R)
    return _predict_dense(x, P, motion_odometry(x[:3], delta_R), F_x, F_u, covariance(Q, "Q", 3))


def _predict_dense(
    x: Array, P: Array, pose_new: Array, F_x: Array, G: Array, Q: Array
) -> tuple[Array, Array]:
    """Eq. 2 as written: ``x' = f(x)``, ``P' = F P Fᵀ + G Q Gᵀ`` with ``F = blockdiag(F_x, I)``
    (landmarks do not move) and ``G`` the noise Jacobian in the robot rows."""
    n = x.size
    F = np.eye(n)
    F[:3, :3] = F_x
    G_full = np.zeros((n, G.shape[1]))
    G_full[:3] = G
    x_new = x.copy()
    x_new[:3] = pose_new
    P_new = F @ P @ F.T + G_full @ Q @ G_full.T
    return x_new, 0.5 * (P_new + P_new.T)


def _sinc_cosc(a: float) -> tuple[float, float, float, float]:
    """sin(a)/a, (1−cos a)/a and their derivatives, with series near 0 (no 0/0)."""
    if abs(a) < 1e-4:
        a2 = a * a
        return 1.0 - a2 / 6.0, a / 2.0 - a * a2 / 24.0, -a / 3.0 + a * a2 / 30.0, 0.5 - a2 / 8.0
    s, c = math.sin(a), math.cos(a)
    return s / a, (1.0 - c) / a, (a * c - s) / (a * a), (a * s - (1.0 - c)) / (a * a)


def arc_increment(v: float, w: float, dt: float) -> tuple[Array, Array]:
    """Robot-frame increment of the arc model and its Jacobian in (v, w).

    Driving at ``v`` (m/s) and ``w`` (rad/s) for ``dt`` (s) moves the robot by
    ``delta_R = [v dt sinc(w dt), v dt cosc(w dt), w dt]`` in its start frame
    (``sinc a = sin a / a``, ``cosc a = (1 − cos a)/a``): the textbook arc written so that
    ``w → 0`` (a straight line) needs no special case.

    Returns
    -------
    delta_R : (3,); V_R : (3, 2) ∂delta_R/∂(v, w)
    """
    a = w * dt
    sc, cc, dsc, dcc = _sinc_cosc(a)
    vdt = v * dt
    delta = np.array([vdt * sc, vdt * cc, a])
    V_R = np.array([[dt * sc, vdt * dt * dsc], [dt * cc, vdt * dt * dcc], [0.0, dt]])
    return delta, V_R


def motion_velocity(pose: ArrayLike, v: float, w: float, dt: float) -> Array:
    """Arc motion model (velocity motion model of Probabilistic Robotics §5.3), (3,)."""
    return motion_odometry(pose, arc_increment(v, w, dt)[0])


def jacobians_velocity(pose: ArrayLike, v: float, w: float, dt: float) -> tuple[Array, Array]:
    """Jacobians of :func:`motion_velocity`: ``G`` (3, 3) in the pose, ``V`` (3, 2) in (v, w)."""
    delta, V_R = arc_increment(v, w, dt)
    F_x, F_u = jacobians_odometry(pose, delta)
    return F_x, F_u @ V_R


def predict_velocity(
    x: ArrayLike, P: ArrayLike, v: float, w: float, dt: float, M: ArrayLike
) -> tuple[Array, Array]:
    """EKF-SLAM prediction with the arc model (paper eq. 2): ``P_rr = G P_rr Gᵀ + V M Vᵀ``.

    Parameters
    ----------
    x, P : state (3 + 2L,) and covariance
    v : forward speed (m/s); w : turn rate (rad/s); dt : duration (s, ≥ 0)
    M : (2, 2) covariance of (v, w) ((m/s)², (rad/s)²)
    """
    x, P = _state(x, P)
    v, w, dt = finite_vector([v, w, dt], "(v, w, dt)", 3)
    if dt < 0:
        raise ValueError(f"dt: must be >= 0, got {dt}")
    M = covariance(M, "M", 2)
    G, V = jacobians_velocity(x[:3], v, w, dt)
    return _predict_dense(x, P, motion_velocity(x[:3], v, w, dt), G, V, M)


class ArcPreintegrator:
    """Fold runs of arc steps into one robot-frame increment each (vectorised over a whole log).

    Built once for a log of N piecewise-constant commands ``(v_k, w_k)`` held for ``dt_k``;
    :meth:`segments` then gives, for consecutive runs ``[b_i, b_{i+1})`` of steps, the
    increments and covariances such that ``predict_odometry(x, P, delta_R, Q_R)`` equals the
    successive :func:`predict_velocity` calls of that run (same linearisation points, exact to
    rounding). Why it works: the arc model is rotation-equivariant, so all steps can be
    integrated once in a common "log" frame; the Jacobian of the composed motion is
    ``∏ G_k``, through which step k's noise reaches the end of its run via the lever arm
    ``p_end − p_{k+1}``; the per-step terms are then summed per run (``np.add.reduceat``).

    Parameters
    ----------
    v, w, dt : (N,) speeds (m/s), turn rates (rad/s), durations (s, ≥ 0)
    M : (2, 2) covariance of (v, w) for every step, or (N, 2, 2) one per step
    """

    def __init__(self, v: ArrayLike, w: ArrayLike, dt: ArrayLike, M: ArrayLike) -> None:
        v = np.atleast_1d(np.asarray(v, dtype=float))
        w = np.atleast_1d(np.asarray(w, dtype=float))
        dt = np.atleast_1d(np.asarray(dt, dtype=float))
        N = v.size
        if v.ndim != 1 or w.shape != (N,) or dt.shape != (N,):
            raise ValueError(
                f"v, w, dt: need equal shapes (N,), got {v.shape}, {w.shape}, {dt.shape}"
            )
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(w)) and np.all(np.isfinite(dt))):
            raise ValueError("v, w, dt: contain NaN or inf")
        if np.any(dt < 0):
            raise ValueError("dt: must be >= 0")
        M = np.asarray(M, dtype=float)
        if M.shape not in ((2, 2), (N, 2, 2)) or not np.all(np.isfinite(M)):
            raise ValueError(f"M: expected a finite (2, 2) or ({N}, 2, 2) array, got {M.shape}")
        self.n = N
        a = w * dt
        small = np.abs(a) < 1e-4
        a_safe = np.where(small, 1.0, a)
        s, c = np.sin(a_safe), np.cos(a_safe)
        a2 = a * a
        sc = np.where(small, 1.0 - a2 / 6.0, s / a_safe)
        cc = np.where(small, a / 2.0 - a * a2 / 24.0, (1.0 - c) / a_safe)
        dsc = np.where(small, -a / 3.0 + a * a2 / 30.0, (a_safe * c - s) / (a_safe * a_safe))
        dcc = np.where(small, 0.5 - a2 / 8.0, (a_safe * s - (1.0 - c)) / (a_safe * a_safe))
        vdt = v * dt
        # heading before each step in the log frame, and the steps rotated into it
        phi = np.concatenate(([0.0], np.cumsum(a)))
        cp, sp = np.cos(phi[:-1]), np.sin(phi[:-1])
        dxl, dyl = vdt * sc, vdt * cc
        step = np.stack([cp * dxl - sp * dyl, sp * dxl + cp * dyl], axis=1)
        self._phi = phi
        self._pos = np.concatenate((np.zeros((1, 2)), np.cumsum(step, axis=0)))  # (N+1, 2)
        # ∂(step k)/∂(v_k, w_k) in the log frame: rows x, y (rotated), and θ
        VR0 = np.stack([dt * sc, vdt * dt * dsc], axis=1)  # (N, 2)
        VR1 = np.stack([dt * cc, vdt * dt * dcc], axis=1)
        self._u0 = cp[:, None] * VR0 - sp[:, None] * VR1
        self._u1 = sp[:, None] * VR0 + cp[:, None] * VR1
        self._dt = dt
        self._M = M

    def segments(self, bounds: ArrayLike) -> tuple[Array, Array]:
        """Increments of the runs between consecutive ``bounds``.

        Parameters
        ----------
        bounds : (S + 1,) increasing step indices in ``0..N``

        Returns
        -------
        delta_R : (S, 3) increment of steps ``bounds[i]..bounds[i+1]-1``, in the robot frame
            at the start of the run (θ wrapped)
        Q_R : (S, 3, 3) its covariance
        """
        b = np.asarray(bounds, dtype=np.int64)
        if b.ndim != 1 or b.size < 2 or np.any(np.diff(b) < 0) or b[0] < 0 or b[-1] > self.n:
            raise ValueError(f"bounds: need increasing indices in 0..{self.n}")
        start, end = b[:-1], b[1:]
        S = start.size
        pos, phi = self._pos, self._phi
        ca, sa = np.cos(phi[start]), np.sin(phi[start])
        d = pos[end] - pos[start]
        delta = np.stack(
            [ca * d[:, 0] + sa * d[:, 1], -sa * d[:, 0] + ca * d[:, 1], phi[end] - phi[start]], 1
        )
        delta[:, 2] = wrap_angle(delta[:, 2])
        Q = np.zeros((S, 3, 3))
        k0, k1 = int(start[0]), int(end[-1])
        if k1 > k0:
            ks = np.arange(k0, k1)
            run = np.searchsorted(end, ks, side="right")  # the run each step belongs to
            lever = pos[end[run]] - pos[ks + 1]  # (K, 2), local: no large numbers cancel
            dt = self._dt[ks]
            W = np.zeros((ks.size, 3, 2))
            W[:, 0, :] = self._u0[ks]
            W[:, 1, :] = self._u1[ks]
            W[:, 0, 1] -= lever[:, 1] * dt  # heading noise swings the rest of the run
            W[:, 1, 1] += lever[:, 0] * dt
            W[:, 2, 1] = dt
            M = self._M
            WM = W @ M if M.ndim == 2 else np.einsum("kia,kab->kib", W, M[ks])
            C = np.einsum("kia,kja->kij", WM, W)
            nonempty = end > start
            Qg = np.add.reduceat(C, start[nonempty] - k0, axis=0)
            # rotate from the log frame into the frame at the start of each run
            Rt = np.zeros((S, 3, 3))
            Rt[:, 0, 0], Rt[:, 0, 1], Rt[:, 1, 0], Rt[:, 1, 1] = ca, sa, -sa, ca
            Rt[:, 2, 2] = 1.0
            Rn = Rt[nonempty]
            Qr = Rn @ Qg @ np.transpose(Rn, (0, 2, 1))
            Q[nonempty] = 0.5 * (Qr + np.transpose(Qr, (0, 2, 1)))
        return delta, Q

    def segment(self, a: int, b: int) -> tuple[Array, Array]:
        """Increment ``delta_R`` (3,) and ``Q_R`` (3, 3) of steps ``a..b-1`` (:meth:`segments`)."""
        d, Q = self.segments([a, b])
        return d[0], Q[0]

    def delta_many(self, a: int, bs: ArrayLike) -> Array:
        """Mean increments (K, 3) from step a to each of the ends ``bs`` (K,), vectorised."""
        bs = np.asarray(bs, dtype=int)
        c_, s_ = math.cos(self._phi[a]), math.sin(self._phi[a])
        d = self._pos[bs] - self._pos[a]
        th = wrap_angle(self._phi[bs] - self._phi[a])
        return np.stack([c_ * d[:, 0] + s_ * d[:, 1], -s_ * d[:, 0] + c_ * d[:, 1], th], axis=1)


def preintegrate_velocity(
    v: ArrayLike, w: ArrayLike, dt: ArrayLike, M: ArrayLike
) -> tuple[Array, Array]:
    """Fold N arc steps into one robot-frame increment and its covariance.

    ``predict_odometry(x, P, delta_R, Q_R)`` with the result equals N successive
    :func:`predict_velocity` calls, exactly to rounding (see :class:`ArcPreintegrator`).

    Parameters
    ----------
    v, w, dt : (N,) speeds (m/s), turn rates (rad/s), durations (s)
    M : (2, 2) covariance of (v, w) for every step, or (N, 2, 2) one per step

    Returns
    -------
    delta_R : (3,) increment in the robot frame at the start (θ part wrapped)
    Q_R : (3, 3) its covariance
    """
    pre = ArcPreintegrator(v, w, dt, M)
    return pre.segment(0, pre.n)


# -------------------------------------------------------------------------------- observation
def observe_point(pose: ArrayLike, m: ArrayLike) -> tuple[Array, Array, Array]:
    """Range-bearing model ``h`` of one landmark (paper eq. 1) and its Jacobians.

    Parameters
    ----------
    pose : (3,) X_WR; m : (2,) landmark in W

    Returns
    -------
    z_hat : (2,) ``[r, φ]``, φ wrapped; H_r : (2, 3) ∂h/∂pose; H_m : (2, 2) ∂h/∂m
    """
    p = np.asarray(pose, dtype=float)
    m = np.asarray(m, dtype=float)
    dx, dy = m[0] - p[0], m[1] - p[1]
    q = dx * dx + dy * dy
    if q < 1e-18:
        raise ValueError("landmark coincides with the robot position: bearing undefined")
    r = math.sqrt(q)
    z_hat = np.array([r, _wrap(math.atan2(dy, dx) - p[2])])
    H_m = np.array([[dx / r, dy / r], [-dy / q, dx / q]])
    H_r = np.array([[-dx / r, -dy / r, 0.0], [dy / q, -dx / q, -1.0]])
    return z_hat, H_r, H_m


def observe(x: ArrayLike, j: int) -> tuple[Array, Array]:
    """Predicted measurement of landmark ``j`` and the full Jacobian.

    Returns
    -------
    z_hat : (2,) ``[r, φ]``; H : (2, len(x)), non-zero only in columns 0–2 and ``3+2j, 4+2j``
    """
    x = np.asarray(x, dtype=float)
    L = n_landmarks(x)
    if not 0 <= j < L:
        raise ValueError(f"j: landmark index {j} out of range (state has {L})")
    sl = landmark_slice(j)
    z_hat, H_r, H_m = observe_point(x[:3], x[sl])
    H = np.zeros((2, x.size))
    H[:, :3] = H_r
    H[:, sl] = H_m
    return z_hat, H


def _check_z_R(z: ArrayLike, R: ArrayLike) -> tuple[Array, Array]:
    z = finite_vector(z, "z", 2)
    if z[0] <= 0.0:
        raise ValueError(f"z: range must be > 0, got {z[0]}")
    return z, covariance(R, "R", 2, definite=True)


def innovation(
    x: ArrayLike, P: ArrayLike, z: ArrayLike, j: int, R: ArrayLike
) -> tuple[Array, Array]:
    """Innovation ``ν = z − h(x)`` (bearing wrapped) and ``S = H P Hᵀ + R`` (paper eq. 3)."""
    x, P = _state(x, P)
    z, R = _check_z_R(z, R)
    nu, S, _ = _innovation(x, P, z, j, R)
    return nu, S


def _innovation(x: Array, P: Array, z: Array, j: int, R: Array) -> tuple[Array, Array, Array]:
    if not 0 <= j < n_landmarks(x):
        raise ValueError(f"j: landmark index {j} out of range (state has {n_landmarks(x)})")
    z_hat, H = observe(x, j)
    nu = z - z_hat
    nu[1] = _wrap(nu[1])
    return nu, H @ P @ H.T + R, H


def kalman_correct(
    x: Array, P: Array, nu: Array, H: Array, R: Array, *, joseph: bool = False
) -> tuple[Array, Array, float]:
    """Eqs. 3–6 given the innovation ``ν`` (m,), its Jacobian ``H`` (m, n) and noise ``R``.

    ``S = H P Hᵀ + R`` (eq. 3), ``K = P Hᵀ S⁻¹`` (eq. 4; the paper's text omits the inverse),
    ``x + K ν`` (eq. 5, heading wrapped), ``P − K S Kᵀ`` (eq. 6) or the Joseph form
    ``(I − K H) P (I − K H)ᵀ + K R Kᵀ``. Returns ``(x, P, nis)`` with ``nis = νᵀ S⁻¹ ν``.
    """
    S = H @ P @ H.T + R
    S = 0.5 * (S + S.T)
    try:
        K = np.linalg.solve(S, H @ P).T  # P Hᵀ S⁻¹ (S and P symmetric)
    except np.linalg.LinAlgError:
        raise ValueError("S = H P Hᵀ + R: not positive definite") from None
    x_new = x + K @ nu
    x_new[2] = _wrap(x_new[2])
    if joseph:
        IKH = np.eye(x.size) - K @ H
        P_new = IKH @ P @ IKH.T + K @ R @ K.T
    else:
        P_new = P - K @ S @ K.T
    return x_new, 0.5 * (P_new + P_new.T), float(nu @ np.linalg.solve(S, nu))


def update(
    x: ArrayLike, P: ArrayLike, z: ArrayLike, j: int, R: ArrayLike, *, joseph: bool = False
) -> tuple[Array, Array, float]:
    """EKF-SLAM correction with one range-bearing measurement of landmark ``j`` (eqs. 3–6).

    Parameters
    ----------
    x, P : state (3 + 2L,) and covariance
    z : (2,) ``[r, φ]`` (m > 0, rad); j : landmark index (0-based); R : (2, 2) noise
    joseph : Joseph-form covariance update

    Returns
    -------
    x, P, nis : posterior state, covariance and ``νᵀ S⁻¹ ν``.
    """
    x, P = _state(x, P)
    z, R = _check_z_R(z, R)
    nu, _, H = _innovation(x, P, z, j, R)
    return kalman_correct(x, P, nu, H, R, joseph=joseph)


def update_batch(
    x: ArrayLike, P: ArrayLike, Z: ArrayLike, js: ArrayLike, R: ArrayLike
) -> tuple[Array, Array, float]:
    """One stacked correction with k measurements of distinct landmarks (eqs. 3–6).

    Parameters
    ----------
    Z : (k, 2) measurements ``[r, φ]``; js : (k,) landmark indices; R : (2, 2) noise of each

    Returns
    -------
    x, P, nis : posterior, and the NIS of the stacked innovation (χ² with 2k dof).
    """
    x, P = _state(x, P)
    Z = np.asarray(Z, dtype=float).reshape(-1, 2)
    js = [int(j) for j in np.atleast_1d(js)]
    if len(js) != Z.shape[0]:
        raise ValueError(f"js: {len(js)} indices for {Z.shape[0]} measurements")
    if len(set(js)) != len(js):
        raise ValueError("js: a landmark appears twice in one batch")
    k = len(js)
    if k == 0:
        return x.copy(), P.copy(), 0.0
    nus, Hs = [], []
    for z, j in zip(Z, js, strict=True):
        z, R_ = _check_z_R(z, R)
        if not 0 <= j < n_landmarks(x):
            raise ValueError(f"js: landmark index {j} out of range")
        z_hat, H = observe(x, j)
        nu = z - z_hat
        nu[1] = _wrap(nu[1])
        nus.append(nu)
        Hs.append(H)
    return kalman_correct(x, P, np.concatenate(nus), np.vstack(Hs), np.kron(np.eye(k), R_))


def update_known(
    x: ArrayLike,
    P: ArrayLike,
    z: ArrayLike,
    m: ArrayLike,
    R: ArrayLike,
    m_cov: ArrayLike | None = None,
) -> tuple[Array, Array, float]:
    """Correction with a landmark at a known position ``m`` (2,) not in the state (localisation).

    ``m_cov`` (2, 2), the map's uncertainty, is added to the noise as ``H_m m_cov H_mᵀ``.
    """
    x, P = _state(x, P)
    z, R = _check_z_R(z, R)
    m = finite_vector(m, "m", 2)
    z_hat, H_r, H_m = observe_point(x[:3], m)
    Rt = R if m_cov is None else R + H_m @ covariance(m_cov, "m_cov", 2) @ H_m.T
    H = np.zeros((2, x.size))
    H[:, :3] = H_r
    nu = z - z_hat
    nu[1] = _wrap(nu[1])
    return kalman_correct(x, P, nu, H, Rt)


def _landmark_from_z(pose: Array, z: Array) -> tuple[Array, Array, Array]:
    """Inverse observation: landmark in W and its Jacobians G_r (2, 3), G_z (2, 2)."""
    r, phi = z
    a = pose[2] + phi
    c, s = math.cos(a), math.sin(a)
    m = np.array([pose[0] + r * c, pose[1] + r * s])
    G_r = np.array([[1.0, 0.0, -r * s], [0.0, 1.0, r * c]])
    G_z = np.array([[c, -r * s], [s, r * c]])
    return m, G_r, G_z


def add_landmark(
    x: ArrayLike, P: ArrayLike, z: ArrayLike, R: ArrayLike, *, pose_lin: ArrayLike | None = None
) -> tuple[Array, Array]:
    """Append a landmark first seen at ``z = [r, φ]`` (state augmentation).

    The new landmark ``m = [x + r cos(θ+φ), y + r sin(θ+φ)]`` gets
    ``P_mm = G_r P_rr G_rᵀ + G_z R G_zᵀ`` and the cross-covariances ``P_m· = G_r P_r·`` with the
    robot and every other landmark (dropping them would make the filter overconfident).

    Parameters
    ----------
    x : (n,) state; P : (n, n); z : (2,) ``[r, φ]`` in R; R : (2, 2) its noise
    pose_lin : (≥2,) FEJ: the robot position the step's other Jacobians are evaluated at (the
        propagated pose ``p_{k|k-1}``). ``G_r``'s heading column is then ``J (m − p_lin)``
        instead of ``J (m − p)``: it carries the filter's global-rotation direction
        ``[−p_lin,y, p_lin,x, 1]`` onto exactly ``[−m_y, m_x]``, the landmark's entries of the
        unobservable direction, so a landmark first seen after other updates of its step (the
        pose already moved) adds no information about the world's rotation (Huang, Mourikis &
        Roumeliotis, IJRR 2010: the linearised system must keep the unobservable subspace).
        The mean ``m`` still comes from the latest pose. None: the textbook ``G_r``.

    Returns
    -------
    x : (n + 2,); P : (n + 2, n + 2)
    """
    x, P = _state(x, P)
    z, R = _check_z_R(z, R)
    m, G_r, G_z = _landmark_from_z(x[:3], z)
    if pose_lin is not None:
        lin = finite_vector(pose_lin, "add_landmark: pose_lin")
        G_r[0, 2], G_r[1, 2] = -(m[1] - lin[1]), m[0] - lin[0]
    n = x.size
    P_mx = G_r @ P[:3, :]  # (2, n)
    P_mm = G_r @ P_mx[:, :3].T + G_z @ R @ G_z.T
    P_new = np.empty((n + 2, n + 2))
    P_new[:n, :n] = P
    P_new[n:, :n] = P_mx
    P_new[:n, n:] = P_mx.T
    P_new[n:, n:] = 0.5 * (P_mm + P_mm.T)
    return np.concatenate((x, m)), P_new


# ------------------------------------------------------------------------------------- class
@dataclass(frozen=True)
class SLAMSettings:
    """Settings of :class:`EKFSLAM`; every option can be switched off on its own.

    Attributes
    ----------
    gate_prob : χ² gate (``prob = 1 − alpha``, see :mod:`~nao_teach.estimation.stats`) on the
        NIS of an update (2 dof; 1 dof for :meth:`EKFSLAM.update_scalar` and the bearing
        fallback); beyond it the measurement is rejected as an outlier and counted in
        ``rejected``. The mission's ``gate_prob`` goes here (it used ``_chi2_2dof`` and a bare
        10.83 = the 1-dof quantile of 0.999).
    confirm_sightings : the ONE confirmation policy. A first sighting enters the state at
        once (textbook augmentation, so no information is lost: initialising later, from a
        pose that has drifted since, costs accuracy) but stays *tentative* — not in
        :meth:`EKFSLAM.landmarks`, not counted in ``initialised`` — until this many mutually
        consistent sightings: each later sighting must pass the χ² gate ``confirm_gate_prob``
        against it. A sighting that fails it means one of the two is an outlier: the tentative
        landmark is marginalised out (its rows and columns dropped, which is exact, and its
        one sighting never moved the robot) and restarted from the newest, counted in
        ``rejected``. 1 = textbook init on first sighting. With 2, a single outlier range
        (MRCLAM: 0.5–3.6 % of rows) cannot seed a wrong landmark. The mission's
        ``confirm_sightings`` goes here; its Euclidean ``confirm_distance`` (0.1 m) has no
        counterpart: the χ² test scales with the actual uncertainty.
    confirm_gate_prob : χ² gate (2 dof) of a tentative landmark's next sightings.
    delayed_init : the older policy: sightings wait *outside* the state (position and
        covariance from the inverse observation), a χ² test on the difference of two
        sightings confirms, and the confirming sighting initialises the landmark; the first
        sighting's information is lost. Better on MRCLAM (range outliers and per-landmark range
        biases make a first sighting a poor anchor), worse on the outdoor scenario (a landmark
        first seen from the anchored start pose is worth most); see README "Measured".
    tentative_max_age : track-quality rule: a tentative landmark not re-sighted within this many
        predictions is marginalised out (clutter, a passing person, an outlier), so the
        candidates do not pile up in the state; ``None`` keeps them.
    bearing_fallback : when ``[r, φ]`` fails the gate but the bearing alone passes the 1-dof
        gate of the same probability, update with the bearing only (counted in
        ``bearing_only``): real range outliers (a partly hidden or misread marker) are far more
        common than bearing outliers, and the bearing still carries information.
    add_landmarks : add new landmark ids to the state (SLAM); False rejects and counts them
        (localisation on a fixed map).
    joseph : Joseph-form covariance correction.
    association : how :meth:`EKFSLAM.update_scan` pairs a scan of unlabelled measurements
        with the map: ``"nn"`` nearest neighbour with mutual exclusion, or ``"jcbb"`` joint
        compatibility branch and bound (Neira & Tardós 2001: the pairs must also be
        compatible together, which nearest neighbour never checks), or ``"nn_plain"``, the
        textbook baseline (each measurement its nearest landmark inside the gate). On
        Victoria Park, with the noise calibrated from the data, the three give the same
        trajectory (3.21 m against GPS, README "Measured"); ``"nn"`` is the default.
    new_gate_prob : a measurement of unknown association starts a new landmark only if every
        mapped landmark is beyond this gate (2 dof); between ``gate_prob`` and it the
        measurement is dropped as ``"unmatched"`` — the safe side of the gap where a real
        landmark seen after a large pose error would otherwise be mapped twice.
    fej : first-estimates Jacobian EKF (Huang, Mourikis & Roumeliotis, ISER 2008; IJRR 2010).
        The textbook EKF linearises the motion at the latest posterior and each observation at
        the latest estimate of the landmark; the Jacobians of successive steps then disagree on
        where the robot was, and the linearised system "observes" the global heading and
        position, which no relative measurement can. The filter gains information it does not
        have and becomes over-confident on long runs (its NEES climbs out of the χ² band). FEJ
        evaluates the motion Jacobian with the *propagated* poses (``p_{k+1|k} − p_{k|k-1}``)
        and each observation Jacobian at the robot's propagated pose and the landmark's *first*
        estimate; a new landmark's initialisation Jacobian ``G_r`` also uses the propagated
        pose (a landmark first seen after other updates of its step would otherwise be anchored
        to the already-corrected pose, which the step's other Jacobians do not share, and claim
        information about the world's rotation). The unobservable subspace keeps its dimension
        (3) and the estimates stay consistent. Chosen over the observability-constrained EKF
        (Huang et al. 2010) because it is the same textbook step with two different
        linearisation points — a change a student can read and derive — and performs as well
        in their experiments. Measured on
        the outdoor scenario (see README, "Measured"); off = the textbook EKF.
    """

    gate_prob: float = 0.999
    confirm_sightings: int = 2
    confirm_gate_prob: float = 0.999
    tentative_max_age: int | None = 50
    bearing_fallback: bool = True
    add_landmarks: bool = True
    joseph: bool = False
    fej: bool = True
    association: str = "nn"
    new_gate_prob: float = 0.99999
    delayed_init: bool = False

    def __post_init__(self) -> None:
        one_of(self.association, "SLAMSettings.association", ("nn", "jcbb", "nn_plain"))
        if self.new_gate_prob < self.gate_prob:
            raise ValueError(
                f"SLAMSettings.new_gate_prob: must be >= gate_prob ({self.gate_prob}),"
                f" got {self.new_gate_prob}"
            )
        for name in ("gate_prob", "confirm_gate_prob", "new_gate_prob"):
            p = getattr(self, name)
            if not 0.0 < p < 1.0:
                raise ValueError(f"SLAMSettings.{name}: must be in (0, 1), got {p}")
        if self.confirm_sightings < 1:
            raise ValueError(
                f"SLAMSettings.confirm_sightings: must be >= 1, got {self.confirm_sightings}"
            )
        age = self.tentative_max_age
        if age is not None and age < 1:
            raise ValueError(f"SLAMSettings.tentative_max_age: must be >= 1 or None, got {age}")


@dataclass(frozen=True)
class RobotExtraStates:
    """Extra robot-side states that change the motion, estimated with the pose (e.g. walk biases).

    They sit in the state right after the pose: ``x = [x, y, θ, b_1..b_k, m1x, m1y, ...]``. They
    do not move by themselves (constant, like landmarks); a prediction with the increment ``δ``
    moves the robot by ``δ + B(δ) b``, so the pose after the step depends on them through
    ``F_u B`` (the input Jacobian of eq. 2 times ``B``) and the filter learns them from the
    landmark updates.

    How the mission uses it: ``RobotExtraStates(WALK_BIAS_NAMES, np.zeros(4),
    np.diag(walk_bias_prior(cfg) ** 2), walk_bias_jacobian)`` passed as ``EKFSLAM(...,
    extra=...)``; then :attr:`EKFSLAM.extra_mean` and :attr:`EKFSLAM.extra_cov` replace
    ``_SLAM.walk_bias`` and ``walk_bias_cov``.

    Attributes
    ----------
    names : (k,) names of the states (for the reader)
    mean0 : (k,) prior mean
    cov0 : (k, k) prior covariance (positive semi-definite)
    input_jacobian : ``B(delta_R) -> (3, k)``, ``∂(true increment)/∂b`` at the odometry
        increment ``delta_R`` (3,) in R
    """

    names: tuple[str, ...]
    mean0: Array
    cov0: Array
    input_jacobian: Callable[[Array], Array]

    def __post_init__(self) -> None:
        k = len(self.names)
        if k < 1:
            raise ValueError("RobotExtraStates.names: need at least one state")
        object.__setattr__(self, "mean0", finite_vector(self.mean0, "RobotExtraStates.mean0", k))
        object.__setattr__(self, "cov0", covariance(self.cov0, "RobotExtraStates.cov0", k))
        if not callable(self.input_jacobian):
            raise TypeError(
                f"RobotExtraStates.input_jacobian: must be callable, got {self.input_jacobian!r}"
            )

    @property
    def size(self) -> int:
        """Number of extra states k."""
        return len(self.names)


@dataclass(frozen=True)
class LandmarkMeasurement:
    """One measurement of a landmark: the record perception and the mission hand to the filter.

    Attributes
    ----------
    z : (2,) ``[range, bearing]`` (m, rad) in R, bearing counter-clockwise from R's x-axis
    R : (2, 2) its noise covariance (filterpy's name)
    id : the landmark's id (camera mark number), or ``None`` for an unlabelled object (unknown
        association: :meth:`EKFSLAM.update_unknown`)
    source : where the range came from: ``"laser"`` or ``"camera"``
    points : (N, 2) the laser points of the object in R, or None (lets the mission refit a
        matched unlabelled object with that landmark's known radius)
    """

    z: Array
    R: Array
    id: int | None = None
    source: str = "laser"
    points: Array | None = None

    @property
    def range(self) -> float:
        """Range (m)."""
        return float(self.z[0])

    @property
    def bearing(self) -> float:
        """Bearing (rad)."""
        return float(self.z[1])

    @property
    def cov(self) -> Array:
        """The same as ``R``."""
        return self.R


@dataclass(frozen=True)
class FilterSteps:
    """The state arithmetic of :class:`EKFSLAM` as pluggable functions (the ex05 exercises).

    ``predict(x, P, delta_R, Q) -> (x, P)``, ``update(x, P, z, j, R) -> (x, P[, nis])`` and
    ``add_landmark(x, P, z, R) -> (x, P)`` on the textbook state ``[pose, m_0, m_1, ...]``.
    :class:`EKFSLAM` keeps its gating, confirmation, association and bookkeeping and calls
    these for the arithmetic, so a student's three functions drive the same filter.

    How the mission uses it: ``EKFSLAM(..., steps=FilterSteps(ms.predict, ms.update,
    ms.add_landmark))`` from its ``MissionSteps``. Extra robot states then ride in the first
    ``k / 2`` landmark slots (k must be even), exactly as ``mission._SLAM`` did: the student's
    ``predict`` leaves them alone like landmarks, and ``EKFSLAM`` adds their coupling ``F_u B``;
    landmark ``j`` is passed to ``update`` as ``j + k / 2``.

    FEJ (notebook 10): with ``predict_fej(x, P, delta_R, Q, pose_lin) -> (x, P)`` and
    ``observe_fej(x, j, pose_lin, m_first) -> (z_hat, H)`` (both, or neither) and
    ``SLAMSettings.fej``, the prediction is ``predict_fej`` with the previous step's propagated
    pose, and each update corrects with ``observe_fej``'s ``z_hat`` and ``H`` (eqs. 3–6 by
    :func:`kalman_correct`; ``pose_lin`` this step's propagated pose, ``m_first`` the landmark's
    first estimate); ``add_landmark``'s covariance is moved to the FEJ point (:func:`fej_anchor`).
    Without them ``SLAMSettings.fej`` does not apply (the textbook Jacobians of ``predict`` and
    ``update``).
    """

    predict: Callable
    update: Callable
    add_landmark: Callable
    predict_fej: Callable | None = None
    observe_fej: Callable | None = None

    def __post_init__(self) -> None:
        for name in ("predict", "update", "add_landmark", "predict_fej", "observe_fej"):
            f = getattr(self, name)
            if not callable(f) and not (f is None and name.endswith("_fej")):
                raise TypeError(f"FilterSteps.{name}: must be callable, got {f!r}")
        if (self.predict_fej is None) != (self.observe_fej is None):
            raise ValueError(
                "FilterSteps: predict_fej and observe_fej go together (FEJ needs both"
                " Jacobians at the first estimates), got only one"
            )

    @property
    def fej(self) -> bool:
        """True when the FEJ hooks are given."""
        return self.predict_fej is not None


def fej_anchor(P: Array, d: ArrayLike) -> Array:
    """Move a just-added landmark's ``G_r`` to the FEJ point: ``P ← T P Tᵀ`` in place.

    A landmark added from the pose ``q`` has ``G_r``'s heading column ``J (m − q)``; FEJ wants
    ``J (m − p_lin)`` (see :func:`add_landmark`'s ``pose_lin``). The two differ by
    ``D = J (q − p_lin)``, and ``T = I + E_m D e_θᵀ`` (the landmark's rows plus ``D`` times the
    heading's row) turns one augmented covariance into the other, whatever code built it:
    ``R`` does not depend on θ.

    Parameters
    ----------
    P : (n, n) covariance with the new landmark in its last two rows/columns, the heading in
        row 2 (changed in place)
    d : (2,) ``q − p_lin``, the pose's move since the step's prediction (m, in W)

    Returns
    -------
    P, symmetric
    """
    D = np.array([-float(d[1]), float(d[0])])  # J (q − p_lin)
    P[-2:, :] += np.outer(D, P[2, :])
    P[:, -2:] += np.outer(P[:, 2], D)
    return P


def _step_result(out: object, n: int, what: str) -> tuple[Array, Array]:
    """``(x, P)`` of a pluggable step, checked: shapes (n,), (n, n) and finite values."""
    try:
        x, P = np.asarray(out[0], dtype=float), np.asarray(out[1], dtype=float)  # type: ignore[index]
    except (TypeError, ValueError, IndexError):
        raise ValueError(f"FilterSteps.{what}: must return (x, P) arrays, got {out!r}") from None
    if x.shape != (n,) or P.shape != (n, n):
        raise ValueError(
            f"FilterSteps.{what}: returned x {x.shape}, P {P.shape}; expected ({n},), ({n}, {n})"
        )
    if not (np.isfinite(x).all() and np.isfinite(P).all()):
        raise ValueError(f"FilterSteps.{what}: returned NaN or inf")
    return x, 0.5 * (P + P.T)


def _landmark_id(lid: object, what: str) -> int:
    """``lid`` as an int landmark id; TypeError naming ``what`` unless it is an integer."""
    if type(lid) is int:  # the common case, without the walk through numbers' ABCs
        return lid
    if isinstance(lid, bool) or not isinstance(lid, numbers.Integral):
        raise TypeError(
            f"EKFSLAM.{what} must be an integer landmark id, got {lid!r} ({type(lid).__name__})"
        )
    return int(lid)


@dataclass
class _Tentative:
    """A landmark in the state but not yet confirmed: consistent sightings, step of the last."""

    count: int
    step: int


#: Ids given to landmarks found by unknown association start here.
UNKNOWN_ID0 = 10000


class EKFSLAM:
    """EKF-SLAM with known association by landmark id (the camera's Naomark number) and unknown
    association for unlabelled objects.

    Parameters
    ----------
    pose0 : (3,) initial X_WR
    pose_cov0 : (3, 3) its covariance (default: 1e-6 I — the start defines the world frame)
    settings : :class:`SLAMSettings`
    known_landmarks : ``{id: (2,)}`` or ``{id: ((2,), (2, 2))}`` landmarks of a known map; they
        are not estimated (localisation), their uncertainty is added to R.
    extra : :class:`RobotExtraStates` (e.g. the walk biases), or None
    steps : :class:`FilterSteps` (a student's predict/update/add_landmark), or None for the
        package's fast kernels

    Examples
    --------
    >>> s = EKFSLAM([0.0, 0.0, 0.0], settings=SLAMSettings(confirm_sightings=1))
    >>> s.update_landmark(7, [2.0, 0.0], np.diag([0.01, 0.001]))
    'initialised'
    >>> s.predict_odometry([0.5, 0.0, 0.0], np.diag([1e-4, 1e-4, 1e-4]))
    >>> s.update_landmark(7, [1.5, 0.0], np.diag([0.01, 0.001]))
    'updated'
    >>> sorted(s.landmarks()), s.updates
    ([7], 1)
    """

    def __init__(
        self,
        pose0: ArrayLike,
        pose_cov0: ArrayLike | None = None,
        settings: SLAMSettings = SLAMSettings(),
        known_landmarks: dict | None = None,
        extra: RobotExtraStates | None = None,
        steps: FilterSteps | None = None,
    ) -> None:
        if steps is not None and not isinstance(steps, FilterSteps):
            raise TypeError(f"EKFSLAM: steps must be a FilterSteps, got {steps!r}")
        if steps is not None and extra is not None and extra.size % 2:
            raise ValueError(
                f"EKFSLAM: with steps, the extra states ride in landmark slots: need an even"
                f" number, got {extra.size}"
            )
        self.steps = steps
        # FEJ changes the linearisation points: the package kernels', or a student's FEJ hooks;
        # a student's plain steps linearise where the textbook does
        self._fej = settings.fej and (steps is None or steps.fej)
        pose0 = finite_vector(pose0, "pose0", 3)
        pose0[2] = _wrap(pose0[2])
        P0 = np.eye(3) * 1e-6 if pose_cov0 is None else covariance(pose_cov0, "pose_cov0", 3)
        self._covs = fast.CovarianceCache()
        self._rows: fast.RobotRows | None = None  # views of P for the prediction
        self._rot = np.eye(3)  # F_u of the last prediction (its 2x2 block is rewritten)
        self.extra = extra
        k = 0 if extra is None else extra.size
        self._o = 3 + k  # index of the first landmark coordinate
        self._x = pose0 if extra is None else np.concatenate((pose0, extra.mean0))
        self._P = np.zeros((self._o, self._o))
        self._P[:3, :3] = P0
        if extra is not None:
            self._P[3:, 3:] = extra.cov0
        self.settings = settings
        self.id_to_index: dict[int, int] = {}
        self._index_to_id: list[int] = []
        self._known: dict[int, tuple[Array, Array | None]] = {}
        for lid, val in (known_landmarks or {}).items():
            if isinstance(val, tuple):
                pos = finite_vector(val[0], f"known_landmarks[{lid}]", 2)
                cov = covariance(val[1], f"known_landmarks[{lid}] cov", 2)
            else:
                pos, cov = finite_vector(val, f"known_landmarks[{lid}]", 2), None
            self._known[_landmark_id(lid, "known_landmarks key")] = (pos, cov)
        self._tentative: dict[int, _Tentative] = {}
        self._delayed: dict[int, tuple[Array, Array, int]] = {}
        self._gate = gate_threshold(settings.gate_prob, 2)
        self._confirm_gate = gate_threshold(settings.confirm_gate_prob, 2)
        self._gate1 = gate_threshold(settings.gate_prob, 1)
        self._new_gate = gate_threshold(settings.new_gate_prob, 2)
        # first-estimates Jacobian: the robot's propagated pose of this step, and each
        # landmark's position when it entered the state (L, 2)
        self._pose_lin = pose0.copy()
        self._m_first = np.zeros((0, 2))
        self._step = 0
        self._next_unknown = UNKNOWN_ID0
        self.updates = 0
        self.rejected = 0
        self.initialised = 0
        self.bearing_only = 0
        self.ambiguous = 0
        self.nis: list[float] = []

    # -- read-only views
    @property
    def x(self) -> Array:
        """(3 + k + 2L,) state (a copy): pose, extra robot states, landmarks."""
        return self._x.copy()

    @property
    def P(self) -> Array:
        """(n, n) covariance (a copy)."""
        return self._P.copy()

    @property
    def pose(self) -> Array:
        """(3,) estimated X_WR (a copy)."""
        return self._x[:3].copy()

    @property
    def pose_cov(self) -> Array:
        """(3, 3) covariance of the pose (a copy)."""
        return self._P[:3, :3].copy()

    @property
    def extra_mean(self) -> Array | None:
        """(k,) estimate of the extra robot states, or None without them."""
        return None if self.extra is None else self._x[3 : self._o].copy()

    @property
    def extra_cov(self) -> Array | None:
        """(k, k) their covariance, or None without them."""
        return None if self.extra is None else self._P[3 : self._o, 3 : self._o].copy()

    def _slice(self, j: int) -> slice:
        lj = self._o + 2 * j
        return slice(lj, lj + 2)

    def landmarks(self) -> dict[int, Array]:
        """``{id: (2,) position in W}`` of the confirmed landmarks (not the known map, not the
        tentative ones)."""
        return {
            i: self._x[self._slice(j)].copy()
            for i, j in self.id_to_index.items()
            if i not in self._tentative
        }

    def landmark_cov(self, lid: int) -> Array:
        """(2, 2) covariance of landmark ``lid``."""
        if lid not in self.id_to_index:
            raise KeyError(f"landmark id {lid} is not in the state")
        sl = self._slice(self.id_to_index[lid])
        return self._P[sl, sl].copy()

    # -- prediction
    def _predict(self, delta_R, Q: Array) -> None:
        """Eq. 2 with the increment ``delta_R`` (3 floats or (3,)) in R and its covariance ``Q``
        (3, 3), both validated by the caller.

        With extra states the increment is ``δ + B b`` and the pose rows get ``F_u B`` in the
        extra columns; with FEJ the heading column of ``F_x`` uses the propagated poses.
        """
        x, P = self._x, self._P
        B = None
        if self.extra is not None:
            B = np.asarray(self.extra.input_jacobian(np.array(delta_R, dtype=float)), dtype=float)
            # a finite sum has finite terms (the full test only when it is not: overflow)
            finite = math.isfinite(np.add.reduce(B, axis=None)) or np.isfinite(B).all()
            if B.shape != (3, self.extra.size) or not finite:
                raise ValueError(
                    f"RobotExtraStates.input_jacobian: must return a finite (3, {self.extra.size})"
                    f" array, got {B.shape}"
                )
            delta_R = (np.asarray(delta_R, dtype=float) + B @ x[3 : self._o]).tolist()
        dx, dy, dth = delta_R
        px, py, th = x[:3].tolist()
        c, s = math.cos(th), math.sin(th)
        if self.steps is not None:
            args = (x.copy(), P.copy(), np.array(delta_R, dtype=float), Q.copy())
            if self._fej:
                out = self.steps.predict_fej(*args, np.array(self._pose_lin, dtype=float))
            else:
                out = self.steps.predict(*args)
            x, P = _step_result(out, x.size, "predict")
            pose_new = tuple(x[:3].tolist())
        else:
            pose_new = (px + c * dx - s * dy, py + s * dx + c * dy, _wrap(th + dth))
            # F_x = I + [-(y' − y), x' − x] in column 2; FEJ: from the propagated pose instead
            rx, ry = (self._pose_lin[0], self._pose_lin[1]) if self._fej else (px, py)
            if kernels.enabled():  # the same arithmetic compiled (nao_teach.kernels)
                from nao_teach.estimation import _ekf_kernels as K  # noqa: PLC0415

                K.predict_inplace(P, c, s, ry - pose_new[1], pose_new[0] - rx, Q)
            else:
                rows = self._rows
                if rows is None or rows.P is not P:
                    rows = self._rows = fast.RobotRows(P)
                fast.predict_inplace(P, c, s, ry - pose_new[1], pose_new[0] - rx, Q, rows)
            x[0], x[1], x[2] = pose_new
        if B is not None and kernels.enabled():
            from nao_teach.estimation import _ekf_kernels as K  # noqa: PLC0415

            K.extra_states_transform(P, c, s, B, self._o)
        elif B is not None:
            # P ← T P Tᵀ with T = I + E_r (F_u B) E_bᵀ: the pose's dependence on b
            rot = self._rot  # F_u = rot(θ) ⊕ 1, in a kept array (cheaper than building it)
            rot[0, 0], rot[0, 1], rot[1, 0], rot[1, 1] = c, -s, s, c
            Mb = rot @ B
            b = slice(3, self._o)
            P[:3] += Mb @ P[b]
            P[:, :3] += P[:, b] @ Mb.T
            np.multiply(P + P.T, 0.5, out=P)  # in place: the robot-row views stay P's
        self._x, self._P = x, P
        self._pose_lin = pose_new
        self._step += 1
        if self._tentative:
            self._expire_tentative()

    def predict_odometry(self, delta_R: ArrayLike, Q: ArrayLike) -> None:
        """Predict with a robot-frame increment (see :func:`predict_odometry`)."""
        self._predict(fast.vector3(delta_R, "delta_R"), self._covs.check(Q, "Q", 3))

    def predict_velocity(self, v: float, w: float, dt: float, M: ArrayLike) -> None:
        """Predict with the arc model (see :func:`predict_velocity`)."""
        v, w, dt = finite_vector([v, w, dt], "(v, w, dt)", 3)
        if dt < 0:
            raise ValueError(f"dt: must be >= 0, got {dt}")
        M = self._covs.check(M, "M", 2)
        delta, V_R = arc_increment(v, w, dt)
        self._predict(delta.tolist(), V_R @ M @ V_R.T)

    def predict_preintegrated(
        self, v: ArrayLike, w: ArrayLike, dt: ArrayLike, M: ArrayLike
    ) -> None:
        """N arc steps at the cost of one (see :func:`preintegrate_velocity`)."""
        delta, Q = preintegrate_velocity(v, w, dt, M)
        self._predict(delta, covariance(Q, "Q", 3))

    # -- correction
    def _valid_z(self, z: ArrayLike, where: str) -> Array | None:
        try:
            z = np.asarray(z, dtype=float)
        except (TypeError, ValueError):
            # Not numbers at all (a string, a ragged list): the caller's bug, not a bad reading.
            raise TypeError(
                f"EKFSLAM.{where}: z must be [range, bearing] as two numbers, got {z!r}"
            ) from None
        if z.shape != (2,):
            return None
        r, b = z.tolist()
        if not (math.isfinite(r) and math.isfinite(b) and r > 0.0):
            return None
        return z

    def _lin(self, j: int) -> tuple[float, float] | None:
        """FEJ linearisation ``(dx, dy)`` of landmark j: first estimate − propagated pose."""
        if not self._fej:
            return None
        m = self._m_first[j]
        return float(m[0] - self._pose_lin[0]), float(m[1] - self._pose_lin[1])

    def _row_H(self, j: int) -> Array:
        """Full (2, n) H of landmark j at the filter's linearisation point (Joseph form)."""
        lj = self._o + 2 * j
        lin = self._lin(j)
        if lin is None:
            lin = (float(self._x[lj] - self._x[0]), float(self._x[lj + 1] - self._x[1]))
        dx, dy = lin
        q = dx * dx + dy * dy
        r = math.sqrt(q)
        H = np.zeros((2, self._x.size))
        H[:, :3] = [[-dx / r, -dy / r, 0.0], [dy / q, -dx / q, -1.0]]
        H[:, lj : lj + 2] = [[dx / r, dy / r], [-dy / q, dx / q]]
        return H

    def update_landmark(self, lid: int, z: ArrayLike, R: ArrayLike) -> str:
        """Use one measurement ``z = [r, φ]`` of landmark ``lid``.

        Returns
        -------
        ``"updated"`` (gated in, state corrected), ``"initialised"`` (landmark added),
        ``"tentative"`` (first sighting(s) of a new landmark, waiting for confirmation) or
        ``"rejected"`` (invalid z — NaN, inf, range ≤ 0 — or outside the χ² gate; counted in
        ``rejected``, state untouched).

        Raises
        ------
        ValueError
            if ``R`` is not a finite symmetric positive-definite (2, 2) matrix.
        TypeError
            if ``lid`` is not an integer (bool, float, str... : ``int()`` would silently merge
            2.7 into landmark 2) or ``z`` is not numeric (e.g. a string).

        A bad ``R``, ``lid`` or non-numeric ``z`` is the caller's bug and raises; a numeric
        ``z`` that is NaN/inf/range ≤ 0/wrong shape is a bad reading and is rejected. Either
        way the state is untouched.
        """
        lid = _landmark_id(lid, "update_landmark: lid")
        R = self._covs.check(R, "R", 2, definite=True)  # the caller's bug: raise, do not count
        zz = self._valid_z(z, "update_landmark")
        if zz is None:
            self.rejected += 1
            return "rejected"
        return self._update_valid(lid, zz, R)

    def _update_valid(self, lid: int, zz: Array, R: Array) -> str:
        x, P = self._x, self._P
        if lid in self._known:
            pos, cov = self._known[lid]
            z_hat, H_r, H_m = observe_point(x[:3], pos)
            Rt = R if cov is None else R + H_m @ cov @ H_m.T
            PHt = P[:, :3] @ H_r.T
            S = H_r @ PHt[:3] + Rt
            nu = zz - z_hat
            nu[1] = _wrap(nu[1])
            S = 0.5 * (S + S.T)
        elif lid in self.id_to_index:
            j = self.id_to_index[lid]
            if kernels.enabled() and self.steps is None and not self.settings.joseph:
                done = self._update_compiled(lid, j, zz, R)
                if done is not None:
                    return done
            # S exactly symmetric by construction
            nu, S, PHt = fast.sparse_innovation(x, P, zz, self._o + 2 * j, R, self._lin(j))
        else:
            return self._new_landmark(lid, zz, R)
        l11, l21, l22 = chol = fast.chol2(S)
        w0 = float(nu[0]) / l11
        w1 = (float(nu[1]) - l21 * w0) / l22
        d2 = w0 * w0 + w1 * w1
        rows = slice(0, 2)
        if lid in self._tentative and not d2 <= self._confirm_gate:
            # inconsistent with its first sighting(s): one is an outlier; keep the newest
            self.rejected += self._tentative[lid].count
            self._remove(lid)
            return self._new_landmark(lid, zz, R)
        if not d2 <= self._gate:
            # the students' update takes [r, φ] only: no bearing-only fallback with steps
            fallback = self.settings.bearing_fallback and (self.steps is None or lid in self._known)
            if not (fallback and nu[1] ** 2 <= self._gate1 * S[1, 1]):
                self.rejected += 1
                return "rejected"
            rows = slice(1, 2)  # the range is the outlier: keep the bearing
            self.bearing_only += 1
        if self.steps is not None and lid not in self._known:
            j = self.id_to_index[lid]
            js = j + (self._o - 3) // 2  # the student's landmark slot
            if self._fej:
                out = self._steps_fej_update(js, self._m_first[j], zz, R)
            else:
                out = self.steps.update(x.copy(), P.copy(), zz.copy(), js, R.copy())
            self._x, self._P = _step_result(out, x.size, "update")
            self.updates += 1
            self.nis.append(d2)
            return self._confirm(lid)
        H = R_ = None
        if self.settings.joseph:
            R_ = R
            if lid in self._known:
                H = np.zeros((2, x.size))
                H[:, :3] = H_r
                R_ = Rt
            else:
                H = self._row_H(self.id_to_index[lid])
            H, R_ = H[rows], R_[rows, rows]
        both = rows.start == 0
        self._x, self._P, nis = fast.correct(
            *(x, P, nu[rows], S[rows, rows], PHt[:, rows], self.settings.joseph, H, R_),
            inplace=True,
            chol=chol if both else None,
        )
        self.updates += 1
        if both:
            self.nis.append(nis)
        return self._confirm(lid)

    def _update_compiled(self, lid: int, j: int, zz: Array, R: Array) -> str | None:
        """The code below for a mapped landmark (innovation, gate, correction in place) in one
        compiled call (``_ekf_kernels.landmark_update``); None where it did not update (outside
        the gate, degenerate): the readable code then decides (and raises) as it always does.
        """
        from nao_teach.estimation import _ekf_kernels as K  # noqa: PLC0415 - only when on

        x, P = self._x, self._P
        if not (P.flags.c_contiguous and x.flags.c_contiguous):
            return None
        gate = self._gate
        if lid in self._tentative:  # a tentative one must pass its confirmation gate too
            gate = min(gate, self._confirm_gate)
        lin = self._lin(j)
        fej = lin is not None
        ldx, ldy = lin if fej else (0.0, 0.0)
        z0, z1 = zz.tolist()
        status, _, nis = K.landmark_update(x, P, z0, z1, self._o + 2 * j, R, fej, ldx, ldy, gate)
        if status:
            return None
        self.updates += 1
        self.nis.append(nis)
        return self._confirm(lid)

    def _steps_fej_update(self, js: int, m_first: Array, z: Array, R: Array):
        """Eqs. 3–6 with the student's ``observe_fej`` (z_hat at x, H at the first estimates)."""
        n = self._x.size
        pose_lin = np.array(self._pose_lin, dtype=float)
        out = self.steps.observe_fej(self._x.copy(), js, pose_lin, m_first.copy())
        try:
            z_hat = np.asarray(out[0], dtype=float)  # type: ignore[index]
            H = np.asarray(out[1], dtype=float)  # type: ignore[index]
        except (TypeError, ValueError, IndexError):
            raise ValueError(
                f"FilterSteps.observe_fej: must return (z_hat, H) arrays, got {out!r}"
            ) from None
        if z_hat.shape != (2,) or H.shape != (2, n):
            raise ValueError(
                f"FilterSteps.observe_fej: returned z_hat {z_hat.shape}, H {H.shape};"
                f" expected (2,), (2, {n})"
            )
        if not (np.isfinite(z_hat).all() and np.isfinite(H).all()):
            raise ValueError("FilterSteps.observe_fej: returned NaN or inf")
        nu = z - z_hat
        nu[1] = _wrap(nu[1])
        return kalman_correct(self._x, self._P, nu, H, R)[:2]

    def _confirm(self, lid: int) -> str:
        """After a gated-in update of ``lid``: count a tentative landmark's sighting, confirm it."""
        t = self._tentative.get(lid)
        if t is None:
            return "updated"
        t.count += 1
        t.step = self._step
        if t.count < self.settings.confirm_sightings:
            return "tentative"
        del self._tentative[lid]
        self.initialised += 1
        return "initialised"

    def update_scalar(
        self, nu: float, H: ArrayLike, r: float, *, gate_prob: float | None = None
    ) -> str:
        """A scalar measurement: innovation ``nu``, Jacobian row ``H``, noise variance ``r``.

        ``S = H P Hᵀ + r``; a χ² gate of 1 dof (``gate_prob``, default the settings') rejects an
        outlier (counted, state untouched); else ``K = P Hᵀ / S``, ``x += K ν``,
        ``P −= K S Kᵀ``.

        How the mission uses it (the wall-heading update): a straight wall at ``alpha_R`` in R
        whose direction in W is known mod π gives ``nu = wrap_{±π/2}(d* − alpha_R − θ)``;
        call ``update_heading(nu, sigma**2)`` (this with ``H = e_θ``).

        Parameters
        ----------
        nu : innovation ``z − h(x)`` (the caller wraps angles)
        H : (n,) row over the whole state, or (3 + k,) over the robot states only (the
            landmark columns are then zero)
        r : measurement noise variance (> 0)

        Returns
        -------
        ``"updated"`` or ``"rejected"``
        """
        nu = finite_real(nu, "EKFSLAM.update_scalar: nu")
        r = finite_real(r, "EKFSLAM.update_scalar: r", positive=True)
        H = finite_vector(H, "EKFSLAM.update_scalar: H")
        n = self._x.size
        if H.size == self._o and n > self._o:
            H = np.concatenate((H, np.zeros(n - self._o)))
        if H.size != n:
            raise ValueError(
                f"EKFSLAM.update_scalar: H must have {n} (the state) or {self._o} (the robot"
                f" states) entries, got {H.size}"
            )
        PHt = self._P @ H
        S = float(H @ PHt) + r
        gate = self._gate1 if gate_prob is None else gate_threshold(gate_prob, 1)
        if not nu * nu <= gate * S:
            self.rejected += 1
            return "rejected"
        self._x, self._P, _ = fast.correct(
            self._x, self._P, np.array([nu]), np.array([[S]]), PHt[:, None]
        )
        self.updates += 1
        return "updated"

    def update_heading(self, nu: float, var: float, *, gate_prob: float | None = None) -> str:
        """:meth:`update_scalar` of a direct heading measurement (``H = e_θ``), e.g. a wall.

        The same update written for that H, without building it: ``P Hᵀ`` is P's heading
        column, ``S = P_θθ + var``, ``K = P Hᵀ / S`` and ``K S Kᵀ`` its outer product over S (a
        test holds it equal, bit for bit, to :meth:`update_scalar` with ``H = e_θ``). State and
        covariance are corrected in place.
        """
        nu = finite_real(nu, "EKFSLAM.update_heading: nu")
        var = finite_real(var, "EKFSLAM.update_heading: var", positive=True)
        x, P = self._x, self._P
        S = P.item(2, 2) + var
        gate = self._gate1 if gate_prob is None else gate_threshold(gate_prob, 1)
        if not nu * nu <= gate * S:
            self.rejected += 1
            return "rejected"
        if not S > 0.0:
            raise ValueError("S = H P Hᵀ + R: not positive definite")
        l11 = math.sqrt(S)  # S = l11², as fast.correct factors a 1x1 S
        if kernels.enabled():  # the same arithmetic compiled (nao_teach.kernels)
            from nao_teach.estimation import _ekf_kernels as K  # noqa: PLC0415 - only when on

            K.heading_update(x, P, nu, l11)
            self.updates += 1
            return "updated"
        U = P[:, 2] / l11  # P Hᵀ / l11 (a new array: P changes below)
        x += U * (nu / l11)  # eq. 5: K ν = U w, w = ν / l11
        x[2] = _wrap(x.item(2))
        P -= U[:, None] * U  # eq. 6: K S Kᵀ = U Uᵀ (exactly symmetric)
        self.updates += 1
        return "updated"

    def _expire_tentative(self) -> None:
        """Track quality: drop the tentative landmarks not re-sighted within the age limit."""
        age = self.settings.tentative_max_age
        if age is None or not self._tentative:
            return
        for lid in [i for i, t in self._tentative.items() if self._step - t.step > age]:
            del self._tentative[lid]
            self._remove(lid)

    def _new_landmark(self, lid: int, z: Array, R: Array) -> str:
        """A first sighting enters the state at once (no information lost) as tentative."""
        if not self.settings.add_landmarks:
            self.rejected += 1
            return "rejected"
        if self.settings.delayed_init and self.settings.confirm_sightings > 1:
            return self._delayed_sighting(lid, z, R)
        self._add(lid, z, R)
        if self.settings.confirm_sightings <= 1:
            self.initialised += 1
            return "initialised"
        self._tentative[lid] = _Tentative(1, self._step)
        return "tentative"

    def _delayed_sighting(self, lid: int, z: Array, R: Array) -> str:
        """``delayed_init``: sightings wait outside the state; the confirming one initialises."""
        m, G_r, G_z = _landmark_from_z(self._x[:3], z)
        C = G_r @ self._P[:3, :3] @ G_r.T + G_z @ R @ G_z.T
        seen = self._delayed.get(lid)
        if seen is not None:
            d = m - seen[0]
            if d @ np.linalg.solve(C + seen[1], d) > self._confirm_gate:
                self.rejected += seen[2]  # inconsistent: keep the newest
                seen = None
        count = 1 if seen is None else seen[2] + 1
        if count >= self.settings.confirm_sightings:
            self._delayed.pop(lid, None)
            self._add(lid, z, R)
            self.initialised += 1
            return "initialised"
        self._delayed[lid] = (m, C, count)
        return "tentative"

    def _remove(self, lid: int) -> None:
        """Marginalise landmark ``lid`` out of the state (drop its rows and columns: exact)."""
        j = self.id_to_index.pop(lid)
        lj = self._o + 2 * j
        keep = np.r_[0:lj, lj + 2 : self._x.size]
        self._x = self._x[keep]
        self._P = self._P[np.ix_(keep, keep)]
        self._m_first = np.delete(self._m_first, j, axis=0)
        self._index_to_id.pop(j)
        for k, i in enumerate(self._index_to_id[j:], start=j):
            self.id_to_index[i] = k
        self._tentative.pop(lid, None)

    def _add(self, lid: int, z: Array, R: Array) -> None:
        if self.steps is not None:
            n = self._x.size
            out = self.steps.add_landmark(self._x.copy(), self._P.copy(), z.copy(), R.copy())
            try:
                shape = np.shape(out[0])  # type: ignore[index]
            except (TypeError, IndexError):
                shape = None
            if shape != (n + 2,):
                raise ValueError(f"FilterSteps.add_landmark: must return x of length {n + 2}")
            self._x, self._P = _step_result(out, n + 2, "add_landmark")
            if self._fej:  # the student's G_r is at the current pose: move it to the FEJ point
                fej_anchor(self._P, self._x[:2] - np.asarray(self._pose_lin[:2]))
        else:
            # FEJ: G_r at the step's propagated pose, like every other Jacobian of the step
            lin = self._pose_lin if self._fej else None
            self._x, self._P = add_landmark(self._x, self._P, z, R, pose_lin=lin)
        self.id_to_index[lid] = len(self._index_to_id)
        self._index_to_id.append(lid)
        self._m_first = np.vstack((self._m_first, self._x[-2:]))

    # -- unknown association
    def _d2_all(self, z: Array, R: Array) -> list[float]:
        """L squared Mahalanobis distances of ``z`` to every mapped landmark, in one pass
        (the scan gate of :func:`~nao_teach.estimation._ekf_fast.scan_d2` with one row)."""
        if kernels.enabled() and self._x.size <= fast.SCALAR_GATE_STATE:
            from nao_teach.estimation import _ekf_kernels as K  # noqa: PLC0415 - only when on

            z0, z1 = z.tolist()
            lp = self._pose_lin
            args = (z0, z1, self._fej, float(lp[0]), float(lp[1]), self._m_first)
            return K.gate_all(self._x, self._P, R, self._o, *args).tolist()
        lin = (self._pose_lin, self._m_first) if self._fej else None
        rows, _ = fast.scan_d2(self._x, self._P, z[None], [z.tolist()], R, self._o, lin)
        return rows[0]

    def _fresh_id(self) -> int:
        lid = self._next_unknown
        self._next_unknown += 1
        return lid

    def update_unknown(
        self,
        z: ArrayLike,
        R: ArrayLike,
        *,
        gate: float | None = None,
        new_landmarks: bool = True,
        refit: Callable[[int], tuple[ArrayLike, ArrayLike]] | None = None,
    ):
        """Unknown association: nearest neighbour with a χ² gate, vectorised over the map.

        The squared Mahalanobis distance to every mapped landmark is computed at once; the
        nearest wins if it is inside the gate and no second one is (else ``"ambiguous"``: one
        wrong association corrupts an EKF for good, a skipped one costs almost nothing).
        A measurement matching no landmark starts or confirms a tentative one (the χ²
        confirmation policy of :class:`SLAMSettings`, with its track-quality expiry); new ids
        are ints from :data:`UNKNOWN_ID0` (10000) up.

        How the mission uses it, for unlabelled laser objects that may be mapped landmarks:
        ``update_unknown(z, R, new_landmarks=False, refit=lambda lid:
        known_radius_measurement(points, size(lid) / 2, cfg))`` — only existing landmarks are
        matched (an obstacle never enters the map) and a match is refitted with that landmark's
        known radius before the update.

        Parameters
        ----------
        z : (2,) ``[r, φ]``; R : (2, 2) its noise
        gate : gate probability (default ``settings.gate_prob``)
        new_landmarks : False: a measurement matching nothing is reported ``"unmatched"`` and
            does not start a tentative landmark
        refit : ``refit(lid) -> (z, R)``, the measurement to use once matched to ``lid``

        Returns
        -------
        ``(id | None, status)``; status as :meth:`update_landmark`, or ``"ambiguous"``
        (counted in ``ambiguous``) or ``"unmatched"``.
        """
        R = self._covs.check(R, "R", 2, definite=True)
        zz = self._valid_z(z, "update_unknown")
        if zz is None:
            self.rejected += 1
            return None, "rejected"
        thr = self._gate if gate is None else gate_threshold(gate, 2)
        d2 = self._d2_all(zz, R)
        j, status = nn_decision(d2, thr)
        if status == "ambiguous":
            self.ambiguous += 1
            return None, "ambiguous"
        if status == "new" and len(d2) and np.min(d2) <= max(thr, self._new_gate):
            status = "unmatched"  # too far to match, too near to be a new landmark
        if status == "match":
            lid = self._index_to_id[j]
            return lid, self._update_matched(lid, zz, R, refit)
        if not new_landmarks or status == "unmatched":
            return None, "unmatched"
        lid = self._fresh_id()
        return lid, self._new_landmark(lid, zz, R)

    def _update_batch(self, js: list[int], Z: list, R: Array, terms=None) -> list[str]:
        """One stacked update (eqs. 3–6) with the scan's paired measurements ``Z`` (k ``[r, φ]``)
        of the landmarks at indices ``js``.

        All pairs passed the individual gate; the stacked innovation is the joint one of JCBB.
        A joint NIS beyond the 2k-dof gate falls back to one-by-one gated updates. ``terms``:
        the gate's :func:`~nao_teach.estimation._ekf_fast.landmark_terms` when it has them.
        """
        k = len(js)
        if terms is None:
            lin = (self._pose_lin, self._m_first) if self._fej else None
            terms = fast.landmark_terms(self._x, self._P, R, self._o, lin, js)
        nis = fast.correct_stacked(self._x, self._P, self._o, js, Z, R, terms, self._joint_gate)
        if nis is None:
            ids = [self._index_to_id[j] for j in js]
            return [self._update_valid(i, np.array(z), R) for i, z in zip(ids, Z, strict=True)]
        self.updates += k
        self.nis.append(nis / k)
        if not self._tentative:  # nothing to confirm (the common case: no per-id call)
            return ["updated"] * k
        return [self._confirm(self._index_to_id[j]) for j in js]

    def _joint_gate(self, dof: int) -> float:
        """χ² threshold of a stacked update's NIS (``dof`` = 2k)."""
        return gate_threshold(self.settings.gate_prob, dof)

    def _jcbb(self, nu: Array, d2: Array, R: Array) -> Array:
        """JCBB over the individually compatible pairs (:func:`association.jcbb_scan`)."""
        lin = (self._pose_lin, self._m_first) if self._fej else (None, None)
        return jcbb_scan(self._x, self._P, R, nu, d2, self._gate, self.settings.gate_prob,
                         offset=self._o, lin_pose=lin[0], lin_m=lin[1])  # fmt: skip

    def update_scan(self, Z: ArrayLike, R: ArrayLike, *, new_landmarks: bool = True):
        """A scan of unlabelled measurements at once: association over the whole scan.

        All M measurements are compared with all L landmarks in one vectorised step (``S_j``
        does not depend on the measurement); ``settings.association`` then pairs them —
        nearest neighbour with mutual exclusion (a landmark explains at most one measurement
        of a scan) or JCBB. The paired measurements update the state in turn, then the
        measurements far from every landmark (``new_gate_prob``) start or confirm tentative
        landmarks. Rejected and unpaired measurements leave the state untouched.

        Parameters
        ----------
        Z : (M, 2) measurements ``[r, φ]`` (m, rad in R); R : (2, 2) the noise of each
        new_landmarks : False: nothing new is mapped (see :meth:`update_unknown`)

        Returns
        -------
        list of M ``(id | None, status)`` as :meth:`update_unknown`.
        """
        R = self._covs.check(R, "R", 2, definite=True)
        try:
            Z = np.asarray(Z, dtype=float).reshape(-1, 2)
        except (TypeError, ValueError):
            raise TypeError(f"EKFSLAM.update_scan: Z must be (M, 2) numbers, got {Z!r}") from None
        Zl = Z.tolist()
        M = len(Zl)
        isf = math.isfinite
        idx = [i for i, (r, b) in enumerate(Zl) if isf(r) and isf(b) and r > 0]
        out: list = [(None, "rejected")] * M
        self.rejected += M - len(idx)
        if not idx:
            return out
        if len(idx) < M:
            Z, Zl = Z[idx], [Zl[i] for i in idx]
        lin = (self._pose_lin, self._m_first) if self._fej else None
        terms = None
        if self.settings.association == "jcbb" and len(self._index_to_id):
            nu, d2 = fast.scan_gate(self._x, self._P, Z, R, self._o, lin)
            match, status = nn_exclusive(d2, self._gate, self._new_gate)
            match = self._jcbb(nu, d2, R).tolist()
            status = [
                "match" if match[k] >= 0 else ("unmatched" if st == "match" else st)
                for k, st in enumerate(status)
            ]
        else:
            d2, terms = fast.scan_d2(self._x, self._P, Z, Zl, R, self._o, lin)
            L = len(self._index_to_id)
            if self.settings.association == "nn_plain":  # the textbook baseline
                match, status = nn_plain_rows(d2, L, self._gate, self._new_gate)
            else:
                match, status = nn_exclusive_rows(d2, L, self._gate, self._new_gate)
        paired = [k for k, j in enumerate(match) if j >= 0]
        if paired and (self.steps is not None or self.settings.joseph):
            for k in paired:  # the pluggable steps and Joseph form update one at a time
                lid = self._index_to_id[match[k]]
                out[idx[k]] = (lid, self._update_valid(lid, Z[k], R))
        elif paired:
            js = [match[k] for k in paired]
            statuses = self._update_batch(js, [Zl[k] for k in paired], R, terms)
            for k, j, st in zip(paired, js, statuses, strict=True):
                out[idx[k]] = (self._index_to_id[j], st)
        for k, st in enumerate(status):
            i = idx[k]
            if st == "ambiguous":
                self.ambiguous += 1
                out[i] = (None, "ambiguous")
            elif st == "unmatched" or (st == "new" and not new_landmarks):
                out[i] = (None, "unmatched")
            elif st == "new":
                lid = self._fresh_id()
                out[i] = (lid, self._new_landmark(lid, Z[k], R))
        return out

    def _update_matched(self, lid: int, z: Array, R: Array, refit) -> str:
        if refit is not None:
            z2, R2 = refit(lid)
            R = self._covs.check(R2, "refit(lid): R", 2, definite=True)
            z = self._valid_z(z2, "update_unknown: refit(lid)")
            if z is None:
                self.rejected += 1
                return "rejected"
        return self._update_valid(lid, z, R)

    def update_measurement(self, meas: LandmarkMeasurement, **unknown_options) -> str:
        """Dispatch a :class:`LandmarkMeasurement`: by id, or by unknown association.

        ``unknown_options`` go to :meth:`update_unknown` when ``meas.id`` is None. Returns the
        status string.
        """
        if meas.id is None:
            return self.update_unknown(meas.z, meas.R, **unknown_options)[1]
        return self.update_landmark(meas.id, meas.z, meas.R)
