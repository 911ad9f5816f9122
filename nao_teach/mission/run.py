"""The loop of paper Fig. 7 as named phases: :class:`MissionRun` and :func:`run_mission`.

Every control period ``T`` (0.1 s, the laser's rate), :meth:`MissionRun.step` calls::

    sense      odometry, camera marks, laser points, sonar (through the session only)
    perceive   camera + laser → landmark measurements, obstacles, walls (perception.fusion)
    estimate   EKF-SLAM: predict with the odometry increment (eq. 2), update (eqs. 3–6)
    record     truth (simulation only), odometry and estimate of the same instant
    command    the PI path follower or the open-loop plan, then avoidance (reflex or VFH+)
    stop rule  the goal, the last landmark, boxed in — or the budget
    act        move, and let the period pass
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from nao_teach.control.avoidance import StopAndTurn, side_ranges, side_veto
from nao_teach.control.pi import PathFollower
from nao_teach.control.planner import VFHPlanner
from nao_teach.geometry import Polyline, between, compose, inverse, wrap_angle

from .config import MissionConfig
from .models import odometry_noise, open_loop_plan, reference_path
from .results import MissionResult, mission_metrics
from .slam import EKFSLAMFilter, MissionSLAM, OdometryCalibration, wall_directions_of
from .steps import MissionSteps

__all__ = ["MissionRun", "run_mission", "Reading", "VFHHold", "OpenLoopPlan", "PHASES"]

Array = np.ndarray

#: the phases of one period, in order (:attr:`MissionRun.phase_seconds` times each)
PHASES = ("sense", "perceive", "estimate", "record", "command", "act")


@dataclass(frozen=True)
class Reading:
    """One period's senses: odometry pose (3,) and its increment in R since the last period,
    camera marks, laser points in R (N, 2) [m], sonar ``(left, right)`` [m]."""

    odo: Array
    delta: Array
    marks: list
    points: Array
    sonar: tuple[float, float]


@dataclass
class VFHHold:
    """VFH+ takes over when the follower's way is blocked, and keeps it ``steps`` periods after
    (so the follower does not cut back into the obstacle); ``events`` counts take-overs."""

    steps: int
    hold: int = 0
    active: bool = False
    events: int = 0

    def update(self, blocked: bool) -> bool:
        """This period's blocked flag → whether VFH+ steers now."""
        if blocked:
            self.hold = self.steps
            self.events += 0 if self.active else 1
        self.active = self.hold > 0
        if self.active:
            self.hold -= 1
        return self.active


@dataclass
class OpenLoopPlan:
    """The paper's constant input: timed (command, duration) legs (:func:`open_loop_plan`)."""

    legs: list
    period: float
    i: int = 0
    t: float = 0.0

    def next(self) -> tuple | None:
        """This period's command, or None once the plan is finished."""
        if self.i >= len(self.legs):
            return None
        cmd, dur = self.legs[self.i]
        self.t += self.period
        if self.t >= dur - 1e-9:
            self.i, self.t = self.i + 1, 0.0
        return cmd


def _session_scenario(session, scenario):
    """The scenario given, else the simulation's own (``NaoTeachSim.getScenario()``, by name)."""
    from nao_teach.sim.world import load_scenario

    if scenario is not None:
        return load_scenario(scenario)
    try:
        return load_scenario(session.service("NaoTeachSim").getScenario())
    except Exception as exc:  # noqa: BLE001
        raise ValueError(
            "run_mission: pass scenario= (the reference path) for a session that is not a "
            f"simulation of a shipped scenario ({exc})"
        ) from None


def _time_budget(cfg: MissionConfig, length: float) -> int:
    """Control periods of the budget: ``max_steps``, or ``max_time`` (default from the path)."""
    T = cfg.period
    max_time = cfg.max_time if cfg.max_time is not None else 3.0 * length / cfg.u0 + 30.0
    if cfg.fast and cfg.max_time is None:
        max_time = min(max_time, 2.0 * length / cfg.u0 + 20.0)
    if not math.isfinite(max_time / T):
        raise ValueError(
            f"run_mission: the time budget {max_time!r} s / period {T!r} s is not finite "
            f"(path length {length!r} m, u0 {cfg.u0!r} m/s); set MissionConfig.max_time"
        )
    return cfg.max_steps or int(math.ceil(max_time / T))


def _filter(pose0: Array, cov0: Array, steps: MissionSteps, cfg: MissionConfig, mark_size):
    """The estimator: the package's EKFSLAM (a student's ex05 steps plugged in through its
    FilterSteps), or, with ``ekfslam=False``, the plain MissionSLAM loop over the same steps."""
    if cfg.ekfslam is False:
        return MissionSLAM(pose0, cov0, steps, cfg, mark_size)
    return EKFSLAMFilter(pose0, cov0, cfg, mark_size, steps)


class MissionRun:
    """One mission, period by period: :meth:`step` until it returns False, then :meth:`finish`.

    Parameters are those of :func:`run_mission`, plus ``clock`` (a ``() -> seconds``
    function, default ``time.perf_counter``) that times the phases (:attr:`phase_seconds`).
    The robot is reached only through the session (:class:`nao_teach.robot.Robot` and, in
    simulation, the ``NaoTeachSim`` service for the truth), so the same code runs on the
    simulator and on a real NAO.
    """

    def __init__(
        self,
        session,
        scenario=None,
        config=None,
        steps=None,
        seed=None,
        *,
        record_scans=False,
        clock=time.perf_counter,
    ):
        from nao_teach.robot import Robot

        self.cfg = cfg = config or MissionConfig()
        self.steps = steps = steps or MissionSteps()
        self.session, self.seed, self.record_scans = session, seed, record_scans
        self.scen = _session_scenario(session, scenario)
        self.line = Polyline(reference_path(self.scen))
        self.robot = robot = Robot(session)
        names = set(session.services())
        self.sim = session.service("NaoTeachSim") if "NaoTeachSim" in names else None
        self.max_steps = _time_budget(cfg, self.line.length)
        if robot.has_laser and "ALLaser" in names:
            laser = session.service("ALLaser")
            laser.laserON()
            laser.setOpeningAngle(float(cfg.laser_angle[0]), float(cfg.laser_angle[1]))
            laser.setDetectingLength(int(cfg.laser_range_mm[0]), int(cfg.laser_range_mm[1]))
        robot.sonar()  # subscribe
        robot.landmarks()
        self.start = np.asarray(self.scen.start, dtype=float)
        self.odo0 = self.odo_prev = robot.odometry()
        self._odo0_inv = inverse(self.odo0)  # between(odo0, X) = compose(inverse(odo0), X)
        # the settings read every period, looked up once (MissionConfig is frozen)
        self._controller, self._avoidance = cfg.controller, cfg.avoidance
        self._goal_tolerance, self._period = cfg.goal_tolerance, cfg.period
        self._side_security = cfg.reflex.side_security
        self._goal_xy = tuple(self.line.end.tolist())
        cov0 = np.diag(np.square(cfg.pose_sigma0))
        self.slam = _filter(self.start, cov0, steps, cfg, robot.mark_size)
        self.wall_dirs = wall_directions_of(self.scen, cfg)
        fcfg = replace(cfg.follower, period=cfg.period, u0=cfg.u0)
        self.follower = PathFollower(self.line, fcfg, law=steps.pi_step)
        self.reflex = StopAndTurn(cfg.reflex, reflex=steps.avoid)
        self.vfh = VFHPlanner(cfg.vfh)
        self.vfh_hold = VFHHold(cfg.vfh_hold_steps)
        legs = open_loop_plan(self.line.points, float(self.start[2]), cfg.u0, 0.3)
        self.plan = OpenLoopPlan(legs if cfg.controller == "open_loop" else [], cfg.period)
        use_calib = cfg.calibrate_odometry and not cfg.walk_bias_states
        self.calib = OdometryCalibration(cfg.calibration_prior_m if use_calib else None)
        self.ids_expected = set(cfg.landmark_ids or [lm.id for lm in self.scen.landmarks])
        self.seen_ids: set[int] = set()
        self.last_seen_step: dict[int, int] = {}
        self.min_clear = float("inf")
        self.k = 0
        self.status, self.message, self.done = "timeout", "", False
        self.t0 = self._now()
        self.log: dict[str, list] = {n: [] for n in ("t", "est", "cov", "odo", "truth", "cmd")}
        self.scans: list[Array] = []
        self.last_points = np.zeros((0, 2))
        #: time spent in each phase of :data:`PHASES` [s] by ``clock`` (default wall time;
        #: ``time.process_time`` for CPU time on a shared machine), summed over the run
        self.phase_seconds = dict.fromkeys(PHASES, 0.0)
        self.clock = clock

    # ------------------------------------------------------------------ phases

    def _now(self) -> float:
        return self.session.time() if hasattr(self.session, "time") else 0.0

    def sense(self) -> Reading:
        """Odometry (and its increment in R), camera marks, laser points, sonar."""
        robot = self.robot
        odo = robot.odometry()
        delta = between(self.odo_prev, odo)
        self.odo_prev = odo
        marks = robot.landmarks()
        pts = robot.laser_scan().points if robot.has_laser else np.zeros((0, 2))
        return Reading(odo, delta, marks, pts, robot.sonar())

    def perceive(self, reading: Reading):
        """Camera + laser → measurements, obstacles, walls (``MissionSteps.perceive``)."""
        return self.steps.perceive(reading.points, reading.marks, self.robot.mark_size, self.cfg)

    def predict(self, delta: Array) -> None:
        """Eq. 2 with the odometry increment ``delta`` (3,) in R and its Q."""
        Q = odometry_noise(delta, self.cfg, bias_states=self.cfg.walk_bias_states)
        self.slam.predict(self.calib.correct(delta), Q)

    def estimate(self, reading: Reading, per) -> None:
        """Predict, then update with each landmark and the longest wall of known direction."""
        slam, cfg = self.slam, self.cfg
        x_before = slam.pose
        self.predict(reading.delta)
        if not cfg.slam:
            return
        n_upd = slam.updates
        for meas in per.landmarks:
            st = slam.observe(meas)
            if meas.id is not None and st in ("updated", "initialised"):
                self.seen_ids.add(meas.id)
                self.last_seen_step[meas.id] = self.k
        # Walls of known direction (Manhattan rooms): the sharpest one fixes the heading, with
        # its fit's σ and what the fit cannot see (sigma_wall) in quadrature.
        if self.wall_dirs is not None and len(getattr(per, "walls", ())):
            alpha, _, sigma = per.walls[int(np.argmin(per.walls[:, 2]))].tolist()
            slam.observe_wall(alpha, self.wall_dirs, math.hypot(sigma, cfg.sigma_wall))
        # Two or more landmarks this period fix the whole pose: learn the walk's bias.
        if slam.updates - n_upd >= 2:
            self.calib.learn(reading.delta, between(x_before, slam.pose))

    def record(self, points: Array) -> None:
        """Truth, odometry and estimate of this instant (before this period's move); ``points``
        the scan (N, 2) the estimate was updated with (kept with ``record_scans``)."""
        log = self.log
        log["t"].append(self._now() - self.t0)
        log["est"].append(self.slam.pose)
        log["cov"].append(self.slam.pose_cov)
        log["odo"].append(compose(self.start, compose(self._odo0_inv, self.odo_prev)))
        if self.sim is not None:
            log["truth"].append(self.robot.true_pose())
        if self.record_scans:
            self.scans.append(np.array(points, dtype=float).reshape(-1, 2))
        log["cmd"].append(np.zeros(3))  # replaced by the command once chosen

    def command(self, reading: Reading, per) -> tuple | None:
        """The controller's (or the plan's) command, then avoidance; None: the run ends."""
        X_est = self.slam.pose
        left, right = reading.sonar
        self.min_clear = min(self.min_clear, left, right)
        if self._controller == "open_loop":
            cmd = self.plan.next()
            if cmd is None:
                return self._end("goal", "open-loop plan finished (the goal, by the clock)")
            err = None
        else:
            x, y = X_est[:2].tolist()
            gx, gy = self._goal_xy
            goal_d = float(np.hypot(x - gx, y - gy))  # np.hypot: its numbers, on two floats
            err = self.follower.errors(X_est)  # one projection per period, for both uses
            if goal_d <= self._goal_tolerance or (err.along <= 0.0 and goal_d < 0.1):
                t = self.k * self._period
                msg = f"goal reached (estimate {goal_d:.3f} m from it) after {t:.1f} s"
                return self._end("goal", msg)
            cmd = self.follower.control(err)
        if self._avoidance == "reflex":
            return self._reflex(cmd, reading, per, X_est)
        if self._avoidance == "vfh" and self._controller == "pi":
            return self._vfh(cmd, per, X_est, err)
        return cmd

    def _reflex(self, cmd: tuple, reading: Reading, per, X_est: Array) -> tuple | None:
        """The paper's sonar stop-and-turn (and, beyond it, the laser's side veto)."""
        reflex = self.reflex
        rc = reflex.step(*reading.sonar, reading.odo)
        if reflex.stuck:
            return self._end(
                "stuck",
                f"avoidance boxed in: {reflex.triggers} stop-and-turns in a row at "
                f"estimate {np.round(X_est[:2], 2).tolist()}; the goal is unreachable",
            )
        if rc is not None:
            self.follower.reset()
            return rc
        if self._side_security is not None and len(per.points):
            # Beyond the paper: the laser watches the sides the sonar cones miss.
            return side_veto(cmd, *side_ranges(per.points), self._side_security)
        return cmd

    def _vfh(self, cmd: tuple, per, X_est: Array, err) -> tuple:
        """VFH+ steers toward a point ahead on the path while the follower's way (its heading
        and its direction of motion) is blocked in the histogram, and a short hold after."""
        cfg, vfh = self.cfg, self.vfh
        vfh.assess(per.points)
        ways = [0.0]
        if math.hypot(cmd[0], cmd[1]) > 1e-3:
            ways.append(math.atan2(cmd[1], cmd[0]))
        blocked = any(vfh.is_blocked(w, cfg.vfh_way_halfwidth) for w in ways)
        if not self.vfh_hold.update(blocked):
            return cmd
        rel = self.line.point_at(err.s + cfg.vfh_lookahead) - X_est[:2]
        target = float(wrap_angle(np.arctan2(rel[1], rel[0]) - X_est[2]))
        self.follower.reset()
        return vfh.command(per.points, target, assessed=True)

    def stop_rule(self) -> bool:
        """Paper Fig. 7's "last landmark?": every expected landmark mapped and out of view."""
        cfg, ids = self.cfg, self.ids_expected
        if not (cfg.stop_at_last_landmark and ids and ids <= self.seen_ids):
            return False
        if not all(self.k - self.last_seen_step[i] > 10 for i in ids):
            return False
        self._end(
            "last_landmark", f"every landmark mapped ({sorted(ids)}); stopping (paper Fig. 7)"
        )
        return True

    def act(self, cmd: tuple) -> None:
        """Send the command and let one period pass."""
        self.log["cmd"][-1] = np.asarray(self.robot.move(*cmd), dtype=float)
        self.session.sleep(self._period)

    def _end(self, status: str, message: str) -> None:
        self.status, self.message, self.done = status, message, True
        return None

    # ------------------------------------------------------------------ the loop

    def step(self) -> bool:
        """One control period through the phases; False once the run has ended."""
        if self.done:
            return False
        clock, spent = self.clock, self.phase_seconds
        t = clock()
        reading = self.sense()
        t1 = clock()
        per = self.perceive(reading)
        t2 = clock()
        self.estimate(reading, per)
        t3 = clock()
        self.record(reading.points)
        self.last_points = reading.points
        t4 = clock()
        cmd = self.command(reading, per)
        go = cmd is not None and not self.stop_rule()
        t5 = clock()
        if go:
            self.act(cmd)
        t6 = clock()
        for name, dt in zip(
            PHASES, (t1 - t, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5), strict=True
        ):
            spent[name] += dt
        if go:
            self.k += 1
            if self.k >= self.max_steps:
                X = self.slam.pose
                rest = float(np.hypot(*(X[:2] - self.line.end)))
                self._end(
                    "timeout",
                    f"goal not reached within the budget ({self.max_steps} steps, "
                    f"{self.max_steps * self.cfg.period:.0f} s): the estimate is still "
                    f"{rest:.2f} m from the goal {self.line.end.round(2).tolist()}"
                    " - is it reachable?",
                )
        return not self.done

    def finish(self) -> MissionResult:
        """Stop the robot, record its final pose, and gather the :class:`MissionResult`."""
        self.robot.stop()
        self.session.sleep(self.cfg.period)
        reading_odo = self.robot.odometry()
        delta = between(self.odo_prev, reading_odo)
        self.odo_prev = reading_odo
        self.predict(delta)
        self.record(self.last_points)
        return self._result()

    def _result(self) -> MissionResult:
        log, sim, slam = self.log, self.sim, self.slam
        means, lcovs = slam.landmarks()
        result = MissionResult(
            status=self.status,
            message=self.message,
            scenario=self.scen.name,
            seed=self.seed,
            config=self.cfg,
            times=np.array(log["t"]),
            est_path=np.array(log["est"]),
            est_cov=np.array(log["cov"]),
            odo_path=np.array(log["odo"]),
            true_path=np.array(log["truth"]) if log["truth"] else None,
            reference=self.line.points,
            commands=np.array(log["cmd"]),
            landmarks=means,
            landmark_covs=lcovs,
            true_landmarks={
                int(lm.id): np.asarray(lm.shape.center, dtype=float) for lm in self.scen.landmarks
            },
            collisions=int(sim.getCollisions()) if sim is not None else 0,
            objects_moved=int(sim.getObjectsMoved()) if sim is not None else 0,
            avoid_events=int(self.reflex.total_triggers) + self.vfh_hold.events,
            updates=slam.updates,
            rejected=slam.rejected,
            nis=slam.nis,
            min_clearance=self.min_clear,
            walk_bias=slam.walk_bias,
            walk_bias_cov=slam.walk_bias_cov,
        )
        result.metrics = mission_metrics(result)
        if self.record_scans:
            result.metrics["scans"] = self.scans
        return result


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
        in simulation, the true landmark positions; default: the simulation's own scenario, by
        name (``NaoTeachSim.getScenario()``) — pass it for a scenario that is not shipped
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
    run = MissionRun(session, scenario, config, steps, seed, record_scans=record_scans)
    while run.step():
        pass
    return run.finish()
