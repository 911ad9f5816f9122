# WRONG ON PURPOSE (tests/unit/test_grading.py): control_step never looks at the sonars.
"""Exercise 08 — the loop of paper Fig. 7: put the pieces together and walk to the goal.

Every control period T (0.1 s, the laser's rate) the NAO of the paper::

    reads its odometry         → the increment delta_R since the last period (exercise 01)
    looks (camera + laser)     → landmark measurements z = [r, φ] with their ids, and
                                 obstacles (exercises 02–03; here nao_teach.mission.perceive)
    estimates (EKF-SLAM)       → predict with delta_R; update with each known landmark; add
                                 each new one (exercise 05)
    decides                    → at the goal? stop.  An obstacle inside the security distance?
                                 the sonar reflex (exercise 07).  Else the PI law steers it
                                 towards the goal (exercise 06)
    moves                      → ALMotion.move(vx, vy, wz)

The *pieces* are functions with the exercises' signatures, gathered in a
:class:`nao_teach.mission.MissionSteps`: yours (``exercises/ex05_ekf_slam.py``, ...) or the
package's. The same pieces also drop into the package's full mission
(:func:`nao_teach.mission.run_mission`), which adds what a real robot needs on top (gating of
outliers, confirmation of new landmarks, a path follower, a stop-and-turn state machine).

Frames and units: poses ``[x, y, θ]`` in W (m, rad); measurements in R; speeds in R (m/s,
rad/s). Everything runs on a NAOqi-shaped session, ``nao_teach.connect("sim://aisl_lab")`` or a
real NAO.
"""

from __future__ import annotations

import numpy as np

from nao_teach.control.pi import pi_step as package_pi_step
from nao_teach.geometry import between, wrap_angle
from nao_teach.mission import MissionConfig, MissionSteps, odometry_noise
from nao_teach.robot import Robot


def mission_steps(
    predict=None, update=None, add_landmark=None, pi_step=None, avoid=None
) -> MissionSteps:
    """Gather your functions into the pieces of the loop.

    Parameters
    ----------
    predict, update, add_landmark : your exercise 05 functions, or None for the package's
    pi_step : your exercise 06 function, or None for the package's law
    avoid : your exercise 07 function, or None for the package's reflex

    Returns
    -------
    MissionSteps
        ``nao_teach.mission.MissionSteps`` with each given function in its field and the
        package's default in the others (build it with only the keywords that are not None).
    """
    given = {
        "predict": predict,
        "update": update,
        "add_landmark": add_landmark,
        "pi_step": pi_step,
        "avoid": avoid,
    }
    return MissionSteps(**{k: f for k, f in given.items() if f is not None})


def slam_step(
    x: np.ndarray,
    P: np.ndarray,
    index: dict,
    delta_R: np.ndarray,
    Q: np.ndarray,
    measurements: list,
    steps: MissionSteps,
) -> tuple[np.ndarray, np.ndarray, dict]:
    """One period of the estimation of Fig. 7.

    1. ``x, P = steps.predict(x, P, delta_R, Q)``;
    2. then, in order, for each measurement ``(id, z, R)``:

       * ``id is None`` — an obstacle the camera did not recognise: not used;
       * ``id`` already in ``index`` — ``x, P = steps.update(x, P, z, index[id], R)``;
       * a new ``id`` — ``x, P = steps.add_landmark(x, P, z, R)`` and the new landmark's
         number ``j`` (0 for the first, 1 for the second, ...) goes into the index.

    A piece may return more than ``(x, P)`` (the package's ``update`` also returns the NIS):
    keep the first two values.

    Parameters
    ----------
    x : (n,) state ``[x, y, θ, m1x, m1y, ...]``; P : (n, n) covariance
    index : dict ``{landmark id: j}``, landmark ``j`` at ``x[3+2j : 5+2j]``
    delta_R : (3,) odometry increment in R; Q : (3, 3) its covariance
    measurements : list of ``(id, z (2,), R (2, 2))``
    steps : MissionSteps (``predict``, ``update``, ``add_landmark``)

    Returns
    -------
    x, P : the new state and covariance
    index : a new dict (the argument is not modified)
    """
    index = dict(index)
    x, P = steps.predict(x, P, delta_R, Q)[:2]
    for lid, z, R in measurements:
        if lid is None:
            continue
        if lid in index:
            x, P = steps.update(x, P, z, index[lid], R)[:2]
        else:
            x, P = steps.add_landmark(x, P, z, R)[:2]
            index[lid] = len(index)
    return np.asarray(x, dtype=float), np.asarray(P, dtype=float), index


def control_step(
    x: np.ndarray,
    goal: np.ndarray,
    integral: float,
    sonar_left: float,
    sonar_right: float,
    steps: MissionSteps,
    T: float = 0.1,
    security: float = 0.3,
    goal_tolerance: float = 0.05,
    speed: float = 0.1,
) -> tuple[np.ndarray, float, str]:
    """The decisions of Fig. 7 for one period, in this order.

    * **goal?** ``‖goal − [x, y]‖ < goal_tolerance`` → command ``[0, 0, 0]``, status
      ``"goal"``, integral unchanged;
    * **obstacle?** either sonar below ``security`` → ``vx, vtheta = steps.avoid(sonar_left,
      sonar_right, security)``, command ``[vx, 0, vtheta]``, status ``"avoid"``, integral
      unchanged;
    * **navigate**: the heading error ``e = wrap(atan2(g_y − y, g_x − x) − θ)`` feeds the PI
      law, ``wz, integral = pi(e, integral, kp=0.8, Ti=5.5, T=T, eps=0.02, u0=0.0)`` (``pi`` is
      ``steps.pi_step``, or the package's ``nao_teach.control.pi.pi_step`` when that is None);
      walk at ``vx = speed · max(0, cos e)`` (slow down to turn); status ``"navigate"``.

    Parameters
    ----------
    x : (n,) state (only the pose ``x[:3]`` is used)
    goal : (2,) or (3,) goal in W [m] (its heading, if any, is not used)
    integral : the PI law's running sum Σe
    sonar_left, sonar_right : sonar distances [m]
    steps : MissionSteps (``pi_step``, ``avoid``)
    T, security, goal_tolerance, speed : period [s], security distance [m], arrival radius
        [m], forward speed [m/s]

    Returns
    -------
    command : (3,) ``[vx, vy, wz]`` in R [m/s, m/s, rad/s]
    integral : float, the new Σe
    status : ``"goal"``, ``"avoid"`` or ``"navigate"``
    """
    pos, th = np.asarray(x[:2], dtype=float), float(x[2])
    g = np.asarray(goal, dtype=float)[:2]
    if np.hypot(*(g - pos)) < goal_tolerance:
        return np.zeros(3), integral, "goal"
    e = float(wrap_angle(np.arctan2(g[1] - pos[1], g[0] - pos[0]) - th))
    pi = steps.pi_step or package_pi_step
    wz, integral = pi(e, integral, kp=0.8, Ti=5.5, T=T, eps=0.02, u0=0.0)
    return np.array([speed * max(0.0, np.cos(e)), 0.0, float(wz)]), float(integral), "navigate"


def run(
    session, goal, steps: MissionSteps | None = None, max_time: float = 90.0, T: float = 0.1
) -> dict:
    """The loop of Fig. 7 on a NAOqi session, until the goal or ``max_time``.

    Set up: ``robot = nao_teach.robot.Robot(session)``; ``robot.wake_up()``; when the robot has
    a laser (``robot.has_laser``) switch it on (``session.service("ALLaser").laserON()``); start
    the EKF at ``x = robot.odometry()`` with ``P = 1e-6 · I`` (3×3) and an empty index.

    Each period: ``odo = robot.odometry()``, ``delta_R = nao_teach.geometry.between(previous,
    odo)`` and ``Q = nao_teach.mission.odometry_noise(delta_R, MissionConfig())``; ``scan =
    robot.laser_scan()``, ``marks = robot.landmarks()``, ``seen = steps.perceive(scan.points,
    marks, robot.mark_size)`` and the measurements ``[(m.id, m.z, m.R) for m in
    seen.landmarks]``; :func:`slam_step`; ``left, right = robot.sonar()``; :func:`control_step`;
    on ``"goal"`` stop (``robot.stop()``) and end; else ``robot.move(*command)`` and
    ``session.sleep(T)`` (the simulator's clock; on a robot, time passes by itself).

    Parameters
    ----------
    session : NAOqi session (``nao_teach.connect(...)``)
    goal : (2,) or (3,) goal in W [m]
    steps : MissionSteps (default: the package's pieces, ``mission_steps()``)
    max_time : budget [s] of (simulated) time; T : control period [s]

    Returns
    -------
    dict with ``"status"`` (``"goal"`` or ``"timeout"``), ``"x"``, ``"P"``, ``"index"`` (the
    final estimate and map) and ``"path"`` ((K, 3) estimated poses, one per period).
    """
    steps = steps or mission_steps()
    robot = Robot(session)
    robot.wake_up()
    if robot.has_laser:
        session.service("ALLaser").laserON()
    prev = robot.odometry()
    x, P, index = prev.copy(), np.eye(3) * 1e-6, {}
    integral, status, path = 0.0, "timeout", []
    config = MissionConfig()
    for _ in range(int(round(max_time / T))):
        odo = robot.odometry()
        delta_R = between(prev, odo)
        prev = odo
        Q = odometry_noise(delta_R, config)
        marks = robot.landmarks()
        points = robot.laser_scan().points if robot.has_laser else np.zeros((0, 2))
        seen = steps.perceive(points, marks, robot.mark_size)
        meas = [(m.id, m.z, m.R) for m in seen.landmarks]
        x, P, index = slam_step(x, P, index, delta_R, Q, meas, steps)
        path.append(x[:3].copy())
        left, right = robot.sonar()
        command, integral, what = control_step(x, goal, integral, left, right, steps, T=T)
        if what == "goal":
            status = "goal"
            break
        robot.move(*command)
        session.sleep(T)
    robot.stop()
    return {"status": status, "x": x, "P": P, "index": index, "path": np.array(path)}
