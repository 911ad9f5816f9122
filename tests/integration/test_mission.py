"""The mission loop of paper Fig. 7 in the simulator, through the NAOqi-shaped session.

Targets of the mission issue on fixed seeds (the 20-seed figures are in
benchmarks/bench_mission.py): the closed loop reaches the goal within 0.10 m, the open-loop goal
error is at least 3x the closed-loop one, no collision with obstacles, estimation RMSE <= 0.05 m,
mean NEES inside the 95 % chi-square bounds; every shipped scenario runs to an end; an
unreachable goal ends with a clear report; student functions plug into the running loop.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import chi2

from nao_teach.mission import MissionConfig, MissionSteps, reference_path, run_mission
from nao_teach.naoqi.services import SimSession
from nao_teach.sim.world import load_scenario, scenario_names

pytestmark = pytest.mark.timeout(240)

SEEDS = (0, 1)
ROOT = Path(__file__).resolve().parents[2]


def _run(scenario, seed, **cfg):
    scen = load_scenario(scenario)
    session = SimSession(scen, seed=seed)
    try:
        return run_mission(session, scenario=scen, config=MissionConfig(**cfg), seed=seed)
    finally:
        session.close()


@pytest.fixture(scope="module")
def runs():
    free = load_scenario("aisl_lab").without_obstacles()
    out = {}
    for seed in SEEDS:
        out["closed", seed] = _run(free, seed)
        out["open", seed] = _run(free, seed, controller="open_loop", slam=False, avoidance="none")
        out["vfh", seed] = _run("aisl_lab", seed, avoidance="vfh")
    out["reflex", 0] = _run("aisl_lab", 0, avoidance="reflex")
    return out


# ----------------------------------------------------------------------------- targets


@pytest.mark.parametrize("seed", SEEDS)
def test_closed_loop_reaches_the_goal(runs, seed):
    r = runs["closed", seed]
    assert r.status == "goal", r.message
    m = r.metrics
    assert m["reached_goal"] and m["goal_error_m"] <= 0.10
    assert m["estimation_rmse_m"] <= 0.05
    assert m["collisions"] == 0


@pytest.mark.parametrize("seed", SEEDS)
def test_nees_inside_chi2_bounds(runs, seed):
    r = runs["closed", seed]
    lo, hi = chi2.ppf([0.025, 0.975], df=3)
    assert lo <= r.metrics["nees_mean"] <= hi
    # The landmark map is right too (2 landmarks of aisl_lab, within 3 cm).
    for lid, m in r.landmarks.items():
        assert np.hypot(*(m - r.true_landmarks[lid])) < 0.03


def test_open_loop_error_is_3x_the_closed_loop_one(runs):
    open_err = np.mean([runs["open", s].metrics["goal_error_m"] for s in SEEDS])
    closed_err = np.mean([runs["closed", s].metrics["goal_error_m"] for s in SEEDS])
    assert open_err >= 3 * closed_err, (open_err, closed_err)


@pytest.mark.parametrize("key", [("vfh", 0), ("vfh", 1), ("reflex", 0)])
def test_obstacle_runs_do_not_collide(runs, key):
    r = runs[key]
    assert r.metrics["collisions"] == 0
    assert r.metrics["objects_moved"] == 0
    assert r.avoid_events >= 1  # the obstacle was in the way and avoidance acted
    assert r.status == "goal", r.message
    assert r.metrics["goal_error_m"] <= 0.15


def test_vfh_steps_away_from_an_obstacle_inside_its_enlarged_radius():
    # aisl_lab seed 3: VFH+ brought the robot within 0.23 m (robot radius + safety) of the
    # obstacle, where every direction ahead is blocked; it turned left and right in place for
    # 60 s while the walk's drift carried it into the obstacle (2 collisions, 93 s). Stepping
    # straight away from the nearest point gets it out.
    r = _run("aisl_lab", 3, avoidance="vfh")
    assert r.metrics["collisions"] == 0
    assert r.status == "goal", r.message
    assert r.metrics["duration_s"] < 45.0  # no long dance beside the obstacle


def test_result_arrays_are_consistent(runs):
    r = runs["closed", 0]
    n = len(r.times)
    assert r.est_path.shape == (n, 3) and r.true_path.shape == (n, 3)
    assert r.est_cov.shape == (n, 3, 3) and r.commands.shape == (n, 3)
    assert np.all(np.diff(r.times) > 0)
    assert np.allclose(r.reference, reference_path(load_scenario("aisl_lab")))
    # Commands respect NAO's walk limits.
    assert np.all(np.abs(r.commands) <= np.array([0.1, 0.07, 0.5]) + 1e-9)


# ---------------------------------------------------------------- every scenario, budgets


@pytest.mark.parametrize("name", scenario_names())
def test_mission_runs_to_completion_on_every_shipped_scenario(name):
    """Every shipped world, with its obstacles and VFH+: to the goal, no collision."""
    scen = load_scenario(name)
    r = _run(scen, 0, avoidance="vfh")
    length = float(np.sum(np.hypot(*np.diff(reference_path(scen), axis=0).T)))
    assert r.status == "goal", r.message
    assert r.times[-1] <= 3 * length / 0.1 + 30 + 1.0
    m = r.metrics
    assert m["collisions"] == 0 and m["reached_goal"], m
    assert m["estimation_rmse_m"] <= 0.05
    assert len(r.landmarks) >= len(scen.landmarks) - 1  # (almost) every landmark mapped


def _boxed_goal_scenario():
    """A 4 m x 2 m room whose goal sits inside a closed box: no way in."""
    box = [
        [[2.6, -0.4], [3.4, -0.4]],
        [[3.4, -0.4], [3.4, 0.4]],
        [[3.4, 0.4], [2.6, 0.4]],
        [[2.6, 0.4], [2.6, -0.4]],
    ]
    return load_scenario(
        {
            "name": "unreachable",
            "walls": [
                [[0.0, -1.0], [4.0, -1.0]],
                [[4.0, -1.0], [4.0, 1.0]],
                [[4.0, 1.0], [0.0, 1.0]],
                [[0.0, 1.0], [0.0, -1.0]],
                *box,
            ],
            "landmarks": [{"id": 1, "shape": "circle", "center": [1.5, 0.5], "radius": 0.06}],
            "obstacles": [],
            "robot": {"start": [0.3, 0.0, 0.0]},
            "goal": [3.0, 0.0, 0.0],
        }
    )


#: What run_mission's report says for each way of not arriving (MissionResult.status).
_NOT_ARRIVED = {"timeout": "not reached within the budget", "stuck": "the goal is unreachable"}


def test_unreachable_goal_ends_with_a_clear_report():
    # The loop must stop on its budget (or when boxed in) and say so, never walk for ever.
    scen = _boxed_goal_scenario()
    for avoidance in ("reflex", "vfh"):
        r = _run(scen, 0, avoidance=avoidance, max_time=40.0)
        assert r.status in ("timeout", "stuck"), (avoidance, r.status, r.message)
        assert "unreachable" in r.message or "not reached" in r.message
        assert r.times[-1] <= 41.0
        assert not r.metrics["reached_goal"]
        assert r.metrics["collisions"] == 0


def test_unreachable_goal_with_the_default_budget_ends_and_says_why():
    # No max_time: the default budget (3 x path length / u0 + 30 s) must end the run, and the
    # report must name the reason explicitly, not just any "not reached".
    scen = _boxed_goal_scenario()
    r = _run(scen, 0)
    assert MissionConfig().max_time is None
    assert r.status in _NOT_ARRIVED, (r.status, r.message)
    assert _NOT_ARRIVED[r.status] in r.message, (r.status, r.message)
    length = float(np.sum(np.hypot(*np.diff(reference_path(scen), axis=0).T)))
    assert r.times[-1] <= 3.0 * length / 0.1 + 30.0 + 1.0
    assert not r.metrics["reached_goal"]
    assert r.metrics["collisions"] == 0


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("u0", 0.0),
        ("u0", -0.1),
        ("u0", float("nan")),
        ("goal_tolerance", 0.0),
        ("goal_tolerance", float("inf")),
        ("max_time", float("inf")),
        ("max_time", float("nan")),
        ("period", float("inf")),
        ("period", float("nan")),
        ("period", "0.1"),
    ],
)
def test_non_finite_or_non_positive_setting_names_the_field(field, value):
    # Before: u0=0 divided by zero, u0<0 ran zero steps, max_time=inf overflowed math.ceil.
    with pytest.raises(ValueError, match=rf"MissionConfig\.{field}: .*{value!r}"):
        MissionConfig(**{field: value})


def test_bad_config_is_a_clear_error():
    with pytest.raises(ValueError, match="controller"):
        MissionConfig(controller="fly")
    with pytest.raises(ValueError, match="avoidance"):
        MissionConfig(avoidance="pray")
    with pytest.raises(TypeError, match="predict"):
        MissionSteps(predict=42)


# ------------------------------------------------------------------- student plug-ins


def _load(name):
    path = ROOT / "solutions" / f"{name}.py"
    if not path.exists():
        pytest.skip(f"{path} not there yet")
    spec = importlib.util.spec_from_file_location(f"sol_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_exercise_functions_plug_into_the_loop():
    ex05, ex06, ex07 = _load("ex05_ekf_slam"), _load("ex06_pi"), _load("ex07_avoidance")
    steps = MissionSteps(
        predict=ex05.predict,
        update=ex05.update,
        add_landmark=ex05.add_landmark,
        pi_step=ex06.pi_step,
        avoid=ex07.avoid,
    )
    scen = load_scenario("aisl_lab")
    session = SimSession(scen, seed=0)
    r = run_mission(session, scenario=scen, config=MissionConfig(avoidance="reflex"), steps=steps)
    assert r.status == "goal", r.message
    assert r.metrics["goal_error_m"] <= 0.15 and r.metrics["collisions"] == 0


def test_a_broken_student_step_shows_in_the_result():
    # A PI step that never commands anything: the robot stands still and the budget ends it.
    steps = MissionSteps(pi_step=lambda e, s, kp, Ti, T, eps, u0: (0.0, s + e))
    r = _run_with_steps(steps, max_time=15.0)
    assert r.status == "timeout" and "not reached" in r.message
    assert r.metrics["goal_error_m"] > 2.0


def _run_with_steps(steps, **cfg):
    scen = load_scenario("aisl_lab").without_obstacles()
    session = SimSession(scen, seed=0)
    return run_mission(session, scenario=scen, config=MissionConfig(**cfg), steps=steps)


# ------------------------------------------------------------------- perception pieces


def test_perceive_removes_the_arc_bias_and_takes_r_from_perception():
    from types import SimpleNamespace

    from nao_teach.geometry import ray_cast
    from nao_teach.mission import perceive
    from nao_teach.perception.objects import (
        known_radius_center_cov,
        object_from_points,
        range_bearing_cov,
    )

    angles = (np.arange(44, 726) - 384) * (2 * np.pi / 1024)
    for D, phi in [(0.8, 0.3), (1.5, -0.5), (2.5, 0.0)]:
        c = D * np.array([np.cos(phi), np.sin(phi)])
        r, _ = ray_cast(np.zeros(2), angles, 5.0, None, np.array([[*c, 0.06]]))
        ok = np.isfinite(r)
        pts = np.stack([r[ok] * np.cos(angles[ok]), r[ok] * np.sin(angles[ok])], axis=1)
        centroid_range = float(np.hypot(*pts.mean(axis=0)))
        mark = SimpleNamespace(id=3, bearing=phi, range=D, size_x=0.1)
        (m,) = [m for m in perceive(pts, [mark], lambda i: 0.12).landmarks if m.id == 3]
        assert D - centroid_range > 0.03  # the centroid of the arc lies well in front
        assert abs(m.z[0] - D) < 0.002 and abs(m.z[1] - phi) < 0.002
        # R: the least-squares covariance of the known-radius fit plus the config's floor.
        cfg = MissionConfig()
        s_b = np.maximum(cfg.laser_sigma[0], cfg.laser_sigma[1] * np.hypot(*pts.T))
        c = object_from_points(pts, radius=0.06).center
        ref = range_bearing_cov(c, known_radius_center_cov(pts, c, s_b), cfg.objects)
        np.testing.assert_allclose(m.R, ref, rtol=1e-6)
        assert m.R[0, 0] >= cfg.objects.sigma_r_min**2 and m.R[1, 1] >= cfg.objects.sigma_phi**2


def test_perceive_r_is_consistent_with_the_simulated_urg():
    """Over noisy scans of a round landmark, νᵀR⁻¹ν must average about 2 (2 dof)."""
    from types import SimpleNamespace

    from nao_teach.geometry import ray_cast
    from nao_teach.mission import perceive
    from nao_teach.sim.sensors import LaserConfig

    lc = LaserConfig()
    rng = np.random.default_rng(5)
    angles = (np.arange(44, 726) - 384) * (2 * np.pi / 1024)
    d2 = []
    for D, phi in [(0.8, 0.3), (1.5, -0.5), (2.3, 0.1)]:
        c = D * np.array([np.cos(phi), np.sin(phi)])
        r0, _ = ray_cast(np.zeros(2), angles, 5.0, None, np.array([[*c, 0.06]]))
        ok = np.isfinite(r0)
        mark = SimpleNamespace(id=3, bearing=phi, range=D, size_x=0.1)
        for _ in range(60):
            r = r0[ok] + np.where(r0[ok] < 1, lc.sigma_near, lc.sigma_far_frac * r0[ok]) * (
                rng.standard_normal(ok.sum())
            )
            pts = np.stack([r * np.cos(angles[ok]), r * np.sin(angles[ok])], axis=1)
            (m,) = [m for m in perceive(pts, [mark], lambda i: 0.12).landmarks if m.id == 3]
            nu = m.z - np.array([D, phi])
            d2.append(float(nu @ np.linalg.solve(m.R, nu)))
    n = len(d2)
    # not over-confident (inside the upper χ² bound) and not more than 2x conservative
    assert 1.0 < np.mean(d2) < chi2.ppf(0.995, 2 * n) / n, np.mean(d2)


def test_perceive_labels_landmarks_and_leaves_obstacles():
    from types import SimpleNamespace

    from nao_teach.geometry import ray_cast
    from nao_teach.mission import perceive

    angles = (np.arange(44, 726) - 384) * (2 * np.pi / 1024)
    circles = np.array([[1.0, 0.4, 0.06], [1.2, -0.3, 0.12]])  # a landmark and an obstacle
    wall = np.array([[[2.0, -2.0], [2.0, 2.0]]])
    r, _ = ray_cast(np.zeros(2), angles, 4.0, wall, circles)
    ok = np.isfinite(r)
    pts = np.stack([r[ok] * np.cos(angles[ok]), r[ok] * np.sin(angles[ok])], axis=1)
    mark = SimpleNamespace(id=7, bearing=float(np.arctan2(0.4, 1.0)) + 0.01, range=1.1, size_x=0.1)
    per = perceive(pts, [mark], lambda i: 0.12)
    labelled = [m for m in per.landmarks if m.id == 7]
    assert len(labelled) == 1
    assert labelled[0].z[0] == pytest.approx(np.hypot(1.0, 0.4), abs=0.005)
    assert labelled[0].z[1] == pytest.approx(np.arctan2(0.4, 1.0), abs=0.005)
    # The obstacle is an obstacle; the wall (a long segment) is neither.
    assert len(per.obstacles) == 1
    assert np.hypot(*(per.obstacles[0] - [1.2, -0.3])) < 0.03


def test_odometry_calibration_learns_a_systematic_walk_error():
    from nao_teach.mission import OdometryCalibration

    cal = OdometryCalibration(prior_m=0.3)
    true_bias = np.array([-0.05, 0.02, 0.12])  # per metre: short strides, creep left, curve
    for _ in range(300):  # 3 m in 1 cm steps...
        raw = np.array([0.01, 0.0, 0.0])
        cal.learn(raw, raw + true_bias * 0.01)
    for _ in range(60):  # ...and 3 rad of turning in place, 10 % more than odometry says
        raw = np.array([0.0, 0.0, 0.05])
        cal.learn(raw, raw + np.array([0.0, 0.0, 0.1 * 0.05]))
    b = cal.bias
    assert b[:3] == pytest.approx(true_bias, rel=0.15)
    assert b[3] == pytest.approx(0.1, rel=0.3)
    corrected = cal.correct(np.array([0.01, 0.0, 0.0]))
    assert corrected[2] == pytest.approx(0.12 * 0.01, rel=0.15)
    off = OdometryCalibration(prior_m=None)
    off.learn(np.array([0.01, 0, 0]), np.array([0.02, 0, 0]))
    assert np.array_equal(off.correct(np.array([0.01, 0.0, 0.0])), [0.01, 0.0, 0.0])


def test_wall_directions_and_the_heading_update():
    from nao_teach.mission import MissionConfig, MissionSLAM, MissionSteps, wall_directions

    rng = np.random.default_rng(0)
    t = np.linspace(-0.6, 0.6, 120)
    # A wall 1 m ahead, seen from a robot turned by +0.1 rad: in R it runs at -0.1 + π/2.
    a = np.pi / 2 - 0.1
    pts = np.stack([1.0 + t * np.cos(a), t * np.sin(a)], axis=1) + rng.normal(0, 0.003, (120, 2))
    w = wall_directions(pts, [np.arange(120)])
    assert w.shape == (1, 3)
    assert w[0, 0] == pytest.approx((a + np.pi / 2) % np.pi - np.pi / 2, abs=0.01)
    assert w[0, 1] == pytest.approx(1.2, abs=0.05)
    # σ of the direction: the noise across the wall (0.003 m) over sqrt(Σ t²), to 20 %
    assert w[0, 2] == pytest.approx(0.003 / np.sqrt(np.sum(t**2)), rel=0.2)
    corner = np.concatenate([pts[:60], pts[59] + np.stack([t[:60] + 0.6, 0 * t[:60]], axis=1)])
    assert len(wall_directions(corner, [np.arange(120)])) == 0  # a corner is not a wall
    # The heading update: estimate θ = 0 with σ 0.1, the wall says θ = 0.1 (walls at 0, π/2).
    slam = MissionSLAM(np.zeros(3), np.diag([1e-4, 1e-4, 1e-2]), MissionSteps(), MissionConfig())
    assert slam.observe_wall(float(w[0, 0]), np.array([0.0, np.pi / 2]), 0.01)
    assert slam.x[2] == pytest.approx(0.1, abs=0.015)
    assert slam.P[2, 2] < 2e-4
    # A wall matched to no known direction within the gate is rejected, state untouched.
    x0 = slam.x.copy()
    assert not slam.observe_wall(0.6, np.array([0.0]), 0.001)
    assert np.array_equal(slam.x, x0)


def test_record_scans_gives_one_scan_per_recorded_pose():
    scen = load_scenario("aisl_lab").without_obstacles()
    session = SimSession(scen, seed=0)
    try:
        r = run_mission(
            session, scenario=scen, config=MissionConfig(max_steps=30), record_scans=True
        )
    finally:
        session.close()
    scans = r.metrics["scans"]
    assert len(scans) == len(r.est_path)
    assert all(s.ndim == 2 and s.shape[1] == 2 for s in scans)
    assert sum(len(s) for s in scans) > 100  # the walls are in view
    # Laser points in R: the walls of the room are within the laser's 4 m.
    assert max(float(np.hypot(*s.T).max()) for s in scans if len(s)) <= 4.0 + 1e-6


def test_a_box_taken_for_a_circle_gets_a_looser_range_variance():
    from types import SimpleNamespace

    from nao_teach.geometry import ray_cast
    from nao_teach.mission import perceive

    angles = (np.arange(44, 726) - 384) * (2 * np.pi / 1024)
    box = np.array([[[0.93, -0.07], [0.93, 0.07]], [[0.93, 0.07], [1.07, 0.07]]])
    box = np.concatenate([box, np.array([[[0.93, -0.07], [1.07, -0.07]]])])
    mark = SimpleNamespace(id=1, bearing=0.0, range=1.0, size_x=0.14)
    variances = []
    for walls, circles in [(None, np.array([[1.0, 0.0, 0.07]])), (box, None)]:
        r, _ = ray_cast(np.zeros(2), angles, 4.0, walls, circles)
        ok = np.isfinite(r)
        pts = np.stack([r[ok] * np.cos(angles[ok]), r[ok] * np.sin(angles[ok])], axis=1)
        (m,) = [m for m in perceive(pts, [mark], lambda i: 0.14).landmarks if m.id == 1]
        variances.append(m.R[0, 0])
    assert variances[1] > 1.5 * variances[0]
    off = perceive(pts, [mark], lambda i: 0.14, MissionConfig(shape_residual_in_r=False))
    assert [m for m in off.landmarks if m.id == 1][0].R[0, 0] < variances[1]


# ------------------------------------------------------------- one filter, one session path


def test_ekfslam_and_the_ex05_functions_drive_the_same_mission():
    """The package's EKFSLAM (default) and MissionSLAM over ex05's functions: the same run."""
    free = load_scenario("aisl_lab").without_obstacles()
    a, b = (_run(free, 0, max_steps=150, ekfslam=ek) for ek in (True, False))
    assert a.updates == b.updates > 100 and a.rejected == b.rejected
    assert np.abs(a.est_path - b.est_path).max() < 1e-4
    assert np.abs(a.true_path - b.true_path).max() < 1e-4
    assert sorted(a.landmarks) == sorted(b.landmarks)
    for lid in a.landmarks:
        assert np.allclose(a.landmarks[lid], b.landmarks[lid], atol=1e-4)
        assert np.allclose(a.landmark_covs[lid], b.landmark_covs[lid], rtol=1e-3, atol=1e-12)
    assert np.allclose(a.walk_bias, b.walk_bias, atol=1e-4)


class _OnlyNAOqi:
    """A session that answers only the NAOqi-shaped calls (no ``backend`` to reach into)."""

    def __init__(self, session):
        self._s = session

    def service(self, name):
        return self._s.service(name)

    def services(self):
        return self._s.services()

    def sleep(self, dt):
        return self._s.sleep(dt)

    def time(self):
        return self._s.time()


def test_the_mission_needs_only_the_naoqi_session_calls():
    session = SimSession(load_scenario("aisl_lab"), seed=0)
    r = run_mission(_OnlyNAOqi(session), config=MissionConfig(max_steps=20))
    assert r.scenario == "aisl_lab" and len(r.est_path) == 21
    assert r.true_path is not None  # the truth through the NaoTeachSim service
