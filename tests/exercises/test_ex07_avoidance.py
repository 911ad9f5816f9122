"""Graded: exercise 07, the sonar reflex — hand-worked cases and a walk towards a wall."""

from __future__ import annotations

import numpy as np
import pytest
from gradelib import two_floats, wrap

from nao_teach import geometry
from nao_teach.control import NAO_WALK_LIMITS
from nao_teach.control.avoidance import stopping_distance

pytestmark = pytest.mark.timeout(5)

MARGIN = 0.03  # [m] below security - stopping distance, for the sonar model (see the wall test)


def _cmd(ex, *args, **kw):
    return two_floats(ex.avoid(*args, **kw), "avoid should return (vx, vtheta)")


@pytest.mark.points(1)
def test_clear_way_walks_forward(ex):
    # (0.3, 0.3): both readings are >= the security distance, exactly: the way is clear
    for left, right in [(1.0, 1.0), (2.5, 0.4), (0.31, 0.31), (0.3, 0.3), (np.inf, np.inf)]:
        vx, wz = _cmd(ex, left, right)
        assert vx > 0 and wz == 0, (
            f"avoid({left}, {right}): nothing nearer than 0.3 m, walk forward (vx > 0, "
            f"vtheta = 0); got ({vx}, {wz})"
        )
    # walking forward whatever the sonars say is not a reflex: the same rule must also stop
    vx, wz = _cmd(ex, 0.2, 0.5)
    assert vx == 0, f"avoid(0.2, 0.5): an echo inside 0.3 m: stop (vx = 0); got ({vx}, {wz})"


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
    vx, wz = _cmd(ex, 0.2, 0.2)
    assert vx == 0 and wz > 0, (
        f"avoid(0.2, 0.2): both equally near: stop and turn left (a tie turns left); "
        f"got ({vx}, {wz})"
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


def _wall_range(ex, d, psi, aim, half):
    got = ex.sonar_wall_range(float(d), float(psi), float(aim), float(half))
    try:
        return float(got)
    except (TypeError, ValueError):
        raise AssertionError(f"sonar_wall_range should return a float, got {got!r}") from None


def cast_wall_range(d, psi, aim, half, n=20001):
    """The grader's reading: many rays across the cone against a long wall, the nearest hit."""
    foot = d * np.array([np.cos(psi), np.sin(psi)])
    along = np.array([-np.sin(psi), np.cos(psi)])
    wall = np.array([[foot - 1e4 * along, foot + 1e4 * along]])
    r, _ = geometry.ray_cast([0.0, 0.0], aim + np.linspace(-half, half, n), 1e6, segments=wall)
    return float(np.min(r))


@pytest.mark.points(1)
def test_sonar_wall_range_hand_worked(ex):
    half = np.radians(30)
    cases = [
        (0.5, 0.0, np.radians(25), 0.5, "the wall's normal is inside the cone: the reading is d"),
        (0.5, 0.0, np.radians(60), 0.5 / np.cos(np.radians(30)), "the normal is 30° outside"),
        (1.0, np.pi, 0.0, np.inf, "the wall is behind the sonar: no echo (inf)"),
        # psi - aim = -6.0 rad is 0.28 rad once wrapped: the normal is inside the cone
        (0.7, -3.0, 3.0, 0.7, "psi and aim on either side of ±π: wrap their difference"),
    ]
    for d, psi, aim, want, why in cases:
        got = _wall_range(ex, d, psi, aim, half)
        ok = got == want if np.isinf(want) else abs(got - want) <= 1e-9
        assert ok, (
            f"sonar_wall_range({d}, {psi:.4f}, {aim:.4f}, {half:.4f}): expected {want:.6f}, got "
            f"{got:.6f} ({why})"
        )


@pytest.mark.points(2)
def test_sonar_wall_range_matches_ray_casting(ex):
    rng = np.random.default_rng(3)
    half = np.radians(30)
    for _ in range(25):
        d, psi = rng.uniform(0.2, 2.0), rng.uniform(-np.pi, np.pi)
        aim = rng.choice([-1, 1]) * np.radians(25)
        got = _wall_range(ex, d, psi, aim, half)
        ref = cast_wall_range(d, psi, aim, half)
        off = np.degrees(abs(wrap(psi - aim)))
        where = (
            f"sonar_wall_range(d={d:.3f}, psi={psi:.3f}, aim={aim:.3f}, half_width={half:.3f}) "
            f"(the normal is {off:.0f}° from the cone's axis)"
        )
        if np.isinf(ref):
            assert np.isinf(got), f"{where}: no ray of the cone meets the wall (inf), got {got}"
            continue
        hint = ""
        if abs(got - d / np.cos(np.radians(off))) < 1e-6 and off > 30:
            hint = ": that is the range along the cone's axis; the cone's nearer edge sees closer"
        assert abs(got - ref) <= 1e-4 * ref + 1e-6, (
            f"{where}: expected {ref:.5f} m (ray casting), got {got:.5f}{hint}"
        )
