"""Graded: exercise 07, the sonar reflex — hand-worked cases and a walk towards a wall."""

from __future__ import annotations

import numpy as np
import pytest
from gradelib import two_floats

from nao_teach import geometry
from nao_teach.control import NAO_WALK_LIMITS
from nao_teach.control.avoidance import stopping_distance

pytestmark = pytest.mark.timeout(5)

MARGIN = 0.03  # [m] below security - stopping distance, for the sonar model (see the wall test)


def _cmd(ex, *args, **kw):
    return two_floats(ex.avoid(*args, **kw), "avoid should return (vx, vtheta)")


@pytest.mark.points(1)
def test_clear_way_walks_forward(ex):
    for left, right in [(1.0, 1.0), (2.5, 0.4), (0.31, 0.31), (np.inf, np.inf)]:
        vx, wz = _cmd(ex, left, right)
        assert vx > 0 and wz == 0, (
            f"avoid({left}, {right}): nothing inside 0.3 m, walk forward (vx > 0, vtheta = 0); "
            f"got ({vx}, {wz})"
        )


@pytest.mark.points(2)
def test_obstacle_stops_and_turns_away(ex):
    vx, wz = _cmd(ex, 1.0, 0.2)
    assert vx == 0 and wz > 0, (
        f"avoid(1.0, 0.2): obstacle on the right: stop, turn left; got ({vx}, {wz})"
    )
    vx, wz = _cmd(ex, 0.2, 1.0)
    assert vx == 0 and wz < 0, (
        f"avoid(0.2, 1.0): obstacle on the left: stop, turn right; got ({vx}, {wz})"
    )
    vx, wz = _cmd(ex, 0.25, 0.29)
    assert vx == 0 and wz < 0, (
        f"avoid(0.25, 0.29): both inside, left nearer: turn right; got ({vx}, {wz})"
    )


@pytest.mark.points(1)
def test_security_distance_is_used(ex):
    vx, wz = _cmd(ex, 0.45, 1.0, security=0.5)
    assert vx == 0 and wz < 0, (
        f"avoid(0.45, 1.0, security=0.5) must stop and turn right; got ({vx}, {wz})"
    )
    vx, wz = _cmd(ex, 0.25, 1.0, security=0.2)
    assert vx > 0 and wz == 0, f"avoid(0.25, 1.0, security=0.2) must walk on; got ({vx}, {wz})"


def sonar(X, segments):
    """Two 60° cones aimed ±25° off the forward axis; each reads its nearest echo (m)."""
    out = []
    for aim in (np.radians(25), np.radians(-25)):
        angles = X[2] + aim + np.radians(np.linspace(-30, 30, 13))
        r, _ = geometry.ray_cast(X[:2], angles, 2.55, segments=segments)
        out.append(float(np.min(r)))
    return out  # [left, right]


@pytest.mark.points(2)
def test_walk_towards_a_wall_keeps_the_security_distance(ex):
    # A wall 1.5 m ahead, slightly slanted; 10 Hz control; the robot walks at what avoid says.
    wall = np.array([[[1.5, -3.0], [1.8, 3.0]]])
    T, security = 0.1, 0.3
    X = np.array([0.0, 0.0, 0.0])
    clearance = []
    for _ in range(600):
        left, right = sonar(X, wall)
        vx, wz = _cmd(ex, left, right, security)
        vx = min(vx, NAO_WALK_LIMITS.vx)  # NAO's top speed
        X = geometry.compose(X, np.array([vx * T, 0.0, wz * T]))
        a, b = wall[0]
        t = np.clip(np.dot(X[:2] - a, b - a) / np.dot(b - a, b - a), 0, 1)
        clearance.append(float(np.linalg.norm(X[:2] - (a + t * (b - a)))))
    clearance = np.array(clearance)
    # Issue 5: never nearer than the security distance minus the stopping distance (at NAO's top
    # speed, one control period of latency and the walk's deceleration: 0.03 m), less a stated
    # margin of MARGIN = 0.03 m for the sonar model: 13 rays 5° apart per cone, and a wall seen at
    # the cones' 55° edge after a turn. Correct reflexes (turn rates 0.2-2 rad/s) come 0.247-0.264
    # m near; one that stops at 0.28 m instead of 0.3 m comes 0.232 m near (bound 0.24 m).
    bound = security - stopping_distance(NAO_WALK_LIMITS.vx, period=T) - MARGIN
    assert clearance.min() >= bound, (
        f"the robot came {clearance.min():.3f} m from the wall (want >= {bound:.2f} m): stop "
        f"as soon as a sonar reads less than the security distance {security} m"
    )
    assert clearance[0] - clearance.min() > 0.8, "the robot should walk towards the wall first"
