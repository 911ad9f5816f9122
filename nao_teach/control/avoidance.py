"""The paper's sonar avoidance reflex (Wen et al. 2014, §3.3) and its stateful version.

The paper calls ``ALNavigation.moveTo``, which walks forward and, when an obstacle enters the
sonars' security area (0.3 m), stops and turns by an angle, then walks on. Two forms here:

* :func:`avoid` — the reflex as one memoryless decision per sonar reading (exercise 07): if
  either sonar distance is below ``security``, stop (``vx = 0``) and turn away from the nearer
  side (``vtheta > 0`` turns left, i.e. when the right sonar is the nearer); else walk forward.
* :class:`StopAndTurn` — the behaviour as ``ALNavigation.moveTo`` shows it over time: a small
  state machine (walk → stop → turn by ``turn_angle``, or from ``min_turn`` on until the sonars
  are clear → walk ``clear_distance`` → hand back to the path follower), measuring its turn
  and walk on the robot's own odometry so it does not depend on the speeds it asked for being
  the speeds it got.

The stopping distance of the reflex is what the robot covers between an echo inside the
security distance and standing still: one sonar period at walking speed plus the walk's own
deceleration. The robot therefore gets no nearer than ``security - stopping_distance``
(tested in the simulator).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

import numpy as np

from nao_teach import kernels
from nao_teach.geometry import wrap_angle_scalar

__all__ = [
    "avoid",
    "AvoidanceConfig",
    "AvoidState",
    "StopAndTurn",
    "stopping_distance",
    "side_ranges",
    "side_veto",
]

#: the sonar cones together cover ±(25° + 30°) about the forward axis [rad]
SONAR_COVER = np.radians(55.0)


def avoid(
    sonar_left: float,
    sonar_right: float,
    security: float = 0.3,
    forward: float = 0.1,
    turn_rate: float = 0.5,
) -> tuple[float, float]:
    """The paper's avoidance reflex for one sonar reading (§3.3).

    Parameters
    ----------
    sonar_left, sonar_right : float
        Distances from the left and right sonars to the nearest echo [m] (NAO v4: 0.25–2.55 m;
        ``inf`` or a large value for no echo).
    security : float
        Security distance [m] (paper: 0.3 m), > 0.
    forward : float
        Forward speed when the way is clear [m/s] (the paper's U0 = 0.1).
    turn_rate : float
        Turning rate magnitude when an obstacle is inside the security distance [rad/s].

    Returns
    -------
    vx : float
        Forward speed [m/s]: 0 when stopping, ``forward`` otherwise.
    vtheta : float
        Turn rate [rad/s], > 0 turns left (counter-clockwise): away from the nearer side;
        0 when the way is clear. A tie turns left.

    Raises
    ------
    ValueError
        For a NaN distance or a security distance that is not > 0.

    Examples
    --------
    >>> avoid(1.0, 0.2)      # obstacle on the right: stop, turn left
    (0.0, 0.5)
    >>> avoid(0.2, 1.0)      # on the left: turn right
    (0.0, -0.5)
    >>> avoid(1.0, 1.0)
    (0.1, 0.0)
    """
    if np.isnan(sonar_left) or np.isnan(sonar_right):
        raise ValueError(f"avoid: sonar distances must not be NaN, got {sonar_left}, {sonar_right}")
    if not security > 0:
        raise ValueError(f"avoid: security distance must be > 0, got {security}")
    if min(sonar_left, sonar_right) < security:
        turn = turn_rate if sonar_right <= sonar_left else -turn_rate
        return 0.0, float(turn)
    return float(forward), 0.0


def stopping_distance(speed: float = 0.1, period: float = 0.1, decel_time: float = 0.2) -> float:
    """Distance the robot still walks after an echo enters the security distance [m].

    One sensing/control ``period`` [s] of latency plus ``decel_time`` [s] for the walk to stop
    (a NAO finishes its current step), both at ``speed`` [m/s].
    """
    return float(speed) * (float(period) + float(decel_time))


def side_ranges(points_R, cover: float = SONAR_COVER, rear: float = np.radians(120.0)):
    """Nearest laser range on each side outside the sonar cones [m]: ``(left, right)``.

    ``points_R`` (N, 2) laser points in R [m]; the sides are the bearings in ``(cover, rear]``
    (left, positive) and ``[-rear, -cover)`` (right); ``inf`` where nothing is seen.
    """
    p = np.asarray(points_R, dtype=float).reshape(-1, 2)
    if kernels.enabled():  # the same numbers in one compiled pass (nao_teach.kernels)
        from nao_teach.control import _avoidance_kernels as K  # noqa: PLC0415 - only when on

        return K.side_ranges(p, float(cover), float(rear))
    if len(p) == 0:
        return float("inf"), float("inf")
    a = np.arctan2(p[:, 1], p[:, 0])
    r = np.hypot(p[:, 0], p[:, 1])
    left = r[(a > cover) & (a <= rear)]
    right = r[(a < -cover) & (a >= -rear)]
    return (
        float(left.min()) if len(left) else float("inf"),
        float(right.min()) if len(right) else float("inf"),
    )


def side_veto(
    command, side_left: float, side_right: float, side_security: float
) -> tuple[float, float, float]:
    """Veto the parts of a command that move the robot toward a near side (beyond the paper).

    ``command`` ``(vx, vy, wz)`` in R; ``side_left``/``side_right`` the laser's nearest
    ranges beside the robot (:func:`side_ranges`) [m]. A side nearer than ``side_security``
    gets no sidestep (``vy``) and no turn (``wz``) toward it: the robot walks straight on past
    the obstacle the sonar cones no longer see, instead of the path follower curving it into
    that obstacle. Forward speed is kept (walking past a thing beside you is safe), and so is
    a turn in place (it does not move the body; vetoing it could deadlock the follower).
    """
    vx, vy, wz = (float(v) for v in command)
    walking = vx > 0.0  # a turn in place does not move the (round) body: never vetoed
    if side_left < side_security:
        vy, wz = min(vy, 0.0), (min(wz, 0.0) if walking else wz)
    if side_right < side_security:
        vy, wz = max(vy, 0.0), (max(wz, 0.0) if walking else wz)
    return vx, vy, wz


class AvoidState(str, Enum):
    """States of :class:`StopAndTurn`."""

    IDLE = "idle"  # not avoiding: the path follower drives
    TURN = "turn"  # stopped, turning in place away from the obstacle
    CLEAR = "clear"  # walking straight on to get past it


@dataclass(frozen=True)
class AvoidanceConfig:
    """Settings of the stop-and-turn reflex.

    ``security`` [m] sonar security distance (paper 0.3); ``turn_angle`` [rad] turned per
    trigger; ``turn_rate`` [rad/s]; ``clear_distance`` [m] walked straight after turning;
    ``forward`` [m/s] speed while clearing; ``max_triggers`` a cap on consecutive triggers
    before the behaviour reports itself stuck. ``clear_margin`` [m]: after a turn, walk on only
    when both sonars read more than ``security + clear_margin`` (else keep turning), as
    ``ALNavigation`` does, so the robot does not walk off with the obstacle at the edge of a
    cone. ``side_security`` [m, from the robot's centre] (beyond the paper; None = sonars
    only): while the path follower drives, the laser's view of the sides, which the sonar
    cones (±55°) do not cover, vetoes sidesteps and turns toward a side nearer than this
    (:func:`side_veto`).

    ``min_turn`` [rad] (beyond the paper; None = always the whole ``turn_angle``): turn at
    least this much, then stop turning as soon as both sonars read clear (by
    ``clear_margin``), instead of always finishing ``turn_angle``. A fixed 0.7 rad turn
    overshoots in a gap between two objects: turning away from the one brings the other into
    the opposite cone, the reflex turns back, and the robot dithers in the gap or turns round
    and walks back (aisl_lab: the obstacle and landmark 2 leave a 0.60 m gap beside the
    path). Measured with the mission (``avoidance="reflex"``, goal within 0.10 m, no
    collision): aisl_lab seeds 0–19 20/20 with ``min_turn = 0.35`` against 11/20 without,
    seeds 20–39 20/20 against 9/20; 0.2 and 0.5 gave 19 and 20 of 20 on seeds 0–19; office
    seeds 0–9 9/10 either way, median duration 178 s against 232 s (``min_turn = 0.5`` there:
    8/10 and collisions). A turn still blocked after ``turn_angle`` counts as a new trigger
    either way, so ``max_triggers`` keeps its meaning.

    ``side_memory`` [m] (beyond the paper; None = off, the default): keep the first trigger's
    turn direction for the re-triggers of an avoidance episode, which ends once the robot has
    walked ``side_memory`` metres (odometry path length) without a trigger. It stops a
    dither between left and right when an obstacle straight ahead puts the nearer sonar to
    chance. Measured worse in the simulator, so off: in aisl_lab the second trigger of a
    detour is usually another object on the remembered side (the landmark beside the gap),
    and turning toward it sends the robot back (20 seeds, with ``min_turn = 0.35``: 18/20
    at 0.5 m, 8/20 at 1 m, against 20/20 without memory).
    """

    security: float = 0.3
    turn_angle: float = 0.7
    turn_rate: float = 0.5
    clear_distance: float = 0.35
    forward: float = 0.1
    max_triggers: int = 12
    clear_margin: float = 0.0
    side_security: float | None = 0.3
    min_turn: float | None = 0.35
    side_memory: float | None = None

    def __post_init__(self) -> None:
        for name in ("security", "turn_angle", "turn_rate", "forward"):
            if not getattr(self, name) > 0:
                raise ValueError(f"AvoidanceConfig.{name}: must be > 0, got {getattr(self, name)}")
        if not self.clear_margin >= 0:
            raise ValueError(f"AvoidanceConfig.clear_margin: must be >= 0, got {self.clear_margin}")
        if self.side_security is not None and not self.side_security > 0:
            raise ValueError(
                f"AvoidanceConfig.side_security: must be > 0 or None, got {self.side_security}"
            )
        for name in ("min_turn", "side_memory"):
            v = getattr(self, name)
            if v is not None and not v > 0:
                raise ValueError(f"AvoidanceConfig.{name}: must be > 0 or None, got {v}")
        if not self.clear_distance >= 0:
            raise ValueError(
                f"AvoidanceConfig.clear_distance: must be >= 0, got {self.clear_distance}"
            )


class StopAndTurn:
    """``ALNavigation.moveTo``'s reflex as a state machine over sonar readings and odometry.

    Call :meth:`step` every control period with the two sonar distances [m] and the robot's
    odometry pose ``X_odo`` (3,) [m, m, rad] (any consistent frame). It returns a velocity
    command ``(vx, vy, wz)`` in R while it is avoiding, or ``None`` when the way is clear and
    the caller's own controller should drive.
    """

    def __init__(
        self, config: AvoidanceConfig | None = None, reflex: Callable | None = None
    ) -> None:
        self.config = config or AvoidanceConfig()
        #: the decision ``reflex(left, right, security) -> (vx, vtheta)``: :func:`avoid` or a
        #: student's ``ex07.avoid``; ``vx == 0`` means "blocked", the sign of vtheta the turn.
        self.reflex = reflex or avoid
        self.state = AvoidState.IDLE
        self.triggers = 0  # consecutive triggers without a completed clear walk
        self.total_triggers = 0
        self._turn_sign = 1.0
        self._turned = 0.0
        self._last_theta = 0.0
        self._start_xy = (0.0, 0.0)
        self._side: float | None = None  # turn sign of the current avoidance episode
        self._walked = 0.0  # odometry path length since the last trigger [m]
        self._prev_xy: tuple[float, float] | None = None

    @property
    def active(self) -> bool:
        """True while the reflex (not the path follower) drives."""
        return self.state is not AvoidState.IDLE

    @property
    def side(self) -> float | None:
        """The turn direction remembered for this avoidance episode (+1 left, -1 right), or
        None (no episode, or ``side_memory`` off)."""
        return self._side

    @property
    def stuck(self) -> bool:
        """True when it has triggered ``max_triggers`` times in a row without getting clear."""
        return self.triggers >= self.config.max_triggers

    def _decide(self, sonar_left: float, sonar_right: float) -> tuple[bool, float]:
        vx, vth = self.reflex(float(sonar_left), float(sonar_right), self.config.security)
        return float(vx) == 0.0, float(np.sign(vth)) or 1.0

    def blocked(self, sonar_left: float, sonar_right: float) -> bool:
        """Does the reflex stop for these readings (an echo inside the security distance)?"""
        return self._decide(sonar_left, sonar_right)[0]

    def step(
        self, sonar_left: float, sonar_right: float, X_odo
    ) -> tuple[float, float, float] | None:
        """One control period; see the class docstring."""
        c = self.config
        # plain floats: a handful of scalars every control period (np.hypot kept for its numbers)
        x, y, th = np.asarray(X_odo, dtype=float).tolist()[:3]
        if self._prev_xy is not None:
            px, py = self._prev_xy
            self._walked += float(np.hypot(x - px, y - py))
        self._prev_xy = (x, y)
        if self._side is not None and self._walked >= (c.side_memory or 0.0):
            self._side = None  # walked far enough without a trigger: the episode is over
        if self.state is AvoidState.IDLE or self.state is AvoidState.CLEAR:
            blocked, sign = self._decide(sonar_left, sonar_right)
            if blocked:
                # Stop and turn away from the nearer side (the paper's reflex), or the way this
                # avoidance episode already goes round (side_memory).
                if self._side is not None:
                    sign = self._side
                elif c.side_memory is not None:
                    self._side = sign
                self._turn_sign = sign
                self._walked = 0.0
                self.state = AvoidState.TURN
                self._turned = 0.0
                self._last_theta = th
                self.triggers += 1
                self.total_triggers += 1
                return (0.0, 0.0, self._turn_sign * c.turn_rate)
        if self.state is AvoidState.TURN:
            self._turned += abs(wrap_angle_scalar(th - self._last_theta))
            self._last_theta = th
            m = c.clear_margin
            clear = not self.blocked(sonar_left - m, sonar_right - m)
            # min_turn: stop turning once clear, not only after the whole turn_angle.
            early = c.min_turn is not None and self._turned >= c.min_turn and clear
            if self._turned < c.turn_angle and not early:
                return (0.0, 0.0, self._turn_sign * c.turn_rate)
            if not clear:
                # Not clear by the margin: keep turning another turn_angle (counts as a new
                # trigger, so a robot boxed in reports itself stuck instead of spinning).
                self._turned = 0.0
                self.triggers += 1
                self.total_triggers += 1
                return (0.0, 0.0, self._turn_sign * c.turn_rate)
            self.state = AvoidState.CLEAR
            self._start_xy = (x, y)
        if self.state is AvoidState.CLEAR:
            sx, sy = self._start_xy
            if np.hypot(x - sx, y - sy) < c.clear_distance:
                return (c.forward, 0.0, 0.0)
            self.state = AvoidState.IDLE
            self.triggers = 0
        return None
