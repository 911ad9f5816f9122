"""Data association for range-bearing landmarks: χ² gates and nearest neighbour (numpy + scipy).

Known association is by landmark id (NAO's camera reads the Naomark number; MRCLAM's barcodes
are mapped to subjects): :class:`~nao_teach.estimation.ekf_slam.EKFSLAM` keeps ``id_to_index``.
Unknown association (laser clusters, Victoria Park's trees) uses :func:`nearest_neighbour`: the
landmark with the smallest Mahalanobis distance ``d² = νᵀ S⁻¹ ν`` wins if it is inside the χ²
gate *and* no other landmark is nearly as close — an ambiguous match is rejected, because one
wrong association corrupts an EKF for good while a skipped one costs almost nothing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nao_teach.estimation.stats import gate_threshold, quadratic_form_inv
from nao_teach.geometry import wrap_angle

__all__ = [
    "gate_threshold",
    "mahalanobis2",
    "mahalanobis2_all",
    "nearest_neighbour",
    "nn_decision",
    "innovations_all",
    "predicted_all",
    "scan_d2",
    "nn_exclusive",
    "nn_plain",
    "nn_exclusive_rows",
    "nn_plain_rows",
    "pair_jacobians",
    "pairs_covariance",
    "jcbb",
    "jcbb_scan",
]

Array = NDArray[np.float64]


def mahalanobis2(nu: ArrayLike, S: ArrayLike) -> float:
    """Squared Mahalanobis distance ``νᵀ S⁻¹ ν`` (Cholesky factor and a triangular solve).

    Raises
    ------
    ValueError
        Naming ``S`` when it is singular, indefinite, non-symmetric, non-finite or of the wrong
        shape, or ``nu`` when it is not a finite 1-D vector.
    """
    return quadratic_form_inv(nu, S, fn="mahalanobis2", v_name="nu", M_name="S")


def innovations_all(
    x: ArrayLike,
    P: ArrayLike,
    z: ArrayLike,
    R: ArrayLike,
    *,
    offset: int = 3,
    lin_pose: ArrayLike | None = None,
    lin_m: ArrayLike | None = None,
) -> tuple[Array, Array]:
    """Innovations of one measurement against every landmark in the state, vectorised.

    Parameters
    ----------
    x : (offset + 2L,) SLAM state (robot pose first, landmarks from ``offset`` on); P : its
        covariance; z : (2,) ``[r, φ]``; R : (2, 2)
    offset : index of the first landmark coordinate (3 + the number of extra robot states)
    lin_pose, lin_m : (3,) and (L, 2) linearisation points of H when they differ from the
        estimate (the first-estimates Jacobian EKF); ν is always taken at the estimate

    Returns
    -------
    nu : (L, 2) innovations (bearing wrapped); S : (L, 2, 2) their covariances
    """
    x = np.asarray(x, dtype=float)
    P = np.asarray(P, dtype=float)
    z = np.asarray(z, dtype=float)
    L = (x.size - offset) // 2
    if L == 0:
        return np.zeros((0, 2)), np.zeros((0, 2, 2))
    m = x[offset:].reshape(L, 2)
    d = m - x[:2]
    zh = np.stack([np.sqrt(np.sum(d * d, axis=1)), np.arctan2(d[:, 1], d[:, 0]) - x[2]], axis=1)
    nu = z - zh
    nu[:, 1] = wrap_angle(nu[:, 1])
    if lin_m is not None:
        p_lin = x[:2] if lin_pose is None else np.asarray(lin_pose, dtype=float)[:2]
        d = np.asarray(lin_m, dtype=float) - p_lin
    q = np.maximum(np.sum(d * d, axis=1), 1e-12)
    r = np.sqrt(q)
    # H_j = [H_r | 0 .. H_m .. 0] with H_m = -H_r[:, :2]; the 2x2 S in closed form:
    # S = A Prr' Aᵀ + R over the 5 non-zero columns, A = [H_r | H_m]
    a0, a1 = -d[:, 0] / r, -d[:, 1] / r  # range row on (x, y); +(dx, dy)/r on m
    b0, b1 = d[:, 1] / q, -d[:, 0] / q  # bearing row on (x, y); −1 on θ
    idx = offset + 2 * np.arange(L)
    # the differences p − m appear everywhere: work in u = (x − mx, y − my, θ)
    Pxx, Pxy, Pyy = P[0, 0], P[0, 1], P[1, 1]
    Pxt, Pyt, Ptt = P[0, 2], P[1, 2], P[2, 2]
    Pmx_x, Pmx_y, Pmx_t = P[idx, 0], P[idx, 1], P[idx, 2]
    Pmy_x, Pmy_y, Pmy_t = P[idx + 1, 0], P[idx + 1, 1], P[idx + 1, 2]
    Pmxmx, Pmxmy, Pmymy = P[idx, idx], P[idx, idx + 1], P[idx + 1, idx + 1]
    Cxx = Pxx - 2 * Pmx_x + Pmxmx  # var(x − mx)
    Cyy = Pyy - 2 * Pmy_y + Pmymy  # var(y − my)
    Cxy = Pxy - Pmx_y - Pmy_x + Pmxmy  # cov(x − mx, y − my)
    Cxt = Pxt - Pmx_t  # cov(x − mx, θ)
    Cyt = Pyt - Pmy_t
    R = np.asarray(R, dtype=float)
    S = np.empty((L, 2, 2))
    S[:, 0, 0] = a0 * a0 * Cxx + 2 * a0 * a1 * Cxy + a1 * a1 * Cyy + R[0, 0]
    S[:, 1, 1] = (
        b0 * b0 * Cxx + 2 * b0 * b1 * Cxy + b1 * b1 * Cyy - 2 * (b0 * Cxt + b1 * Cyt) + Ptt
    ) + R[1, 1]
    S[:, 0, 1] = a0 * b0 * Cxx + (a0 * b1 + a1 * b0) * Cxy + a1 * b1 * Cyy
    S[:, 0, 1] -= a0 * Cxt + a1 * Cyt
    S[:, 0, 1] += R[0, 1]
    S[:, 1, 0] = S[:, 0, 1]
    return nu, S


def mahalanobis2_all(nu: ArrayLike, S: ArrayLike) -> Array:
    """``νᵢᵀ Sᵢ⁻¹ νᵢ`` for (L, 2) innovations and (L, 2, 2) covariances, in closed form.

    A non-positive-definite ``Sᵢ`` gives ``inf`` (never inside a gate) rather than a NaN.
    """
    nu = np.asarray(nu, dtype=float)
    S = np.asarray(S, dtype=float)
    a, b, c = S[:, 0, 0], S[:, 0, 1], S[:, 1, 1]
    det = a * c - b * b
    ok = (a > 0) & (det > 0)
    safe = np.where(ok, det, 1.0)
    d2 = (c * nu[:, 0] ** 2 - 2 * b * nu[:, 0] * nu[:, 1] + a * nu[:, 1] ** 2) / safe
    return np.where(ok, d2, np.inf)


def nn_decision(d2: ArrayLike, threshold: float, ambiguity: float | None = None):
    """The nearest-neighbour rule on squared distances ``d2`` (L,): ``(j | None, status)``.

    ``"match"`` when the best is inside ``threshold`` and no second one is inside it within
    ``ambiguity`` (default: the threshold itself, i.e. any second candidate inside the gate);
    ``"ambiguous"`` when there is such a second one; ``"new"`` when none is inside the gate.
    A short list (one measurement against a small map) is decided in Python floats, the same
    rule (a test holds the two equal).
    """
    amb = threshold if ambiguity is None else float(ambiguity)
    if type(d2) is list and len(d2) <= 64 and amb > 0.0 and math.isfinite(threshold):
        decided = _nn_decision_floats(d2, threshold, amb)
        if decided is not None:
            return decided
    d2 = np.asarray(d2, dtype=float)
    if d2.size == 0:
        return None, "new"
    if d2.size == 1:
        return (0, "match") if d2[0] <= threshold else (None, "new")
    i0, i1 = np.argpartition(d2, 1)[:2]
    if d2[i1] < d2[i0]:
        i0, i1 = i1, i0
    if d2[i0] > threshold:
        return None, "new"
    if d2[i1] <= threshold and d2[i1] - d2[i0] < amb:
        return None, "ambiguous"
    return int(i0), "match"


def _nn_decision_floats(d2: list, threshold: float, amb: float):
    """:func:`nn_decision` of a list of floats; None when one is NaN (numpy decides those).

    With ``amb > 0`` ties cannot change the answer: two equal best inside the gate are
    ambiguous, outside it new, whichever index comes first.
    """
    best = second = math.inf
    i0 = -1
    try:
        for i, v in enumerate(d2):
            if v < second:
                if v < best:
                    best, second, i0 = v, best, i
                else:
                    second = v
            elif v != v:
                return None
    except TypeError:  # not numbers: numpy's conversion says what is wrong
        return None
    if i0 < 0 or best > threshold:
        return None, "new"
    if second <= threshold and second - best < amb:
        return None, "ambiguous"
    return i0, "match"


def nearest_neighbour(
    x: ArrayLike,
    P: ArrayLike,
    z: ArrayLike,
    R: ArrayLike,
    *,
    gate: float = 0.99,
    ambiguity: float | None = None,
) -> tuple[int | None, float, str]:
    """Nearest-neighbour association with a χ² gate that rejects ambiguous matches.

    Parameters
    ----------
    x, P : SLAM state (3 + 2L,) and covariance
    z : (2,) measurement ``[r, φ]`` (m, rad in R)
    R : (2, 2) measurement noise
    gate : probability of the χ² gate (2 dof) on the squared Mahalanobis distance
    ambiguity : a second landmark within the gate whose d² exceeds the best by less than this
        makes the match ambiguous; default: the gate threshold itself (any second candidate
        inside the gate is too close to call).

    Returns
    -------
    j : index of the matched landmark, or None
    d2 : the best squared Mahalanobis distance (inf when there is no landmark)
    status : ``"match"``, ``"new"`` (nothing inside the gate: a new landmark or an outlier) or
        ``"ambiguous"`` (two or more candidates inside the gate, too close to call)
    """
    nu, S = innovations_all(x, P, z, R)
    if nu.shape[0] == 0:
        return None, float("inf"), "new"
    if not (np.isfinite(nu).all() and np.isfinite(S).all()):
        raise ValueError(
            "nearest_neighbour: the innovations or their covariances S = H P Hᵀ + R have NaN/inf:"
            " check x, P, z and R"
        )
    d2 = mahalanobis2_all(nu, S)
    if not np.isfinite(d2).all():
        raise ValueError(
            "nearest_neighbour: an innovation covariance S = H P Hᵀ + R is singular: R (and the"
            f" landmark block of P) must be positive definite, got R = {np.asarray(R).tolist()}"
        )
    j, status = nn_decision(d2, gate_threshold(gate, 2), ambiguity)
    return j, float(d2.min()), status


def predicted_all(
    x: ArrayLike,
    P: ArrayLike,
    R: ArrayLike,
    *,
    offset: int = 3,
    lin_pose: ArrayLike | None = None,
    lin_m: ArrayLike | None = None,
) -> tuple[Array, Array]:
    """Predicted measurements ``h_j(x)`` (L, 2) and ``S_j`` (L, 2, 2) of every landmark.

    ``S`` does not depend on the measurement, so a scan of M measurements needs this once
    (see :func:`innovations_all` for the arguments).
    """
    x = np.asarray(x, dtype=float)
    L = (x.size - offset) // 2
    if L == 0:
        return np.zeros((0, 2)), np.zeros((0, 2, 2))
    nu, S = innovations_all(x, P, np.zeros(2), R, offset=offset, lin_pose=lin_pose, lin_m=lin_m)
    return -nu, S  # ν = 0 − h (the bearing wrapped either way)


def scan_d2(Z: ArrayLike, z_hat: ArrayLike, S: ArrayLike) -> tuple[Array, Array]:
    """Innovations (M, L, 2) and squared Mahalanobis distances (M, L) of M measurements
    ``Z`` (M, 2) against L predictions ``z_hat`` (L, 2) with covariances ``S`` (L, 2, 2)."""
    Z = np.asarray(Z, dtype=float).reshape(-1, 2)
    z_hat = np.asarray(z_hat, dtype=float)
    S = np.asarray(S, dtype=float)
    nu = Z[:, None, :] - z_hat[None, :, :]
    nu[..., 1] = wrap_angle(nu[..., 1])
    a, b, c = S[:, 0, 0], S[:, 0, 1], S[:, 1, 1]
    det = a * c - b * b
    ok = (a > 0) & (det > 0)
    safe = np.where(ok, det, 1.0)
    n0, n1 = nu[..., 0], nu[..., 1]
    d2 = (c * n0 * n0 - 2 * b * n0 * n1 + a * n1 * n1) / safe
    return nu, np.where(ok, d2, np.inf)


def nn_exclusive(
    d2: ArrayLike, threshold: float, new_threshold: float, ambiguity: float | None = None
) -> tuple[Array, list[str]]:
    """Nearest neighbour over a whole scan with mutual exclusion (one landmark, one measurement).

    Parameters
    ----------
    d2 : (M, L) squared Mahalanobis distances (:func:`scan_d2`)
    threshold : individual gate (χ², 2 dof)
    new_threshold : a measurement is a new landmark only if every landmark is beyond this
        (≥ ``threshold``); in between it is neither matched nor new (``"unmatched"``)
    ambiguity : as :func:`nn_decision`

    Returns
    -------
    match : (M,) landmark index per measurement, −1 for none
    status : M strings ``"match"``, ``"new"``, ``"ambiguous"`` (two landmarks too close to
        call, or the landmark taken by a closer measurement) or ``"unmatched"``

    Pairs are taken in increasing d2; a measurement or landmark is used once.
    """
    d2 = np.asarray(d2, dtype=float)
    M, L = d2.shape
    match, status = nn_exclusive_rows(d2.tolist(), L, threshold, new_threshold, ambiguity)
    return np.array(match, dtype=int), status


def nn_exclusive_rows(
    rows: list[list[float]],
    L: int,
    threshold: float,
    new_threshold: float,
    ambiguity: float | None = None,
) -> tuple[list[int], list[str]]:
    """:func:`nn_exclusive` on M Python lists of L distances; returns ``match`` as a list.

    The rule itself: a scan is a few measurements, so Python lists beat numpy calls here (the
    per-scan path of ``EKFSLAM.update_scan``, whose gate already gives lists). No checks.
    """
    M = len(rows)
    match = [-1] * M
    if L == 0:
        return match, ["new"] * M
    amb = threshold if ambiguity is None else float(ambiguity)
    status = [""] * M
    cand = []
    for i, row in enumerate(rows):
        inside = [(v, i, j) for j, v in enumerate(row) if v <= threshold]
        n_in = len(inside)
        if n_in == 0:
            best = min(row)
            if best > new_threshold:
                status[i] = "new"
            elif best > threshold:
                status[i] = "unmatched"
            # else (a NaN) stays "" and ends "ambiguous", as nothing can take it
        elif n_in == 1:
            cand.append(inside[0])
        else:
            inside.sort()
            if inside[1][0] - inside[0][0] < amb:
                status[i] = "ambiguous"
            else:
                cand += inside
    if len(cand) > 1:
        cand.sort()
    used: set[int] = set()
    for _, i, j in cand:
        if match[i] >= 0 or j in used:
            continue
        match[i] = j
        used.add(j)
        status[i] = "match"
    return match, [st or "ambiguous" for st in status]  # "": its landmark went to a closer one


def nn_plain(d2: ArrayLike, threshold: float, new_threshold: float) -> tuple[Array, list[str]]:
    """The plain nearest-neighbour baseline over a scan: each measurement takes its nearest
    landmark when it is inside the gate, independently of the others.

    No mutual exclusion (two measurements may take one landmark) and no ambiguity rule: the
    textbook NN-EKF that :func:`nn_exclusive` and :func:`jcbb` are measured against.

    Parameters
    ----------
    d2 : (M, L) squared Mahalanobis distances; threshold, new_threshold : as
        :func:`nn_exclusive`

    Returns
    -------
    match : (M,) landmark index or −1; status : ``"match"``, ``"new"`` or ``"unmatched"``
    """
    d2 = np.asarray(d2, dtype=float)
    M, L = d2.shape
    match, status = nn_plain_rows(d2.tolist(), L, threshold, new_threshold)
    return np.array(match, dtype=int), status


def nn_plain_rows(
    rows: list[list[float]], L: int, threshold: float, new_threshold: float
) -> tuple[list[int], list[str]]:
    """:func:`nn_plain` on M Python lists of L distances; returns ``match`` as a list."""
    M = len(rows)
    if L == 0:
        return [-1] * M, ["new"] * M
    match, status = [], []
    for row in rows:
        best = min(row)
        if best <= threshold:
            match.append(row.index(best))  # the first of equal minima, as np.argmin
            status.append("match")
        else:
            match.append(-1)
            status.append("new" if best > new_threshold else "unmatched")
    return match, status


def pair_jacobians(
    x: ArrayLike,
    js: ArrayLike,
    *,
    offset: int = 3,
    lin_pose: ArrayLike | None = None,
    lin_m: ArrayLike | None = None,
) -> Array:
    """The non-zero block of ``H`` for each of c (measurement, landmark) pairs, vectorised.

    ``h_j = [‖m_j − p‖, atan2(m_j − p) − θ]`` depends on five states only, ``(x, y, θ)`` of
    the robot and ``(m_jx, m_jy)``; with ``d = m_j − p``, ``q = ‖d‖²``:
    ``A_j = [[−dx/√q, −dy/√q, 0, dx/√q, dy/√q], [dy/q, −dx/q, −1, −dy/q, dx/q]]``.

    Parameters
    ----------
    x : (offset + 2L,) SLAM state; js : (c,) landmark index (0-based) of each pair
    offset : index of the first landmark coordinate
    lin_pose, lin_m : (3,) and (L, 2) linearisation points (FEJ), as :func:`innovations_all`

    Returns
    -------
    (c, 2, 5) Jacobians on ``[x, y, θ, m_jx, m_jy]`` (m⁻¹ / rad per m and per rad)
    """
    x = np.asarray(x, dtype=float)
    js = np.asarray(js, dtype=int).reshape(-1)
    if lin_m is None:
        d = x[offset:].reshape(-1, 2)[js] - x[:2]
    else:
        p = x[:2] if lin_pose is None else np.asarray(lin_pose, dtype=float)[:2]
        d = np.asarray(lin_m, dtype=float)[js] - p
    q = np.maximum(np.sum(d * d, axis=1), 1e-12)
    r = np.sqrt(q)
    A = np.zeros((js.size, 2, 5))
    A[:, 0, 0], A[:, 0, 1] = -d[:, 0] / r, -d[:, 1] / r
    A[:, 1, 0], A[:, 1, 1] = d[:, 1] / q, -d[:, 0] / q
    A[:, 1, 2] = -1.0
    A[:, :, 3:] = -A[:, :, :2]
    return A


def pairs_covariance(
    P: ArrayLike,
    pairs: ArrayLike,
    R: ArrayLike,
    A: ArrayLike,
    *,
    offset: int = 3,
) -> Array:
    """Joint innovation covariance (2c, 2c) of c candidate pairs, from the five-state blocks.

    ``S_ab = A_a P[s_a, s_b] A_bᵀ (+ R when a and b are the same measurement)`` with
    ``s_a = (0, 1, 2, o + 2j_a, o + 2j_a + 1)``: the cross terms carry the correlation through
    the shared robot pose and the landmarks' common history. Vectorised: one gather of the
    (c, c, 5, 5) blocks of P and one ``einsum``, never the dense (2c, n) ``H`` times the
    (n, n) ``P`` (that product was most of JCBB's cost on Victoria Park's 600-state map).

    Parameters
    ----------
    P : (n, n) state covariance; pairs : (c, 2) rows ``(measurement i, landmark j)``
    R : (2, 2) measurement noise; A : (c, 2, 5) from :func:`pair_jacobians`
    offset : index of the first landmark coordinate

    Returns
    -------
    (2c, 2c) symmetric matrix; rows ``2a, 2a + 1`` belong to pair ``a``
    """
    P = np.asarray(P, dtype=float)
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    A = np.asarray(A, dtype=float)
    c = pairs.shape[0]
    lj = offset + 2 * pairs[:, 1]
    s = np.empty((c, 5), dtype=int)
    s[:, :3] = (0, 1, 2)
    s[:, 3], s[:, 4] = lj, lj + 1
    blocks = P[s[:, None, :, None], s[None, :, None, :]]  # (c, c, 5, 5)
    S = np.einsum("aik,abkl,bjl->abij", A, blocks, A, optimize=True)  # (c, c, 2, 2)
    same = pairs[:, 0][:, None] == pairs[:, 0][None, :]
    S[same] += np.asarray(R, dtype=float)  # the same measurement: its noise
    S = S.transpose(0, 2, 1, 3).reshape(2 * c, 2 * c)
    return 0.5 * (S + S.T)


@dataclass
class _Search:
    """JCBB's best hypothesis so far and the work done (``nodes``)."""

    pairs: list[int]
    nis: float
    nodes: int = 0


def jcbb(
    nu: ArrayLike,
    d2: ArrayLike,
    joint_S: Callable[[list[tuple[int, int]]], Array] | ArrayLike,
    threshold: float,
    joint_prob: float,
    *,
    pairs: ArrayLike | None = None,
    max_nodes: int = 20000,
) -> Array:
    """Joint compatibility branch and bound (Neira & Tardós 2001).

    Finds the hypothesis (one landmark or none per measurement, each landmark at most once)
    with the most pairings whose *joint* innovation passes the χ² test of ``2k`` dof; ties go
    to the smaller joint NIS. Individual compatibility (``d2 ≤ threshold``) prunes the tree;
    the joint test catches the pairings that are each plausible but not together — the
    failure of nearest neighbour in clutter and after a large pose error.

    The search: measurements with the fewest candidates first (the bound bites early), each
    measurement's candidates by increasing d2; a branch is cut when even pairing every
    remaining measurement cannot beat the best hypothesis so far. The joint NIS grows by one
    block Cholesky step per node, ``NIS_{k+1} = NIS_k + ‖L_c⁻¹ (ν_b − Y w)‖²`` with
    ``Y = C L⁻ᵀ`` and ``L_c L_cᵀ = S_bb − Y Yᵀ`` (the Schur complement), so a node costs
    O(k²), not a fresh O(k³) factorisation. ``max_nodes`` caps the work (the best hypothesis
    found by then is returned; the nearest-neighbour-first order makes it a good one).

    Parameters
    ----------
    nu : (M, L, 2) innovations; d2 : (M, L) their individual squared distances
    joint_S : the (2c, 2c) covariance of the candidate ``pairs`` (:func:`pairs_covariance`),
        or a callable ``joint_S([(i, j), ...]) -> (2k, 2k)`` over the individually compatible
        pairs ``np.argwhere(d2 <= threshold)``
    threshold : individual gate; joint_prob : probability of the joint gate
    pairs : (c, 2) rows ``(i, j)`` that ``joint_S`` (an array) covers (needed with an array);
        pairs beyond ``threshold`` are not candidates
    max_nodes : most hypotheses to test per call

    Returns
    -------
    (M,) landmark index per measurement, −1 for none
    """
    nu = np.asarray(nu, dtype=float)
    d2 = np.asarray(d2, dtype=float)
    M = d2.shape[0]
    out = np.full(M, -1, dtype=int)
    if callable(joint_S):
        pr = np.argwhere(d2 <= threshold)
        if pr.shape[0] == 0:
            return out
        S_all = np.asarray(joint_S([(int(i), int(j)) for i, j in pr]), dtype=float)
    else:
        if pairs is None:
            raise ValueError("jcbb: an array joint_S needs the pairs it covers")
        pr = np.asarray(pairs, dtype=int).reshape(-1, 2)
        S_all = np.asarray(joint_S, dtype=float)
    if S_all.shape != (2 * pr.shape[0], 2 * pr.shape[0]):
        raise ValueError(
            f"jcbb: joint_S must be (2c, 2c) for the c = {pr.shape[0]} pairs, got {S_all.shape}"
        )
    d2_pr = d2[pr[:, 0], pr[:, 1]] if pr.size else np.zeros(0)
    v_all = nu[pr[:, 0], pr[:, 1]]  # (c, 2)
    by_meas: dict[int, list[int]] = {}
    for a in np.argsort(d2_pr, kind="stable").tolist():
        if d2_pr[a] <= threshold:  # individual compatibility
            by_meas.setdefault(int(pr[a, 0]), []).append(a)
    order = sorted(by_meas, key=lambda i: (len(by_meas[i]), i))
    cand = [by_meas[i] for i in order]
    n_lev = len(cand)
    gates = [gate_threshold(joint_prob, 2 * k) for k in range(1, n_lev + 1)]
    best = _Search([], np.inf)

    def extend(hyp, L, w, nis, a):
        """The joint NIS with pair ``a`` added: (L', w', nis') or None if S is not PD."""
        ia = [2 * a, 2 * a + 1]
        Sbb = S_all[np.ix_(ia, ia)]
        if not hyp:
            Y = np.zeros((2, 0))
            Sc = Sbb
            r = v_all[a]
        else:
            ib = [k for b in hyp for k in (2 * b, 2 * b + 1)]
            C = S_all[np.ix_(ia, ib)]
            Y = np.linalg.solve(L, C.T).T  # C L⁻ᵀ
            Sc = Sbb - Y @ Y.T
            r = v_all[a] - Y @ w
        s00, s01, s11 = Sc[0, 0], Sc[0, 1], Sc[1, 1]
        if not s00 > 0.0:
            return None
        l11 = math.sqrt(s00)
        l21 = s01 / l11
        e = s11 - l21 * l21
        if not e > 0.0:
            return None
        l22 = math.sqrt(e)
        w0 = r[0] / l11
        w1 = (r[1] - l21 * w0) / l22
        k = L.shape[0]
        L2 = np.zeros((k + 2, k + 2))
        L2[:k, :k] = L
        L2[k:, :k] = Y
        L2[k, k], L2[k + 1, k], L2[k + 1, k + 1] = l11, l21, l22
        return L2, np.concatenate((w, [w0, w1])), nis + w0 * w0 + w1 * w1

    def rec(level, hyp, used, L, w, nis):
        if best.nodes >= max_nodes:
            return
        if level == n_lev:
            if len(hyp) > len(best.pairs) or (len(hyp) == len(best.pairs) and nis < best.nis):
                best.pairs, best.nis = list(hyp), nis
            return
        if len(hyp) + n_lev - level < len(best.pairs):
            return  # bound: cannot beat the best any more
        for a in cand[level]:
            j = int(pr[a, 1])
            if j in used:
                continue
            best.nodes += 1
            ext = extend(hyp, L, w, nis, a)
            if ext is not None and ext[2] <= gates[len(hyp)]:
                rec(level + 1, [*hyp, a], used | {j}, *ext)
        if len(hyp) + n_lev - level - 1 >= len(best.pairs):
            rec(level + 1, hyp, used, L, w, nis)  # this measurement paired with nothing

    rec(0, [], frozenset(), np.zeros((0, 0)), np.zeros(0), 0.0)
    for a in best.pairs:
        out[pr[a, 0]] = pr[a, 1]
    return out


def jcbb_scan(
    x: ArrayLike,
    P: ArrayLike,
    R: ArrayLike,
    nu: ArrayLike,
    d2: ArrayLike,
    threshold: float,
    joint_prob: float,
    *,
    offset: int = 3,
    lin_pose: ArrayLike | None = None,
    lin_m: ArrayLike | None = None,
    max_nodes: int = 20000,
) -> Array:
    """:func:`jcbb` for one scan of an EKF-SLAM state: the individually compatible pairs
    (``d2 ≤ threshold``), their joint covariance (:func:`pair_jacobians`,
    :func:`pairs_covariance`), then the search. Arguments as those functions'; returns the
    (M,) landmark index per measurement, −1 for none."""
    d2 = np.asarray(d2, dtype=float)
    pairs = np.argwhere(d2 <= threshold)
    if pairs.size == 0:
        return np.full(d2.shape[0], -1, dtype=int)
    A = pair_jacobians(x, pairs[:, 1], offset=offset, lin_pose=lin_pose, lin_m=lin_m)
    S = pairs_covariance(P, pairs, R, A, offset=offset)
    return jcbb(nu, d2, S, threshold, joint_prob, pairs=pairs, max_nodes=max_nodes)
