"""Graded: exercise 06, the paper's PI law — hand-worked cases and a loop that settles."""

from __future__ import annotations

import numpy as np
import pytest
from gradelib import diagnose, two_floats

pytestmark = pytest.mark.timeout(20)


def _step(ex, *args, **kw):
    return two_floats(ex.pi_step(*args, **kw), "pi_step should return (u, integral)")


def pi_mistakes(e, prev, kp=0.8, Ti=5.5, T=0.1):
    """What the usual mistakes of the discrete PI law give for one step (the grader's list)."""
    s = prev + e
    return {
        "the integral did not include this step's error e_k (use the new sum Σe + e_k)": kp
        * (e + T / Ti * prev),
        "the sum is not multiplied by T (the rectangle rule: each sample stands for T seconds)": kp
        * (e + s / Ti),
        "the sum is multiplied by T · Ti instead of T / Ti": kp * (e + T * Ti * s),
        "the sum is divided by T · Ti instead of multiplied by T / Ti": kp * (e + s / (T * Ti)),
        "kp multiplies only the error, not the integral term": kp * e + T / Ti * s,
        "the integral term is missing (P only)": kp * e,
        "the error term is missing (I only)": kp * T / Ti * s,
    }


def probe(ex, e, prev, **kw):
    """Which inputs change the student's u (finite differences of pi_step itself)."""
    u0, _ = _step(ex, e, prev, **kw)
    moved = []
    for name, de, dp in (("this step's error e", 1e-3, 0.0), ("the previous sum", 0.0, 1e-1)):
        u1, _ = _step(ex, e + de, prev + dp, **kw)
        if abs(u1 - u0) < 1e-12:
            moved.append(name)
    return f"; your u does not change with {' nor '.join(moved)}" if moved else ""


@pytest.mark.points(2)
def test_pi_branch_hand_worked(ex):
    for e, prev in ((0.5, 2.0), (0.5, 0.0), (-0.2, 1.0)):
        u, s = _step(ex, e, prev)
        assert s == pytest.approx(prev + e), (
            f"pi_step({e}, {prev}): the new integral should be {prev} + {e} = {prev + e}, got {s}"
        )
        want = 0.8 * (e + 0.1 / 5.5 * (prev + e))
        if u != pytest.approx(want):
            why = diagnose(u, pi_mistakes(e, prev)) or (
                "no usual mistake gives that: write U(t) for the samples step by step"
            )
            raise AssertionError(
                f"pi_step({e}, {prev}) with kp = 0.8, Ti = 5.5, T = 0.1: u should be {want:.6f}, "
                f"got {u:.6f} — {why}{probe(ex, e, prev)}"
            )


@pytest.mark.points(2)
def test_dead_band_gives_u0(ex):
    u, s = _step(ex, 0.01, 0.5)
    assert u == pytest.approx(0.1), (
        f"pi_step(0.01, 0.5): |e| <= eps = 0.05 should give u = u0 = 0.1, got {u:.6f}"
    )
    assert s == pytest.approx(0.51), f"pi_step(0.01, 0.5): the sum still grows to 0.51, got {s}"
    u, _ = _step(ex, -0.04, 0.0)
    assert u == pytest.approx(0.1), f"pi_step(-0.04, 0.0): |e| <= eps, u should be 0.1, got {u}"
    # on the threshold itself (0.25 and 0.5 are exact in binary): |e| <= eps is the dead band
    for e in (0.25, -0.25):
        u, _ = _step(ex, e, 0.0, eps=0.25, u0=0.5)
        assert u == pytest.approx(0.5), (
            f"pi_step({e}, 0.0, eps=0.25, u0=0.5): |e| = eps is inside the dead band "
            f"(the PI branch runs only when |e| > eps): u should be u0 = 0.5, got {u}"
        )


@pytest.mark.points(1)
def test_parameters_are_used(ex):
    u, s = _step(ex, 0.3, 2.0, kp=1.5, Ti=2.0, T=0.5, eps=0.2, u0=0.0)
    want = 1.5 * (0.3 + 0.5 / 2.0 * 2.3)
    if not (u == pytest.approx(want) and s == pytest.approx(2.3)):
        defaults = {"kp": 0.8, "Ti": 5.5, "T": 0.1}
        mistakes = {
            f"{name} keeps its default {dflt} (use the argument)": _with(name, dflt)
            for name, dflt in defaults.items()
        }
        mistakes.update(pi_mistakes(0.3, 2.0, kp=1.5, Ti=2.0, T=0.5))
        why = diagnose(u, mistakes)
        why = f" — {why}" if why else ""
        raise AssertionError(
            f"pi_step(0.3, 2.0, kp=1.5, Ti=2.0, T=0.5, eps=0.2, u0=0.0) should give "
            f"({want}, 2.3), got ({u}, {s}){why}"
        )
    u, _ = _step(ex, 0.1, 0.0, eps=0.2, u0=-0.3)
    assert u == pytest.approx(-0.3), (
        f"with eps=0.2 the error 0.1 is in the dead band: u = u0 = -0.3, got {u}"
    )


def _with(name, value):
    """u of the parameters test with one parameter at its default instead of the argument."""
    p = {"kp": 1.5, "Ti": 2.0, "T": 0.5}
    p[name] = value
    return p["kp"] * (0.3 + p["T"] / p["Ti"] * 2.3)


def run_loop(ex, steps=600, T=0.1, drift=0.1, e0=1.0):
    """Integrator plant with a constant drift that u0 cancels: y' = u - drift; e = r - y."""
    r, y, s = e0, 0.0, 0.0
    errs = []
    for _ in range(steps):
        e = r - y
        u, s = _step(ex, e, s, T=T)
        y += T * (u - drift)
        errs.append(e)
    return np.array(errs)


@pytest.mark.points(2)
def test_loop_settles_on_a_first_order_plant(ex):
    errs = run_loop(ex)
    last = np.abs(errs[-100:])
    assert np.all(last <= 0.06), (
        f"the PI loop does not settle: |e| over the last 10 s reaches {last.max():.3f} "
        "(want within the threshold, about 0.05)"
    )
    assert np.abs(errs).max() <= 1.0 + 1e-9 and np.all(np.isfinite(errs)), "the loop diverges"


@pytest.mark.points(2)
def test_heading_loop_in_the_simulator(ex):
    """NAO drifts when it walks open loop; the student's PI law on the heading keeps it on y = 0."""
    # The simulator is a hard dependency: a failure here is a test error, never a skip (which
    # would silently drop these points; the solutions run catches it).
    import nao_teach
    from nao_teach.robot import Robot

    session = nao_teach.connect("sim://aisl_lab", seed=3)
    robot = Robot(session)
    robot.wake_up()
    T, lookahead = 0.1, 0.3
    s = 0.0
    lateral = []
    for _ in range(120):  # 12 s at 0.1 m/s: from x = 0.3 to about 1.5 m, short of the obstacle
        x, y, th = robot.true_pose()  # a perfect estimate: this test grades the controller
        e = float((np.arctan2(-y, lookahead) - th + np.pi) % (2 * np.pi) - np.pi)
        wz, s = _step(ex, e, s, kp=0.8, Ti=5.5, T=T, eps=0.02, u0=0.0)
        robot.move(0.1, 0.0, wz)
        session.sleep(T)
        lateral.append(float(robot.true_pose()[1]))
    robot.stop()
    lateral = np.abs(np.array(lateral))
    assert lateral[-40:].max() <= 0.05, (
        f"in the simulator the heading loop left the robot {lateral[-40:].max():.3f} m off the "
        "line y = 0 (want <= 0.05 m): check the PI branch and the integral"
    )
