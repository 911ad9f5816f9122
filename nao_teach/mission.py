"""The navigation loop of paper Fig. 7, over any NAOqi session (``sim://`` or ``tcp://``).

Every control period ``T`` (0.1 s, the laser's rate)::

    camera: which objects are landmarks?  (LandmarkDetected → id, bearing)
    laser:  read the scan, cut it into objects, k-means (paper eqs. 7–8) → object centres
    match:  camera bearings ↔ laser objects → landmark measurements z = [r, φ];
            the rest are obstacles (or landmarks tracked by nearest neighbour)
    EKF-SLAM: predict with the odometry increment, update with each landmark (eqs. 1–6)
    controller: the paper's PI law on the errors between the reference path and the estimate
    avoidance: an obstacle in the way → the sonar reflex (stop and turn, §3.3) or VFH+
    move; stop at the goal (or after the last landmark) — or with a clear report when the
    time/step budget runs out or the robot is boxed in, never an endless walk.

Beyond the paper, both switchable in :class:`MissionConfig`: the walk's systematic errors
(stride scale, sideways creep, heading drift, turn scale) are states of the filter
(``walk_bias_states``, :func:`walk_bias_jacobian`), and straight walls of known direction update
the heading (with one landmark in view the heading is not observable, and a NAO's walk curves).
Without the walls the office scenario's map drifts by tens of centimetres; with both the
targets hold there too, the NEES inside its χ² bounds (``benchmarks/bench_mission.py``). The
noise models are the simulator's, measured (``tests/integration/test_mission_noise.py``); on a
real NAO start from :data:`ROBOT_NOISE`.

The robot is driven only through :class:`nao_teach.robot.Robot` over the session, so the same
code runs on the simulator and on a real NAO; the true pose is read from ``NaoTeachSim`` only
when the session is a simulation, and only for the metrics.

Each step is pluggable (:class:`MissionSteps`), with the exercises' signatures, so a student's
function drops into the running loop::

    from exercises import ex05_ekf_slam as ex05, ex06_pi as ex06, ex07_avoidance as ex07
    steps = MissionSteps(predict=ex05.predict, update=ex05.update,
                         add_landmark=ex05.add_landmark, pi_step=ex06.pi_step, avoid=ex07.avoid)
    result = run_mission(nao_teach.connect("sim://aisl_lab", seed=1), steps=steps)
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from nao_teach.checks import is_finite_real
from nao_teach.control.avoidance import (
    AvoidanceConfig,
    StopAndTurn,
    avoid,
    side_ranges,
    side_veto,
)
from nao_teach.control.pi import PathFollower, PathFollowerConfig, path_errors
from nao_teach.control.planner import VFHConfig, VFHPlanner
from nao_teach.estimation import ekf_slam
from nao_teach.geometry import between, compose, from_range_bearing, wrap_angle
from nao_teach.perception.objects import ObjectConfig

__all__ = [
    "MissionConfig",
    "MissionSteps",
    "MissionResult",
    "Measurement",
    "Perception",
    "perceive",
    "known_radius_measurement",
    "odometry_noise",
    "walk_bias_jacobian",
    "walk_bias_prior",
    "reference_path",
    "run_mission",
    "fast_mode",
    "OdometryCalibration",
    "PAPER_LASER",
    "ROBOT_NOISE",
    "wall_directions",
]

Array = np.ndarray
_URG_STEP = 2 * math.pi / 1024  # URG-04LX angular step [rad]


#: ALLaser settings of paper Table 3: ``MissionConfig(**PAPER_LASER)``.
PAPER_LASER = {"laser_range_mm": (20, 1500), "laser_angle": (-math.pi / 2, math.pi / 2)}

#: Noise settings for a real NAO: ``MissionConfig(**ROBOT_NOISE)``. The defaults are measured
#: on the simulator, whose URG errs independently beam by beam and whose walls are straight; a
#: real URG-04LX also errs by surface (colour, incidence), the same way on all beams of one
#: object, and a real wall is not a line. So: the URG spec as R's floor (±10 mm / 1 % and a beam
#: step as 1σ), a wall heading good to 10 mrad, and the walk model's slip as specified.
ROBOT_NOISE = {
    "objects": ObjectConfig(),
    "sigma_wall": 0.01,
    "odo_xy_per_step": 0.0025,
    "odo_theta_per_step": 0.0032,
}


def fast_mode() -> bool:
    """True when ``NAO_TEACH_FAST=1`` (notebooks): shorter budgets, fewer extras."""
    return os.environ.get("NAO_TEACH_FAST", "") not in ("", "0", "false", "False")


# ------------------------------------------------------------------------------ settings


def _finite_positive(v) -> bool:
    """True if ``v`` is a finite real number > 0 (False for NaN, inf, non-numbers)."""
    try:
        return bool(math.isfinite(v) and v > 0)
    except TypeError:
        return False


@dataclass(frozen=True)
class MissionConfig:
    """Settings of one mission.

    Attributes
    ----------
    period : control period T [s] (the laser's 10 Hz)
    controller : ``"pi"`` (closed loop on the estimate) or ``"open_loop"`` (the paper's
        constant input U0 along each leg, timed, no feedback: Figs. 2 and 9)
    slam : run EKF-SLAM; False keeps only the odometry prediction (dead reckoning)
    avoidance : ``"reflex"`` (sonar stop-and-turn, the paper), ``"vfh"`` (laser VFH+) or
        ``"none"``
    u0 : the paper's constant input, the nominal forward speed [m/s]
    goal_tolerance : arrival when the *estimate* is this near the goal [m]
    max_time : budget of simulated time [s]; None: ``3 × path length / u0 + 30``
    max_steps : budget of control periods; None: from ``max_time``
    stop_at_last_landmark : end once every landmark in ``landmark_ids`` has been mapped and
        the last one has left the view (paper Fig. 7's "last landmark?")
    landmark_ids : ids the mission expects (default: the scenario's)
    laser_range_mm, laser_angle : ALLaser settings; default the URG-04LX's rated 4 m over
        ±120°. Paper Table 3's 20–1500 mm over ±90° (:data:`PAPER_LASER`) also runs, but in
        aisl_lab the second landmark is then first ranged only after the pose has drifted,
        and the map inherits that drift
    objects : perception's object settings. A landmark's R is the least-squares covariance
        of its known-radius centre fit (:func:`known_radius_measurement`) plus this config's
        noise floor: by default 1 mm, 0.1 % and 0.5 mrad, what is left after the fit in the
        simulator, whose URG errors are independent from beam to beam. A real URG-04LX errs
        by surface (colour, incidence) too, the same way on all the beams of one object: on
        a robot use the spec as the floor, ``ObjectConfig()`` (±10 mm / 1 %, one beam step):
        ``MissionConfig(**ROBOT_NOISE)``
    laser_sigma : the beams' range noise std ``(σ_min [m], σ_rel)``: ``max(σ_min, σ_rel r)``,
        the URG-04LX's ±10 mm / ±1 % read as ±2σ (the simulator's ``LaserConfig``)
    max_object_size : laser segments longer than this [m] are walls, not objects
    shape_residual_in_r : add the residual of the points about the landmark's assumed circle,
        beyond the beams' noise, to R as a position variance (a box taken for a circle is
        biased by about as much, the same way in every scan; see
        :func:`known_radius_measurement`)
    camera_bearing_sigma : bearing noise of camera-only measurements [rad]
    camera_range_frac : camera-only range noise as a fraction of the range (no laser head)
    odo_* : odometry noise model (Q), see :func:`odometry_noise`; the defaults are the
        simulator's walking errors (``WalkErrorModel``): stride scale 5 % (sideways creep
        4 %/m, odometry 1 %), turn scale 5 %, heading drift 0.12 rad/m; the slip per 0.1 s
        period as measured on the simulated walk, 2.2 mm and 2.9 mrad (the model's
        0.008 m/√s and 0.01 rad/√s give 2.5 mm and 3.2 mrad at the velocity, and the
        physics' drive constraint smooths a little of it away; ``tests/integration/
        test_mission_noise.py`` measures it)
    pose_sigma0 : initial pose standard deviations [m, m, rad]
    gate_prob : χ² gate of landmark updates (2 dof)
    confirm_sightings : camera + laser sightings (mutually within ``confirm_distance``) before
        a landmark enters the map, so one bad sighting cannot poison it
    track_unlabelled : also update with laser objects the camera did not label, when they fall
        unambiguously in the gate of a mapped landmark (the laser sees 180°, the camera 61°)
    walk_bias_states : beyond the paper (on by default): the walk's systematic errors are
        constant for one robot, so they are estimated as states of the filter (an augmented
        EKF, :func:`walk_bias_jacobian`) with 1σ priors ``odo_frac_xy`` (stride scale),
        ``odo_lateral_per_m`` (sideways creep), ``odo_theta_per_m`` (heading drift) and
        ``odo_frac_theta`` (turn scale); Q keeps only the white part
        (``odometry_noise(..., bias_states=True)``). Treated as white noise instead, a
        constant drift accumulates linearly with the distance while its variance grows only
        linearly too, and the filter turns over-confident
    odo_lateral_per_m : prior 1σ of the sideways creep per metre walked [m/m]
    odo_white_frac : relative white noise of an odometry increment with ``walk_bias_states``
    calibrate_odometry, calibration_prior_m : without ``walk_bias_states``: learn the walk's
        systematic error per metre while two landmarks fix the pose
        (:class:`OdometryCalibration`, a regression outside the filter)
    wall_heading, wall_directions, sigma_wall : beyond the paper: the direction of a straight
        wall seen by the laser updates the heading, given the room's wall directions (mod π;
        default: those of the scenario's walls). With a single landmark in view the heading is
        not observable and the walk's systematic curve drives the estimate off; a wall of known
        direction pins it. ``sigma_wall`` [rad] is that measurement's noise (measured on
        the simulator: 1.95 mrad rms, white, unbiased)
    vfh_way_halfwidth, vfh_hold_steps, vfh_lookahead : VFH mode takes over when a sector
        within ±``vfh_way_halfwidth`` [rad] of the follower's way is blocked, keeps it for
        ``vfh_hold_steps`` periods after, and aims at the path ``vfh_lookahead`` [m] ahead
    follower, reflex, vfh : settings of the PI path follower, the reflex and VFH+
    """

    period: float = 0.1
    controller: str = "pi"
    slam: bool = True
    avoidance: str = "reflex"
    u0: float = 0.1
    goal_tolerance: float = 0.03
    max_time: float | None = None
    max_steps: int | None = None
    stop_at_last_landmark: bool = False
    landmark_ids: tuple[int, ...] | None = None
    laser_range_mm: tuple[int, int] = (20, 4000)
    laser_angle: tuple[float, float] = (-2.09, 2.09)
    objects: ObjectConfig = ObjectConfig(sigma_r_min=0.001, sigma_r_rel=0.001, sigma_phi=0.0005)
    max_object_size: float = 0.6
    shape_residual_in_r: bool = True
    laser_sigma: tuple[float, float] = (0.005, 0.005)
    camera_bearing_sigma: float = 0.01
    camera_range_frac: float = 0.05
    odo_frac_xy: float = 0.05
    odo_frac_theta: float = 0.05
    odo_theta_per_m: float = 0.12
    odo_xy_per_step: float = 0.0022
    odo_theta_per_step: float = 0.0029
    pose_sigma0: tuple[float, float, float] = (1e-3, 1e-3, 1e-3)
    gate_prob: float = 0.999
    confirm_sightings: int = 2
    confirm_distance: float = 0.1
    track_unlabelled: bool = True
    walk_bias_states: bool = True
    odo_lateral_per_m: float = 0.04
    odo_white_frac: float = 0.01
    calibrate_odometry: bool = True
    wall_heading: bool = True
    wall_directions: tuple[float, ...] | None = None
    sigma_wall: float = 0.002
    calibration_prior_m: float = 0.3
    vfh_way_halfwidth: float = 0.15
    vfh_hold_steps: int = 15
    vfh_lookahead: float = 0.6
    follower: PathFollowerConfig = PathFollowerConfig()
    reflex: AvoidanceConfig = AvoidanceConfig()
    vfh: VFHConfig = VFHConfig()

    def __post_init__(self) -> None:
        if self.controller not in ("pi", "open_loop"):
            raise ValueError(
                f"MissionConfig.controller: 'pi' or 'open_loop', got {self.controller!r}"
            )
        if self.avoidance not in ("reflex", "vfh", "none"):
            raise ValueError(
                f"MissionConfig.avoidance: 'reflex', 'vfh' or 'none', got {self.avoidance!r}"
            )
        # Finite and > 0: u0 = 0 divided by zero in the default budget, a negative u0 gave a
        # zero-step run, and an infinite max_time overflowed math.ceil.
        for name, unit in (("period", " s"), ("u0", " m/s"), ("goal_tolerance", " m")):
            v = getattr(self, name)
            if not _finite_positive(v):
                raise ValueError(f"MissionConfig.{name}: must be finite and > 0{unit}, got {v!r}")
        if self.max_time is not None and not _finite_positive(self.max_time):
            raise ValueError(
                f"MissionConfig.max_time: must be finite and > 0 s (or None), got {self.max_time!r}"
            )
        if self.max_steps is not None and not self.max_steps > 0:
            raise ValueError(f"MissionConfig.max_steps: must be > 0, got {self.max_steps}")
        # Noise levels: a NaN or a negative one would give a silently broken filter.
        noise = [n for n in self.__dataclass_fields__ if n.startswith("odo_")]
        noise += ["camera_bearing_sigma", "camera_range_frac"]
        for name in noise:
            v = getattr(self, name)
            if not (is_finite_real(v) and v >= 0):
                raise ValueError(f"MissionConfig.{name}: must be a finite number >= 0, got {v!r}")
        for name, n in (("laser_sigma", 2), ("pose_sigma0", 3)):
            v = getattr(self, name)
            ok = len(v) == n if isinstance(v, tuple | list) else False
            if not (ok and all(is_finite_real(a) and a >= 0 for a in v)):
                raise ValueError(
                    f"MissionConfig.{name}: must be {n} finite numbers >= 0, got {v!r}"
                )
        if not _finite_positive(self.sigma_wall):
            raise ValueError(
                f"MissionConfig.sigma_wall: must be finite and > 0 rad, got {self.sigma_wall!r}"
            )


@dataclass(frozen=True)
class Measurement:
    """A landmark measurement in R: ``id`` (None: not labelled by the camera), ``z = [r, φ]``
    [m, rad] and its covariance ``R`` (2, 2).

    ``points`` (n, 2) [m, R], optional: the laser points of an unlabelled object. Its centre
    is a free circle fit (or the centroid), which noise biases toward the robot; once the
    tracker has matched it to a mapped landmark it refits them with that landmark's known
    radius (:func:`known_radius_measurement`).
    """

    id: int | None
    z: Array
    R: Array
    points: Array | None = None


@dataclass(frozen=True)
class Perception:
    """What one period's perception gives: landmark measurements and obstacle centres in R
    ``(K, 2)`` [m] with their radii ``(K,)`` [m]; ``points`` the laser points used (N, 2)."""

    landmarks: list[Measurement]
    obstacles: Array
    obstacle_radii: Array
    points: Array
    #: directions (mod π) of straight wall pieces in R [rad] with their lengths [m], (K, 2)
    walls: Array = field(default_factory=lambda: np.zeros((0, 2)))


def _default_predict(x, P, delta_R, Q):
    return ekf_slam.predict_odometry(x, P, delta_R, Q)


def _default_update(x, P, z, j, R):
    return ekf_slam.update(x, P, z, j, R)


def _default_add_landmark(x, P, z, R):
    return ekf_slam.add_landmark(x, P, z, R)


@dataclass(frozen=True)
class MissionSteps:
    """The pluggable steps of the loop, with the exercises' signatures.

    ``perceive(points_R (N,2), marks, mark_size) -> Perception`` (see :func:`perceive`);
    ``predict(x, P, delta_R, Q) -> (x, P)`` (ex05); ``update(x, P, z, j, R) -> (x, P)`` or
    ``(x, P, nis)`` (ex05); ``add_landmark(x, P, z, R) -> (x, P)`` (ex05);
    ``pi_step(e, integral, kp, Ti, T, eps, u0) -> (u, integral)`` (ex06) or None for the
    package's law with anti-windup; ``avoid(left, right, security) -> (vx, vtheta)`` (ex07).
    """

    perceive: Callable = field(default=None)  # type: ignore[assignment]
    predict: Callable = _default_predict
    update: Callable = _default_update
    add_landmark: Callable = _default_add_landmark
    pi_step: Callable | None = None
    avoid: Callable = avoid

    def __post_init__(self) -> None:
        if self.perceive is None:
            object.__setattr__(self, "perceive", perceive)
        for name in ("perceive", "predict", "update", "add_landmark", "avoid"):
            if not callable(getattr(self, name)):
                raise TypeError(
                    f"MissionSteps.{name}: must be callable, got {getattr(self, name)!r}"
                )


@dataclass
class MissionResult:
    """Everything one mission recorded (arrays are per control period, W frame).

    ``status``: ``"goal"`` (reached, on the estimate), ``"last_landmark"``, ``"timeout"``
    (budget spent), ``"stuck"`` (avoidance boxed in) or ``"error"``; ``message`` says what
    happened in one line a person can act on. ``true_path`` is None off the simulator.
    """

    status: str
    message: str
    scenario: str
    seed: int | None
    config: MissionConfig
    times: Array
    est_path: Array
    est_cov: Array
    odo_path: Array
    true_path: Array | None
    reference: Array
    commands: Array
    landmarks: dict[int, Array]
    landmark_covs: dict[int, Array]
    true_landmarks: dict[int, Array]
    obstacle_hits: int = 0
    collisions: int = 0
    objects_moved: int = 0
    avoid_events: int = 0
    updates: int = 0
    rejected: int = 0
    nis: list = field(default_factory=list)
    nees: Array | None = None
    min_clearance: float = float("inf")
    metrics: dict = field(default_factory=dict)
    #: the estimated walk biases at the end (``MissionConfig.walk_bias_states``,
    #: :data:`WALK_BIAS_NAMES`) and their covariance (4, 4), or None
    walk_bias: Array | None = None
    walk_bias_cov: Array | None = None

    @property
    def reached_goal(self) -> bool:
        return bool(self.metrics.get("reached_goal", False))


# ------------------------------------------------------------------------------ pieces


def reference_path(scenario) -> Array:
    """The reference polyline (K, 2) in W: start, then ``waypoints`` when given, else the goal.

    A last waypoint equal to the goal is not repeated; the goal always ends the path.
    """
    start = np.asarray(scenario.start, dtype=float)[:2]
    goal = np.asarray(scenario.goal, dtype=float)[:2]
    pts = [start]
    wps = getattr(scenario, "waypoints", None)
    if wps is not None:
        for w in np.asarray(wps, dtype=float).reshape(-1, 2):
            if np.hypot(*(w - pts[-1])) > 1e-6:
                pts.append(w)
    if np.hypot(*(goal - pts[-1])) > 1e-6:
        pts.append(goal)
    if len(pts) < 2:
        raise ValueError(f"scenario {scenario.name}: the goal is the start, nothing to do")
    return np.array(pts)


def odometry_noise(delta_R, config: MissionConfig, *, bias_states: bool = False) -> Array:
    """Process noise Q (3, 3) of one odometry increment ``delta_R = [dx, dy, dθ]`` in R (eq. 2).

    The error sources of a NAO's walk (those of ``nao_teach.sim.nao.WalkErrorModel``), each
    independent, so their variances add: per metre walked ``d``, the stride-scale and sideways
    creep errors (``odo_frac_xy``) and the heading drift (``odo_theta_per_m``); per radian
    turned, the turn-rate error (``odo_frac_theta``); and, per control period while walking,
    the random slip of the feet (``odo_xy_per_step``, ``odo_theta_per_step``: a slip density
    times √T)::

        σ_xy² = (frac_xy · d)² + xy_per_step²
        σ_θ²  = (frac_θ · dθ)² + (θ_per_m · d)² + θ_per_step²

    The systematic parts are constant for one robot; a plain EKF can only treat them as
    white noise per increment. With ``bias_states=True`` they are states of the filter
    instead (:func:`walk_bias_jacobian`), and Q is the white part alone: the slip plus the
    odometry's own relative noise ``odo_white_frac`` on each component. Standing still, Q is
    zero (the feet do not slip).
    """
    d = float(np.hypot(delta_R[0], delta_R[1]))
    dth = abs(float(delta_R[2]))
    c = config
    moving = d > 1e-6 or dth > 1e-6
    frac_xy, frac_th, th_per_m = (
        (c.odo_white_frac, c.odo_white_frac, 0.0)
        if bias_states
        else (c.odo_frac_xy, c.odo_frac_theta, c.odo_theta_per_m)
    )
    var_xy = (frac_xy * d) ** 2 + (c.odo_xy_per_step**2 if moving else 0.0)
    var_th = (
        (frac_th * dth) ** 2 + (th_per_m * d) ** 2 + (c.odo_theta_per_step**2 if moving else 0.0)
    )
    return np.diag([var_xy, var_xy, var_th]) + 1e-12 * np.eye(3)


#: the walk-bias states: stride scale [-], sideways creep [m/m], heading drift [rad/m], turn
#: scale [-]; in the state right after the pose, as two pseudo-landmark slots (index 0 and 1),
#: so every landmark function that takes a ``3 + 2L`` state handles them unchanged.
WALK_BIAS_NAMES = ("stride_scale", "lateral_per_m", "heading_per_m", "turn_scale")


def walk_bias_prior(config: MissionConfig) -> Array:
    """1σ priors (4,) of the walk-bias states (:data:`WALK_BIAS_NAMES`)."""
    c = config
    return np.array([c.odo_frac_xy, c.odo_lateral_per_m, c.odo_theta_per_m, c.odo_frac_theta])


def walk_bias_jacobian(delta_R) -> Array:
    """``B = ∂δ_true/∂b`` (3, 4): how the walk biases ``b`` change an increment in R.

    A NAO's true increment is the odometry's ``δ = [dx, dy, dθ]`` with each stride scaled,
    a creep sideways and a drift in heading per metre walked ``d = ‖(dx, dy)‖``, and each turn
    scaled (the error sources of ``nao_teach.sim.nao.WalkErrorModel``)::

        δ_true ≈ δ + B b,  B = [[dx, 0, 0, 0 ], [dy, d, 0, 0 ], [0, 0, d, dθ]]

    to first order. The pose after the step, ``X ⊕ (δ + B b)``, then depends on ``b`` through
    ``F_u B`` (eq. 2's input Jacobian times B).
    """
    dx, dy, dth = (float(v) for v in np.asarray(delta_R, dtype=float)[:3])
    d = math.hypot(dx, dy)
    return np.array([[dx, 0.0, 0.0, 0.0], [dy, d, 0.0, 0.0], [0.0, 0.0, d, dth]])


def _detections(marks) -> list:
    """Camera marks (:meth:`nao_teach.robot.Robot.landmarks`) → perception ``Detection``s."""
    from nao_teach.perception.vision import Detection

    out = []
    for m in marks:
        rng = getattr(m, "range", None)
        rng = float(rng) if rng is not None and np.isfinite(rng) and rng > 0 else None
        out.append(Detection(int(m.id), float(m.bearing), float(getattr(m, "size_x", 0.0)), rng))
    return out


def perceive(
    points_R, marks, mark_size: Callable[[int], float], config: MissionConfig | None = None
):
    """Camera + laser → landmark measurements and obstacles (the decision of paper Fig. 7).

    A thin adapter over :mod:`nao_teach.perception` (the course's own steps, exercises 02–03):
    the points become a :class:`~nao_teach.perception.scan.Scan`, which
    :func:`~nao_teach.perception.fusion.scan_objects` cuts at breakpoints and groups by k-means
    (eqs. 7–8, k from the camera's count per segment) into objects with their centre and
    covariance (:func:`~nao_teach.perception.objects.object_from_points`), and
    :func:`~nao_teach.perception.fusion.fuse` matches to the camera marks by bearing; a matched
    object's centre is refitted with the mark's known radius (no arc-centroid bias).

    Parameters
    ----------
    points_R : (N, 2) laser points in R [m] (after ALLaser's filters)
    marks : camera marks of this period (objects with ``id``, ``bearing`` [rad], ``range`` [m],
        ``size_x`` [rad]), e.g. :meth:`nao_teach.robot.Robot.landmarks`; may be empty
    mark_size : ``mark_size(id) -> diameter`` [m]
    config : MissionConfig (``objects``: the noise floor of R; ``camera_range_frac``)

    Returns
    -------
    Perception
        ``landmarks``: one measurement per labelled landmark, with R the perception's
        covariance of the object centre (point scatter / n plus the URG noise floor); with no
        laser at all, camera-only ones (range from the mark's size). Objects cut by the edge of
        the opening angle (their centre is biased) are dropped. Objects no mark labelled are
        ``obstacles`` and also ``id=None`` measurements (for nearest-neighbour tracking).
        ``walls``: straight wall pieces (:func:`wall_directions`, beyond the paper).
    """
    from nao_teach.perception.fusion import PerceptionConfig, fuse, scan_objects
    from nao_teach.perception.scan import Scan, segment

    cfg = config or MissionConfig()
    P = np.asarray(points_R, dtype=float).reshape(-1, 2)
    dets = _detections(marks)
    out: list[Measurement] = []
    obs, radii = [], []
    walls = np.zeros((0, 2))
    if len(P):
        ranges = np.hypot(P[:, 0], P[:, 1])
        angles = np.arctan2(P[:, 1], P[:, 0])
        order = np.argsort(angles, kind="stable")
        scan = Scan(P[order], ranges[order], angles[order])
        pcfg = PerceptionConfig(
            max_object_size=cfg.max_object_size,
            objects=cfg.objects,
        )  # no landmark radii for fuse: known_radius_measurement refits each match once
        walls = wall_directions(scan.points, segment(scan, pcfg.segment))
        objs = scan_objects(scan, [d.bearing for d in dets] if dets else None, pcfg)
        # Objects at the edge of the opening angle are cut by it: their centre is biased.
        lo = max(float(cfg.laser_angle[0]), -2.09) + 3 * _URG_STEP
        hi = min(float(cfg.laser_angle[1]), 2.09) - 3 * _URG_STEP

        def inside(o) -> bool:
            a = np.arctan2(o.points[:, 1], o.points[:, 0])
            return bool(a.min() > lo and a.max() < hi)

        candidates = [o for o in objs if inside(o)]
        meas, rest = fuse(dets, candidates, pcfg.fusion, cfg.objects)
        for m in meas:  # m carries its object's bearing exactly
            o = min(candidates, key=lambda o: abs(float(wrap_angle(o.bearing - m.bearing))))
            z, R = known_radius_measurement(o.points, 0.5 * float(mark_size(m.id)), cfg)
            out.append(Measurement(int(m.id), z, R))
        for o in rest:
            obs.append(o.center)
            radii.append(o.radius if o.radius is not None else 0.5 * _extent(o.points))
            out.append(Measurement(None, np.array([o.range, o.bearing]), o.cov, o.points))
    else:
        for d in dets:  # no laser: the camera's range from the mark's size
            if d.range is None:
                continue
            s_r = cfg.camera_range_frac * d.range
            R_cam = np.diag([s_r**2, cfg.camera_bearing_sigma**2])
            out.append(Measurement(d.id, np.array([d.range, d.bearing]), R_cam))
    return Perception(
        landmarks=out,
        obstacles=np.array(obs).reshape(-1, 2),
        obstacle_radii=np.array(radii),
        points=P,
        walls=walls,
    )


def known_radius_measurement(
    points: Array, radius: float, config: MissionConfig | None = None
) -> tuple[Array, Array]:
    """A landmark's ``z = [r, φ]`` (2,) and ``R`` (2, 2) from its laser points (n, 2) in R.

    The centre is fitted with the landmark's known ``radius`` [m]
    (:func:`~nao_teach.perception.objects.fit_circle_known_radius`: neither the arc-centroid
    bias nor a free fit's noise bias, which pulls the centre toward the robot), and ``R`` is
    that fit's least-squares covariance from the beams' range noise ``σ_b`` (``laser_sigma``;
    :func:`~nao_teach.perception.objects.known_radius_center_cov`), propagated to
    range–bearing, plus the noise floor of ``config.objects``.

    With ``shape_residual_in_r``, a landmark that is not the assumed circle (a box) leaves
    residuals about the fitted circle beyond the beams' own noise ``σ_b`` (``laser_sigma``):
    ``e² = max(0, rms² − σ_b² (n − 2)/n)``. Its centre is then off by up to about twice that
    (measured on the office's two boxes: 1–1.8 e), in the same direction scan after scan, so
    ``(2e)²`` enters ``R`` as a position variance: on range, and over r² on bearing. A circle
    adds about nothing.
    """
    from nao_teach.perception.objects import (
        fit_circle_known_radius,
        known_radius_center_cov,
        range_bearing_cov,
    )

    cfg = config or MissionConfig()
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    c, rms = fit_circle_known_radius(p, radius)
    r = float(np.hypot(*c))
    z = np.array([r, math.atan2(c[1], c[0])])
    ranges = np.hypot(p[:, 0], p[:, 1])
    s_b = np.maximum(cfg.laser_sigma[0], cfg.laser_sigma[1] * ranges)
    cov_xy = known_radius_center_cov(p, c, s_b)
    if not np.all(np.isfinite(cov_xy)):  # one point: the spread of a beam around the rim
        cov_xy = np.eye(2) * (radius**2 + float(s_b.max()) ** 2)
    R = range_bearing_cov(c, cov_xy, cfg.objects)
    n = p.shape[0]
    if cfg.shape_residual_in_r and n > 2:
        excess2 = max(0.0, rms**2 - float(np.mean(s_b**2)) * (n - 2) / n)
        R[0, 0] += 4.0 * excess2
        R[1, 1] += 4.0 * excess2 / max(r, 1e-3) ** 2
    return z, R


def wall_directions(points: Array, segs: list[np.ndarray], min_length: float = 0.8) -> Array:
    """Directions of straight wall pieces in a scan: ``(K, 2)`` rows ``[angle mod π, length]``.

    A segment counts when it is at least ``min_length`` long and straight (RMS distance of its
    points from their principal line below 1 cm, so a corner is not a wall).
    """
    out = []
    for sgi in segs:
        pts = points[sgi]
        if len(pts) < 15:
            continue
        length = _extent(pts)
        if length < min_length:
            continue
        c = pts - pts.mean(axis=0)
        w, V = np.linalg.eigh(c.T @ c / len(c))
        if math.sqrt(max(w[0], 0.0)) > 0.01:
            continue
        d = V[:, 1]
        out.append(((math.atan2(d[1], d[0]) + math.pi / 2) % math.pi - math.pi / 2, length))
    return np.array(out).reshape(-1, 2)


def _extent(pts: Array) -> float:
    return float(np.hypot(*(pts[-1] - pts[0]))) if len(pts) >= 2 else 0.0


# ------------------------------------------------------------------------------ the loop


class _SLAM:
    """The mission's functional EKF-SLAM state, driven by the pluggable steps."""

    def __init__(
        self,
        pose0: Array,
        cov0: Array,
        steps: MissionSteps,
        cfg: MissionConfig,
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
        self.gate = _chi2_2dof(cfg.gate_prob)
        self._gate1 = 10.83  # χ² 1 dof, 99.9 %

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

    def observe(self, meas: Measurement) -> str:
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

    def _track(self, meas: Measurement) -> str:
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
            z, R = known_radius_measurement(meas.points, 0.5 * float(self.mark_size(lid)), self.cfg)
        return "updated" if self._update(z, self.index[lid], R) else "rejected"

    def observe_wall(self, alpha_R: float, directions: Array, sigma: float) -> bool:
        """Heading update from a straight wall whose world direction (mod π) is known.

        The wall's direction in W is ``alpha_R + θ``; the nearest of ``directions`` (mod π)
        is taken as the truth, so the innovation is ``wrap_{±π/2}(d* − alpha_R − θ)``, with
        ``H = ∂h/∂x`` the unit row on θ. A χ² gate (1 dof) rejects a wall matched to the
        wrong direction.
        """
        th = float(self.x[2])
        cand = (np.asarray(directions) - alpha_R - th + math.pi / 2) % math.pi - math.pi / 2
        nu = float(cand[np.argmin(np.abs(cand))])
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


def _wall_directions_of(scen, cfg) -> Array | None:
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


def _chi2_2dof(prob: float) -> float:
    return float(-2.0 * math.log(1.0 - prob))  # χ² quantile with 2 dof, closed form


def _open_loop_plan(path: Array, start_theta: float, u0: float, wz: float) -> list[tuple]:
    """Timed constant commands (turn, walk) for each leg: the paper's fixed input U0."""
    plan = []
    th = start_theta
    for a, b in zip(path[:-1], path[1:], strict=True):
        psi = float(np.arctan2(b[1] - a[1], b[0] - a[0]))
        dth = float(wrap_angle(psi - th))
        if abs(dth) > 1e-3:
            plan.append(((0.0, 0.0, math.copysign(wz, dth)), abs(dth) / wz))
        plan.append(((u0, 0.0, 0.0), float(np.hypot(*(b - a))) / u0))
        th = psi
    return plan


def _robot(session):
    from nao_teach.robot import Robot

    return Robot(session)


def _session_scenario(session, scenario):
    from nao_teach.sim.world import load_scenario

    if scenario is not None:
        return load_scenario(scenario)
    backend = getattr(session, "backend", None)
    if backend is not None and getattr(backend, "scenario", None) is not None:
        return backend.scenario
    try:
        return load_scenario(session.service("NaoTeachSim").getScenario())
    except Exception as exc:  # noqa: BLE001
        raise ValueError(
            "run_mission: pass scenario= (the reference path) for a session that is not a "
            f"simulation ({exc})"
        ) from None


def run_mission(
    session,
    scenario=None,
    config: MissionConfig | None = None,
    steps: MissionSteps | None = None,
    seed: int | None = None,
    *,
    record_scans: bool = False,
) -> MissionResult:
    """Run the loop of paper Fig. 7 until the goal, the last landmark, or the budget.

    Parameters
    ----------
    session : a NAOqi session (``nao_teach.connect(...)``), simulated or real
    scenario : scenario name/file/dict giving the reference path (start, waypoints, goal) and,
        in simulation, the true landmark positions; default: the session's own scenario
    config : MissionConfig
    steps : MissionSteps (pluggable functions); default: the package's
    seed : recorded in the result (the session's own seed sets the simulation's randomness)
    record_scans : keep the laser points in R (N_i, 2) of every recorded instant in
        ``result.metrics["scans"]``, a list as long as ``result.est_path`` (the scan the
        estimate of that instant was updated with; for ``viz.animate_run(scans=...)``)

    Returns
    -------
    MissionResult (``metrics`` holds the DESIGN §6 numbers when the true pose is known)
    """
    cfg = config or MissionConfig()
    steps = steps or MissionSteps()
    scen = _session_scenario(session, scenario)
    path = reference_path(scen)
    robot = _robot(session)
    names = set(session.services())
    simulated = "NaoTeachSim" in names
    sim = session.service("NaoTeachSim") if simulated else None
    T = cfg.period
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
    max_time = cfg.max_time if cfg.max_time is not None else 3.0 * length / cfg.u0 + 30.0
    if fast_mode() and cfg.max_time is None:
        max_time = min(max_time, 2.0 * length / cfg.u0 + 20.0)
    if not math.isfinite(max_time / T):
        raise ValueError(
            f"run_mission: the time budget {max_time!r} s / period {T!r} s is not finite "
            f"(path length {length!r} m, u0 {cfg.u0!r} m/s); set MissionConfig.max_time"
        )
    max_steps = cfg.max_steps or int(math.ceil(max_time / T))

    if robot.has_laser and "ALLaser" in names:
        laser = session.service("ALLaser")
        laser.laserON()
        laser.setOpeningAngle(float(cfg.laser_angle[0]), float(cfg.laser_angle[1]))
        laser.setDetectingLength(int(cfg.laser_range_mm[0]), int(cfg.laser_range_mm[1]))
    robot.sonar()  # subscribe
    robot.landmarks()

    start = np.asarray(scen.start, dtype=float)
    odo0 = robot.odometry()
    odo_prev = odo0
    cov0 = np.diag(np.square(cfg.pose_sigma0))
    slam = _SLAM(start, cov0, steps, cfg, robot.mark_size)
    wall_dirs = _wall_directions_of(scen, cfg)
    follower = PathFollower(path, replace(cfg.follower, period=T, u0=cfg.u0), law=steps.pi_step)
    reflex = StopAndTurn(cfg.reflex, reflex=steps.avoid)
    vfh = VFHPlanner(cfg.vfh)
    plan = (
        _open_loop_plan(path, float(start[2]), cfg.u0, 0.3) if cfg.controller == "open_loop" else []
    )
    plan_i, plan_t = 0, 0.0
    vfh_hold, vfh_active, vfh_events = 0, False, 0
    use_calib = cfg.calibrate_odometry and not cfg.walk_bias_states
    calib = OdometryCalibration(cfg.calibration_prior_m if use_calib else None)

    def predict(delta: Array) -> None:
        Q = odometry_noise(delta, cfg, bias_states=cfg.walk_bias_states)
        slam.predict(calib.correct(delta), Q)

    times, est, covs, odo_w, truth, cmds = [], [], [], [], [], []
    scans: list[Array] = []  # laser points in R, one per recorded instant (record_scans)
    pts = np.zeros((0, 2))
    t0 = session.time() if hasattr(session, "time") else 0.0
    status, message = "timeout", ""
    ids_expected = set(cfg.landmark_ids or [lm.id for lm in scen.landmarks])
    seen_ids: set[int] = set()
    last_seen_step: dict[int, int] = {}
    min_clear = float("inf")

    def record():
        # Truth, odometry and estimate of the same instant (before this period's move).
        times.append((session.time() if hasattr(session, "time") else 0.0) - t0)
        est.append(slam.x[:3].copy())
        covs.append(slam.P[:3, :3].copy())
        odo_w.append(compose(start, between(odo0, odo_prev)))
        if sim is not None:
            truth.append(np.asarray(sim.getTruePose(), dtype=float))
        if record_scans:
            scans.append(np.array(pts, dtype=float).reshape(-1, 2))

    for k in range(max_steps):
        # -- odometry → EKF predict (eq. 2)
        odo = robot.odometry()
        delta = between(odo_prev, odo)
        odo_prev = odo
        x_before = slam.x[:3].copy()
        predict(delta)
        # -- camera → laser → k-means → landmark or obstacle
        marks = robot.landmarks()
        pts = robot.laser_scan().points if robot.has_laser else np.zeros((0, 2))
        per = steps.perceive(pts, marks, robot.mark_size, cfg)
        if cfg.slam:
            n_upd = slam.updates
            for meas in per.landmarks:
                st = slam.observe(meas)
                if meas.id is not None and st in ("updated", "initialised"):
                    seen_ids.add(meas.id)
                    last_seen_step[meas.id] = k
            # Walls of known direction (Manhattan rooms): the longest one fixes the heading.
            if wall_dirs is not None and len(getattr(per, "walls", ())):
                best = int(np.argmax(per.walls[:, 1]))
                slam.observe_wall(float(per.walls[best, 0]), wall_dirs, cfg.sigma_wall)
            # Two or more landmarks this period fix the whole pose: learn the walk's bias.
            if slam.updates - n_upd >= 2:
                calib.learn(delta, between(x_before, slam.x[:3]))
        X_est = slam.x[:3].copy()
        record()
        cmds.append(np.zeros(3))  # replaced by the command once chosen
        left, right = robot.sonar()
        min_clear = min(min_clear, left, right)
        # -- controller (or the open-loop plan), avoidance
        err = path_errors(X_est, path, s_min=follower.s_progress - 0.3)
        if cfg.controller == "open_loop":
            if plan_i >= len(plan):
                status, message = "goal", "open-loop plan finished (the goal, by the clock)"
                break
            cmd, dur = plan[plan_i]
            plan_t += T
            if plan_t >= dur - 1e-9:
                plan_i, plan_t = plan_i + 1, 0.0
        else:
            goal_d = float(np.hypot(*(X_est[:2] - path[-1])))
            if goal_d <= cfg.goal_tolerance or (err.along <= 0.0 and goal_d < 0.1):
                status = "goal"
                message = f"goal reached (estimate {goal_d:.3f} m from it) after {k * T:.1f} s"
                break
            cmd, err = follower.command(X_est)
        if cfg.avoidance == "reflex":
            rc = reflex.step(left, right, odo)
            if reflex.stuck:
                status = "stuck"
                message = (
                    f"avoidance boxed in: {reflex.triggers} stop-and-turns in a row at "
                    f"estimate {np.round(X_est[:2], 2).tolist()}; the goal is unreachable"
                )
                break
            if rc is not None:
                cmd = rc
                follower.reset()
            elif cfg.reflex.side_security is not None and len(per.points):
                # Beyond the paper: the laser watches the sides the sonar cones miss.
                cmd = side_veto(cmd, *side_ranges(per.points), cfg.reflex.side_security)
        elif cfg.avoidance == "vfh" and cfg.controller == "pi":
            # The follower's way (its heading and its direction of motion) blocked in the
            # histogram → VFH+ steers toward a point ahead on the path, and keeps steering for
            # a short hold so the follower does not cut back into the obstacle.
            vfh.assess(per.points)
            ways = [0.0]
            if math.hypot(cmd[0], cmd[1]) > 1e-3:
                ways.append(math.atan2(cmd[1], cmd[0]))
            if any(vfh.is_blocked(w, cfg.vfh_way_halfwidth) for w in ways):
                vfh_hold = cfg.vfh_hold_steps
                vfh_events += 1 if not vfh_active else 0
            vfh_active = vfh_hold > 0
            if vfh_active:
                vfh_hold -= 1
                la = _lookahead_point(path, err.s + cfg.vfh_lookahead)
                rel = la - X_est[:2]
                target = float(wrap_angle(np.arctan2(rel[1], rel[0]) - X_est[2]))
                cmd = vfh.command(per.points, target, assessed=True)
                follower.reset()
        if (
            cfg.stop_at_last_landmark
            and ids_expected
            and ids_expected <= seen_ids
            and all(k - last_seen_step[i] > 10 for i in ids_expected)
        ):
            status = "last_landmark"
            message = f"every landmark mapped ({sorted(ids_expected)}); stopping (paper Fig. 7)"
            break
        # -- move
        cmds[-1] = np.asarray(robot.move(*cmd), dtype=float)
        session.sleep(T)
    else:
        X_est = slam.x[:3]
        rest = float(np.hypot(*(X_est[:2] - path[-1])))
        message = (
            f"goal not reached within the budget ({max_steps} steps, {max_steps * T:.0f} s): "
            f"the estimate is still {rest:.2f} m from the goal {path[-1].round(2).tolist()}"
            " - is it reachable?"
        )
    robot.stop()
    session.sleep(T)
    odo = robot.odometry()
    delta = between(odo_prev, odo)
    odo_prev = odo
    predict(delta)
    record()
    cmds.append(np.zeros(3))

    means, lcovs = slam.landmarks()
    result = MissionResult(
        status=status,
        message=message,
        scenario=scen.name,
        seed=seed,
        config=cfg,
        times=np.array(times),
        est_path=np.array(est),
        est_cov=np.array(covs),
        odo_path=np.array(odo_w),
        true_path=np.array(truth) if truth else None,
        reference=path,
        commands=np.array(cmds),
        landmarks=means,
        landmark_covs=lcovs,
        true_landmarks={
            int(lm.id): np.asarray(lm.shape.center, dtype=float) for lm in scen.landmarks
        },
        collisions=int(sim.getCollisions()) if sim is not None else 0,
        objects_moved=int(sim.getObjectsMoved()) if sim is not None else 0,
        avoid_events=int(reflex.total_triggers) + vfh_events,
        updates=slam.updates,
        rejected=slam.rejected,
        nis=slam.nis,
        min_clearance=min_clear,
        walk_bias=slam.walk_bias,
        walk_bias_cov=slam.walk_bias_cov,
    )
    result.metrics = mission_metrics(result)
    if record_scans:
        result.metrics["scans"] = scans
    return result


def _lookahead_point(path: Array, s: float) -> Array:
    seg = np.hypot(*np.diff(path, axis=0).T)
    s0 = np.concatenate([[0.0], np.cumsum(seg)])
    s = min(max(s, 0.0), s0[-1])
    k = int(np.clip(np.searchsorted(s0, s, side="right") - 1, 0, len(seg) - 1))
    t = (s - s0[k]) / seg[k] if seg[k] > 0 else 0.0
    return path[k] + t * (path[k + 1] - path[k])


# ------------------------------------------------------------------------------ metrics


def _dist_to_path(p: Array, path: Array) -> Array:
    a, b = path[:-1], path[1:]
    d = b - a
    L2 = np.maximum(np.sum(d * d, axis=1), 1e-12)
    t = np.clip(((p[:, None, :] - a[None]) * d[None]).sum(-1) / L2[None], 0, 1)
    foot = a[None] + t[..., None] * d[None]
    return np.min(np.hypot(*(p[:, None, :] - foot).transpose(2, 0, 1)), axis=1)


def pose_nees(err: Array, cov: Array) -> Array:
    """NEES ``eᵀ P⁻¹ e`` of pose errors (N, 3) against covariances (N, 3, 3), θ wrapped."""
    e = np.array(err, dtype=float)
    e[:, 2] = wrap_angle(e[:, 2])
    return np.einsum("ni,ni->n", e, np.linalg.solve(cov, e[..., None])[..., 0])


def mission_metrics(r: MissionResult) -> dict:
    """The DESIGN §6 metrics of one run (needs the true path, i.e. a simulation).

    ``goal_error_m``: true final position to goal; ``estimation_rmse_m``: RMS of true minus
    estimated position over the run; ``tracking_rmse_m``: RMS distance of the true path from
    the reference polyline; ``nees_mean``: mean pose NEES (3 dof) over the run.
    """
    if r.true_path is None or len(r.true_path) == 0:
        return {}
    tp = r.true_path
    goal = r.reference[-1]
    goal_err = float(np.hypot(*(tp[-1, :2] - goal)))
    est_err = np.hypot(*(tp[:, :2] - r.est_path[:, :2]).T)
    nees = pose_nees(tp - r.est_path, r.est_cov)
    r.nees = nees
    return {
        "reached_goal": bool(goal_err <= 0.10),
        "goal_error_m": goal_err,
        "estimation_rmse_m": float(np.sqrt(np.mean(est_err**2))),
        "tracking_rmse_m": float(np.sqrt(np.mean(_dist_to_path(tp[:, :2], r.reference) ** 2))),
        "collisions": int(r.collisions),
        "objects_moved": int(r.objects_moved),
        "duration_s": float(r.times[-1]) if len(r.times) else 0.0,
        "nees_mean": float(np.mean(nees)),
    }
