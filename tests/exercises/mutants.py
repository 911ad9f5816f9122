"""Wrong implementations for the grader's tests: each one a solution with one mistake put in.

A mutant is ``solutions/exNN_topic.py`` with a snippet replaced, written to a scratch folder at
test time (:func:`write_mutant`), so it never goes stale when a solution changes. The snippet
must occur exactly once in the solution: when a solution is rewritten and the snippet is gone
(or repeated), :func:`mutate` raises naming the case instead of silently testing a correct file.
A case may list several rows (all applied, in order); ``tests/unit/test_grading.py`` grades them
and checks that each loses points.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

SOLUTIONS = Path(__file__).resolve().parents[2] / "solutions"


class Mutant(NamedTuple):
    """One edit of a case: in ``solutions/{module}.py``, ``old`` (exactly once) becomes ``new``."""

    case: str
    module: str
    old: str
    new: str
    why: str


MUTANTS: tuple[Mutant, ...] = (
    Mutant(
        "ex01_jacobian_sign",
        "ex01_motion",
        "F_x = np.array([[1.0, 0.0, -s * dx - c * dy],",
        "F_x = np.array([[1.0, 0.0, s * dx + c * dy],",
        "F_x has a sign error in d x'/d theta",
    ),
    Mutant(
        "ex01_no_wrap",
        "ex01_motion",
        "return float((a + np.pi) % (2.0 * np.pi) - np.pi)",
        "return float(a)",
        "wrap_angle does not wrap",
    ),
    Mutant(
        "ex01_no_wrap",
        "ex01_motion",
        "wrap_angle(th + dth)])",
        "th + dth])",
        "compose forgets to wrap theta",
    ),
    Mutant(
        "ex02_nan_empty",
        "ex02_kmeans",
        """        if len(members):
            means[i] = members.mean(axis=0)
        else:
            means[i] = points[rng.integers(len(points))]
""",
        "        means[i] = members.sum(axis=0) / len(members)\n",
        "an empty cluster's mean becomes NaN (0/0)",
    ),
    Mutant(
        "ex02_assign_farthest",
        "ex02_kmeans",
        "return np.argmin(d2, axis=1)",
        "return np.argmax(d2, axis=1)",
        "assign (eq. 7) picks the farthest mean, not the nearest",
    ),
    Mutant(
        "ex02_update_wrong_count",
        "ex02_kmeans",
        "means[i] = members.mean(axis=0)",
        "means[i] = members.sum(axis=0) / len(points)",
        "update_means (eq. 8) divides by the number of all points, not the cluster's",
    ),
    Mutant(
        "ex03_no_wrap",
        "ex03_landmarks",
        "diff = np.abs((cam[:, None] - clu[None, :] + np.pi) % (2 * np.pi) - np.pi)",
        "diff = np.abs(cam[:, None] - clu[None, :])",
        "bearing differences are not wrapped",
    ),
    Mutant(
        "ex04_no_inverse",
        "ex04_kalman",
        "K = P @ H.T @ np.linalg.inv(Z)",
        "K = P @ H.T @ Z",
        "K = P H^T Z, the paper's misprinted eq. 4",
    ),
    Mutant(
        "ex04_no_q",
        "ex04_kalman",
        "P = F @ P @ F.T + Q",
        "P = F @ P @ F.T",
        "kf_predict forgets the process noise Q",
    ),
    Mutant(
        "ex05_add_no_cross_cov",
        "ex05_ekf_slam",
        "    P_new[n:, :n] = P_mx\n    P_new[:n, n:] = P_mx.T\n",
        "",
        "add_landmark leaves the new landmark's cross-covariance with pose and map at 0",
    ),
    Mutant(
        "ex05_no_bearing_wrap",
        "ex05_ekf_slam",
        "    y[1] = _wrap(y[1])\n",
        "",
        "update does not wrap the bearing innovation",
    ),
    Mutant(
        "ex05_no_cross_cov",
        "ex05_ekf_slam",
        "    P[:3, 3:] = F_x @ P[:3, 3:]\n    P[3:, :3] = P[:3, 3:].T\n",
        "",
        "predict drops the pose-map cross-covariance",
    ),
    Mutant(
        "ex05_no_inverse",
        "ex05_ekf_slam",
        "K = P @ H.T @ np.linalg.inv(Z)",
        "K = P @ H.T @ Z",
        "update uses K = P H^T Z (no inverse)",
    ),
    Mutant(
        "ex05_observe_sign",
        "ex05_ekf_slam",
        "[d[1] / q, -d[0] / q, -1.0]",
        "[d[1] / q, -d[0] / q, 1.0]",
        "H has d phi / d theta = +1",
    ),
    Mutant(
        "ex06_ignores_eps",
        "ex06_pi",
        """    if abs(e) > eps:
        u = kp * (e + (T / Ti) * integral)
    else:
        u = u0
""",
        "    u = kp * (e + (T / Ti) * integral)\n",
        "the PI branch runs even inside the threshold",
    ),
    Mutant(
        "ex06_no_integral",
        "ex06_pi",
        "u = kp * (e + (T / Ti) * integral)",
        "u = kp * e",
        "P only: the sum is ignored",
    ),
    Mutant(
        "ex07_ignores_security",
        "ex07_avoidance",
        "if min(sonar_left, sonar_right) < security:",
        "if min(sonar_left, sonar_right) < 0.3:",
        "a fixed 0.3 m instead of the security argument",
    ),
    Mutant(
        "ex07_stops_late",
        "ex07_avoidance",
        "if min(sonar_left, sonar_right) < security:",
        "if min(sonar_left, sonar_right) < security - 0.02:",
        "stops 2 cm inside the security distance",
    ),
    Mutant(
        "ex07_turns_towards",
        "ex07_avoidance",
        "return 0.0, TURN_RATE if sonar_right <= sonar_left else -TURN_RATE",
        "return 0.0, -TURN_RATE if sonar_right <= sonar_left else TURN_RATE",
        "turns towards the nearer side",
    ),
    Mutant(
        "ex01_wrap_closed_at_pi",
        "ex01_motion",
        "return float((a + np.pi) % (2.0 * np.pi) - np.pi)",
        "return float(-((np.pi - a) % (2.0 * np.pi) - np.pi))",
        "wrap_angle wraps to (-pi, pi]: wrap(pi) = +pi",
    ),
    Mutant(
        "ex02_random_start",
        "ex02_kmeans",
        "    means = kmeanspp_init(points, k, rng)\n",
        "    means = points[rng.choice(len(points), k, replace=False)]\n",
        "kmeans starts from k points drawn uniformly, not from k-means++",
    ),
    Mutant(
        "ex02_pp_distance_not_squared",
        "ex02_kmeans",
        "d2 = ((points[:, None, :] - means[None, :, :]) ** 2).sum(axis=2).min(axis=1)",
        "d2 = np.sqrt(((points[:, None, :] - means[None, :, :]) ** 2).sum(axis=2).min(axis=1))",
        "k-means++ probabilities proportional to D, not D squared",
    ),
    Mutant(
        "ex02_pp_uniform",
        "ex02_kmeans",
        "idx = rng.choice(len(points), p=kmeanspp_probabilities(points, np.array(means)))",
        "idx = rng.integers(len(points))",
        "kmeanspp_init draws every mean uniformly (ignores the k-means++ rule)",
    ),
    Mutant(
        "ex03_noise_not_averaged",
        "ex03_landmarks",
        "cov_c = (float(sigma) ** 2 / len(pts)) * np.eye(2)",
        "cov_c = float(sigma) ** 2 * np.eye(2)",
        "the centroid's covariance is not divided by the number of points",
    ),
    Mutant(
        "ex04_cv_velocity_noise_only",
        "ex04_kalman",
        "Q = q * np.block([[T**3 / 3 * I2, T**2 / 2 * I2], [T**2 / 2 * I2, T * I2]])",
        "Q = q * T * np.diag([0.0, 0.0, 1.0, 1.0])",
        "cv_model puts the noise on the velocity only (no integration over the period)",
    ),
    Mutant(
        "ex05_fej_motion_at_estimate",
        "ex05_ekf_slam",
        "F[0, 2] = -(moved[1] - pose_lin[1])\n    F[1, 2] = moved[0] - pose_lin[0]\n",
        "F[0, 2] = -(moved[1] - pose[1])\n    F[1, 2] = moved[0] - pose[0]\n",
        "predict_fej evaluates F_x at the current estimate (the textbook predict)",
    ),
    Mutant(
        "ex05_fej_motion_sign",
        "ex05_ekf_slam",
        "F[0, 2] = -(moved[1] - pose_lin[1])",
        "F[0, 2] = moved[1] - pose_lin[1]",
        "predict_fej has a sign error in d x'/d theta",
    ),
    Mutant(
        "ex05_fej_observe_at_estimate",
        "ex05_ekf_slam",
        "    x_lin[3 + 2 * j : 5 + 2 * j] = m_first\n",
        "",
        "observe_fej evaluates H at the landmark's current estimate, not its first one",
    ),
    Mutant(
        "ex05_inverse_jacobian_sign",
        "ex05_ekf_slam",
        "G_r = np.array([[1.0, 0.0, -r * s], [0.0, 1.0, r * c]])",
        "G_r = np.array([[1.0, 0.0, r * s], [0.0, 1.0, r * c]])",
        "G_r has a sign error in d m_x / d theta",
    ),
    Mutant(
        "ex06_integral_without_ek",
        "ex06_pi",
        "u = kp * (e + (T / Ti) * integral)",
        "u = kp * (e + (T / Ti) * (integral - e))",
        "the integral term uses the previous sum, without this step's error",
    ),
    Mutant(
        "ex07_wall_axis_only",
        "ex07_avoidance",
        "delta = max(0.0, off - half_width)",
        "delta = off",
        "sonar_wall_range reads along the cone's axis only (ignores the cone's width)",
    ),
    Mutant(
        "ex02_empty_not_reseeded",
        "ex02_kmeans",
        "means[i] = points[rng.integers(len(points))]",
        "means[i] = 0.0",
        "an empty cluster's mean is left at the origin, not re-seeded from a point",
    ),
    Mutant(
        "ex02_one_iteration",
        "ex02_kmeans",
        "for _ in range(max_iter):",
        "for _ in range(1):",
        "kmeans stops after one assign / update round, before the labels stop changing",
    ),
    Mutant(
        "ex05_heading_not_wrapped",
        "ex05_ekf_slam",
        "    x[2] = _wrap(x[2])\n    P = P - K",
        "    P = P - K",
        "update does not wrap the corrected heading x + K y",
    ),
    Mutant(
        "ex06_dead_band_open",
        "ex06_pi",
        "if abs(e) > eps:",
        "if abs(e) >= eps:",
        "|e| = eps runs the PI branch (the dead band is |e| <= eps)",
    ),
    Mutant(
        "ex07_stops_at_security",
        "ex07_avoidance",
        "if min(sonar_left, sonar_right) < security:",
        "if min(sonar_left, sonar_right) <= security:",
        "stops at a reading equal to the security distance (the way is clear at >= security)",
    ),
    Mutant(
        "ex07_tie_turns_right",
        "ex07_avoidance",
        "TURN_RATE if sonar_right <= sonar_left",
        "TURN_RATE if sonar_right < sonar_left",
        "a tie (both sonars equally near) turns right, not left",
    ),
    Mutant(
        "ex07_wall_offset_not_wrapped",
        "ex07_avoidance",
        "off = abs((psi - aim + math.pi) % (2 * math.pi) - math.pi)",
        "off = abs(psi - aim)",
        "sonar_wall_range does not wrap psi - aim (wrong when they lie on either side of ±π)",
    ),
    Mutant(
        "ex08_no_avoid",
        "ex08_mission",
        """    if min(sonar_left, sonar_right) < security:
        vx, wz = steps.avoid(sonar_left, sonar_right, security)
        return np.array([float(vx), 0.0, float(wz)]), integral, "avoid"
""",
        "",
        "control_step never looks at the sonars",
    ),
    Mutant(
        "ex08_slam_no_update",
        "ex08_mission",
        "x, P = steps.update(x, P, z, index[lid], R)[:2]",
        "pass  # the update of a known landmark is skipped",
        "slam_step never updates with a known landmark (odometry and new landmarks only)",
    ),
)

CASES: tuple[str, ...] = tuple(dict.fromkeys(m.case for m in MUTANTS))


def module_of(case: str) -> str:
    """The exercise module a case breaks, e.g. ``"ex05_no_inverse"`` → ``"ex05_ekf_slam"``."""
    (module,) = {m.module for m in MUTANTS if m.case == case} or {None}
    if module is None:
        raise KeyError(f"unknown mutant case {case!r}; known: {', '.join(CASES)}")
    return module


def mutate(case: str, solutions: Path = SOLUTIONS) -> str:
    """The text of ``case``'s wrong implementation: its solution with every edit applied.

    Raises ``AssertionError`` naming the case when an ``old`` snippet does not occur exactly once
    in the solution (it was rewritten: update the row in :data:`MUTANTS`).
    """
    module = module_of(case)
    path = solutions / f"{module}.py"
    text = path.read_text()
    whys = []
    for m in (m for m in MUTANTS if m.case == case):
        n = text.count(m.old)
        assert n == 1, (
            f"mutant {case!r}: the snippet {m.old!r} occurs {n} times in {path} (expected once); "
            "the solution changed, update its row in tests/exercises/mutants.py"
        )
        text = text.replace(m.old, m.new)
        whys.append(m.why)
    return f"# WRONG ON PURPOSE (tests/exercises/mutants.py, {case}): {'; '.join(whys)}.\n" + text


def write_mutant(case: str, folder: Path, solutions: Path = SOLUTIONS) -> Path:
    """Write ``case``'s wrong ``exNN_topic.py`` into ``folder`` (created) and return its path."""
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / f"{module_of(case)}.py"
    out.write_text(mutate(case, solutions))
    return out
