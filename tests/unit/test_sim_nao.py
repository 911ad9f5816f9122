"""sim/nao.py: walk limits, moveTo on odometry, the walking-error model (paper Fig. 2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_teach.geometry import compose, wrap_angle
from nao_teach.sim.nao import SimNao, WalkErrorModel, WalkLimits
from nao_teach.sim.world import World

pytestmark = pytest.mark.timeout(60)


def _walk(seed, dist=2.0, errors=None, scenario="aisl_lab_no_obstacle"):
    w = World(scenario, seed=seed)
    nao = SimNao(w, errors=errors)
    nao.move_to(dist, 0.0, 0.0)
    n = 0
    while nao.is_active():
        nao.step(0.1)
        n += 1
        assert n < 2000, "move_to never finished"
    return w, nao


def test_clamp_to_walk_limits():
    lim = WalkLimits()
    assert lim.max_vx == 0.1 and lim.max_vy == 0.07 and lim.max_wz == 0.5
    assert np.allclose(lim.clamp([1.0, -1.0, 3.0]), [0.1, -0.07, 0.5])
    assert np.allclose(lim.clamp([-1.0, 0.01, -0.1]), [-lim.max_vx_back, 0.01, -0.1])
    nao = SimNao(World("aisl_lab"), errors=WalkErrorModel.perfect())
    nao.move(5.0, 0.0, -5.0)
    assert np.allclose(nao.velocity(), [0.1, 0.0, -0.5])
    nao.move_toward(1.0, -1.0, 0.5)
    assert np.allclose(nao.velocity(), [0.1, -0.07, 0.25])
    with pytest.raises(ValueError, match="move_toward"):
        nao.move_toward(1.5, 0, 0)
    with pytest.raises(ValueError, match="SimNao.move"):
        nao.move(float("nan"), 0, 0)


def test_perfect_walk_truth_equals_odometry():
    w = World("aisl_lab_no_obstacle")
    nao = SimNao(w, errors=WalkErrorModel.perfect())
    nao.move(0.1, 0.0, 0.2)
    for _ in range(50):
        nao.step(0.1)
    # odometry integrates the command exactly; truth lags it by one physics step at most
    assert np.allclose(nao.odometry()[:2], w.true_pose()[:2], atol=3e-3)
    assert abs(wrap_angle(nao.odometry()[2] - w.true_pose()[2])) < 5e-3


def test_move_to_relative_to_odometry_and_done_when_odometry_says_so():
    w = World("aisl_lab_no_obstacle", seed=2)
    nao = SimNao(w)
    start = nao.odometry()
    nao.move_to(1.0, 0.3, 0.5)
    assert nao.is_active()
    t = 0.0
    while nao.is_active():
        nao.step(0.1)
        t += 0.1
    target = compose(start, [1.0, 0.3, 0.5])
    assert np.allclose(nao.odometry()[:2], target[:2], atol=2e-3)
    assert abs(wrap_angle(nao.odometry()[2] - target[2])) < 5e-3
    assert t >= 1.0 / 0.1 - 0.2  # no faster than the top speed allows
    assert np.hypot(*(w.true_pose()[:2] - nao.odometry()[:2])) > 1e-3  # the truth drifted
    # a second move_to is relative to where the odometry is now
    o = nao.odometry()
    nao.move_to(0.0, 0.0, -0.5)
    while nao.is_active():
        nao.step(0.1)
    assert np.allclose(nao.odometry()[:2], o[:2], atol=2e-3)
    assert abs(wrap_angle(nao.odometry()[2] - o[2] + 0.5)) < 5e-3


def test_stop_and_is_active():
    nao = SimNao(World("aisl_lab"))
    assert not nao.is_active()
    nao.move(0.05, 0, 0)
    assert nao.is_active()
    nao.stop()
    assert not nao.is_active() and np.all(nao.velocity() == 0)
    nao.move_to(1.0, 0, 0)
    nao.step(0.5)
    nao.move(0, 0, 0)  # move cancels move_to
    assert not nao.is_active() and nao.target() is None


def test_walking_drift_statistics_match_paper_fig2():
    # Fig. 2: a 2 m open-loop walk ends tens of centimetres from where the odometry believes.
    errs = []
    for seed in range(40):
        w, nao = _walk(seed)
        errs.append(np.hypot(*(w.true_pose()[:2] - nao.odometry()[:2])))
    errs = np.array(errs)
    assert 0.15 <= errs.mean() <= 0.4, errs.mean()
    assert errs.std() > 0.03  # the error differs from robot to robot (seed to seed)


def test_drift_components_have_their_documented_effect():
    # heading drift only: a constant curvature k over distance L ends k L^2 / 2 to the side
    k = 0.1
    e = WalkErrorModel(0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    w, nao = _walk(0, errors=e)
    side = w.true_pose()[1] - nao.odometry()[1]
    assert side == pytest.approx(k * 2.0**2 / 2.0, rel=0.05)
    assert nao.heading_drift == k
    # speed scale only: the walk ends (1 + s) times as far
    w2 = World("aisl_lab_no_obstacle", seed=5)
    n2 = SimNao(w2, errors=WalkErrorModel(0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0))
    n2.move_to(2.0, 0.0, 0.0)
    while n2.is_active():
        n2.step(0.1)
    walked = w2.true_pose()[0] - w2.scenario.start[0]
    assert walked == pytest.approx(2.0 * n2.speed_scale, abs=3e-3)
    assert n2.speed_scale != 1.0


def test_odometry_keeps_counting_when_blocked():
    # a NAO walking into a wall believes it walks on (leg odometry)
    w = World("aisl_lab_no_obstacle")
    w.set_true_pose([3.5, 0.0, 0.0])
    nao = SimNao(w, errors=WalkErrorModel.perfect())
    nao._odo = w.true_pose()
    nao.move(0.1, 0.0, 0.0)
    for _ in range(100):
        nao.step(0.1)
    assert nao.odometry()[0] == pytest.approx(4.5, abs=1e-6)
    assert w.true_pose()[0] < 4.0 - 0.14
    assert w.collisions == 1


def test_determinism_under_seed():
    a = _walk(11)
    b = _walk(11)
    c = _walk(12)
    assert np.array_equal(a[0].true_pose(), b[0].true_pose())
    assert np.array_equal(a[1].odometry(), b[1].odometry())
    assert not np.array_equal(a[0].true_pose(), c[0].true_pose())


def test_step_splits_long_steps_into_control_ticks():
    w1, w2 = World("aisl_lab_no_obstacle", seed=1), World("aisl_lab_no_obstacle", seed=1)
    n1, n2 = SimNao(w1), SimNao(w2)
    n1.move_to(1.0, 0.0, 0.0)
    n2.move_to(1.0, 0.0, 0.0)
    n1.step(3.0)
    for _ in range(30):
        n2.step(0.1)
    assert np.allclose(w1.true_pose(), w2.true_pose()) and w1.time == pytest.approx(3.0)
    with pytest.raises(ValueError, match="dt"):
        n1.step(-0.1)
    assert math.isclose(w1.time, w2.time)


# ---------------------------------------------------------------- numbers: numpy scalars in


def _pair():
    a, b = World("aisl_lab_no_obstacle", seed=3), World("aisl_lab_no_obstacle", seed=3)
    return (a, SimNao(a)), (b, SimNao(b))


@pytest.mark.parametrize(
    "dt", [np.int64(2), np.float32(2.0), np.array(2.0)], ids=lambda d: type(d).__name__
)
def test_step_accepts_numpy_scalars(dt):
    # Before: SimNao.step(np.int64(2)) / np.float32 were refused ("dt must be >= 0 s").
    (w1, n1), (w2, n2) = _pair()
    for n in (n1, n2):
        n.move(np.float32(0.05), np.int64(0), np.float64(0.1))
    n1.step(dt)
    n2.step(2.0)
    assert w1.time == w2.time == pytest.approx(2.0)
    np.testing.assert_array_equal(w1.true_pose(), w2.true_pose())
    np.testing.assert_array_equal(n1.odometry(), n2.odometry())


@pytest.mark.parametrize(
    "dt", [True, np.bool_(True), np.float64("nan"), np.inf, np.int64(-1), "0.1", [0.1]]
)
def test_step_rejects_bools_non_finite_negative_and_strings(dt):
    # Before: step(True) walked 1 s (a bool is a Python int).
    w = World("aisl_lab_no_obstacle")
    nao = SimNao(w)
    with pytest.raises(ValueError, match=r"SimNao.step: dt must be a finite number >= 0 s"):
        nao.step(dt)
    assert w.time == 0.0


def test_move_commands_take_numpy_scalars_like_floats():
    (w1, n1), (w2, n2) = _pair()
    n1.move_to(np.int64(1), np.float32(0.25), np.float64(0.5))
    n2.move_to(1.0, 0.25, 0.5)
    np.testing.assert_array_equal(n1.target(), n2.target())
    n1.move_toward(np.float32(0.5), np.int64(0), np.float64(-0.5))
    n2.move_toward(0.5, 0.0, -0.5)
    np.testing.assert_array_equal(n1.velocity(), n2.velocity())


@pytest.mark.parametrize("bad", [True, "0.1", np.array([0.1])], ids=["bool", "str", "1-array"])
def test_move_commands_reject_bools_and_strings(bad):
    # Before: float(True) and float("0.1") went through as 1.0 and 0.1.
    nao = SimNao(World("aisl_lab_no_obstacle"))
    for call in (nao.move, nao.move_to, nao.move_toward):
        with pytest.raises(ValueError, match=rf"SimNao.{call.__name__}: need three numbers"):
            call(bad, 0.0, 0.0)
    assert not nao.is_active()
    with pytest.raises(ValueError, match=r"SimNao.move: arguments must be finite"):
        nao.move(np.float32("nan"), 0.0, 0.0)


@pytest.mark.parametrize("control_dt", [0, -0.1, np.float64("nan"), True, "0.1"])
def test_control_dt_must_be_a_positive_number(control_dt):
    # Before: control_dt=0 was a ZeroDivisionError at the first step, NaN a ValueError from ceil.
    with pytest.raises(ValueError, match=r"SimNao: control_dt must be a finite number > 0 s"):
        SimNao(World("aisl_lab_no_obstacle"), control_dt=control_dt)


def test_control_dt_accepts_a_numpy_scalar():
    (w1, _), (w2, _) = _pair()
    n1, n2 = SimNao(w1, control_dt=np.int64(1)), SimNao(w2, control_dt=1.0)
    assert n1.control_dt == 1.0 and type(n1.control_dt) is float
    for n in (n1, n2):
        n.move(0.1, 0.0, 0.2)
        n.step(3.0)  # three 1 s ticks in both
    np.testing.assert_array_equal(n1.odometry(), n2.odometry())
