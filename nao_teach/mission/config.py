"""Settings of one mission, in groups: what the experiment is, the laser, the noise models,
the SLAM filter, the avoidance (each a frozen dataclass), bundled by :class:`MissionConfig`.

A group goes to the phase that uses it (:mod:`nao_teach.mission.run`): the laser settings to
perception, the noise to the filter's Q and R, the SLAM settings to the filter, the avoidance
settings to the command phase. For short, every setting of every group is also a keyword and an
attribute of :class:`MissionConfig` itself: ``MissionConfig(controller="open_loop")`` is
``MissionConfig(experiment=ExperimentSettings(controller="open_loop"))`` and
``config.controller`` reads ``config.experiment.controller``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from nao_teach.checks import is_finite_real
from nao_teach.control.avoidance import AvoidanceConfig
from nao_teach.control.pi import PathFollowerConfig
from nao_teach.control.planner import VFHConfig
from nao_teach.perception.fusion import LaserSettings
from nao_teach.perception.objects import ObjectConfig

__all__ = [
    "ExperimentSettings",
    "LaserSettings",
    "NoiseSettings",
    "FilterSettings",
    "AvoidanceSettings",
    "MissionConfig",
    "PAPER_LASER",
    "ROBOT_NOISE",
]

#: ALLaser settings of paper Table 3: ``MissionConfig(**PAPER_LASER)`` (or
#: :meth:`MissionConfig.paper_laser`).
PAPER_LASER = {"laser_range_mm": (20, 1500), "laser_angle": (-math.pi / 2, math.pi / 2)}

#: Noise settings for a real NAO: ``MissionConfig(**ROBOT_NOISE)`` (or
#: :meth:`MissionConfig.robot`). The defaults are measured on the simulator, whose URG errs
#: independently beam by beam and whose walls are straight; a real URG-04LX also errs by surface
#: (colour, incidence), the same way on all beams of one object, and a real wall is not a line.
#: So: the URG spec as R's floor (±10 mm / 1 % and a beam step as 1σ), a wall heading good to
#: 10 mrad. The walk's slip is the walk model's own, as in the defaults.
ROBOT_NOISE = {
    "objects": ObjectConfig(),
    "sigma_wall": 0.01,
}


def _positive(name: str, v: Any, unit: str, *, optional: bool = False) -> None:
    """Raise ValueError naming ``MissionConfig.name`` unless ``v`` is finite and > 0."""
    if optional and v is None:
        return
    if not (is_finite_real(v) and v > 0):
        more = " (or None)" if optional else ""
        raise ValueError(f"MissionConfig.{name}: must be finite and > 0{unit}{more}, got {v!r}")


def _non_negative(name: str, v: Any) -> None:
    if not (is_finite_real(v) and v >= 0):
        raise ValueError(f"MissionConfig.{name}: must be a finite number >= 0, got {v!r}")


def _non_negative_tuple(name: str, v: Any, n: int) -> None:
    ok = len(v) == n if isinstance(v, tuple | list) else False
    if not (ok and all(is_finite_real(a) and a >= 0 for a in v)):
        raise ValueError(f"MissionConfig.{name}: must be {n} finite numbers >= 0, got {v!r}")


@dataclass(frozen=True)
class ExperimentSettings:
    """What the run is: the paper's switches, the goal, the budget.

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
        (``2 × … + 20`` with ``fast``)
    max_steps : budget of control periods; None: from ``max_time``
    stop_at_last_landmark : end once every landmark in ``landmark_ids`` has been mapped and
        the last one has left the view (paper Fig. 7's "last landmark?")
    landmark_ids : ids the mission expects (default: the scenario's)
    fast : shorter default budget (notebook tests, CI); the callers set it, e.g. from
        ``nao_teach.environment.flag("NAO_TEACH_FAST")``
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
    fast: bool = False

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
        _positive("period", self.period, " s")
        _positive("u0", self.u0, " m/s")
        _positive("goal_tolerance", self.goal_tolerance, " m")
        _positive("max_time", self.max_time, " s", optional=True)
        if self.max_steps is not None and not self.max_steps > 0:
            raise ValueError(f"MissionConfig.max_steps: must be > 0, got {self.max_steps}")


@dataclass(frozen=True)
class NoiseSettings:
    """The noise models: odometry (Q, see :func:`~nao_teach.mission.odometry_noise`), the
    walk-bias priors and the initial pose (the measurements' R: the ``laser`` group).

    Attributes
    ----------
    odo_frac_xy, odo_frac_theta, odo_theta_per_m : the simulator's walking errors
        (``WalkErrorModel``): stride scale 5 % (sideways creep 4 %/m, odometry 1 %), turn
        scale 5 %, heading drift 0.12 rad/m
    odo_xy_per_step, odo_theta_per_step : the slip per 0.1 s period, 2.5 mm and 3.2 mrad: the
        walk model's 0.008 m/√s and 0.01 rad/√s times √0.1 s. Measured on the simulated walk
        over one period and as the growth rate over 10 periods (a smoothed slip would look
        smaller over one period than it drives the pose over many; the filter needs the
        latter): 2.56 mm and 3.28 mrad, 2.42 mm and 3.59 mrad, four seeds × 300 periods
        (``tests/integration/test_mission_noise.py``)
    odo_lateral_per_m : prior 1σ of the sideways creep per metre walked [m/m]
    odo_white_frac : relative white noise of an odometry increment with ``walk_bias_states``
    pose_sigma0 : initial pose standard deviations [m, m, rad]
    """

    odo_frac_xy: float = 0.05
    odo_frac_theta: float = 0.05
    odo_theta_per_m: float = 0.12
    odo_xy_per_step: float = 0.0025
    odo_theta_per_step: float = 0.0032
    odo_lateral_per_m: float = 0.04
    odo_white_frac: float = 0.01
    pose_sigma0: tuple[float, float, float] = (1e-3, 1e-3, 1e-3)

    def __post_init__(self) -> None:
        # A NaN or a negative noise level would give a silently broken filter.
        for f in dataclasses.fields(self):
            if f.name != "pose_sigma0":
                _non_negative(f.name, getattr(self, f.name))
        _non_negative_tuple("pose_sigma0", self.pose_sigma0, 3)


@dataclass(frozen=True)
class FilterSettings:
    """The filter: gates, map management, and the two additions beyond the paper.

    Attributes
    ----------
    gate_prob : χ² gate of landmark updates (2 dof) and of the wall heading (1 dof)
    confirm_sightings : camera + laser sightings (mutually within ``confirm_distance`` [m])
        before a landmark enters the map, so one bad sighting cannot poison it
    track_unlabelled : also update with laser objects the camera did not label, when they fall
        unambiguously in the gate of a mapped landmark (the laser sees 180°, the camera 61°)
    walk_bias_states : beyond the paper (on by default): the walk's systematic errors are
        constant for one robot, so they are estimated as states of the filter (an augmented
        EKF, :func:`~nao_teach.mission.walk_bias_jacobian`) with 1σ priors ``odo_frac_xy``
        (stride scale), ``odo_lateral_per_m`` (sideways creep), ``odo_theta_per_m`` (heading
        drift) and ``odo_frac_theta`` (turn scale); Q keeps only the white part. Treated as
        white noise instead, a constant drift accumulates linearly with the distance while its
        variance grows only linearly too, and the filter turns over-confident
    calibrate_odometry, calibration_prior_m : without ``walk_bias_states``: learn the walk's
        systematic error per metre while two landmarks fix the pose
        (:class:`~nao_teach.mission.OdometryCalibration`, a regression outside the filter)
    wall_heading, wall_directions, sigma_wall : beyond the paper: the direction of a straight
        wall seen by the laser updates the heading, given the room's wall directions (mod π;
        default: those of the scenario's walls). With a single landmark in view the heading is
        not observable and the walk's systematic curve drives the estimate off; a wall of known
        direction pins it. The scan's sharpest wall is used, with the standard error of its
        own line fit (:func:`~nao_teach.perception.scan.wall_directions`: 0.3–0.9 mrad in the
        simulator) and ``sigma_wall`` [rad] added in quadrature: what the fit cannot see. In
        the shipped rooms with their obstacles (300 random poses each) the fit alone leaves a
        normalised error of rms 0.95 (aisl_lab) and 0.92 (office), since a corner's stray
        points are trimmed off a piece's ends (1.19 and 1.11 before), so the default is only a
        numerical floor, 0.1 mrad (``tests/integration/test_mission_noise.py``). A real wall is
        not a line: on a robot 10 mrad (:data:`ROBOT_NOISE`). One constant for all walls
        would be too large for most of them and too small for the worst quarter
    ekfslam : which filter runs: None/True (default) the package's one EKF-SLAM,
        :class:`~nao_teach.estimation.ekf_slam.EKFSLAM`, with a student's
        ``predict``/``update``/``add_landmark`` of ``MissionSteps`` plugged in through its
        ``FilterSteps``; False the plain loop of :class:`~nao_teach.mission.slam.MissionSLAM`
        over the same steps (the readable reference the tests hold EKFSLAM to)
    fej : the first-estimates Jacobian of :class:`~nao_teach.estimation.ekf_slam.EKFSLAM`
        (``SLAMSettings.fej``; the EKFSLAM filter with the package's steps only)
    """

    gate_prob: float = 0.999
    confirm_sightings: int = 2
    confirm_distance: float = 0.1
    track_unlabelled: bool = True
    walk_bias_states: bool = True
    calibrate_odometry: bool = True
    calibration_prior_m: float = 0.3
    wall_heading: bool = True
    wall_directions: tuple[float, ...] | None = None
    sigma_wall: float = 0.0001
    ekfslam: bool | None = None
    fej: bool = False

    def __post_init__(self) -> None:
        _positive("sigma_wall", self.sigma_wall, " rad")
        if not (is_finite_real(self.gate_prob) and 0 < self.gate_prob < 1):
            raise ValueError(f"MissionConfig.gate_prob: must be in (0, 1), got {self.gate_prob!r}")


@dataclass(frozen=True)
class AvoidanceSettings:
    """The paper's sonar reflex, VFH+ and how VFH+ takes over from the path follower.

    Attributes
    ----------
    vfh_way_halfwidth, vfh_hold_steps, vfh_lookahead : VFH mode takes over when a sector
        within ±``vfh_way_halfwidth`` [rad] of the follower's way is blocked, keeps it for
        ``vfh_hold_steps`` periods after, and aims at the path ``vfh_lookahead`` [m] ahead
    reflex, vfh : settings of the stop-and-turn reflex and of VFH+
    """

    vfh_way_halfwidth: float = 0.15
    vfh_hold_steps: int = 15
    vfh_lookahead: float = 0.6
    reflex: AvoidanceConfig = AvoidanceConfig()
    vfh: VFHConfig = VFHConfig()


#: the groups of MissionConfig: field name → settings class
_GROUPS: dict[str, type] = {
    "experiment": ExperimentSettings,
    "laser": LaserSettings,
    "noise": NoiseSettings,
    "filter": FilterSettings,
    "avoider": AvoidanceSettings,
}
#: every group's setting → the group that holds it (the flat keywords of MissionConfig)
_FLAT: dict[str, str] = {
    f.name: group for group, cls in _GROUPS.items() for f in dataclasses.fields(cls)
}


@dataclass(frozen=True, init=False)
class MissionConfig:
    """Settings of one mission, in groups (see the module docstring).

    Parameters
    ----------
    experiment, laser, noise, filter, avoider : the groups (default: their defaults)
    follower : the PI path follower (:class:`~nao_teach.control.pi.PathFollowerConfig`;
        its ``period`` and ``u0`` are the experiment's)
    **settings : any setting of any group by its own name, applied on top of the groups
        (``MissionConfig(controller="open_loop", odo_frac_xy=0.1)``)

    Raises
    ------
    TypeError
        For a keyword that is no setting.
    ValueError
        For a bad value, naming it (``MissionConfig.u0: must be finite and > 0 m/s, ...``).

    Examples
    --------
    >>> cfg = MissionConfig(controller="open_loop")
    >>> cfg.controller, cfg.experiment.controller, cfg.filter.gate_prob
    ('open_loop', 'open_loop', 0.999)
    >>> MissionConfig.paper_laser().laser_range_mm
    (20, 1500)
    """

    experiment: ExperimentSettings
    laser: LaserSettings
    noise: NoiseSettings
    filter: FilterSettings
    avoider: AvoidanceSettings
    follower: PathFollowerConfig

    def __init__(
        self,
        experiment: ExperimentSettings | None = None,
        laser: LaserSettings | None = None,
        noise: NoiseSettings | None = None,
        filter: FilterSettings | None = None,  # noqa: A002 - the group's name
        avoider: AvoidanceSettings | None = None,
        follower: PathFollowerConfig | None = None,
        **settings: Any,
    ) -> None:
        given = {
            "experiment": experiment,
            "laser": laser,
            "noise": noise,
            "filter": filter,
            "avoider": avoider,
        }
        unknown = sorted(set(settings) - set(_FLAT))
        if unknown:
            raise TypeError(f"MissionConfig: no setting {unknown[0]!r}")
        for group, cls in _GROUPS.items():
            mine = {k: v for k, v in settings.items() if _FLAT[k] == group}
            base = given[group] if given[group] is not None else cls()
            if not isinstance(base, cls):
                raise TypeError(f"MissionConfig.{group}: a {cls.__name__}, got {base!r}")
            object.__setattr__(self, group, dataclasses.replace(base, **mine) if mine else base)
        object.__setattr__(self, "follower", follower or PathFollowerConfig())

    def __getattr__(self, name: str) -> Any:
        # Only called when normal lookup fails: a flat setting reads its group's field.
        group = _FLAT.get(name)
        if group is None or group not in self.__dict__:
            raise AttributeError(f"MissionConfig has no setting {name!r}")
        return getattr(self.__dict__[group], name)

    def replace(self, **changes: Any) -> MissionConfig:
        """A copy with ``changes`` (groups or flat settings), like ``dataclasses.replace``."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ presets

    @classmethod
    def paper_laser(cls, **settings: Any) -> MissionConfig:
        """The ALLaser settings of paper Table 3 (20–1500 mm over ±90°), see :data:`PAPER_LASER`."""
        return cls(**{**PAPER_LASER, **settings})

    @classmethod
    def robot(cls, **settings: Any) -> MissionConfig:
        """Noise settings for a real NAO (the URG spec as R's floor), see :data:`ROBOT_NOISE`."""
        return cls(**{**ROBOT_NOISE, **settings})

    @classmethod
    def open_loop(cls, **settings: Any) -> MissionConfig:
        """The paper's open-loop walk (constant input U0 along each leg, Figs. 2 and 9)."""
        return cls(**{"controller": "open_loop", **settings})
