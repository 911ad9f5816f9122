"""The paper's sonar reflex (§3.3): hand-worked decisions, the stop-and-turn behaviour, clearance.

The clearance guarantee (the robot gets no nearer than the security distance minus its stopping
distance) is checked on a kinematic walk with cone-shaped sonars here, and in the pymunk
simulator (with its own sonar model and walking errors) when it is installed.
"""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.control.avoidance import (
    AvoidanceConfig,
    AvoidState,
    StopAndTurn,
    avoid,
    stopping_distance,
)
from nao_teach.geometry import compose, ray_cast

pytestmark = pytest.mark.timeout(60)

ROBOT_R = 0.15  # body radius of the kinematic model below [m]
SONAR_X = 0.05  # sonars sit on the chest, this far ahead of the robot origin [m]


def test_avoid_hand_worked():
    assert avoid(1.0, 0.2) == (0.0, 0.5)  # right nearer: turn left
    assert avoid(0.2, 1.0) == (0.0, -0.5)  # left nearer: turn right
    assert avoid(0.29, 0.25, security=0.3)[1] > 0
    assert avoid(1.0, 1.0) == (0.1, 0.0)
    assert avoid(np.inf, np.inf) == (0.1, 0.0)
    assert avoid(0.2, 0.2)[0] == 0.0  # tie: stop, turn left by convention
    assert avoid(0.2, 0.2)[1] > 0


def test_avoid_security_is_strict_and_parametrised():
    assert avoid(0.3, 0.3, security=0.3) == (0.1, 0.0)
    assert avoid(0.5, 0.45, security=0.5)[0] == 0.0
    assert avoid(0.5, 0.45, security=0.4)[0] == 0.1
    assert avoid(1.0, 0.1, forward=0.05, turn_rate=0.3) == (0.0, 0.3)


def test_avoid_bad_input():
    with pytest.raises(ValueError, match="NaN"):
        avoid(float("nan"), 1.0)
    with pytest.raises(ValueError, match="security"):
        avoid(1.0, 1.0, security=0.0)
    with pytest.raises(ValueError, match="turn_angle"):
        AvoidanceConfig(turn_angle=-1)


def test_stopping_distance():
    assert stopping_distance(0.1, 0.1, 0.2) == pytest.approx(0.03)
    assert stopping_distance(0.0) == 0.0


# ---------------------------------------------------------------- kinematic sonar and walk


def _sonar(X, circles, segments=None):
    """Noise-free left/right sonar: nearest echo in a 60° cone aimed ±25°, from the chest."""
    o = X[:2] + SONAR_X * np.array([np.cos(X[2]), np.sin(X[2])])
    out = []
    for side in (+1, -1):
        angles = X[2] + side * np.deg2rad(25) + np.deg2rad(np.linspace(-30, 30, 241))
        r, _ = ray_cast(o, angles, 2.55, segments, circles)
        d = float(np.min(r))
        out.append(min(d, 2.55) if np.isfinite(d) else 2.55)
    return out[0], out[1]


def _body_clearance(X, circles):
    c = np.asarray(circles)
    return float(np.min(np.hypot(c[:, 0] - X[0], c[:, 1] - X[1]) - c[:, 2] - ROBOT_R))


def _walk(circles, X0, n=400, T=0.1, cfg=None, steer_back=True):
    """Walk at 0.1 m/s with the reflex; the command acts one period late (latency).

    When the reflex hands back, a plain heading controller steers back to the x axis (as the
    mission's path follower would) unless ``steer_back`` is False. Returns the behaviour, the
    final pose, the body clearance and the noise-free sonar distance (min of both) per step.
    """
    beh = StopAndTurn(cfg or AvoidanceConfig())
    X = np.array(X0, dtype=float)
    cmd_pending = (0.0, 0.0, 0.0)
    body, seen = [], []
    for _ in range(n):
        l, r = _sonar(X, circles)
        cmd = beh.step(l, r, X)
        if cmd is None:
            wz = float(np.clip(-0.8 * X[2], -0.5, 0.5)) if steer_back else 0.0
            cmd = (0.1 * max(np.cos(X[2]), 0.0) if steer_back else 0.1, 0.0, wz)
        X = compose(X, np.array(cmd_pending) * T)  # last period's command acts now
        cmd_pending = cmd
        body.append(_body_clearance(X, circles))
        seen.append(min(_sonar(X, circles)))
    return beh, X, np.array(body), np.array(seen)


# Stopping distance of this walk: one sampling period + one period of actuation latency at
# 0.1 m/s (no deceleration in the kinematic model).
BOUND = 0.3 - stopping_distance(0.1, 0.1, 0.1)


@pytest.mark.parametrize("offset", [-0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2])
@pytest.mark.parametrize("steer_back", [False, True])
def test_reflex_keeps_security_minus_stopping_distance(offset, steer_back):
    """What the sonars see never comes nearer than security - stopping distance, the robot never
    touches the obstacle (the cones' sides are blind: the body clearance is only > 0), and with
    a controller steering back to the line it gets past."""
    circles = np.array([[1.2, offset, 0.12]])
    beh, X, body, seen = _walk(circles, [0.0, 0.0, 0.0], steer_back=steer_back)
    assert beh.total_triggers >= 1
    assert seen.min() >= BOUND - 1e-9, f"sonar saw {seen.min():.3f} m < {BOUND:.3f} m"
    assert body.min() > 0.05
    if steer_back:
        assert X[0] > 2.0


def test_reflex_without_its_security_distance_collides():
    # The same walk with a security distance below the sonar's blind zone collides: the test
    # above can fail.
    circles = np.array([[1.2, 0.0, 0.12]])
    _, _, body, _ = _walk(circles, [0.0, 0.0, 0.0], cfg=AvoidanceConfig(security=0.01), n=150)
    assert body.min() < 0


def test_reflex_turns_away_from_the_nearer_side():
    # Obstacle slightly to the right: the robot ends up left of it (turned left).
    beh, X, _, _ = _walk(np.array([[1.0, -0.08, 0.12]]), [0.0, 0.0, 0.0], n=120)
    assert beh.total_triggers >= 1
    assert X[1] > 0.1
    beh, X, _, _ = _walk(np.array([[1.0, 0.08, 0.12]]), [0.0, 0.0, 0.0], n=120)
    assert X[1] < -0.1


def test_state_machine_sequence():
    beh = StopAndTurn(AvoidanceConfig(turn_angle=0.2, turn_rate=0.5, clear_distance=0.05))
    X = np.zeros(3)
    assert beh.step(2.0, 2.0, X) is None and beh.state is AvoidState.IDLE
    cmd = beh.step(2.0, 0.2, X)  # obstacle on the right: stop and turn left
    assert cmd == (0.0, 0.0, 0.5) and beh.state is AvoidState.TURN
    X = np.array([0.0, 0.0, 0.1])
    assert beh.step(2.0, 2.0, X)[2] > 0  # 0.1 rad turned of 0.2: still turning
    X = np.array([0.0, 0.0, 0.25])
    cmd = beh.step(2.0, 2.0, X)  # turned enough, clear: walk on
    assert cmd[0] > 0 and beh.state is AvoidState.CLEAR
    X = np.array([0.06, 0.0, 0.25])
    assert beh.step(2.0, 2.0, X) is None and beh.state is AvoidState.IDLE
    assert beh.triggers == 0 and beh.total_triggers == 1


def _boxed_in(config: AvoidanceConfig) -> StopAndTurn:
    """Drive a reflex for up to 40 s inside a ring of 16 posts at 0.4 m; return it."""
    ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    circles = np.stack([0.4 * np.cos(ang), 0.4 * np.sin(ang), np.full(16, 0.1)], axis=1)
    beh = StopAndTurn(config)
    X = np.zeros(3)
    for _ in range(400):
        l, r = _sonar(X, circles)
        cmd = beh.step(l, r, X) or (0.1, 0.0, 0.0)
        X = compose(X, np.array(cmd) * 0.1)
        if beh.stuck:
            break
    return beh


def test_dead_end_reports_stuck():
    # Surrounded: every direction is blocked, the behaviour must say so instead of spinning.
    assert _boxed_in(AvoidanceConfig(max_triggers=3)).stuck


def _turn_in_place(beh, sonar_of_heading, th0=0.0, dth=0.05, n=200):
    """Drive ``beh`` with sonar readings that depend on the heading only (the robot turns in
    place; a CLEAR walk ends the script). Returns the heading at which it walked off, or None."""
    th = th0
    for _ in range(n):
        cmd = beh.step(*sonar_of_heading(th), [0.0, 0.0, th])
        if cmd is not None and cmd[0] > 0:
            return th
        if cmd is not None:
            th += np.sign(cmd[2]) * dth
    return None


def _gap(th):
    """A gap: the object that triggered is in the right cone until the robot has turned 0.3 rad
    left; a second object enters the left cone once it has turned beyond 0.6 rad."""
    return (0.25 if th > 0.6 else 2.0), (0.25 if th < 0.3 else 2.0)


def test_min_turn_walks_off_once_clear():
    # Default (min_turn 0.35): the sonars are clear from 0.3 rad on, so it walks off at the
    # first check past 0.35 rad, before the second object enters the left cone.
    beh = StopAndTurn(AvoidanceConfig())
    th = _turn_in_place(beh, _gap)
    assert th is not None and 0.35 <= th < 0.6
    assert beh.total_triggers == 1 and beh.state is AvoidState.CLEAR


def test_full_turn_overshoots_into_the_gap_side():
    # The paper's fixed turn (min_turn=None) finishes its 0.7 rad, the second object is then
    # in the left cone: a new trigger, and it keeps turning (the dither the option removes).
    beh = StopAndTurn(AvoidanceConfig(min_turn=None))
    cmd = None
    for th in np.arange(0.0, 0.76, 0.05):
        cmd = beh.step(*_gap(th), [0.0, 0.0, th])
    assert beh.total_triggers == 2 and beh.state is AvoidState.TURN and cmd[0] == 0.0


def test_min_turn_is_a_minimum():
    # Clear readings before min_turn is reached: keep turning; still blocked after it: keep
    # turning up to turn_angle without a new trigger (max_triggers keeps its meaning).
    beh = StopAndTurn(AvoidanceConfig(min_turn=0.35, turn_angle=0.7))
    beh.step(2.0, 0.2, [0.0, 0.0, 0.0])  # trigger: turn left
    assert beh.step(2.0, 2.0, [0.0, 0.0, 0.2]) == (0.0, 0.0, 0.5)  # 0.2 < 0.35: turning on
    assert beh.step(2.0, 0.2, [0.0, 0.0, 0.5])[0] == 0.0  # blocked: turning on
    assert beh.total_triggers == 1
    assert beh.step(2.0, 0.2, [0.0, 0.0, 0.75])[0] == 0.0  # full turn, blocked: new trigger
    assert beh.total_triggers == 2 and beh.triggers == 2
    assert beh.step(2.0, 2.0, [0.0, 0.0, 1.15])[0] > 0  # 0.4 rad of the new turn, clear
    assert beh.state is AvoidState.CLEAR


def _episode(beh, first, second, walk_between):
    """Trigger on ``first`` readings, turn 0.7 rad, walk clear, walk ``walk_between`` m more
    (idle), then trigger on ``second``; returns the sign of the second turn."""
    X = np.zeros(3)
    assert beh.step(*first, X)[0] == 0.0
    X = np.array([0.0, 0.0, 0.8 * np.sign(beh._turn_sign)])
    assert beh.step(2.0, 2.0, X)[0] > 0  # turned, clear: walk
    X = X + [beh.config.clear_distance + 0.01, 0.0, 0.0]
    assert beh.step(2.0, 2.0, X) is None  # walked clear: idle
    X = X + [walk_between, 0.0, 0.0]
    assert beh.step(2.0, 2.0, X) is None
    cmd = beh.step(*second, X)
    assert cmd[0] == 0.0 and beh.state is AvoidState.TURN
    return np.sign(cmd[2])


def test_side_memory_keeps_the_first_side():
    # First trigger: the right sonar is nearer (turn left); on the re-trigger the left one is
    # nearer. With memory the turn stays left; the memoryless reflex turns right.
    cfg = AvoidanceConfig(side_memory=1.0)
    beh = StopAndTurn(cfg)
    assert _episode(beh, (0.29, 0.28), (0.28, 0.29), 0.2) == 1.0
    assert beh.side == 1.0
    plain = StopAndTurn(AvoidanceConfig(side_memory=None))
    assert _episode(plain, (0.29, 0.28), (0.28, 0.29), 0.2) == -1.0
    assert plain.side is None
    # ... and to the other side too
    assert _episode(StopAndTurn(cfg), (0.28, 0.29), (0.29, 0.28), 0.2) == -1.0


def test_side_memory_expires_after_the_configured_distance():
    # 0.36 m of clear walk + 0.7 m = 1.06 m without a trigger > 1.0 m: the episode is over.
    cfg = AvoidanceConfig(side_memory=1.0)
    beh = StopAndTurn(cfg)
    assert _episode(beh, (0.29, 0.28), (0.28, 0.29), 0.7) == -1.0
    assert beh.side == -1.0  # a new episode, on the new trigger's side
    # 0.36 + 0.6 = 0.96 m < 1.0 m: still remembered
    assert _episode(StopAndTurn(cfg), (0.29, 0.28), (0.28, 0.29), 0.6) == 1.0
    # A longer memory keeps it over the same walk
    longer = StopAndTurn(AvoidanceConfig(side_memory=2.0))
    assert _episode(longer, (0.29, 0.28), (0.28, 0.29), 0.7) == 1.0


def test_side_memory_counts_from_the_last_trigger():
    # Three triggers 0.9 m apart: each re-trigger restarts the count, so the side is kept
    # although 1.8 m > side_memory have been walked since the episode began.
    beh = StopAndTurn(AvoidanceConfig(side_memory=1.0, clear_distance=0.0))
    X = np.zeros(3)
    signs = []
    for k, reading in enumerate([(2.0, 0.2), (0.2, 2.0), (0.2, 2.0)]):
        X = np.array([0.9 * k, 0.0, 0.0])
        beh.step(2.0, 2.0, X)
        signs.append(np.sign(beh.step(*reading, X)[2]))
        beh.step(2.0, 2.0, X + [0.0, 0.0, 0.8 * signs[-1]])  # turned, clear
        beh.step(2.0, 2.0, X + [0.0, 0.0, 0.8 * signs[-1]])  # clear_distance 0: idle
        assert beh.state is AvoidState.IDLE
    assert signs == [1.0, 1.0, 1.0]


def test_new_settings_bad_input():
    for name in ("min_turn", "side_memory"):
        for bad in (0.0, -1.0, float("nan")):
            with pytest.raises(ValueError, match=name):
                AvoidanceConfig(**{name: bad})
        assert getattr(AvoidanceConfig(**{name: None}), name) is None


def test_dead_end_reports_stuck_with_side_memory():
    # The memory must not hide a box: surrounded, it still reports itself stuck.
    assert _boxed_in(AvoidanceConfig(max_triggers=3, side_memory=1.0)).stuck


# ------------------------------------------------------------------------ in the simulator


@pytest.mark.parametrize("offset,seed", [(-0.05, 3), (0.0, 5), (0.1, 7)])
def test_reflex_in_the_simulator(offset, seed):
    """The pymunk world, its walking-error model and its own sonar: clearance bound holds."""
    world_mod = pytest.importorskip("nao_teach.sim.world")
    nao_mod = pytest.importorskip("nao_teach.sim.nao")
    sensors = pytest.importorskip("nao_teach.sim.sensors")
    if not hasattr(sensors, "sonar"):
        pytest.skip("nao_teach.sim.sensors.sonar not available yet")
    scen = {
        "name": "avoid_test",
        "walls": [
            [[-0.5, -1.0], [3.0, -1.0]],
            [[3.0, -1.0], [3.0, 1.0]],
            [[3.0, 1.0], [-0.5, 1.0]],
            [[-0.5, 1.0], [-0.5, -1.0]],
        ],
        "landmarks": [],
        "obstacles": [{"shape": "circle", "center": [1.2, offset], "radius": 0.12}],
        "robot": {"start": [0.0, 0.0, 0.0]},
        "goal": [2.5, 0.0, 0.0],
    }
    world = world_mod.World(world_mod.load_scenario(scen), seed=seed)
    nao = nao_mod.SimNao(world, rng=np.random.default_rng(seed))
    rng = np.random.default_rng(seed + 1)
    beh = StopAndTurn()
    T = 0.1
    min_seen = np.inf
    for _ in range(300):
        l, r = sensors.sonar(world, rng)
        cmd = beh.step(l, r, nao.odometry())
        if cmd is None:  # steer back to the x axis, as the path follower would
            th = nao.odometry()[2]
            cmd = (0.1 * max(np.cos(th), 0.0), 0.0, float(np.clip(-0.8 * th, -0.5, 0.5)))
        nao.move(*cmd)
        for _ in range(int(round(T / world.dt))):
            nao.step(world.dt)
            min_seen = min(min_seen, *sensors.sonar(world, None))  # noise-free, every 10 ms
    bound = 0.3 - stopping_distance(0.1, T, 0.2)
    assert world.collisions == 0
    assert beh.total_triggers >= 1
    assert min_seen >= bound, f"sonar saw {min_seen:.3f} m < {bound:.3f} m"


def test_side_ranges_see_only_outside_the_sonar_cones():
    from nao_teach.control.avoidance import side_ranges

    pts = np.array([[0.0, 0.4], [0.5, 0.5], [0.0, -0.25], [1.0, 0.0], [-0.5, -0.01]])
    left, right = side_ranges(pts)
    assert left == pytest.approx(0.4)  # the point at 45° is inside the left cone: not counted
    assert right == pytest.approx(0.25)  # the one straight behind is not a side
    assert side_ranges(np.zeros((0, 2))) == (np.inf, np.inf)


def test_side_veto_stops_motion_toward_a_near_side_only():
    from nao_teach.control.avoidance import side_veto

    assert side_veto((0.1, 0.05, 0.3), 0.2, 1.0, 0.3) == (0.1, 0.0, 0.0)  # left near
    assert side_veto((0.1, -0.05, -0.3), 0.2, 1.0, 0.3) == (0.1, -0.05, -0.3)  # away: kept
    assert side_veto((0.1, -0.05, -0.3), 1.0, 0.2, 0.3) == (0.1, 0.0, 0.0)  # right near
    assert side_veto((0.1, 0.05, 0.3), 1.0, 1.0, 0.3) == (0.1, 0.05, 0.3)  # both clear
    assert side_veto((0.0, 0.05, 0.3), 0.2, 1.0, 0.3) == (0.0, 0.0, 0.3)  # turn in place kept


@pytest.mark.parametrize("seed", [2, 7])
def test_reflex_mission_gets_through_the_aisl_lab_gap(seed):
    """The whole mission with the reflex on aisl_lab: seeds whose detour goes right, into the
    0.60 m gap between the obstacle and landmark 2 (with the paper's fixed 0.7 rad turns these
    two turned round there and timed out, 0.86 and 0.97 m from the goal)."""
    mission = pytest.importorskip("nao_teach.mission")
    services = pytest.importorskip("nao_teach.naoqi.services")
    world = pytest.importorskip("nao_teach.sim.world")
    scen = world.load_scenario("aisl_lab")
    session = services.SimSession(scen, seed=seed)
    try:
        cfg = mission.MissionConfig(avoidance="reflex")
        r = mission.run_mission(session, scenario=scen, config=cfg, seed=seed)
    finally:
        session.close()
    assert r.metrics["collisions"] == 0
    assert r.metrics["goal_error_m"] <= 0.10, (r.status, r.message)
