"""The paper's PI closed-loop controller (Wen et al. 2014, §2.3, Fig. 3, Table 3).

The printed law, for an error ``e`` between where the robot should be and where the EKF says it
is::

    if |e| > eps:  U = kp * (e + (T / Ti) * sum(e))
    else:          U = U0                         (the constant input, U0 = 0.1)

with ``kp = 0.8``, ``Ti = 5.5`` s, ``U0 = 0.1`` (Table 3), ``T`` the control period [s] and
``eps`` a user threshold. :func:`pi_step` is that law, one step at a time; the running sum
``integral`` is Σe *including* the current step and is accumulated on both branches (the paper
sums every error it has seen). Beyond the paper, and switched off by default so that the plain
function is the paper's law:

* **output limits** — ``u_min``/``u_max`` clip ``U`` (e.g. to NAO's walk limits,
  :data:`NAO_WALK_LIMITS`);
* **anti-windup** by conditional integration ("clamping"): when the unclipped output saturates
  and the error would push it further into saturation, this step's error is *not* added to the
  sum. Without it, a long saturated walk piles up Σe and the robot overshoots its goal.

How the mission applies the law (one :class:`PIController` per axis, errors between the
reference path and the EKF estimate, see :func:`path_errors`):

* **along-track** ``e_s`` = path length still to go from the estimate's projection to the goal
  [m] → forward speed ``vx`` [m/s], clipped to ``[0, U0]``. The paper's ``U0 = 0.1`` is the
  *nominal forward command*: the open-loop runs walk at ``vx = U0`` throughout, and in closed
  loop it is the cruise speed, because far from the goal ``kp * e_s`` exceeds it and is clipped
  back to it. Inside the dead band (``|e_s| <= eps``) the printed law would command ``U0``
  again; the mission has arrived there and stops instead.
* **cross-track** ``e_y`` = signed lateral offset of the path from the estimate, in R (left
  positive) [m] → sideways speed ``vy`` [m/s] (NAO walks sideways). ``U0 = 0``: inside the dead
  band no correction.
* **heading** ``e_θ`` = wrapped path direction minus estimated heading [rad] → turn rate ``wz``
  [rad/s]. ``U0 = 0`` likewise.

Examples
--------
>>> u, s = pi_step(0.5, 0.0)          # |e| > eps: PI branch, Σe = 0.5
>>> round(u, 6), s
(0.407273, 0.5)
>>> pi_step(0.01, 0.5)                # |e| <= eps: U = U0, the sum still grows
(0.1, 0.51)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from nao_teach.geometry import Polyline, wrap_angle_scalar

__all__ = [
    "PIConfig",
    "PIController",
    "WalkVelocityLimits",
    "NAO_WALK_LIMITS",
    "pi_step",
    "path_errors",
    "PathErrors",
    "PathFollowerConfig",
    "PathFollower",
]


@dataclass(frozen=True)
class WalkVelocityLimits:
    """NAO's walk limits as velocities in R (DESIGN §4: top speed about 0.1 m/s forward).

    ``vx`` [m/s] forward, ``vy`` [m/s] sideways, ``wz`` [rad/s] turning. MaxStepY = 0.16 m
    includes the feet's own separation (~0.09 m), so sideways walking is about half as fast as
    forward; MaxStepTheta = 0.524 rad per step at ~1 step/s gives the turn rate.
    """

    vx: float = 0.1
    vy: float = 0.05
    wz: float = 0.5


#: Default walk limits used to clip controller outputs.
NAO_WALK_LIMITS = WalkVelocityLimits()


def pi_step(
    e,
    integral,
    kp: float = 0.8,
    Ti: float = 5.5,
    T: float = 0.1,
    eps: float = 0.05,
    u0=0.1,
    *,
    u_min=None,
    u_max=None,
    anti_windup: bool = False,
):
    """One step of the paper's PI law (§2.3), optionally clipped and with anti-windup.

    Parameters
    ----------
    e : float or (n,) array
        Error ``x_ref - x_est`` this step (units of the controlled axis, e.g. m or rad).
        Arrays are handled element-wise (one controller per element).
    integral : float or (n,) array
        Σe of the previous steps (same units as ``e``).
    kp : float
        Proportional gain (Table 3: 0.8), output units per error unit.
    Ti : float
        Integral time [s] (Table 3: 5.5), > 0.
    T : float
        Control period [s], > 0.
    eps : float
        Threshold ε (≥ 0): the PI branch runs when ``|e| > eps``.
    u0 : float or (n,) array
        The constant output of the dead band (Table 3: 0.1).
    u_min, u_max : float, array or None
        Output limits (``None``: unbounded). Applied to both branches.
    anti_windup : bool
        If True, skip this step's error in Σe when the unclipped PI output is saturated and the
        error has the sign that drives it further out (conditional integration).

    Returns
    -------
    u : float or (n,) array
        Output ``U``.
    integral : float or (n,) array
        The new Σe, including this step's ``e`` (unless anti-windup held it).

    Raises
    ------
    ValueError
        If ``e``, ``integral``, ``kp`` or ``u0`` is not finite, ``Ti``/``T`` not > 0, ``eps``
        < 0, a limit is NaN, or ``u_min > u_max``.
    """
    if not (Ti > 0 and T > 0):
        raise ValueError(f"pi_step: Ti and T must be > 0, got Ti={Ti!r}, T={T!r}")
    if not eps >= 0:
        raise ValueError(f"pi_step: eps must be >= 0, got {eps!r}")
    # Called every control period: plain math on floats, numpy only for array arguments.
    if not math.isfinite(kp):
        raise ValueError(f"pi_step: kp must be finite, got kp={kp!r}")
    if not (math.isfinite(u0) if isinstance(u0, (int, float)) else np.all(np.isfinite(u0))):
        raise ValueError(f"pi_step: u0 must be finite, got u0={u0!r}")
    _check_limits("pi_step", u_min, u_max)
    if _all_scalars(e, integral, u0, u_min, u_max):
        return _pi_step_scalar(e, integral, kp, Ti, T, eps, u0, u_min, u_max, anti_windup)
    scalar = np.ndim(e) == 0 and np.ndim(integral) == 0 and np.ndim(u0) == 0
    e_a = np.asarray(e, dtype=float)
    s_prev = np.asarray(integral, dtype=float)
    if not (np.all(np.isfinite(e_a)) and np.all(np.isfinite(s_prev))):
        raise ValueError(
            f"pi_step: error and integral must be finite, got e={e!r}, sum={integral!r}"
        )
    lo = -np.inf if u_min is None else np.asarray(u_min, dtype=float)
    hi = np.inf if u_max is None else np.asarray(u_max, dtype=float)

    s_new = s_prev + e_a  # Σe including this step
    active = np.abs(e_a) > eps
    u_raw = kp * (e_a + (T / Ti) * s_new)
    if anti_windup:
        # Conditional integration: do not integrate when saturated in the direction of e.
        wind = ((u_raw > hi) & (e_a * kp > 0)) | ((u_raw < lo) & (e_a * kp < 0))
        s_new = np.where(active & wind, s_prev, s_new)
        u_raw = kp * (e_a + (T / Ti) * s_new)
    u = np.where(active, u_raw, np.asarray(u0, dtype=float))
    u = np.clip(u, lo, hi)
    if scalar:
        return float(u), float(s_new)
    return u, s_new


def _all_scalars(*values) -> bool:
    """True when every value is a Python/numpy float or int, or None (no arrays)."""
    return all(v is None or isinstance(v, (float, int)) for v in values)


def _pi_step_scalar(e, integral, kp, Ti, T, eps, u0, u_min, u_max, anti_windup):
    """:func:`pi_step` on floats (called every control period): the same operations in the
    same order as the array path, so the same numbers, without numpy's per-call overhead."""
    if not (math.isfinite(e) and math.isfinite(integral)):
        raise ValueError(
            f"pi_step: error and integral must be finite, got e={e!r}, sum={integral!r}"
        )
    lo = -math.inf if u_min is None else float(u_min)
    hi = math.inf if u_max is None else float(u_max)
    e, integral = float(e), float(integral)
    s_new = integral + e  # Σe including this step
    active = abs(e) > eps
    u_raw = kp * (e + (T / Ti) * s_new)
    if anti_windup and active and ((u_raw > hi and e * kp > 0) or (u_raw < lo and e * kp < 0)):
        s_new = integral  # conditional integration: saturated in the direction of e
        u_raw = kp * (e + (T / Ti) * s_new)
    u = u_raw if active else float(u0)
    return min(max(u, lo), hi), s_new


def _check_limits(who: str, u_min, u_max) -> None:
    """Raise ValueError if a limit is NaN or ``u_min > u_max`` (``None`` = unbounded)."""
    for name, v in (("u_min", u_min), ("u_max", u_max)):
        if v is not None and (
            math.isnan(v) if isinstance(v, (int, float)) else np.any(np.isnan(np.asarray(v)))
        ):
            raise ValueError(f"{who}: {name} must not be NaN, got {name}={v!r}")
    if u_min is not None and u_max is not None:
        bad = u_min > u_max  # a bool for floats, an array for arrays
        if bad is True or (bad is not False and np.any(bad)):
            raise ValueError(
                f"{who}: u_min must be <= u_max, got u_min={u_min!r} > u_max={u_max!r}"
            )


@dataclass(frozen=True)
class PIConfig:
    """Settings of one PI axis (paper Table 3 defaults).

    ``kp`` gain, ``Ti`` [s], ``T`` control period [s], ``eps`` threshold, ``u0`` dead-band
    output, ``u_min``/``u_max`` output limits (None = unbounded), ``anti_windup`` switch.
    """

    kp: float = 0.8
    Ti: float = 5.5
    T: float = 0.1
    eps: float = 0.05
    u0: float = 0.1
    u_min: float | None = None
    u_max: float | None = None
    anti_windup: bool = False

    def __post_init__(self) -> None:
        if not (self.Ti > 0 and self.T > 0):
            raise ValueError(f"PIConfig: Ti and T must be > 0, got Ti={self.Ti}, T={self.T}")
        if not self.eps >= 0:
            raise ValueError(f"PIConfig: eps must be >= 0, got {self.eps}")
        for name in ("kp", "u0"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(
                    f"PIConfig: {name} must be finite, got {name}={getattr(self, name)}"
                )
        _check_limits("PIConfig", self.u_min, self.u_max)
        # Checked here once: a controller on floats may skip pi_step's checks of the settings.
        scalars = _all_scalars(self.kp, self.u0, self.u_min, self.u_max)
        object.__setattr__(self, "_scalar", scalars)


@dataclass
class PIController:
    """A PI axis with its running sum: a thin stateful wrapper around :func:`pi_step`.

    Examples
    --------
    >>> c = PIController(PIConfig(eps=0.0, u_max=0.1, anti_windup=True))
    >>> c.step(2.0)      # saturated: clipped to 0.1, and Σe not grown
    0.1
    >>> c.integral
    0.0
    """

    config: PIConfig = field(default_factory=PIConfig)
    integral: float = 0.0
    #: Optional replacement of the law with :func:`pi_step`'s first seven arguments, e.g. a
    #: student's ``ex06.pi_step(e, integral, kp, Ti, T, eps, u0) -> (u, integral)``; limits and
    #: anti-windup are then applied around it.
    law: Callable | None = None

    def step(self, e: float) -> float:
        """Output ``U`` for error ``e`` (updates the running sum)."""
        c = self.config
        if self.law is not None:
            prev = self.integral
            u, s = self.law(float(e), prev, c.kp, c.Ti, c.T, c.eps, c.u0)
            u, s = float(u), float(s)
            hi = np.inf if c.u_max is None else c.u_max
            lo = -np.inf if c.u_min is None else c.u_min
            if c.anti_windup and abs(e) > c.eps and ((u > hi and e > 0) or (u < lo and e < 0)):
                s = prev  # conditional integration around the plugged-in law
            self.integral = s
            return float(np.clip(u, lo, hi))
        if type(e) is float and type(self.integral) is float and getattr(c, "_scalar", False):
            # pi_step on floats with settings PIConfig has checked: its float law directly
            u, self.integral = _pi_step_scalar(
                e, self.integral, c.kp, c.Ti, c.T, c.eps, c.u0, c.u_min, c.u_max, c.anti_windup
            )
            return u
        u, self.integral = pi_step(
            e,
            self.integral,
            kp=c.kp,
            Ti=c.Ti,
            T=c.T,
            eps=c.eps,
            u0=c.u0,
            u_min=c.u_min,
            u_max=c.u_max,
            anti_windup=c.anti_windup,
        )
        return u

    def reset(self) -> None:
        """Forget the running sum (e.g. after an avoidance manoeuvre)."""
        self.integral = 0.0


# --------------------------------------------------------------------------- path errors


@dataclass(frozen=True)
class PathErrors:
    """Errors of an estimated pose against a reference polyline.

    ``along`` [m]: path length still to go from the projection to the end; ``cross`` [m]:
    signed lateral offset of the path from the robot, in R (left positive), i.e. the sideways
    move that would put the robot on the path; ``heading`` [rad]: path direction at the
    look-ahead point minus robot heading, wrapped; ``s`` [m]: arc length of the projection;
    ``segment``: index of the segment projected on; ``distance`` [m]: unsigned distance to path.
    """

    along: float
    cross: float
    heading: float
    s: float
    segment: int
    distance: float


def path_errors(X_WR, path, lookahead: float = 0.0, s_min: float = 0.0) -> PathErrors:
    """Along-track, cross-track and heading errors of pose ``X_WR`` against a polyline.

    Parameters
    ----------
    X_WR : (3,) estimated robot pose in W [m, m, rad]
    path : (K, 2) reference polyline in W [m], K >= 2 (start ... goal), or a
        :class:`~nao_teach.geometry.Polyline` (built once, cheaper when called every period)
    lookahead : float
        The heading reference is the path direction at arc length ``s + lookahead`` [m].
    s_min : float
        Only project onto the part of the path beyond this arc length [m] (monotone progress,
        so a path that comes back on itself is not short-cut).

    Returns
    -------
    PathErrors
    """
    X = np.asarray(X_WR, dtype=float)
    line = path if isinstance(path, Polyline) else Polyline(path)
    s, j, t, foot, dist = line.project(X[:2], s_min)
    # Plain floats from here: a handful of scalars, where numpy's per-call cost dominates.
    x, y, th = X[:3].tolist()
    fx, fy = foot.tolist()
    # Signed offset of the path from the robot, expressed in R's y axis (left positive):
    # the vector robot -> foot in W, turned into R.
    cross = -math.sin(th) * (fx - x) + math.cos(th) * (fy - y)
    # Along the path beyond the end: negative along-track error (overshoot).
    along = float(line.length) - s
    if j == len(line.seg_len) - 1 and t >= 1.0:
        along -= float(np.dot(X[:2] - foot, line.d[j] / line.seg_len[j]))
    # Heading reference at the look-ahead arc length.
    psi = float(line.direction_at(s + max(lookahead, 0.0)))
    heading = wrap_angle_scalar(psi - th)
    return PathErrors(along=along, cross=cross, heading=heading, s=s, segment=j, distance=dist)


@dataclass(frozen=True)
class PathFollowerConfig:
    """The three PI axes of the mission's path follower and their output limits.

    ``along``/``cross``/``heading`` are :class:`PIConfig` for ``vx``, ``vy``, ``wz``; their
    ``T`` is overwritten by ``period``. ``limits`` are the walk limits (outputs are clipped to
    them). ``lookahead`` [m] for the heading reference; ``aim_gain`` [rad/m] turns the robot
    toward the path when the lateral error is large (``heading_ref += atan(aim_gain*e_y)``).
    ``u0`` is the paper's constant input (nominal forward speed, m/s).
    """

    period: float = 0.1
    u0: float = 0.1
    along: PIConfig = PIConfig(eps=0.02, u0=0.0, anti_windup=True)
    cross: PIConfig = PIConfig(kp=0.8, eps=0.01, u0=0.0, anti_windup=True)
    heading: PIConfig = PIConfig(kp=0.8, eps=0.02, u0=0.0, anti_windup=True)
    limits: WalkVelocityLimits = NAO_WALK_LIMITS
    lookahead: float = 0.15
    aim_gain: float = 1.5


class PathFollower:
    """Closed-loop path following with one paper PI law per axis (along, cross, heading).

    ``law`` optionally replaces :func:`pi_step` (see :attr:`PIController.law`).
    ``command(X_WR_est)`` returns ``(vx, vy, wz)`` in R (m/s, m/s, rad/s) and the
    :class:`PathErrors` it used. See the module docstring for how ``U0`` maps to each axis.
    """

    def __init__(
        self, path, config: PathFollowerConfig | None = None, law: Callable | None = None
    ) -> None:
        #: the reference path (one :class:`~nao_teach.geometry.Polyline`, built once)
        self.line = path if isinstance(path, Polyline) else Polyline(path)
        self.path = self.line.points
        self.config = config or PathFollowerConfig()
        c = self.config
        lim = c.limits
        self.along = PIController(
            replace(c.along, T=c.period, u_min=0.0, u_max=min(c.u0, lim.vx)), law=law
        )
        self.cross = PIController(
            replace(c.cross, T=c.period, u_min=-lim.vy, u_max=lim.vy), law=law
        )
        self.heading = PIController(
            replace(c.heading, T=c.period, u_min=-lim.wz, u_max=lim.wz), law=law
        )
        self.s_progress = 0.0

    def reset(self) -> None:
        """Forget the three running sums (e.g. after an avoidance manoeuvre)."""
        self.along.reset()
        self.cross.reset()
        self.heading.reset()

    def errors(self, X_WR) -> PathErrors:
        """:func:`path_errors` with this follower's look-ahead and monotone progress."""
        err = path_errors(X_WR, self.line, self.config.lookahead, s_min=self.s_progress - 0.3)
        self.s_progress = max(self.s_progress, err.s)
        return err

    def command(self, X_WR) -> tuple[tuple[float, float, float], PathErrors]:
        """Velocity command in R for estimated pose ``X_WR`` (3,), and the errors used."""
        err = self.errors(X_WR)
        return self.control(err), err

    def control(self, err: PathErrors) -> tuple[float, float, float]:
        """The three PI laws on the errors ``err`` of :meth:`errors`: ``(vx, vy, wz)`` in R."""
        c = self.config
        vx = self.along.step(err.along)
        vy = self.cross.step(err.cross)
        e_th = wrap_angle_scalar(err.heading + math.atan(c.aim_gain * err.cross))
        wz = self.heading.step(e_th)
        # Do not walk forward while facing far off the path direction (turn first).
        vx *= max(0.0, math.cos(e_th))
        return (vx, vy, wz)
