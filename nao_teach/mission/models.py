"""The models the mission's filter runs on: the reference path, the odometry's noise (Q) and
the walk's systematic errors as states (beyond the paper), the open-loop plan of the paper's
constant input.
"""

from __future__ import annotations

import math

import numpy as np

from nao_teach.geometry import wrap_angle

__all__ = [
    "reference_path",
    "odometry_noise",
    "WALK_BIAS_NAMES",
    "walk_bias_prior",
    "walk_bias_jacobian",
    "open_loop_plan",
]

Array = np.ndarray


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


def odometry_noise(delta_R, config, *, bias_states: bool = False) -> Array:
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
    d = float(np.hypot(delta_R[0], delta_R[1]))  # (math.hypot differs in the last bit at times)
    dth = abs(float(delta_R[2]))
    # a MissionConfig's noise group, read directly: its flat aliases cost a __getattr__ each
    c = getattr(config, "noise", config)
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
    # diag([var_xy, var_xy, var_th]) + 1e-12 I, built at once: numpy calls cost more than this
    v, w = var_xy + 1e-12, var_th + 1e-12
    return np.array([[v, 0.0, 0.0], [0.0, v, 0.0], [0.0, 0.0, w]])


#: the walk-bias states: stride scale [-], sideways creep [m/m], heading drift [rad/m], turn
#: scale [-]; in the state right after the pose, as two pseudo-landmark slots (index 0 and 1),
#: so every landmark function that takes a ``3 + 2L`` state handles them unchanged.
WALK_BIAS_NAMES = ("stride_scale", "lateral_per_m", "heading_per_m", "turn_scale")


def walk_bias_prior(config) -> Array:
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
    dx, dy, dth = np.asarray(delta_R, dtype=float)[:3].tolist()
    d = math.hypot(dx, dy)
    return np.array([[dx, 0.0, 0.0, 0.0], [dy, d, 0.0, 0.0], [0.0, 0.0, d, dth]])


def open_loop_plan(path: Array, start_theta: float, u0: float, wz: float) -> list[tuple]:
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
