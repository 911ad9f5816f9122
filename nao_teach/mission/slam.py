"""The mission's EKF-SLAM: the functional steps of exercise 05 (pluggable), a χ² gate, a
confirmation of new landmarks, nearest-neighbour tracking of unlabelled objects, the walk
biases as states and the wall-heading update (beyond the paper).

Two filters behind one interface (``predict``, ``observe``, ``observe_wall``, ``landmarks``,
``x``, ``P``, ``pose``, ``pose_cov``, ``updates``, ``rejected``, ``nis``, ``walk_bias``,
``walk_bias_cov``):

* :class:`EKFSLAMFilter`, the default: the package's one
  :class:`~nao_teach.estimation.ekf_slam.EKFSLAM` (with the mission's confirmation policy,
  ``delayed_init``, and the textbook linearisation); a student's ex05
  ``predict``/``update``/``add_landmark`` plug into it through its ``FilterSteps``;
* :class:`MissionSLAM` (``MissionConfig(ekfslam=False)``): the same policy written out as a
  plain loop over the ex05 steps, the reference the tests hold EKFSLAM to (same run to 1e-4 m).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from nao_teach.checks import covariance, small_covariance
from nao_teach.estimation import ekf_slam
from nao_teach.estimation.ekf_slam import EKFSLAM, FilterSteps, RobotExtraStates
from nao_teach.estimation.stats import gate_threshold
from nao_teach.geometry import from_range_bearing, wrap_angle, wrap_angle_scalar
from nao_teach.perception.fusion import LandmarkMeasurement, known_radius_measurement

from .models import WALK_BIAS_NAMES, walk_bias_jacobian, walk_bias_prior

__all__ = [
    "MissionSLAM",
    "EKFSLAMFilter",
    "OdometryCalibration",
    "wall_directions_of",
    "wall_innovation",
    "outside_every_gate",
]

Array = np.ndarray


def wall_innovation(alpha_R: float, directions: Array, theta: float) -> float:
    """Heading innovation [rad] of a straight wall at ``alpha_R`` in R, mod π.

    The wall's direction in W is ``alpha_R + θ``; the nearest of the known ``directions``
    (mod π) is taken as the truth, so ``ν = wrap_{±π/2}(d* − alpha_R − θ)`` (``H = e_θ``).
    """
    # a handful of directions: Python floats (the same operations as numpy's, bit for bit)
    half = math.pi / 2
    cand = [
        (d - alpha_R - theta + half) % math.pi - half
        for d in np.asarray(directions, dtype=float).ravel().tolist()
    ]
    return float(min(cand, key=abs))  # the first of equal magnitudes, as argmin


class MissionSLAM:
    """The mission's functional EKF-SLAM state, driven by the pluggable steps.

    Parameters
    ----------
    pose0 : (3,) initial pose in W [m, m, rad]; cov0 : (3, 3) its covariance
    steps : :class:`~nao_teach.mission.MissionSteps` (``predict``, ``update``,
        ``add_landmark``: exercise 05's signatures)
    cfg : :class:`~nao_teach.mission.MissionConfig` (its ``filter``, ``noise`` and ``laser``)
    mark_size : ``mark_size(id) -> diameter`` [m], for refitting tracked unlabelled objects
    """

    def __init__(
        self,
        pose0: Array,
        cov0: Array,
        steps,
        cfg,
        mark_size: Callable[[int], float] | None = None,
    ):
        self.mark_size = mark_size
        self.x = np.asarray(pose0, dtype=float).copy()
        self.P = np.asarray(cov0, dtype=float).copy()
        # The walk biases ride in the first two landmark slots (see WALK_BIAS_NAMES).
        self.n_bias = len(WALK_BIAS_NAMES) if cfg.walk_bias_states else 0
        if self.n_bias:
            self.x = np.concatenate((self.x[:3], np.zeros(self.n_bias)))
            P = np.zeros((3 + self.n_bias, 3 + self.n_bias))
            P[:3, :3] = self.P[:3, :3]
            P[3:, 3:] = np.diag(np.square(walk_bias_prior(cfg)))
            self.P = P
        self.steps = steps
        self.cfg = cfg
        self.index: dict[int, int] = {}
        self.tentative: dict[int, list[Array]] = {}
        self.updates = 0
        self.rejected = 0
        self.nis: list[float] = []
        self.gate = gate_threshold(cfg.gate_prob, 2)  # a landmark's [r, φ]
        self._gate1 = gate_threshold(cfg.gate_prob, 1)  # the wall heading

    def predict(self, delta_R: Array, Q: Array) -> None:
        """Eq. 2 with the pluggable step; with bias states, ``X ⊕ (δ + B b)``.

        The step moves the pose with the bias-corrected increment and leaves the bias slots
        alone (they are constant, like landmarks); the pose's dependence on the biases,
        ``M = F_u B``, is then applied as ``P ← T P Tᵀ`` with ``T = I + E_r M E_bᵀ``, which
        is exactly the augmented filter's ``F P Fᵀ`` (F has M in the robot rows, bias columns).
        """
        b = slice(3, 3 + self.n_bias)
        if self.n_bias:
            B = walk_bias_jacobian(delta_R)
            c, s = math.cos(float(self.x[2])), math.sin(float(self.x[2]))
            M = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ B
            delta_R = np.asarray(delta_R, dtype=float) + B @ self.x[b]
        x, P = self.steps.predict(self.x, self.P, delta_R, Q)[:2]
        self.x, self.P = np.asarray(x, dtype=float), np.array(P, dtype=float)
        if self.n_bias:
            self.P[:3] += M @ self.P[b]
            self.P[:, :3] += self.P[:, b] @ M.T
            self.P = 0.5 * (self.P + self.P.T)

    @property
    def pose(self) -> Array:
        """(3,) the estimated pose X_WR (a copy)."""
        return self.x[:3].copy()

    @property
    def pose_cov(self) -> Array:
        """(3, 3) its covariance (a copy)."""
        return self.P[:3, :3].copy()

    @property
    def walk_bias(self) -> Array | None:
        """The estimated walk biases (:data:`WALK_BIAS_NAMES`), or None without bias states."""
        return self.x[3 : 3 + self.n_bias].copy() if self.n_bias else None

    @property
    def walk_bias_cov(self) -> Array | None:
        """Their covariance (n_bias, n_bias), or None without bias states."""
        b = slice(3, 3 + self.n_bias)
        return self.P[b, b].copy() if self.n_bias else None

    def _innovation(self, z: Array, j: int, R: Array) -> tuple[Array, Array]:
        z_hat, H = ekf_slam.observe(self.x, j)
        nu = np.asarray(z, dtype=float) - z_hat
        nu[1] = float(wrap_angle(nu[1]))
        S = H @ self.P @ H.T + R
        return nu, S

    def _update(self, z: Array, j: int, R: Array) -> bool:
        nu, S = self._innovation(z, j, R)
        d2 = float(nu @ np.linalg.solve(S, nu))
        if not np.isfinite(d2) or d2 > self.gate:
            self.rejected += 1
            return False
        out = self.steps.update(self.x, self.P, np.asarray(z, dtype=float), j, R)
        self.x, self.P = np.asarray(out[0], dtype=float), np.asarray(out[1], dtype=float)
        self.P = 0.5 * (self.P + self.P.T)
        self.updates += 1
        self.nis.append(d2)
        return True

    def observe(self, meas: LandmarkMeasurement) -> str:
        z = np.asarray(meas.z, dtype=float)
        if not (np.all(np.isfinite(z)) and z[0] > 0):
            self.rejected += 1
            return "rejected"
        if meas.id is None:
            return self._track(meas)
        if meas.id in self.index:
            return "updated" if self._update(z, self.index[meas.id], meas.R) else "rejected"
        # A new landmark: wait for consistent sightings (one bad one cannot poison the map).
        m = from_range_bearing(self.x[:3], z)
        seen = self.tentative.setdefault(meas.id, [])
        if seen and np.hypot(*(m - seen[-1])) > self.cfg.confirm_distance:
            seen.clear()
        seen.append(m)
        if len(seen) < self.cfg.confirm_sightings:
            return "tentative"
        x, P = self.steps.add_landmark(self.x, self.P, z, meas.R)[:2]
        self.x, self.P = np.asarray(x, dtype=float), np.asarray(P, dtype=float)
        self.index[meas.id] = (len(self.x) - 3) // 2 - 1
        del self.tentative[meas.id]
        return "initialised"

    def _track(self, meas: LandmarkMeasurement) -> str:
        """Nearest neighbour among mapped landmarks; only an unambiguous match is used."""
        if not (self.cfg.track_unlabelled and self.index):
            return "obstacle"
        d2s = []
        for lid, j in self.index.items():
            nu, S = self._innovation(meas.z, j, meas.R)
            d2s.append((float(nu @ np.linalg.solve(S, nu)), lid))
        d2s.sort()
        if d2s[0][0] > self.gate:
            return "obstacle"
        if len(d2s) > 1 and d2s[1][0] < self.gate:
            return "ambiguous"
        lid = d2s[0][1]
        z, R = meas.z, meas.R
        if meas.points is not None and len(meas.points) and self.mark_size is not None:
            z, R = known_radius_measurement(
                meas.points, 0.5 * float(self.mark_size(lid)), self.cfg.laser
            )
        return "updated" if self._update(z, self.index[lid], R) else "rejected"

    def observe_wall(self, alpha_R: float, directions: Array, sigma: float) -> bool:
        """Heading update from a straight wall whose world direction (mod π) is known.

        The wall's direction in W is ``alpha_R + θ``; the nearest of ``directions`` (mod π)
        is taken as the truth, so the innovation is ``wrap_{±π/2}(d* − alpha_R − θ)``, with
        ``H = ∂h/∂x`` the unit row on θ. A χ² gate (1 dof) rejects a wall matched to the
        wrong direction.
        """
        nu = wall_innovation(alpha_R, directions, float(self.x[2]))
        S = float(self.P[2, 2]) + sigma**2
        if nu * nu / S > self._gate1:
            self.rejected += 1
            return False
        K = self.P[:, 2] / S
        self.x = self.x + K * nu
        self.x[2] = float(wrap_angle(self.x[2]))
        self.P = self.P - np.outer(K, self.P[2, :])
        self.P = 0.5 * (self.P + self.P.T)
        self.updates += 1
        return True

    def landmarks(self) -> tuple[dict[int, Array], dict[int, Array]]:
        means, covs = {}, {}
        for lid, j in self.index.items():
            sl = slice(3 + 2 * j, 5 + 2 * j)
            means[lid] = self.x[sl].copy()
            covs[lid] = self.P[sl, sl].copy()
        return means, covs


class OdometryCalibration:
    """Online estimate of the walk's systematic errors (beyond the paper).

    A NAO's walk errs systematically: it curves (heading drift per metre walked), its strides
    and turns are a few per cent off. With one landmark in view the EKF cannot tell a heading
    error from a sideways one, and an unmodelled curve drives exactly that blind direction.
    While two or more landmarks fix the whole pose, the corrections the updates make to each
    odometry increment (in R) are regressed, with a ridge prior, on the distance walked ``d``
    (for x, y and θ) and on the angle turned ``dθ`` (for θ): ``Δx ≈ b_x d``, ``Δy ≈ b_y d``,
    ``Δθ ≈ b_θ d + s_θ dθ``. Later increments are corrected by those amounts.
    ``prior_m=None`` switches it off.
    """

    def __init__(self, prior_m: float | None = 0.3, prior_rad: float = 0.5) -> None:
        self.enabled = prior_m is not None
        self.prior_m = float(prior_m or 0.0)
        self.prior_rad = float(prior_rad)
        self.sd = np.zeros(2)  # Σ d·Δx, Σ d·Δy (per-metre fits use Σ d² ≈ d·Σd)
        self.dd = 0.0  # Σ d²
        self.A = np.zeros((2, 2))  # normal equations of Δθ on [d, dθ]
        self.b = np.zeros(2)

    @property
    def bias(self) -> Array:
        """``[b_x, b_y, b_θ, s_θ]``: m/m, m/m, rad/m and rad/rad."""
        if not self.enabled or self.dd == 0.0:
            return np.zeros(4)
        bxy = self.sd / (self.dd + self.prior_m * 0.01)  # prior: prior_m metres in 1 cm steps
        A = self.A + np.diag([self.prior_m * 0.01, self.prior_rad * 0.05])
        bth = np.linalg.solve(A, self.b)
        return np.array([bxy[0], bxy[1], bth[0], bth[1]])

    def correct(self, delta_R: Array) -> Array:
        delta = np.asarray(delta_R, dtype=float)
        if not self.enabled:
            return delta
        d = float(np.hypot(delta[0], delta[1]))
        b = self.bias
        return delta + np.array([b[0] * d, b[1] * d, b[2] * d + b[3] * delta[2]])

    def learn(self, delta_raw: Array, delta_est: Array) -> None:
        if not self.enabled:
            return
        raw = np.asarray(delta_raw, dtype=float)
        d = float(np.hypot(raw[0], raw[1]))
        diff = np.asarray(delta_est, dtype=float) - raw
        diff[2] = float(wrap_angle(diff[2]))
        self.sd += d * diff[:2]
        self.dd += d * d
        u = np.array([d, raw[2]])
        self.A += np.outer(u, u)
        self.b += u * diff[2]


def outside_every_gate(
    x: Array, P: Array, offset: int, z: Array, R: Array, threshold: float
) -> bool:
    """True when ``z`` is provably outside the χ² gate of every landmark in the state.

    Cheap lower bounds on each squared Mahalanobis distance ``d² = νᵀ S⁻¹ ν`` replace its
    exact value. For a positive definite S and any direction e, ``d² ≥ (eᵀν)² / eᵀSe``
    (Cauchy–Schwarz); e on range and on bearing give ``d² ≥ max(ν_r² / S_rr, ν_φ² / S_φφ)``.
    With ``S = H P Hᵀ + R``, u the unit vector from the robot to the landmark, w its normal,
    ``C = cov(p − m) ⪯ 2 (P_pp + P_mm)`` (p the robot's position, m the landmark's) and
    ``T = tr P_pp + tr P_mm``::

        S_rr = uᵀ C u + R_rr                         ≤ 2T + R_rr
        S_φφ = wᵀ C w / q − 2 wᵀ cov(p − m, θ) / r + P_θθ + R_φφ
             ≤ (√(2T / q) + √P_θθ)² + R_φφ          (q = r² the squared distance)

    When the bound exceeds ``threshold`` (with a margin far above rounding) for every
    landmark, nearest-neighbour association finds no match: the same answer as computing
    every ``d²``, at a fraction of the cost. False (decide exactly) when the bound is not
    conclusive, or ``z``/``R`` are not a valid reading (so that ``EKFSLAM.update_unknown``
    counts or reports them as before).

    Parameters
    ----------
    x : (offset + 2L,) state; P : its covariance; offset : index of the first landmark
    z : (2,) ``[r, φ]`` in R; R : (2, 2) its covariance; threshold : the gate on d²
    """
    r, b = float(z[0]), float(z[1])
    if not (math.isfinite(r) and math.isfinite(b) and r > 0.0):
        return False
    R = np.asarray(R, dtype=float)
    if R.shape != (2, 2):
        return False
    (r00, _), (_, r11) = R.tolist()
    if not (r00 > 0.0 and r11 > 0.0):  # (NaN fails too) not a covariance: the filter says so
        return False
    # plain floats: a handful of landmarks, where numpy's per-call cost would dominate
    xs, diag = x.tolist(), P.diagonal().tolist()
    px, py, th = xs[:3]
    t_p = diag[0] + diag[1]
    sd_th = math.sqrt(max(diag[2], 0.0))
    thr = threshold * (1.0 + 1e-6)
    sqrt, atan2, pi = math.sqrt, math.atan2, math.pi
    for i in range(offset, len(xs) - 1, 2):
        dx, dy = xs[i] - px, xs[i + 1] - py
        q = max(dx * dx + dy * dy, 1e-12)
        nu_r = r - sqrt(q)
        t2 = max(2.0 * (t_p + diag[i] + diag[i + 1]), 0.0)
        if nu_r * nu_r / (t2 + r00) > thr:
            continue
        nu_b = b - (atan2(dy, dx) - th)
        if not -pi <= nu_b < pi:  # wrap only what needs it (a bound: the last bit is moot)
            nu_b = wrap_angle_scalar(nu_b)
        if nu_b * nu_b / ((sqrt(t2 / q) + sd_th) ** 2 + r11) > thr:
            continue
        return False  # this landmark may be inside its gate: let the filter decide
    # and R must pass the check EKFSLAM makes of it (the one validation module)
    if small_covariance(R) is not None:
        return True
    try:
        covariance(R, "R", 2, definite=True)
    except ValueError:
        return False
    return True


def wall_directions_of(scen, cfg) -> Array | None:
    """Known wall directions (mod π) for heading updates, or None when switched off."""
    if not cfg.wall_heading:
        return None
    if cfg.wall_directions is not None:
        return np.asarray(cfg.wall_directions, dtype=float) % math.pi
    walls = np.asarray(scen.walls, dtype=float).reshape(-1, 2, 2)
    if len(walls) == 0:
        return None
    d = walls[:, 1] - walls[:, 0]
    ang = np.arctan2(d[:, 1], d[:, 0]) % math.pi
    dirs: list[float] = []
    for a in ang:
        if all(abs((a - b + math.pi / 2) % math.pi - math.pi / 2) > 0.02 for b in dirs):
            dirs.append(float(a))
    return np.array(dirs)


class EKFSLAMFilter:
    """The mission's filter interface over :class:`~nao_teach.estimation.ekf_slam.EKFSLAM`.

    The walk biases are its :class:`~nao_teach.estimation.ekf_slam.RobotExtraStates`, the wall
    heading its :meth:`~nao_teach.estimation.ekf_slam.EKFSLAM.update_heading`, an unlabelled
    object goes to :meth:`~nao_teach.estimation.ekf_slam.EKFSLAM.update_unknown` (mapped
    landmarks only, refitted with the matched landmark's known radius).

    Parameters are those of :class:`MissionSLAM`; a student's ``steps`` (``predict``,
    ``update``, ``add_landmark`` of exercise 05) drive it through
    :class:`~nao_teach.estimation.ekf_slam.FilterSteps`.
    """

    def __init__(
        self, pose0: Array, cov0: Array, cfg, mark_size: Callable | None = None, steps=None
    ):
        extra = None
        if cfg.walk_bias_states:
            prior = np.diag(np.square(walk_bias_prior(cfg)))
            extra = RobotExtraStates(WALK_BIAS_NAMES, np.zeros(4), prior, walk_bias_jacobian)
        # The mission's measured policy: confirmation outside the state (delayed_init); the
        # linearisation is MissionConfig.fej's
        settings = ekf_slam.SLAMSettings(
            gate_prob=cfg.gate_prob,
            confirm_sightings=cfg.confirm_sightings,
            delayed_init=True,
            fej=cfg.fej,
        )
        fsteps = None
        if steps is not None and not steps.package_filter:
            fsteps = FilterSteps(steps.predict, steps.update, steps.add_landmark)
        self.f = EKFSLAM(pose0, cov0, settings, extra=extra, steps=fsteps)
        self.cfg, self.mark_size = cfg, mark_size
        self._gate2 = gate_threshold(cfg.gate_prob, 2)  # EKFSLAM's own landmark gate
        # read once: a MissionConfig's flat setting costs a __getattr__ per read
        self._track_unlabelled = bool(cfg.track_unlabelled)
        self._offset = 3 + (0 if extra is None else extra.size)  # the first landmark's index
        #: unlabelled objects that :func:`outside_every_gate` proved unmatched (no
        #: ``update_unknown`` call needed)
        self.skipped_unknown = 0

    x = property(lambda self: self.f.x, doc="(n,) the state (a copy)")
    P = property(lambda self: self.f.P, doc="(n, n) its covariance (a copy)")
    pose = property(lambda self: self.f.pose, doc="(3,) the pose X_WR (a copy)")
    pose_cov = property(lambda self: self.f.pose_cov, doc="(3, 3) its covariance (a copy)")
    updates = property(lambda self: self.f.updates)
    rejected = property(lambda self: self.f.rejected)
    nis = property(lambda self: self.f.nis)
    walk_bias = property(lambda self: self.f.extra_mean)
    walk_bias_cov = property(lambda self: self.f.extra_cov)

    def predict(self, delta_R: Array, Q: Array) -> None:
        """Eq. 2 (with the walk biases: ``X ⊕ (δ + B b)``)."""
        self.f.predict_odometry(delta_R, Q)

    def observe(self, meas) -> str:
        """A labelled landmark by id; an unlabelled object against the mapped landmarks."""
        f = self.f
        if meas.id is not None:
            return f.update_landmark(meas.id, meas.z, meas.R)
        if not (self._track_unlabelled and f.id_to_index):
            return "obstacle"
        if not f.settings.fej and outside_every_gate(
            f._x, f._P, self._offset, meas.z, meas.R, self._gate2
        ):  # (EKFSLAM's own arrays, read only: its x and P properties would copy them)
            # update_unknown would find no landmark inside its gate and, with
            # new_landmarks=False, report "unmatched" without touching the filter
            self.skipped_unknown += 1
            return "obstacle"
        refit = None
        if meas.points is not None and len(meas.points) and self.mark_size is not None:

            def refit(lid: int):
                radius = 0.5 * float(self.mark_size(lid))
                return known_radius_measurement(meas.points, radius, self.cfg.laser)

        status = f.update_unknown(meas.z, meas.R, new_landmarks=False, refit=refit)[1]
        return "obstacle" if status == "unmatched" else status

    def observe_wall(self, alpha_R: float, directions: Array, sigma: float) -> bool:
        """Heading update from a straight wall of known direction (mod π)."""
        nu = wall_innovation(alpha_R, directions, float(self.f.pose[2]))
        return self.f.update_heading(nu, sigma**2) == "updated"

    def landmarks(self) -> tuple[dict[int, Array], dict[int, Array]]:
        """``({id: (2,)}, {id: (2, 2)})`` means and covariances in W."""
        means = self.f.landmarks()
        return means, {lid: self.f.landmark_cov(lid) for lid in means}
