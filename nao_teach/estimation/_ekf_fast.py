"""Fast kernels of the EKF-SLAM steps, held equal to the textbook functions by tests.

``ekf_slam.py`` writes eqs. 1–6 as a student writes them (full Jacobians, ``F P Fᵀ``,
``K = P Hᵀ S⁻¹``); :class:`~nao_teach.estimation.ekf_slam.EKFSLAM` runs these instead:

* the prediction changes only the robot rows/columns of P (the map does not move), and both
  motion models have ``F_x = I`` plus two entries in column 2, so ``F P Fᵀ`` is two row axpys,
  their transpose, and a 3x3 block in scalars, done in place (:func:`predict_inplace`);
* H of one range-bearing measurement has non-zeros only in the robot's three columns and the
  landmark's two, so ``P Hᵀ`` needs 5 columns of P (:func:`sparse_innovation`);
* the correction ``P − K S Kᵀ`` is a rank-2 update ``P − U Uᵀ`` with ``U = P Hᵀ L⁻ᵀ``, its 2x2
  Cholesky factor done in scalars (:func:`correct`); k measurements of a scan are one stacked
  update in place, through scipy's raw LAPACK/BLAS (:func:`correct_stacked`);
* a scan of M unlabelled measurements against L landmarks is gated in one pass
  (:func:`landmark_terms`): ``S_j`` does not depend on the measurement, so
  it is computed once per landmark, and the H rows of the gate are the update's; for small
  maps in Python scalars (with 4–20 landmarks a numpy call costs more than the arithmetic),
  for large ones vectorised.

On a large map (Victoria Park: several hundred states) the O(n²) ``P −= U Uᵀ`` dominates, and
it runs BLAS on one thread (:func:`one_blas_thread`): split over threads on a loaded machine,
it waited for them at every update.

The cost of a step on a small map is the number of Python-level calls, not arithmetic: the
inputs are validated once, at the public boundary (``EKFSLAM``'s methods; Q and R through
:class:`CovarianceCache`), and the kernels trust them.

Private: the public, validated entry points are ``ekf_slam``'s functions and ``EKFSLAM``.
"""

from __future__ import annotations

import math
from contextlib import nullcontext
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_teach.checks import covariance, finite_vector, small_covariance
from nao_teach.geometry import wrap_angle, wrap_angle_scalar

Array = NDArray[np.float64]


#: :func:`nao_teach.geometry.wrap_angle` of one float (the kernels call it per update, where a
#: numpy call would cost more than the update's arithmetic)
_wrap = wrap_angle_scalar


def _n_landmarks(x) -> int:
    n = x.shape[0]
    if n < 3 or (n - 3) % 2:
        raise ValueError(f"x: a SLAM state has length 3 + 2L, got {n}")
    return (n - 3) // 2


class CovarianceCache:
    """:func:`nao_teach.checks.covariance` for matrices passed again and again (Q, R each step).

    The checks (an eigenvalue test for a singular Q) cost more than an EKF step on a small
    map; a matrix equal, byte for byte, to one already accepted under the same name is accepted
    again without them. The accepted matrices are read-only (they are handed out again).
    A float array that :func:`~nao_teach.checks.small_covariance` accepts (the common case:
    a fresh, clearly definite Q or R every step) is returned as given (or symmetrised), without
    a copy or a cache entry: the filter only reads it, within the call it was passed to.
    """

    def __init__(self, size: int = 16) -> None:
        self._ok: dict[tuple[str, bool, bytes], Array] = {}
        self._size = size

    def check(self, C, name: str, n: int, *, definite: bool = False) -> Array:
        if type(C) is np.ndarray and C.shape == (n, n):
            small = small_covariance(C)
            if small is not None:
                return small
        a = C if type(C) is np.ndarray and C.dtype.char == "d" else np.asarray(C, dtype=float)
        key = None
        if a.shape == (n, n):
            key = (name, definite, a.tobytes())
            hit = self._ok.get(key)
            if hit is not None:
                return hit
        a = covariance(C, name, n, definite=definite)
        if len(self._ok) >= self._size:
            self._ok.pop(next(iter(self._ok)))
        a.flags.writeable = False  # handed out again and again: nobody may change it
        self._ok[key] = a
        return a


def vector3(v, name: str) -> tuple[float, float, float]:
    """``v`` as three finite floats; anything else goes to :func:`~nao_teach.checks.finite_vector`
    for its error message (the per-step check of an odometry increment, without a copy)."""
    if type(v) is np.ndarray and v.shape == (3,) and v.dtype.char == "d":
        a, b, c = v.tolist()
        if math.isfinite(a) and math.isfinite(b) and math.isfinite(c):
            return a, b, c
    a, b, c = finite_vector(v, name, 3).tolist()
    return a, b, c


def state_guards(x: ArrayLike, P: ArrayLike) -> tuple[Array, Array]:
    x = np.asarray(x, dtype=float)
    P = np.asarray(P, dtype=float)
    _n_landmarks(x)
    if P.shape != (x.size, x.size):
        raise ValueError(f"P: expected shape ({x.size}, {x.size}), got {P.shape}")
    # cheap O(n²) guards (a full PD test would cost more than the update): a sum is NaN/inf
    # if any entry is; a covariance has a non-negative diagonal and is symmetric
    # min and max propagate NaN and show ±inf, without the RuntimeWarning a sum would give on
    # inf − inf, and without the thread start-up a BLAS dot pays on a large P
    if not (math.isfinite(x.min()) and math.isfinite(x.max())):
        raise ValueError("x: contains NaN or inf")
    if not (math.isfinite(P.min()) and math.isfinite(P.max())):
        raise ValueError("P: contains NaN or inf")
    if P.diagonal().min() < 0.0:
        raise ValueError(f"P: not a covariance (negative variance {P.diagonal().min():.3g})")
    if P[0, 1] != P[1, 0] and abs(P[0, 1] - P[1, 0]) > 1e-9 * abs(P[0, 0] + P[1, 1]):
        raise ValueError("P: not symmetric")
    return x, P


def _axpy_numpy(x: Array, y: Array, a: float) -> None:
    """``y += a x`` in place, for rows that are not contiguous."""
    y += a * x


class RobotRows:
    """Views of P that :func:`predict_inplace` writes every step (made once per P: creating a
    view costs as much as the arithmetic on a small map). ``P`` is the matrix they view."""

    __slots__ = ("P", "r0", "r1", "r2", "cross_T", "cross_dst", "axpy")

    def __init__(self, P: Array) -> None:
        from scipy.linalg.blas import daxpy

        self.P = P
        self.r0, self.r1, self.r2 = P[0], P[1], P[2]  # contiguous rows: daxpy writes in place
        self.cross_T, self.cross_dst = P[:2, 3:].T, P[3:, :2]
        # BLAS y += a x: two calls cost half of numpy's rank-1 ``P[:2] += f P[2]`` (a (2, n)
        # temporary, broadcasting) on a small map; daxpy writes in place only into a
        # contiguous row (else it returns a copy), so a P in another layout gets numpy's
        self.axpy = daxpy if P.flags.c_contiguous else _axpy_numpy


def predict_inplace(
    P: Array, c: float, s: float, f02: float, f12: float, Q: Array, rows: RobotRows | None = None
) -> None:
    """``P ← F P Fᵀ + F_u Q F_uᵀ`` in place, ``F = blockdiag(F_x, I)`` (eq. 2: the map stays).

    Both motion models have ``F_x = I`` plus ``f02``, ``f12`` in column 2 (the heading's effect
    on x and y) and ``F_u = rot(θ) ⊕ 1`` at the prior heading (``c, s = cos θ, sin θ``). So
    ``F P`` changes rows 0 and 1 by a rank-1 update, ``(F P) Fᵀ`` outside the robot block is
    its transpose (P is symmetric), and the 3x3 robot block is written in scalars, exactly
    symmetric. ``Q`` (3, 3) is read from its upper triangle; ``rows``: :class:`RobotRows` of
    this P.
    """
    if rows is None:
        rows = RobotRows(P)
    (p00, p01, p02), (_, p11, p12), (_, _, p22) = P[:3, :3].tolist()
    (q00, q01, q02), (_, q11, q12), (_, _, q22) = Q.tolist()
    r2, axpy = rows.r2, rows.axpy
    axpy(r2, rows.r0, a=f02)  # (F P)[0] = P[0] + f02 P[2]
    axpy(r2, rows.r1, a=f12)
    rows.cross_dst[...] = rows.cross_T
    n00, n01, n02, n11, n12, n22 = robot_block(
        c, s, f02, f12, (p00, p01, p02, p11, p12, p22), (q00, q01, q02, q11, q12, q22)
    )
    # nine scalar writes cost less than numpy parsing one nested tuple
    P[0, 0], P[0, 1], P[0, 2], P[1, 1], P[1, 2], P[2, 2] = n00, n01, n02, n11, n12, n22
    P[1, 0], P[2, 0], P[2, 1] = n01, n02, n12


def robot_block(c: float, s: float, f02: float, f12: float, p: tuple, q: tuple) -> tuple:
    """The robot block ``(F P Fᵀ + F_u Q F_uᵀ)[:3, :3]`` of :func:`predict_inplace` in scalars:
    its upper triangle ``(n00, n01, n02, n11, n12, n22)`` from P's and Q's, ``p`` and ``q``
    (six floats each). Plain arithmetic: the compiled kernel compiles this very function."""
    p00, p01, p02, p11, p12, p22 = p
    q00, q01, q02, q11, q12, q22 = q
    # F_u Q F_uᵀ: the rotation of Q's (x, y) block and of its cross terms with θ
    a00, a01 = c * q00 - s * q01, c * q01 - s * q11
    a10, a11 = s * q00 + c * q01, s * q01 + c * q11
    w00, w01, w11 = a00 * c - a01 * s, a00 * s + a01 * c, a10 * s + a11 * c
    b02, b12 = p02 + f02 * p22, p12 + f12 * p22  # (F P)[:2, 2]
    n00 = p00 + f02 * (p02 + b02) + w00
    n01 = p01 + f12 * p02 + f02 * b12 + w01
    n11 = p11 + f12 * (p12 + b12) + w11
    n02, n12 = b02 + c * q02 - s * q12, b12 + s * q02 + c * q12
    return n00, n01, n02, n11, n12, p22 + q22


def sparse_innovation(x, P, z, lj, R, lin=None):
    """ν (2,), S (2, 2) and P Hᵀ (n, 2) for the landmark at ``x[lj:lj+2]`` from H's 5 columns.

    With ``d = m − p`` and ``q = |d|²``: ``H_r = [[−dx/r, −dy/r, 0], [dy/q, −dx/q, −1]]`` and
    ``H_m = −H_r[:, :2]``, so ``P Hᵀ`` needs only ``P[:, 0:2] − P[:, m]`` and ``P[:, 2]``.
    ``lin = (dx, dy)`` evaluates H at another linearisation point than the estimate (the
    first-estimates Jacobian); ν is always ``z − h(x)`` at the estimate.
    """
    item = x.item
    xr, yr, th = item(0), item(1), item(2)
    dx, dy = item(lj) - xr, item(lj + 1) - yr
    q = dx * dx + dy * dy
    if q < 1e-18:
        raise ValueError("landmark coincides with the robot position: bearing undefined")
    r = math.sqrt(q)
    z0, z1 = z[0], z[1]
    nu = np.array([z0 - r, _wrap(z1 - math.atan2(dy, dx) + th)])
    if lin is not None:
        dx, dy = lin
        q = dx * dx + dy * dy
        if q < 1e-18:
            raise ValueError("landmark's first estimate coincides with the robot position")
        r = math.sqrt(q)
    c0 = P[:, 0] - P[:, lj]
    c1 = P[:, 1] - P[:, lj + 1]
    a0, a1 = -dx / r, -dy / r  # range row
    b0, b1 = dy / q, -dx / q  # bearing row (and −1 on θ)
    PHt = np.empty((P.shape[0], 2))
    PHt[:, 0] = a0 * c0 + a1 * c1
    PHt[:, 1] = b0 * c0 + b1 * c1 - P[:, 2]
    # S = H (P Hᵀ) + R from the five rows of P Hᵀ that H touches, in scalars
    rows = PHt.tolist()  # (one conversion costs less than picking the five rows first)
    (h00, h01), (h10, h11), (h20, h21) = rows[:3]
    (l0, l1), (m0, m1) = rows[lj], rows[lj + 1]
    g00, g01, g10, g11 = h00 - l0, h01 - l1, h10 - m0, h11 - m1
    (r00, r01), (_, r11) = R.tolist()
    s00 = a0 * g00 + a1 * g10 + r00
    s11 = b0 * g01 + b1 * g11 - h21 + r11
    s01 = 0.5 * (a0 * g01 + a1 * g11 + b0 * g00 + b1 * g10 - h20) + r01
    return nu, np.array([[s00, s01], [s01, s11]]), PHt


def chol2(S: Array) -> tuple[float, float, float]:
    """Cholesky factor ``[[l11, 0], [l21, l22]]`` of a 2x2 S in scalars (no LAPACK call)."""
    a, b, c = float(S[0, 0]), float(S[0, 1]), float(S[1, 1])
    if not (a > 0.0 and a * c - b * b > 0.0):
        raise ValueError("S = H P Hᵀ + R: not positive definite")
    l11 = math.sqrt(a)
    l21 = b / l11
    return l11, l21, math.sqrt(c - l21 * l21)


def correct(x, P, nu, S, PHt, joseph=False, H=None, R=None, *, inplace=False, chol=None):
    """Eqs. 4–6 given ν, S and P Hᵀ. Returns (x, P, nis).

    With ``S = L Lᵀ`` (Cholesky) and ``U = P Hᵀ L⁻ᵀ``: ``K = P Hᵀ S⁻¹ = U L⁻¹`` (eq. 4),
    ``K ν = U w`` with ``w = L⁻¹ ν`` (eq. 5), ``K S Kᵀ = U Uᵀ`` (eq. 6) and ``NIS = wᵀ w``.
    For one range-bearing measurement (m ≤ 2) the factorisation is done in scalars and
    ``P − U Uᵀ`` as rank-1 outer products, which are exactly symmetric. BLAS runs on one
    thread on a large map (:func:`one_blas_thread`). ``inplace``: write the corrected x and P
    (not Joseph's) into the given arrays, which are returned (the same values; views of P,
    like :class:`RobotRows`, stay valid). ``chol``: :func:`chol2` of a 2x2 S, when the caller
    has it already (its gate).
    """
    if x.size < ONE_THREAD_STATE:  # a small map: no context to enter and leave
        return _correct(x, P, nu, S, PHt, joseph, H, R, inplace, chol)
    with one_blas_thread(x.size):
        return _correct(x, P, nu, S, PHt, joseph, H, R, inplace, chol)


def _corrected(x, P, Uw, UUt, inplace):
    """``x + U w`` (θ wrapped) and ``P − U Uᵀ``: new arrays, or written into x and P."""
    if inplace:
        x += Uw
        P -= UUt
    else:
        x, P = x + Uw, P - UUt
    x[2] = _wrap(x.item(2))
    return x, P


def _correct(x, P, nu, S, PHt, joseph, H, R, inplace=False, chol=None):
    m = nu.size
    if m <= 2 and not joseph:
        if m == 1:
            s11 = float(S[0, 0])
            if not s11 > 0.0:
                raise ValueError("S = H P Hᵀ + R: not positive definite")
            l11 = math.sqrt(s11)
            U = PHt / l11
            w_ = np.array([float(nu[0]) / l11])
        else:
            l11, l21, l22 = chol2(S) if chol is None else chol
            i11, i22 = 1.0 / l11, 1.0 / l22
            i21 = -l21 * i11 * i22
            U = PHt @ np.array([[i11, i21], [0.0, i22]])  # P Hᵀ L⁻ᵀ
            n0, n1 = float(nu[0]), float(nu[1])
            w_ = np.array([n0 * i11, i21 * n0 + i22 * n1])  # L⁻¹ ν
        # U @ U.T is computed by BLAS syrk (numpy spots the A Aᵀ pattern): exactly symmetric
        return (*_corrected(x, P, U @ w_, U @ U.T, inplace), float(w_ @ w_))
    try:
        L = np.linalg.cholesky(S)
    except np.linalg.LinAlgError:
        raise ValueError("S = H P Hᵀ + R: not positive definite") from None
    n = x.size
    A = np.empty((m, n + 1))  # one triangular solve for L⁻¹ [H P | ν]
    A[:, :n] = PHt.T
    A[:, n] = nu
    W = np.linalg.solve(L, A)  # (scipy's solve_triangular costs more at these sizes)
    U, w_ = W[:, :n].T, W[:, n]  # U = P Hᵀ L⁻ᵀ (n, m), w = L⁻¹ ν
    nis = float(w_ @ w_)
    if joseph:
        x_new = x + U @ w_  # eq. 5
        x_new[2] = _wrap(x_new[2])
        K = np.linalg.solve(L.T, U.T).T
        IKH = np.eye(n) - K @ H
        P_new = IKH @ P @ IKH.T + K @ R @ K.T
        return x_new, 0.5 * (P_new + P_new.T), nis
    # eq. 5, and eq. 6: P − K S Kᵀ; U Uᵀ by BLAS syrk, exactly symmetric
    return (*_corrected(x, P, U @ w_, U @ U.T, inplace), nis)


@lru_cache(maxsize=32)
def _block_R(r00: float, r01: float, r11: float, k: int) -> Array:
    """``blockdiag(R, …, R)`` (2k, 2k), read-only: the noise of k stacked measurements."""
    Rk = np.kron(np.eye(k), [[r00, r01], [r01, r11]])
    Rk.flags.writeable = False
    return Rk


_LAPACK: tuple | None = None


def _lapack() -> tuple:
    """scipy's raw Cholesky and triangular solve (numpy.linalg's wrappers cost more than a
    small system's arithmetic); imported on first use."""
    global _LAPACK
    from scipy.linalg.blas import dtrsm
    from scipy.linalg.lapack import dpotrf

    _LAPACK = (dpotrf, dtrsm)
    return _LAPACK


#: From this state size on, the updates run BLAS on one thread (:func:`one_blas_thread`).
ONE_THREAD_STATE = 150

_BLAS = None


def one_blas_thread(n: int):
    """A context in which the BLAS libraries numpy and scipy load use one thread, for a state
    of size ``n`` ≥ :data:`ONE_THREAD_STATE` (below it, a no-op: OpenBLAS keeps small products
    on one thread anyway, and the switch costs about 17 us).

    Why: ``P −= U Uᵀ`` on a few hundred states is just big enough for OpenBLAS to split it
    over threads, and each split waits for every thread to be scheduled. On a loaded machine
    (load 8 on 2 cores) that wait made the stacked update of Victoria Park's 335-state map
    cost 52 ms instead of 0.6 ms (``U Uᵀ`` + ``H P``: 6.6 ms CPU on two threads, 0.27 ms on
    one, measured with process_time). The previous limits are restored on exit.
    """
    global _BLAS
    if n < ONE_THREAD_STATE:
        return nullcontext()
    if _BLAS is None:
        from threadpoolctl import ThreadpoolController

        _lapack()  # scipy's BLAS too: the controller sees the libraries loaded so far
        _BLAS = ThreadpoolController()
    return _BLAS.limit(limits=1, user_api="blas")


def correct_stacked(x: Array, P: Array, o: int, js, Zl, R: Array, terms, gate) -> float | None:
    """Eqs. 3–6 for k measurements of distinct landmarks at once, **in place** on ``x``, ``P``.

    Parameters
    ----------
    x, P : state (n,) and covariance, landmarks from index ``o``
    js : (k,) landmark indices; Zl : k ``[r, φ]`` (m, rad) measurements of them
    R : (2, 2) noise of each; terms : ``{j: (r̂, φ̂, a0, a1, b0, b1, …)}`` of
        :func:`landmark_terms` (the prediction at the estimate, H's rows at the linearisation
        point)
    gate : ``gate(dof) -> threshold`` of the joint NIS (χ², 2k dof)

    Returns
    -------
    The NIS ``νᵀ S⁻¹ ν``, or None when it is beyond the gate (then x and P are untouched).

    H of the k measurements has non-zeros only in the robot's 3 columns and the landmarks'
    2k; on a large map ``H P = H_c P[cols]`` with the compact ``H_c`` (2k, 3 + 2k). With
    ``S = L Lᵀ``, ``U = P Hᵀ L⁻ᵀ`` and ``w = L⁻¹ ν``: ``x += U w`` (eq. 5) and ``P −= U Uᵀ``
    (eq. 6, ``K S Kᵀ``). One triangular solve of ``[P Hᵀ; νᵀ]`` gives ``[U; wᵀ]``, and one
    BLAS syrk of it gives ``U Uᵀ`` (exactly symmetric), ``U w`` and the NIS ``wᵀ w`` at once
    (on a small map each numpy call costs more than its arithmetic); no Joseph form
    (``EKFSLAM`` runs Joseph one update at a time through :func:`correct`). BLAS runs on one
    thread on a large map (:func:`one_blas_thread`).
    """
    if x.size < ONE_THREAD_STATE:  # a small map: no context to enter and leave
        return _correct_stacked(x, P, o, js, Zl, R, terms, gate)
    with one_blas_thread(x.size):
        return _correct_stacked(x, P, o, js, Zl, R, terms, gate)


def _correct_stacked(x: Array, P: Array, o: int, js, Zl, R: Array, terms, gate) -> float | None:
    k = len(js)
    m, n = 2 * k, x.size
    nu = []
    if n <= SMALL_STATE:  # dense H (2k, n), filled through a flat list: H P without indexing
        cols = None
        flat = [0.0] * (m * n)
    else:  # compact H over the robot's and the k landmarks' columns: O(k n), not O(k n²)
        cols = [0, 1, 2]
        w_ = 3 + m
        flat = [0.0] * (m * w_)
    for i, (j, (z0, z1)) in enumerate(zip(js, Zl, strict=True)):
        r_hat, b_hat, a0, a1, b0, b1 = terms[j][:6]
        lj = o + 2 * j
        if cols is None:
            e, c = 2 * i * n, lj
        else:
            cols += (lj, lj + 1)
            e, c = 2 * i * w_, 3 + 2 * i
        f = e + (n if cols is None else w_)
        flat[e], flat[e + 1], flat[e + c], flat[e + c + 1] = a0, a1, -a0, -a1
        flat[f], flat[f + 1], flat[f + 2], flat[f + c], flat[f + c + 1] = b0, b1, -1.0, -b0, -b1
        n1 = z1 - b_hat
        nu += (z0 - r_hat, n1 if -math.pi <= n1 < math.pi else _wrap(n1))
    H = np.array(flat, dtype=float)  # the dtype spares numpy a type scan
    H.shape = (m, len(flat) // m)  # in place: cheaper than reshape's new view
    # B = [P Hᵀ; νᵀ] (n + 1, 2k): one triangular solve gives U = P Hᵀ L⁻ᵀ and wᵀ = (L⁻¹ ν)ᵀ
    B = np.empty((n + 1, m))
    np.dot(P if cols is None else P[cols].T, H.T, out=B[:n])  # P Hᵀ (P is symmetric)
    B[n] = nu
    (r00, r01), (_, r11) = R.tolist()
    S = H @ (B[:n] if cols is None else B[cols]) + _block_R(r00, r01, r11, k)  # eq. 3
    dpotrf, dtrsm = _LAPACK or _lapack()
    L, info = dpotrf(S.T, lower=1, clean=0, overwrite_a=1)  # its lower triangle only is read
    if info != 0:
        raise ValueError("S = H P Hᵀ + R: not positive definite")
    X = dtrsm(1.0, L, B, side=1, lower=1, trans_a=1)  # [U; wᵀ] (n + 1, 2k)
    # G = [U; wᵀ] [U; wᵀ]ᵀ, by syrk: U Uᵀ, U w and the NIS wᵀ w in one product
    G = X @ X.T
    nis = G.item(n, n)
    if not nis <= gate(m):
        return None
    x += G[:n, n]  # eq. 5: K ν = U w
    x[2] = _wrap(x.item(2))
    P -= G[:n, :n]  # eq. 6: K S Kᵀ = U Uᵀ (exactly symmetric)
    return nis


#: Up to this state size, :func:`correct_stacked` uses a dense H (beyond it, a compact one).
SMALL_STATE = 40

#: Up to this state size, the scan gate works in Python scalars (a numpy call costs more than
#: the arithmetic of a small map); beyond it, association's vectorised gate. Measured with 4
#: measurements on a loaded machine: scalars 22 us at 4 landmarks, 157 us at 25, 243 us at
#: 35; vectorised 180–210 us from 4 to 50 landmarks.
SCALAR_GATE_STATE = 60


def landmark_terms(x: Array, P: Array, R: Array, o: int, lin, js=None, Zl=None, rows=None):
    """Per landmark: the predicted ``[r̂, φ̂]`` and what its gate and update need, in scalars.

    Parameters
    ----------
    x, P : state and covariance, landmarks from index ``o``; R : (2, 2) measurement noise
    lin : ``(pose_lin (3,), m_first (L, 2))`` linearises H at the first estimates (FEJ), or
        None (at the estimate)
    js : the landmark indices wanted (default all)
    Zl, rows : M measurements ``[r, φ]`` and M empty lists: each landmark's squared
        Mahalanobis distance to measurement i is appended to ``rows[i]`` (the gate of a scan)

    Returns
    -------
    ``{j: (r̂, φ̂, a0, a1, b0, b1, w00, w01, w11)}`` (a list in index order for all
    landmarks): the prediction at the estimate, H's range row ``(a0, a1)`` and bearing row
    ``(b0, b1)`` on (x, y) (−those on the landmark, −1 on θ), and ``S⁻¹`` as
    ``d² = w00 n0² + w01 n0 n1 + w11 n1²``; a landmark whose S is not positive definite is
    at d² = inf (never inside a gate). With ``d = m − p`` at the linearisation point,
    ``q = |d|²``, ``r = √q``: ``H_r = [[−dx, −dy, 0] / r, [dy, −dx, −q] / q]`` and
    ``H_m = −H_r[:, :2]``, so S needs only the covariance ``C`` of ``(x − mx, y − my)``,
    ``c_θ = cov(x − mx, θ), cov(y − my, θ)`` and ``P_θθ``:
    ``S00 = dᵀ C d / q + R00``, ``S11 = d⊥ᵀ C d⊥ / q² − 2 d⊥ · c_θ / q + P_θθ + R11``,
    ``S01 = −dᵀ C d⊥ / (r q) + d · c_θ / r + R01`` with ``d⊥ = (dy, −dx)``.
    """
    xl = x.tolist()
    px, py, th = xl[0], xl[1], xl[2]
    (r00, r01), (_, r11) = R.tolist()
    lin_m = None if lin is None else lin[1].tolist()
    Pl = P.tolist() if js is None else None  # the whole map: one conversion beats 2L rows
    (Pxx, Pxy, Pxt), (_, Pyy, Pyt), (_, _, Ptt) = (
        (Pl[0][:3], Pl[1][:3], Pl[2][:3]) if Pl is not None else P[:3, :3].tolist()
    )
    lpx, lpy = (px, py) if lin is None else (float(lin[0][0]), float(lin[0][1]))
    out: dict | list = {} if js is not None else []
    sqrt, atan2, wrap, inf, pi = math.sqrt, math.atan2, _wrap, math.inf, math.pi
    meas = None if Zl is None else list(zip(Zl, rows, strict=True))
    for j in range((x.size - o) // 2) if js is None else js:
        lj = o + 2 * j
        dx, dy = xl[lj] - px, xl[lj + 1] - py
        r_hat = sqrt(dx * dx + dy * dy)
        b_hat = atan2(dy, dx) - th
        if lin_m is not None:
            dx, dy = lin_m[j][0] - lpx, lin_m[j][1] - lpy
        u, v, t = dx * dx, dy * dy, dx * dy
        q = u + v
        r = sqrt(q)
        rx, ry = (Pl[lj], Pl[lj + 1]) if Pl is not None else (P[lj].tolist(), P[lj + 1].tolist())
        cxx = Pxx - 2 * rx[0] + rx[lj]
        cyy = Pyy - 2 * ry[1] + ry[lj + 1]
        cxy = Pxy - ry[0] - rx[1] + rx[lj + 1]
        cxt, cyt = Pxt - rx[2], Pyt - ry[2]
        s00 = (u * cxx + 2 * t * cxy + v * cyy) / q + r00
        s11 = (v * cxx - 2 * t * cxy + u * cyy) / (q * q) - 2 * (dy * cxt - dx * cyt) / q
        s11 += Ptt + r11
        s01 = (dx * cxt + dy * cyt - (t * (cxx - cyy) + (v - u) * cxy) / q) / r + r01
        det = s00 * s11 - s01 * s01
        if s00 > 0.0 and det > 0.0:
            w00, w01, w11 = s11 / det, -2.0 * s01 / det, s00 / det
        else:
            w00, w01, w11 = inf, 0.0, inf
        term = (r_hat, b_hat, -dx / r, -dy / r, dy / q, -dx / q, w00, w01, w11)
        if js is None:
            out.append(term)
        else:
            out[j] = term
        if meas is None:
            continue
        if w00 == inf:
            for _, row in meas:
                row.append(inf)
            continue
        for (z0, z1), row in meas:
            n0 = z0 - r_hat
            n1 = z1 - b_hat
            if not -pi <= n1 < pi:  # wrap only what needs it: most pairs don't
                n1 = wrap(n1)
            row.append(n0 * (w00 * n0 + w01 * n1) + w11 * n1 * n1)
    return out


def _vectorised_gate(x, P, Z, R, o, lin) -> tuple[Array, Array]:
    from nao_teach.estimation.association import predicted_all, scan_d2

    lin_pose, lin_m = (None, None) if lin is None else lin
    z_hat, S = predicted_all(x, P, R, offset=o, lin_pose=lin_pose, lin_m=lin_m)
    return scan_d2(Z, z_hat, S)


def scan_gate(
    x: Array, P: Array, Z: Array, R: Array, o: int, lin: tuple[Array, Array] | None
) -> tuple[Array, Array]:
    """Innovations (M, L, 2) and squared Mahalanobis distances (M, L) of a scan, all pairs.

    ``lin = (pose_lin (3,), m_first (L, 2))`` linearises H at the first estimates (FEJ).
    Equal to ``association.predicted_all`` + ``association.scan_d2`` (a test holds them).
    """
    L = (x.size - o) // 2
    M = Z.shape[0]
    if L == 0:
        return np.zeros((M, 0, 2)), np.zeros((M, 0))
    if x.size > SCALAR_GATE_STATE:
        return _vectorised_gate(x, P, Z, R, o, lin)
    rows: list[list[float]] = [[] for _ in range(M)]
    terms = landmark_terms(x, P, R, o, lin, Zl=Z.tolist(), rows=rows)
    nu = Z[:, None, :] - np.array([t[:2] for t in terms])[None]
    nu[..., 1] = wrap_angle(nu[..., 1])
    return nu, np.array(rows)


def scan_d2(x: Array, P: Array, Z: Array, Zl: list, R: Array, o: int, lin):
    """The squared distances of :func:`scan_gate` as M lists, and the :func:`landmark_terms`
    of every landmark (None for a large map: the caller asks for the matched ones only).
    ``Zl`` is ``Z.tolist()``."""
    if x.size > SCALAR_GATE_STATE:
        return _vectorised_gate(x, P, Z, R, o, lin)[1].tolist(), None
    rows: list[list[float]] = [[] for _ in Zl]
    return rows, landmark_terms(x, P, R, o, lin, Zl=Zl, rows=rows)
