"""The mission's noise models against the simulator they run in, and the walk-bias states.

Each noise value in :class:`MissionConfig` is checked against what the simulated NAO and URG
actually do (so a change on either side that breaks the filter's consistency fails here),
the augmented prediction against an explicit finite-difference EKF, and the bias estimates
against the simulated robot's own systematic errors.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.stats import chi2

from nao_teach.geometry import between, rot2, wrap_angle
from nao_teach.mission import (
    WALK_BIAS_NAMES,
    MissionConfig,
    MissionRun,
    MissionSLAM,
    MissionSteps,
    known_radius_measurement,
    perceive,
    run_mission,
    walk_bias_jacobian,
    walk_bias_prior,
    wall_directions_of,
)
from nao_teach.naoqi.services import SimSession
from nao_teach.robot import Robot
from nao_teach.sim.nao import WalkErrorModel
from nao_teach.sim.world import load_scenario

pytestmark = pytest.mark.timeout(120)


def _motion(pose, delta):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array(
        [
            pose[0] + c * delta[0] - s * delta[1],
            pose[1] + s * delta[0] + c * delta[1],
            pose[2] + delta[2],
        ]
    )


def test_bias_state_prediction_is_the_augmented_ekf():
    """x' = [X ⊕ (δ + B b), b, m]: the mean, and P' = F P Fᵀ + F_u Q F_uᵀ with F by differences."""
    cfg = MissionConfig()
    slam = MissionSLAM(np.array([0.4, -0.2, 0.7]), np.diag([1e-4, 2e-4, 3e-4]), MissionSteps(), cfg)
    assert slam.x.shape == (3 + len(WALK_BIAS_NAMES),)
    rng = np.random.default_rng(3)
    n = 3 + 4 + 4  # pose, biases, two landmarks
    x = np.concatenate([slam.x[:3], [0.03, -0.02, 0.1, 0.04], rng.normal(size=4)])
    A = rng.normal(size=(n, n)) * 0.05
    P = A @ A.T + 1e-4 * np.eye(n)
    slam.x, slam.P = x.copy(), P.copy()
    delta = np.array([0.012, 0.003, 0.025])
    Q = np.diag([4e-6, 5e-6, 9e-6])

    def g(v):
        out = v.copy()
        out[:3] = _motion(v[:3], delta + walk_bias_jacobian(delta) @ v[3:7])
        return out

    eps = 1e-6
    F = np.column_stack([(g(x + eps * e) - g(x - eps * e)) / (2 * eps) for e in np.eye(n)])
    c, s = math.cos(x[2]), math.sin(x[2])
    F_u = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    P_ref = F @ P @ F.T
    P_ref[:3, :3] += F_u @ Q @ F_u.T
    slam.predict(delta, Q)
    np.testing.assert_allclose(slam.x, g(x), atol=1e-12)
    np.testing.assert_allclose(slam.P, P_ref, atol=1e-9)


def test_without_bias_states_the_state_is_pose_and_landmarks():
    slam = MissionSLAM(
        np.zeros(3), np.eye(3) * 1e-6, MissionSteps(), MissionConfig(walk_bias_states=False)
    )
    assert slam.x.shape == (3,) and slam.walk_bias is None


def test_walk_biases_are_learned_consistently():
    """The filter's bias estimate lands on the simulated robot's own systematic errors."""
    scen = load_scenario("office").without_obstacles()
    session = SimSession(scen, seed=4)
    nao = session.backend.nao
    truth = np.array(
        [nao.speed_scale - 1.0, nao.lateral_drift, nao.heading_drift, nao.turn_scale - 1.0]
    )
    r = run_mission(session, scenario=scen, seed=4)
    assert r.status == "goal"
    e = r.walk_bias - truth
    # consistent: inside the 99.9 % χ² ellipsoid of its own covariance (4 dof) ...
    assert e @ np.linalg.solve(r.walk_bias_cov, e) < chi2.ppf(0.999, 4), (e, truth)
    # ... and informative: far tighter than the prior it started from
    prior = np.square(walk_bias_prior(MissionConfig()))
    assert np.all(np.diag(r.walk_bias_cov) < 0.05 * prior)
    assert abs(e[2]) < 0.25 * abs(truth[2])  # the heading drift, -0.08 rad/m here


def test_q_slip_matches_the_simulated_walk():
    """The true increment minus the odometry's, against Q's slip: over one period (±10 %) and
    as the growth rate over ten (±25 %: 120 sums). A smoothed slip would pass the first and
    not the second; a Q fitted to the first alone was 12 % small (NEES 3.7 with the map known)."""
    errors = dataclasses.replace(WalkErrorModel.perfect(), slip_xy=0.008, slip_theta=0.01)
    cfg = MissionConfig()
    res = []
    for seed in (3, 4):
        session = SimSession("aisl_lab_no_obstacle", seed=seed, nao_kwargs={"errors": errors})
        robot, sim = Robot(session), session.service("NaoTeachSim")
        for cmd in [(0.1, 0.0, 0.0), (0.0, 0.0, 0.3)]:
            robot.move(*cmd)
            session.sleep(0.5)
            o0, t0 = robot.odometry(), np.asarray(sim.getTruePose())
            for _ in range(300):
                session.sleep(cfg.period)
                o1, t1 = robot.odometry(), np.asarray(sim.getTruePose())
                d = between(t0, t1) - between(o0, o1)
                d[2] = float(wrap_angle(d[2]))
                res.append(d)
                o0, t0 = o1, t1
        session.close()
    res = np.array(res)  # (1200, 3): four runs of 300 periods, in order
    q = np.array([cfg.odo_xy_per_step, cfg.odo_xy_per_step, cfg.odo_theta_per_step])
    np.testing.assert_allclose(np.std(res, axis=0), q, rtol=0.1)
    tens = res.reshape(-1, 10, 3).sum(axis=1)  # no window spans two runs (300 = 30 × 10)
    np.testing.assert_allclose(np.std(tens, axis=0) / math.sqrt(10), q, rtol=0.25)


def _at_random_poses(scen, seed: int, rng_seed: int, wait: float, clear: float = 0.0):
    """Teleport the simulated NAO to uniform random poses inside ``scen``'s walls (0.4 m in; not
    inside office's partition, not within ``clear`` of a landmark), wait ``wait`` s each, and
    yield ``(robot, true_pose)`` there."""
    session = SimSession(scen, seed=seed)
    robot, sim = Robot(session), session.service("NaoTeachSim")
    rng = np.random.default_rng(rng_seed)
    corners = scen.walls.reshape(-1, 2)
    lo, hi = corners.min(axis=0) + 0.4, corners.max(axis=0) - 0.4
    while True:
        X = np.array([*rng.uniform(lo, hi), rng.uniform(-np.pi, np.pi)])
        if clear and any(lm.shape.distance(X[:2]) < clear for lm in scen.landmarks):
            continue
        if scen.name.startswith("office") and abs(X[0] - 4.5) < 0.4 and X[1] < 3.5:
            continue  # inside the partition wall
        session.backend.world.set_true_pose(X)
        session.sleep(wait)
        yield robot, np.asarray(sim.getTruePose())


@pytest.mark.parametrize("name", ["office", "aisl_lab"])
def test_wall_sigma_matches_the_wall_heading_error(name):
    """The heading update's σ (the sharpest wall's own line-fit standard error and
    ``sigma_wall`` in quadrature) against the error it has, at 200 random poses: normalised,
    rms ≈ 1.

    One constant σ could not pass both rooms: the walls' σ spread 0.3–0.9 mrad."""
    scen = load_scenario(name).without_obstacles()
    cfg = MissionConfig()
    dirs = wall_directions_of(scen, cfg)
    z, sig = [], []
    for robot, T in _at_random_poses(scen, seed=1, rng_seed=0, wait=0.1):
        if len(z) == 200:  # the rms of 40 draws of this heavy-tailed error varies by ±30 %
            break
        per = perceive(robot.laser_scan().points, [], robot.mark_size, cfg)
        if not len(per.walls):
            continue
        a, _, s = per.walls[int(np.argmin(per.walls[:, 2]))]
        cand = (dirs - a - T[2] + math.pi / 2) % math.pi - math.pi / 2
        z.append(float(cand[np.argmin(np.abs(cand))]) / math.hypot(s, cfg.sigma_wall))
        sig.append(s)
    rms = float(np.sqrt(np.mean(np.square(z))))
    assert 0.75 < rms < 1.35, rms
    assert np.percentile(sig, 90) > 2 * np.percentile(sig, 10)  # σ varies: a constant is wrong


@pytest.mark.parametrize("name", ["aisl_lab", "office"])
def test_landmark_r_against_the_measured_error(name):
    """R of each labelled circle's measurement against its error from the true pose, at 400
    random poses: the mean of νᵀ R⁻¹ ν is 1.52 (aisl_lab) and 1.41 (office) where an exact R
    gives 2 (χ²₂): R errs on the safe side, by its noise floor, mostly in range (0.60 / 0.66
    of 1; bearing 0.92 / 0.76). This fails when R turns over-confident (> 2.4) or far more
    cautious than today (< 1.1). The camera's marks come at 5 Hz: each pose waits for a frame
    taken there, or its labels would be those of the last pose."""
    scen = load_scenario(name).without_obstacles()
    cfg = MissionConfig()
    centers = {
        lm.id: np.asarray(lm.shape.center) for lm in scen.landmarks if lm.shape.kind == "circle"
    }
    q = []
    for robot, T in _at_random_poses(scen, seed=2, rng_seed=1, wait=0.45, clear=0.4):
        if len(q) >= 400:
            break
        per = perceive(robot.laser_scan().points, robot.landmarks(), robot.mark_size, cfg)
        for m in per.landmarks:
            if m.id in centers:
                d = centers[m.id] - T[:2]
                nu = m.z - [math.hypot(*d), math.atan2(d[1], d[0]) - T[2]]
                nu[1] = float(wrap_angle(nu[1]))
                q.append(float(nu @ np.linalg.solve(m.R, nu)))
    assert 1.1 < np.mean(q) < 2.4, np.mean(q)


def test_landmark_errors_are_white_along_the_walk():
    """The filter takes each scan's landmark errors as independent of the last scan's. Along
    an office tour (labelled circles, each measurement against the true pose of its scan) the
    normalised range and bearing errors are uncorrelated from one period to the next and not
    larger than R says. Errors that carried over from scan to
    scan (a noise drawn once per pose, or a fit that smooths over scans) fail here: at 10 Hz
    the filter would count one error ten times a second.

    A box measured as a circle is not white (ρ ≈ 0.55 over 1-20 periods): its fit errs the
    same way while the view is the same; the README says what that costs."""
    scen = load_scenario("office").without_obstacles()
    circles = {lm.id: lm.shape for lm in scen.landmarks if lm.shape.kind == "circle"}
    session = SimSession(scen, seed=0)
    cfg = MissionConfig()
    run = MissionRun(session, scenario=scen, config=cfg, seed=0)
    truth = session.service("NaoTeachSim")
    errors: dict[int, dict[int, np.ndarray]] = {}  # landmark id -> {period: (2,) error / σ}
    plain = run.perceive

    def perceive_and_keep_errors(reading):
        per = plain(reading)
        T = np.asarray(truth.getTruePose())
        for m in per.landmarks:
            lid, z, R = m.id, m.z, m.R
            if lid is None and m.points is not None and len(m.points):
                # an unlabelled object, as the filter refits it: with the known radius of the
                # landmark it is (here from the truth; in the filter from the association)
                p = T[:2] + rot2(T[2]) @ np.asarray(m.points, dtype=float).mean(axis=0)
                near = [i for i, c in circles.items() if c.distance(p) < 0.1]
                if len(near) != 1:
                    continue
                lid = near[0]
                z, R = known_radius_measurement(m.points, circles[lid].radius, cfg.laser)
            if lid in circles:
                d = np.asarray(circles[lid].center) - T[:2]
                nu = z - [math.hypot(*d), math.atan2(d[1], d[0]) - T[2]]
                nu[1] = float(wrap_angle(nu[1]))
                errors.setdefault(lid, {})[run.k] = nu / np.sqrt(np.diag(R))
        return per

    run.perceive = perceive_and_keep_errors
    while run.step():
        pass
    session.close()
    now, nxt = [], []  # each measurement and the landmark's one of the next period
    for by_period in errors.values():
        for k, e in by_period.items():
            if k + 1 in by_period:
                now.append(e)
                nxt.append(by_period[k + 1])
    now, nxt = np.array(now), np.array(nxt)
    assert len(now) > 800, len(now)
    for i, what in enumerate(("range", "bearing")):
        rho = np.corrcoef(now[:, i], nxt[:, i])[0, 1]
        assert abs(rho) < 0.1, (what, rho)
        assert np.mean(now[:, i] ** 2) < 1.2, (what, np.mean(now[:, i] ** 2))


def test_tracked_unlabelled_landmark_is_refitted_with_its_known_radius():
    """A free circle fit is pulled toward the robot; the tracker refits with the mark's radius."""
    from nao_teach.geometry import ray_cast

    seen = []

    def update(x, P, z, j, R):
        seen.append(np.array(z))
        return MissionSteps().update(x, P, z, j, R)

    cfg = MissionConfig()
    slam = MissionSLAM(
        np.zeros(3), np.eye(3) * 1e-6, MissionSteps(update=update), cfg, lambda i: 0.12
    )
    c = np.array([1.5, 0.2])
    angles = (np.arange(44, 726) - 384) * (2 * np.pi / 1024)
    r, _ = ray_cast(np.zeros(2), angles, 5.0, None, np.array([[*c, 0.06]]))
    ok = np.isfinite(r)
    pts = np.c_[r[ok] * np.cos(angles[ok]), r[ok] * np.sin(angles[ok])]
    z_true = np.array([np.hypot(*c), math.atan2(c[1], c[0])])
    # map the landmark, then hand the tracker a measurement 9 mm short (a free fit's bias)
    x, P = MissionSteps().add_landmark(slam.x, slam.P, z_true, np.diag([1e-6, 1e-6]))
    slam.x, slam.P, slam.index = x, P, {5: (len(x) - 3) // 2 - 1}
    from nao_teach.estimation.ekf_slam import LandmarkMeasurement

    short = LandmarkMeasurement(z_true - [0.009, 0.0], np.diag([1e-4, 1e-4]), None, points=pts)
    assert slam.observe(short) == "updated"
    assert abs(seen[-1][0] - z_true[0]) < 1e-3 and abs(seen[-1][1] - z_true[1]) < 1e-3
    # without points it can only use the measurement as it came
    assert slam.observe(LandmarkMeasurement(short.z, short.R)) == "updated"
    np.testing.assert_allclose(seen[-1], short.z)


def test_robot_noise_is_the_conservative_side():
    """ROBOT_NOISE (the URG spec as R's floor) must be less confident than the defaults."""
    from nao_teach.mission import ROBOT_NOISE

    scen = load_scenario("aisl_lab").without_obstacles()
    runs = {}
    for name, kw in (("sim", {}), ("robot", ROBOT_NOISE)):
        r = run_mission(SimSession(scen, seed=3), scenario=scen, config=MissionConfig(**kw))
        assert r.status == "goal" and r.metrics["goal_error_m"] <= 0.10, (name, r.message)
        runs[name] = r
    assert runs["robot"].metrics["nees_mean"] < runs["sim"].metrics["nees_mean"]
    assert np.median(runs["robot"].est_cov[:, 0, 0]) > np.median(runs["sim"].est_cov[:, 0, 0])


@pytest.mark.parametrize(
    ("field", "bad"),
    [
        ("odo_white_frac", -0.01),
        ("odo_xy_per_step", float("nan")),
        ("odo_lateral_per_m", "0.04"),
        ("camera_bearing_sigma", float("inf")),
        ("laser_sigma", (0.005,)),
        ("laser_sigma", (0.005, -1.0)),
        ("pose_sigma0", (1e-3, 1e-3)),
        ("sigma_wall", 0.0),
    ],
)
def test_bad_noise_settings_name_the_field(field, bad):
    # the message names the group's class for the laser's settings (perception's LaserSettings)
    with pytest.raises(ValueError, match=rf"(MissionConfig|LaserSettings)\.{field}: "):
        MissionConfig(**{field: bad})
