"""The paper's PI law (§2.3): hand-worked cases, settling, saturation, anti-windup, path errors."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.control.pi import (
    PathFollower,
    PathFollowerConfig,
    PIConfig,
    PIController,
    path_errors,
    pi_step,
)
from nao_teach.geometry import compose

pytestmark = pytest.mark.timeout(30)


# ----------------------------------------------------------------------------- the law


def test_pi_branch_hand_worked():
    # |e| = 0.5 > eps = 0.05: U = kp (e + T/Ti Σe), Σe = 0.2 + 0.5 = 0.7
    u, s = pi_step(0.5, 0.2, kp=0.8, Ti=5.5, T=0.1, eps=0.05, u0=0.1)
    assert s == pytest.approx(0.7)
    assert u == pytest.approx(0.8 * (0.5 + 0.1 / 5.5 * 0.7))


def test_threshold_branch_gives_u0_and_still_sums():
    u, s = pi_step(0.03, 1.0, eps=0.05, u0=0.1)
    assert u == 0.1
    assert s == pytest.approx(1.03)
    # The threshold is strict: |e| == eps is inside the dead band.
    assert pi_step(0.05, 0.0, eps=0.05, u0=0.1)[0] == 0.1
    assert pi_step(-0.05, 0.0, eps=0.05, u0=0.1)[0] == 0.1
    # Just beyond it, the PI branch.
    assert pi_step(-0.0501, 0.0, eps=0.05, u0=0.1)[0] < 0


def test_integral_is_running_sum_including_this_step():
    errors = [0.3, -0.1, 0.02, 0.4, -0.6]
    s = 0.0
    for k, e in enumerate(errors):
        u, s = pi_step(e, s, kp=2.0, Ti=1.0, T=0.5, eps=0.05, u0=-7.0)
        total = sum(errors[: k + 1])
        assert s == pytest.approx(total)
        expected = -7.0 if abs(e) <= 0.05 else 2.0 * (e + 0.5 * total)
        assert u == pytest.approx(expected)


def test_array_is_elementwise():
    e = np.array([0.5, 0.01, -0.3])
    s0 = np.array([0.1, 0.2, -0.4])
    u, s = pi_step(e, s0, eps=0.05)
    for i in range(3):
        ui, si = pi_step(float(e[i]), float(s0[i]), eps=0.05)
        assert u[i] == pytest.approx(ui)
        assert s[i] == pytest.approx(si)
    # Inputs untouched (pure function).
    assert np.array_equal(e, [0.5, 0.01, -0.3]) and np.array_equal(s0, [0.1, 0.2, -0.4])


def test_saturation_clips_both_branches():
    u, _ = pi_step(10.0, 0.0, u_min=-0.1, u_max=0.1)
    assert u == 0.1
    u, _ = pi_step(-10.0, 0.0, u_min=-0.1, u_max=0.1)
    assert u == -0.1
    u, _ = pi_step(0.0, 0.0, u0=0.5, u_max=0.1)
    assert u == 0.1


def test_anti_windup_holds_the_sum_only_while_saturated_outward():
    # Saturated high with a positive error: the sum is held.
    u, s = pi_step(2.0, 0.3, eps=0.0, u_max=0.1, anti_windup=True)
    assert (u, s) == (0.1, 0.3)
    # Same without anti-windup: the sum grows.
    assert pi_step(2.0, 0.3, eps=0.0, u_max=0.1)[1] == pytest.approx(2.3)
    # Saturated high but the error pulls back (negative): integrate to unwind.
    _, s = pi_step(-0.2, 100.0, eps=0.0, u_max=0.1, anti_windup=True)
    assert s == pytest.approx(99.8)
    # Not saturated: integrate normally.
    _, s = pi_step(0.01, 0.0, eps=0.0, u_max=0.1, anti_windup=True)
    assert s == pytest.approx(0.01)


@pytest.mark.parametrize(
    "kwargs",
    [{"Ti": 0.0}, {"T": -0.1}, {"eps": -1.0}],
)
def test_bad_settings_raise(kwargs):
    with pytest.raises(ValueError):
        pi_step(0.1, 0.0, **kwargs)


def test_non_finite_error_raises():
    with pytest.raises(ValueError, match="finite"):
        pi_step(float("nan"), 0.0)
    with pytest.raises(ValueError, match="finite"):
        pi_step(0.1, float("inf"))
    with pytest.raises(ValueError, match="u_min"):
        PIConfig(u_min=1.0, u_max=0.0)


def test_controller_class_matches_function():
    cfg = PIConfig(kp=0.8, Ti=5.5, T=0.1, eps=0.05, u0=0.1)
    c = PIController(cfg)
    s = 0.0
    for e in [0.4, 0.3, 0.04, -0.2]:
        u_ref, s = pi_step(e, s, 0.8, 5.5, 0.1, 0.05, 0.1)
        assert c.step(e) == pytest.approx(u_ref)
        assert c.integral == pytest.approx(s)
    c.reset()
    assert c.integral == 0.0


# ----------------------------------------------------------------------- step responses


def _simulate(cfg: PIConfig, ref: float, n: int, bias: float = 0.0, x0: float = 0.0):
    """Integrator plant x' = u + bias (a walking robot's position), sampled every cfg.T."""
    c = PIController(cfg)
    x = x0
    xs = []
    for _ in range(n):
        u = c.step(ref - x)
        x = x + cfg.T * (u + bias)
        xs.append(x)
    return np.array(xs)


def test_step_response_settles_inside_the_dead_band():
    cfg = PIConfig(eps=0.02, u0=0.0, u_min=-0.1, u_max=0.1, anti_windup=True)
    xs = _simulate(cfg, ref=1.0, n=600)
    tail = xs[-100:]
    assert np.all(np.abs(1.0 - tail) <= 0.02 + 1e-9)
    assert np.ptp(tail) < 1e-6  # at rest, not oscillating


def test_integral_removes_a_constant_disturbance():
    # A drifting walk (bias) leaves a P-only controller off by bias/kp; the PI removes it.
    bias = -0.03
    p_only = PIConfig(kp=0.8, Ti=1e9, eps=0.0, u0=0.0)
    pi = PIConfig(kp=0.8, Ti=5.5, eps=0.0, u0=0.0)
    xp = _simulate(p_only, 1.0, 1500, bias)
    xpi = _simulate(pi, 1.0, 1500, bias)
    assert abs(1.0 - xp[-1]) == pytest.approx(abs(bias) / 0.8, rel=0.02)
    assert abs(1.0 - xpi[-1]) < 0.005


def test_anti_windup_reduces_overshoot_of_a_saturated_walk():
    # A long walk at the speed limit: without anti-windup Σe piles up and the robot overshoots.
    base = dict(kp=0.8, Ti=5.5, eps=0.0, u0=0.0, u_min=-0.1, u_max=0.1)
    x_wind = _simulate(PIConfig(**base), 2.0, 1500)
    x_aw = _simulate(PIConfig(**base, anti_windup=True), 2.0, 1500)
    over_wind = x_wind.max() - 2.0
    over_aw = x_aw.max() - 2.0
    assert over_wind > 0.2
    assert over_aw < 0.25 * over_wind
    assert abs(x_aw[-1] - 2.0) < 0.01


def test_paper_literal_u0_dead_band_keeps_walking():
    # With U0 = 0.1 in the dead band the literal law does not rest at the reference: it walks
    # on until the error leaves the band, gets pushed back, and chatters at the band's edge
    # for ever. That is why the mission stops at arrival instead.
    cfg = PIConfig(eps=0.05, u0=0.1, u_min=-0.1, u_max=0.1)
    xs = _simulate(cfg, 1.0, 400)
    tail = xs[-100:]
    assert np.ptp(tail) > 0.005  # never at rest
    assert np.min(tail) > 1.0  # it sits past the reference, at the edge of the band


# --------------------------------------------------------------------------- path errors


def test_path_errors_hand_worked():
    path = [[0.0, 0.0], [2.0, 0.0]]
    e = path_errors([0.5, 0.2, 0.0], path)
    assert e.along == pytest.approx(1.5)
    assert e.cross == pytest.approx(-0.2)  # the path is to the robot's right
    assert e.heading == pytest.approx(0.0)
    assert e.distance == pytest.approx(0.2)
    # Facing +y below the path: the path is straight ahead, no lateral error in R.
    e = path_errors([0.5, -0.1, np.pi / 2], path)
    assert e.cross == pytest.approx(0.0, abs=1e-12)
    assert e.heading == pytest.approx(-np.pi / 2)
    # Beyond the end: negative along-track error.
    assert path_errors([2.3, 0.0, 0.0], path).along == pytest.approx(-0.3)


def test_path_errors_corner_and_lookahead():
    path = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    e = path_errors([0.95, 0.0, 0.0], path, lookahead=0.2)
    assert e.along == pytest.approx(1.05)
    assert e.heading == pytest.approx(np.pi / 2)  # look-ahead is past the corner
    with pytest.raises(ValueError, match="path"):
        path_errors([0, 0, 0], [[0.0, 0.0]])


def test_path_follower_beats_open_loop_on_a_drifting_walk():
    """A unicycle that drifts (heading bias, speed scale) follows an L path with the three PIs."""
    path = np.array([[0.0, 0.0], [1.5, 0.0], [1.5, 1.0]])
    cfg = PathFollowerConfig()
    T = cfg.period
    drift = 0.04  # rad/s of heading drift, as a real NAO's walk
    scale = 0.9

    def walk(X, v):
        vx, vy, wz = v
        return compose(X, [scale * vx * T, scale * vy * T, (wz + drift) * T])

    f = PathFollower(path, cfg)
    X = np.array([0.0, 0.0, 0.0])
    max_dev = 0.0
    for _ in range(1200):
        v, err = f.command(X)
        max_dev = max(max_dev, err.distance)
        if err.along <= cfg.along.eps:
            break
        X = walk(X, v)
    goal_err_closed = np.hypot(*(X[:2] - path[-1]))
    # Open loop: the nominal walk of the same length at U0, turning at the corner.
    X = np.array([0.0, 0.0, 0.0])
    for _ in range(int(1.5 / (cfg.u0 * T))):
        X = walk(X, (cfg.u0, 0.0, 0.0))
    for _ in range(int((np.pi / 2) / (0.5 * T))):
        X = walk(X, (0.0, 0.0, 0.5))
    for _ in range(int(1.0 / (cfg.u0 * T))):
        X = walk(X, (cfg.u0, 0.0, 0.0))
    goal_err_open = np.hypot(*(X[:2] - path[-1]))
    assert goal_err_closed < 0.05
    assert max_dev < 0.1
    assert goal_err_open > 3 * goal_err_closed


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"kp": float("nan")}, "kp"),
        ({"kp": float("inf")}, "kp"),
        ({"u0": float("nan")}, "u0"),
        ({"u0": np.array([0.1, float("nan")])}, "u0"),
        ({"u_min": 1.0, "u_max": 0.0}, "u_min"),
        ({"u_min": np.array([0.0, 1.0]), "u_max": np.array([1.0, 0.5])}, "u_min"),
        ({"u_max": float("nan")}, "u_max"),
    ],
)
def test_bad_gain_u0_or_limits_raise_naming_the_parameter(kwargs, name):
    # Before: NaN kp/u0 gave a silent NaN output and u_min > u_max was clipped without a word.
    with pytest.raises(ValueError, match=name):
        pi_step(0.1, 0.0, **kwargs)
    with pytest.raises(ValueError, match=name):
        pi_step(0.01, 0.0, **kwargs)  # dead-band branch too


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"kp": float("nan")}, "kp"),
        ({"u0": float("inf")}, "u0"),
        ({"u_min": float("nan")}, "u_min"),
    ],
)
def test_pi_config_rejects_non_finite_settings(kwargs, name):
    with pytest.raises(ValueError, match=name):
        PIConfig(**kwargs)


def test_pi_step_on_floats_gives_the_array_paths_numbers_exactly():
    """The float fast path must be the same law: compare with 1-element arrays, bit for bit."""
    rng = np.random.default_rng(3)
    for _ in range(300):
        e, s = rng.normal(0, 0.2, 2)
        kw = dict(kp=0.8, Ti=5.5, T=0.1, eps=float(rng.choice([0.0, 0.05])), u0=0.1)
        lim = dict(u_min=-0.05, u_max=0.1, anti_windup=bool(rng.integers(2)))
        u, s_new = pi_step(float(e), float(s), **kw, **lim)
        ua, sa = pi_step(np.array([e]), np.array([s]), **kw, **lim)
        assert (u, s_new) == (float(ua[0]), float(sa[0]))
        assert isinstance(u, float) and isinstance(s_new, float)


def test_controller_on_floats_is_pi_step_exactly():
    """PIController.step on floats skips pi_step's checks of settings PIConfig has already
    checked: the same numbers, bit for bit, saturated or not; arrays still go through pi_step."""
    rng = np.random.default_rng(8)
    for anti_windup in (False, True):
        cfg = PIConfig(kp=0.8, eps=0.02, u0=0.0, u_min=-0.05, u_max=0.1, anti_windup=anti_windup)
        c, s = PIController(cfg), 0.0
        for e in rng.normal(0.0, 0.3, 200).tolist():
            u_ref, s = pi_step(e, s, 0.8, 5.5, 0.1, 0.02, 0.0, **_limits(cfg))
            assert c.step(e) == u_ref and c.integral == s
    with pytest.raises(ValueError, match="finite"):
        PIController(PIConfig()).step(float("nan"))
    vec = PIController(PIConfig(u0=np.array([0.1, 0.0]), eps=0.5))
    assert vec.step(np.array([0.1, 0.2])).tolist() == [0.1, 0.0]


def _limits(cfg: PIConfig) -> dict:
    return dict(u_min=cfg.u_min, u_max=cfg.u_max, anti_windup=cfg.anti_windup)
