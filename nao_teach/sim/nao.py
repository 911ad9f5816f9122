"""The walking NAO: velocity commands, relative ``moveTo``, walking errors and odometry.

What the robot *believes* (its odometry, what ``ALMotion.getRobotPosition(True)`` reports) is the
integral of the commanded, clamped velocity with a little noise. What it *does* (the true body
velocity handed to :meth:`World.set_body_velocity`) is the command distorted by a walking-error
model, as a real NAO walking open loop on a lab floor (paper Fig. 2):

* a systematic **heading drift** [rad per metre walked] — the robot curves to one side;
* a systematic **speed scale** error — strides are a few per cent longer or shorter;
* a systematic **lateral creep** [m per metre walked];
* random **slip**: white noise on the body velocity (a random walk on the pose).

The systematic errors are drawn once from ``rng`` when the :class:`SimNao` is made (one robot on
one floor), the slip at every control tick, so a seed fixes everything. With the defaults a 2 m
open-loop walk ends, on average over seeds, ≈ 0.25 m from where the odometry believes it is
(paper Fig. 2 shows tens of centimetres; ``tests/unit/test_sim_nao.py`` checks 0.15–0.4 m).

Walk limits (:class:`WalkLimits`): NAOqi's *default* gait (MaxStepX 0.04 m, MaxStepY 0.14 m,
MaxStepTheta 0.349 rad, the 2.x locomotion page's Move config table) walks at top speeds of
≈ 0.1 m/s forward, 0.06 m/s backward, 0.07 m/s sideways and 0.5 rad/s turning; other gaits
scale them (``nao_teach.naoqi.services.gait``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nao_teach.checks import is_finite_real as _is_num
from nao_teach.checks import real as _real
from nao_teach.geometry import compose, wrap_angle, wrap_angle_scalar

from .world import World

__all__ = ["WalkLimits", "WalkErrorModel", "SimNao"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class WalkLimits:
    """NAO's walk limits; commands are clamped to ``[-max_vx_back, max_vx] × ±max_vy × ±max_wz``.

    Attributes
    ----------
    max_step_x, max_step_y, max_step_theta : NAOqi MaxStepX [m], MaxStepY [m], MaxStepTheta [rad]
    max_vx : top forward speed [m/s]; max_vx_back : top backward speed [m/s] (> 0)
    max_vy : top lateral speed [m/s]; max_wz : top turn rate [rad/s]
    """

    max_step_x: float = 0.04
    max_step_y: float = 0.14
    max_step_theta: float = 0.349
    max_vx: float = 0.1
    max_vx_back: float = 0.06
    max_vy: float = 0.07
    max_wz: float = 0.5

    def clamp(self, v: Any) -> Array:
        """Clamp a body velocity ``[vx, vy, wz]`` (3,) to the limits."""
        vx, vy, wz = (float(x) for x in v)
        return np.array(
            [
                min(max(vx, -self.max_vx_back), self.max_vx),
                min(max(vy, -self.max_vy), self.max_vy),
                min(max(wz, -self.max_wz), self.max_wz),
            ]
        )


@dataclass(frozen=True)
class WalkErrorModel:
    """How the true walk differs from the command (defaults reproduce paper Fig. 2's drift).

    Attributes
    ----------
    heading_drift_mean, heading_drift_std : systematic yaw drift per metre walked [rad/m]
    speed_scale_std : systematic relative error of the stride length [-]
    turn_scale_std : systematic relative error of the turn rate [-]
    lateral_drift_std : systematic sideways creep per metre walked [m/m]
    slip_xy, slip_theta : random slip, white-noise density on the velocity [m/√s], [rad/√s]
    odometry_noise : relative noise of the odometry increments [-] (the belief's own noise)
    """

    heading_drift_mean: float = 0.0
    heading_drift_std: float = 0.12
    speed_scale_std: float = 0.05
    turn_scale_std: float = 0.05
    lateral_drift_std: float = 0.04
    slip_xy: float = 0.008
    slip_theta: float = 0.01
    odometry_noise: float = 0.01

    @classmethod
    def perfect(cls) -> WalkErrorModel:
        """No walking error at all: truth follows the command exactly, odometry is exact."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class SimNao:
    """The simulated NAO's legs: commands, the walking-error model and odometry.

    Parameters
    ----------
    world : World (the robot body it drives)
    limits : WalkLimits
    errors : WalkErrorModel
    rng : numpy Generator; defaults to ``world.rng``
    control_dt : control tick [s]; :meth:`step` splits longer steps into ticks

    Notes
    -----
    :meth:`step` advances the world too (it calls ``world.step``); drive the simulation through
    ``SimNao.step`` and never also call ``world.step`` for the same interval.
    """

    #: move_to is done when the odometry is within these of the target [m], [rad]
    POS_TOL = 1e-3
    ANG_TOL = 2e-3

    def __init__(
        self,
        world: World,
        limits: WalkLimits | None = None,
        errors: WalkErrorModel | None = None,
        rng: np.random.Generator | None = None,
        *,
        control_dt: float = 0.1,
    ) -> None:
        self.world = world
        self.limits = limits or WalkLimits()
        self.errors = errors if errors is not None else WalkErrorModel()
        self.rng = rng if rng is not None else world.rng
        if not (_is_num(control_dt) and control_dt > 0):
            raise ValueError(
                f"SimNao: control_dt must be a finite number > 0 s, got {control_dt!r}"
            )
        self.control_dt = float(control_dt)
        e = self.errors
        # Systematic errors of this robot on this floor, drawn once (see module doc).
        self.heading_drift = float(
            e.heading_drift_mean + e.heading_drift_std * self.rng.standard_normal()
        )
        self.speed_scale = float(1.0 + e.speed_scale_std * self.rng.standard_normal())
        self.turn_scale = float(1.0 + e.turn_scale_std * self.rng.standard_normal())
        self.lateral_drift = float(e.lateral_drift_std * self.rng.standard_normal())
        self._odo = np.asarray(world.scenario.start, dtype=float).copy()
        self._odo[2] = float(wrap_angle(self._odo[2]))
        self._v_cmd = np.zeros(3)
        self._target: Array | None = None  # move_to target in the odometry frame
        self._reached = True  # the last move_to ended at its target (not stopped)

    # ------------------------------------------------------------------------------ commands

    def move(self, vx: float, vy: float, wz: float) -> None:
        """Walk with body velocity ``(vx, vy, wz)`` [m/s, m/s, rad/s] in R, clamped to the limits.

        Non-blocking, as ``ALMotion.move``; cancels a ``move_to``. All zeros stops.
        """
        if type(vx) is type(vy) is type(wz) is float and math.isfinite(vx + vy + wz):
            v: Any = (vx, vy, wz)  # plain finite floats (each control period): no array
        else:
            v = _finite3("SimNao.move", vx, vy, wz)
        self._target = None
        self._reached = False
        self._v_cmd = self.limits.clamp(v)

    def move_toward(self, x: float, y: float, theta: float) -> None:
        """``ALMotion.moveToward``: normalised velocity, each in [-1, 1] of the top speed."""
        v = _finite3("SimNao.move_toward", x, y, theta)
        if np.any(np.abs(v) > 1.0):
            raise ValueError(f"SimNao.move_toward: arguments must be in [-1, 1], got {v.tolist()}")
        lim = self.limits
        vx = v[0] * (lim.max_vx if v[0] >= 0 else lim.max_vx_back)
        self.move(vx, v[1] * lim.max_vy, v[2] * lim.max_wz)

    def move_to(self, x: float, y: float, theta: float) -> None:
        """Walk to ``(x, y, theta)`` [m, m, rad] given in R, relative to the current *odometry*.

        Done (``is_active()`` false) when the odometry reaches the target; the true pose then
        differs by the walking error, as on a real NAO. Non-blocking here: the caller steps.
        """
        d = _finite3("SimNao.move_to", x, y, theta)
        self._target = compose(self._odo, d)
        self._reached = False
        self._v_cmd = np.zeros(3)

    def stop(self) -> None:
        """Stop walking (``ALMotion.stopMove``)."""
        if self._target is not None:
            self._reached = False
        self._target = None
        self._v_cmd = np.zeros(3)

    def is_active(self) -> bool:
        """True while walking (a move_to in progress or a non-zero velocity command)."""
        return self._target is not None or bool(self._v_cmd.any())

    def reached(self) -> bool:
        """True when the last :meth:`move_to` ended at its target (False while walking, after
        :meth:`stop` cut it short, or after a :meth:`move`)."""
        return self._reached and self._target is None

    def odometry(self) -> Array:
        """Believed pose X_WR (3,) — what ``getRobotPosition(True)`` reports (not the truth)."""
        return self._odo.copy()

    def velocity(self) -> Array:
        """Commanded body velocity ``[vx, vy, wz]`` in R (3,) — ``getRobotVelocity()``."""
        return self._v_cmd.copy()

    def target(self) -> Array | None:
        """The current move_to target in the odometry frame (3,), or None."""
        return None if self._target is None else self._target.copy()

    # ------------------------------------------------------------------------------ stepping

    def step(self, dt: float) -> None:
        """Advance robot and world by ``dt`` [s] in control ticks of at most ``control_dt``.

        ``dt`` is a real number (``int``, ``float``, a numpy integer/floating scalar); a bool,
        a string, NaN, ±inf or a negative value is a ``ValueError``.
        """
        if not (_is_num(dt) and dt >= 0):
            raise ValueError(f"SimNao.step: dt must be a finite number >= 0 s, got {dt!r}")
        dt = float(dt)
        n = max(1, math.ceil(dt / self.control_dt - 1e-9)) if dt > 0 else 0
        h = dt / n if n else 0.0
        for _ in range(n):
            self._tick(h)

    def _move_to_command(self, h: float) -> Array:
        """Velocity that brings the odometry to the target: all axes finish together."""
        assert self._target is not None
        ox, oy, oth = (float(v) for v in self._odo)
        tx, ty, tth = (float(v) for v in self._target)
        c, s = math.cos(oth), math.sin(oth)
        dx, dy = tx - ox, ty - oy
        ex, ey = c * dx + s * dy, -s * dx + c * dy
        eth = float(wrap_angle(tth - oth))
        if math.hypot(ex, ey) < self.POS_TOL and abs(eth) < self.ANG_TOL:
            self._target = None
            self._reached = True
            return np.zeros(3)
        lim = self.limits
        vx_max = lim.max_vx if ex >= 0 else lim.max_vx_back
        # Time each axis needs at top speed; the slowest sets the pace (NAO's omni walk), and
        # never less than one tick, so the last tick lands on the target without overshoot.
        T = max(abs(ex) / vx_max, abs(ey) / lim.max_vy, abs(eth) / lim.max_wz, h)
        return lim.clamp((ex / T, ey / T, eth / T))

    def _tick(self, h: float) -> None:
        # Plain floats: this runs ~50 times per simulated second (speed budget, DESIGN §10).
        if self._target is not None:
            self._v_cmd = self._move_to_command(h)
        vx_c, vy_c, wz_c = self._v_cmd.tolist()
        e = self.errors
        moving = vx_c != 0.0 or vy_c != 0.0 or wz_c != 0.0
        if moving:
            # Belief: the commanded motion, with a little relative noise on the increment.
            n = (
                self.rng.standard_normal(6).tolist()
                if (e.odometry_noise or e.slip_xy or e.slip_theta)
                else _ZERO6
            )
            k = e.odometry_noise
            dx, dy, dth = (
                vx_c * h * (1 + k * n[0]),
                vy_c * h * (1 + k * n[1]),
                wz_c * h * (1 + k * n[2]),
            )
            x, y, th = self._odo.tolist()
            c, s = math.cos(th), math.sin(th)
            th = wrap_angle_scalar(th + dth)
            self._odo = np.array([x + c * dx - s * dy, y + s * dx + c * dy, th])
            # Truth: the walking-error model.
            walking = math.hypot(vx_c, vy_c)
            sq = 1.0 / math.sqrt(h) if h > 0 else 0.0
            vx = vx_c * self.speed_scale + e.slip_xy * sq * n[3]
            vy = vy_c * self.speed_scale + self.lateral_drift * walking + e.slip_xy * sq * n[4]
            wz = wz_c * self.turn_scale + self.heading_drift * walking + e.slip_theta * sq * n[5]
            self.world.set_body_velocity((vx, vy, wz))
        else:
            self.world.set_body_velocity(_ZERO3)
        self.world.step(h)


_ZERO3 = (0.0, 0.0, 0.0)
_ZERO6 = (0.0,) * 6


def _finite3(name: str, a: Any, b: Any, c: Any) -> Array:
    """Three finite real numbers (Python or numpy scalars; not bools or strings) as a (3,)."""
    vals = [_real(a), _real(b), _real(c)]
    if None in vals:
        raise ValueError(f"{name}: need three numbers, got {(a, b, c)!r}")
    v = np.array(vals)
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: arguments must be finite, got {v.tolist()}")
    return v
