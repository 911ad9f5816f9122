# WRONG ON PURPOSE (tests/unit/test_grading.py): a fixed 0.3 m instead of the security argument.
"""Exercise 07 — the sonar avoidance reflex (paper §3.3).

NAO's two sonars (``Device/SubDeviceList/US/Left|Right/Sensor/Value``, metres, 0.25–2.55 m on a
NAO v4) look about 20–25° to the left and to the right of straight ahead. The paper's rule: walk
forward; when an obstacle comes inside the security distance (0.3 m) stop and turn — away from
the side that sees it nearer — then walk on.

Commands are velocities in R: ``vx`` [m/s] forward, ``vtheta`` [rad/s] counter-clockwise
(> 0 turns left), as ``ALMotion.move(vx, 0, vtheta)`` takes them.
"""

from __future__ import annotations

FORWARD_SPEED = 0.1  # m/s, NAO's comfortable top speed (and the paper's U = 0.1)
TURN_RATE = 0.5  # rad/s


def avoid(sonar_left: float, sonar_right: float, security: float = 0.3) -> tuple[float, float]:
    """Decide the walk command from one pair of sonar readings.

    Parameters
    ----------
    sonar_left, sonar_right : float, distances to the nearest echo on each side [m]
    security : float, the security distance [m]

    Returns
    -------
    vx : float, ``FORWARD_SPEED`` when both distances are ≥ security, else 0 (stop)
    vtheta : float, 0 when the way is clear; when stopping, ``+TURN_RATE`` (turn left) if the
        right side is the nearer (a tie turns left), ``-TURN_RATE`` if the left side is.
    """
    if min(sonar_left, sonar_right) < 0.3:
        return 0.0, TURN_RATE if sonar_right <= sonar_left else -TURN_RATE
    return FORWARD_SPEED, 0.0
