"""The extended Kalman filter of the paper, eqs. 1–6 (numpy only).

Paper (Wen et al. 2014, §2.2), read with the inverse that the printed eq. 4 drops:

* (1) ``y = h(x) + v``                      observation model, ``v ~ N(0, R)``
* (2) ``P = F P Fᵀ + Q``                     covariance prediction
* (3) ``z = y − h(x̂)``, ``Z = H P Hᵀ + R``  innovation and its covariance
* (4) ``K = P Hᵀ Z⁻¹``                       Kalman gain (computed by a solve, not an inverse)
* (5) ``x̂ = x̂ + K z``                       state correction
* (6) ``P = P − K Z Kᵀ``                     covariance correction (or Joseph form)

Q is process noise and R measurement noise (filterpy's names; Probabilistic Robotics swaps
them). Functions are pure: they return new arrays and never modify their inputs. Bad input
(NaN, a covariance that is not symmetric positive definite, wrong shapes) raises
``ValueError`` naming the argument, before anything is computed.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "check_covariance",
    "check_finite",
    "symmetrize",
    "predict",
    "innovation",
    "update",
    "EKF",
]

Array = NDArray[np.float64]
Residual = Callable[[Array, Array], Array]
StateAdd = Callable[[Array, Array], Array]


def check_finite(a: ArrayLike, name: str) -> Array:
    """``a`` as a float array, or ``ValueError`` naming ``name`` if it holds NaN or inf."""
    arr = np.asarray(a, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or inf: {arr!r}")
    return arr


def symmetrize(P: ArrayLike) -> Array:
    """``(P + Pᵀ) / 2``: removes the asymmetry that rounding adds to a covariance."""
    P = np.asarray(P, dtype=float)
    return 0.5 * (P + P.T)


def check_covariance(P: ArrayLike, name: str = "P", *, semi: bool = False) -> Array:
    """Validate a covariance matrix.

    Parameters
    ----------
    P : (n, n) covariance
    name : what to call it in the error message
    semi : accept positive *semi*-definite (e.g. a process noise with a zero block)

    Returns
    -------
    (n, n) float array (the input, not copied).

    Raises
    ------
    ValueError
        if P is not square, holds NaN/inf, is not symmetric (relative 1e-9) or not positive
        (semi-)definite.
    """
    P = check_finite(P, name)
    if P.ndim != 2 or P.shape[0] != P.shape[1]:
        raise ValueError(f"{name}: must be a square matrix, got shape {P.shape}")
    scale = max(float(np.max(np.abs(P))) if P.size else 0.0, 1e-300)
    if np.max(np.abs(P - P.T), initial=0.0) > 1e-9 * scale:
        raise ValueError(f"{name}: not symmetric")
    if semi:
        if P.size and np.linalg.eigvalsh(P)[0] < -1e-9 * scale:
            raise ValueError(f"{name}: not positive semi-definite")
    else:
        try:
            np.linalg.cholesky(P)
        except np.linalg.LinAlgError:
            raise ValueError(f"{name}: not positive definite") from None
    return P


def _as_vector(x: ArrayLike, name: str) -> Array:
    x = check_finite(x, name)
    if x.ndim != 1:
        raise ValueError(f"{name}: must be a 1-D vector, got shape {x.shape}")
    return x


def _value(f: Array | Callable[[Array], ArrayLike], x: Array) -> Array:
    return np.asarray(f(x) if callable(f) else f, dtype=float)


def predict(
    x: ArrayLike,
    P: ArrayLike,
    f: ArrayLike | Callable[[Array], ArrayLike],
    F: ArrayLike | Callable[[Array], ArrayLike],
    Q: ArrayLike,
) -> tuple[Array, Array]:
    """EKF prediction, paper eq. 2: ``x = f(x)``, ``P = F P Fᵀ + Q``.

    Parameters
    ----------
    x : (n,) state
    P : (n, n) its covariance
    f : (n,) the predicted state, or a callable ``f(x) -> (n,)``
    F : (n, n) Jacobian of f at x, or a callable ``F(x) -> (n, n)``
    Q : (n, n) process noise (positive semi-definite)

    Returns
    -------
    x, P : the predicted state (n,) and covariance (n, n), P symmetric.
    """
    x = _as_vector(x, "x")
    n = x.size
    P = check_covariance(P, "P", semi=True)
    Q = check_covariance(Q, "Q", semi=True)
    x_new = _as_vector(_value(f, x), "f(x)")
    F = check_finite(_value(F, x), "F")
    for name, M, shape in (("P", P, (n, n)), ("Q", Q, (n, n)), ("F", F, (n, n))):
        if M.shape != shape:
            raise ValueError(f"{name}: expected shape {shape}, got {M.shape}")
    if x_new.shape != (n,):
        raise ValueError(f"f(x): expected shape {(n,)}, got {x_new.shape}")
    return x_new, symmetrize(F @ P @ F.T + Q)


def innovation(
    x: ArrayLike,
    P: ArrayLike,
    z: ArrayLike,
    h: ArrayLike | Callable[[Array], ArrayLike],
    H: ArrayLike | Callable[[Array], ArrayLike],
    R: ArrayLike,
    residual: Residual | None = None,
) -> tuple[Array, Array]:
    """Innovation and its covariance, paper eq. 3: ``ν = z − h(x)``, ``Z = H P Hᵀ + R``.

    Returns
    -------
    nu : (m,) innovation (through ``residual`` when given, e.g. to wrap a bearing)
    Z : (m, m) innovation covariance
    """
    x = np.asarray(x, dtype=float)
    P = np.asarray(P, dtype=float)
    zh = _value(h, x)
    Hm = _value(H, x)
    nu = residual(np.asarray(z, float), zh) if residual else np.asarray(z, float) - zh
    return np.asarray(nu, dtype=float), symmetrize(Hm @ P @ Hm.T + np.asarray(R, float))


def update(
    x: ArrayLike,
    P: ArrayLike,
    z: ArrayLike,
    h: ArrayLike | Callable[[Array], ArrayLike],
    H: ArrayLike | Callable[[Array], ArrayLike],
    R: ArrayLike,
    *,
    residual: Residual | None = None,
    state_add: StateAdd | None = None,
    joseph: bool = False,
) -> tuple[Array, Array, float]:
    """EKF correction, paper eqs. 3–6.

    Parameters
    ----------
    x : (n,) prior state
    P : (n, n) prior covariance
    z : (m,) measurement (``y`` of eq. 1)
    h : (m,) predicted measurement ``h(x)``, or a callable
    H : (m, n) Jacobian of h at x, or a callable
    R : (m, m) measurement noise (positive definite)
    residual : ``residual(z, h(x)) -> ν``; default ``z − h(x)``. Pass one that wraps angles.
    state_add : ``state_add(x, Kν) -> x``; default ``x + Kν``. Pass one that wraps angles.
    joseph : use the Joseph form ``(I − KH) P (I − KH)ᵀ + K R Kᵀ`` (stays PSD under rounding)
        instead of eq. 6 ``P − K Z Kᵀ``.

    Returns
    -------
    x : (n,) posterior state
    P : (n, n) posterior covariance, symmetric
    nis : float, normalised innovation squared ``νᵀ Z⁻¹ ν`` (χ² with m dof when consistent)

    Raises
    ------
    ValueError
        NaN/inf anywhere, R or P not a covariance, Z not positive definite, wrong shapes.
    """
    x = _as_vector(x, "x")
    z = _as_vector(z, "z")
    n, m = x.size, z.size
    P = check_covariance(P, "P", semi=True)
    R = check_covariance(R, "R")
    zh = _as_vector(_value(h, x), "h(x)")
    Hm = check_finite(_value(H, x), "H")
    for name, M, shape in (("P", P, (n, n)), ("R", R, (m, m)), ("H", Hm, (m, n))):
        if M.shape != shape:
            raise ValueError(f"{name}: expected shape {shape}, got {M.shape}")
    if zh.shape != (m,):
        raise ValueError(f"h(x): expected shape {(m,)}, got {zh.shape}")
    nu = np.asarray(residual(z, zh) if residual else z - zh, dtype=float)
    PHt = P @ Hm.T  # (n, m)
    Z = symmetrize(Hm @ PHt + R)  # eq. 3
    try:
        L = np.linalg.cholesky(Z)
    except np.linalg.LinAlgError:
        raise ValueError("Z = H P Hᵀ + R: not positive definite") from None
    # eq. 4 K = P Hᵀ Z⁻¹ with Z = L Lᵀ: solve with L, then with Lᵀ (no explicit inverse). The
    # factor L is needed anyway (the PD check, and nis = ‖L⁻¹ν‖²); the solves are numpy's
    # general LU ones: scipy's solve_triangular / cho_solve skip the LU but cost more per call:
    # for m = 2 the whole gain took 17 µs here vs 20–22 µs with scipy at n = 3, 19 vs 19.4–20 µs
    # at n = 43 (timeit, scipy 1.17); scipy only wins from m ≈ 6 (24 vs 21 µs).
    K = np.linalg.solve(L.T, np.linalg.solve(L, PHt.T)).T  # (n, m)
    w = np.linalg.solve(L, nu)
    nis = float(w @ w)
    dx = K @ nu
    x_new = state_add(x, dx) if state_add else x + dx  # eq. 5
    if joseph:
        IKH = np.eye(n) - K @ Hm
        P_new = IKH @ P @ IKH.T + K @ R @ K.T
    else:
        P_new = P - K @ Z @ K.T  # eq. 6
    return np.asarray(x_new, dtype=float), symmetrize(P_new), nis


class EKF:
    """A small stateful wrapper on :func:`predict` and :func:`update`.

    Parameters
    ----------
    x : (n,) initial state
    P : (n, n) initial covariance
    residual, state_add, joseph : passed to every :func:`update`

    Examples
    --------
    >>> f = EKF([0.0], [[1.0]])
    >>> f.predict([0.0], [[1.0]], [[1.0]])
    >>> nis = f.update([1.0], [0.0], [[1.0]], [[1.0]])
    >>> round(float(f.x[0]), 3), round(float(f.P[0, 0]), 3)
    (0.667, 0.667)
    """

    def __init__(
        self,
        x: ArrayLike,
        P: ArrayLike,
        *,
        residual: Residual | None = None,
        state_add: StateAdd | None = None,
        joseph: bool = False,
    ) -> None:
        self.x = _as_vector(x, "x").copy()
        self.P = check_covariance(np.array(P, dtype=float), "P", semi=True).copy()
        if self.P.shape != (self.x.size, self.x.size):
            raise ValueError(f"P: expected shape {(self.x.size,) * 2}, got {self.P.shape}")
        self.residual = residual
        self.state_add = state_add
        self.joseph = joseph

    def predict(self, f, F, Q) -> None:
        """Eq. 2 in place (the state is unchanged if the inputs are rejected)."""
        self.x, self.P = predict(self.x, self.P, f, F, Q)

    def update(self, z, h, H, R) -> float:
        """Eqs. 3–6 in place; returns the NIS (the state is unchanged on ValueError)."""
        self.x, self.P, nis = update(
            self.x,
            self.P,
            z,
            h,
            H,
            R,
            residual=self.residual,
            state_add=self.state_add,
            joseph=self.joseph,
        )
        return nis
