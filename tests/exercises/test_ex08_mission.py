"""Graded: exercise 08, the loop of paper Fig. 7 — its decisions with spy pieces, then whole runs
in the simulator (your loop with the package's pieces; your pieces in the package's mission).

The student's functions run in the grader's sandboxed worker; the simulator, the spies and the
judging stay here. The student's ``run`` drives the simulated robot through the NAOqi calls of
:class:`StudentSession` (called back from the worker), and the verdict reads the simulator's
true pose here, where the student's code cannot reach.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from gradelib import as_array, check_close, fmt

pytestmark = pytest.mark.timeout(30)


def _mission():
    # Imported when a test runs (a broken mission module errors those tests, not the collection);
    # never turned into a skip, which would silently drop the points.
    from nao_teach import mission

    return mission


class Spy:
    """Pieces that record their calls and return recognisable results."""

    def __init__(self):
        self.calls = []

    def predict(self, x, P, delta_R, Q):
        self.calls.append(("predict", None))
        return np.asarray(x, dtype=float) + 1.0, np.asarray(P, dtype=float) * 2.0

    def update(self, x, P, z, j, R):
        self.calls.append(("update", j))
        return np.asarray(x, dtype=float) * 0.5, np.asarray(P, dtype=float), 1.23  # + a NIS

    def add_landmark(self, x, P, z, R):
        self.calls.append(("add_landmark", None))
        n = len(x)
        P2 = np.zeros((n + 2, n + 2))
        P2[:n, :n] = P
        return np.concatenate([x, z]), P2

    def pi_step(self, e, integral, kp=0.8, Ti=5.5, T=0.1, eps=0.05, u0=0.1):
        self.calls.append(("pi_step", (e, integral, kp, Ti, T, eps, u0)))
        return 0.42, integral + e

    def avoid(self, left, right, security=0.3):
        self.calls.append(("avoid", (left, right, security)))
        return 0.0, -0.7

    def steps(self):
        return _mission().MissionSteps(
            predict=self.predict,
            update=self.update,
            add_landmark=self.add_landmark,
            pi_step=self.pi_step,
            avoid=self.avoid,
        )


@pytest.mark.points(1)
def test_mission_steps_plugs_your_functions(ex):
    spy = Spy()
    steps = ex.mission_steps(predict=spy.predict, pi_step=spy.pi_step, avoid=spy.avoid)
    default = _mission().MissionSteps()
    assert isinstance(steps, _mission().MissionSteps), f"expected a MissionSteps, got {steps!r}"
    assert steps.predict == spy.predict and steps.pi_step == spy.pi_step, (
        "mission_steps: the functions given must be in their fields"
    )
    assert steps.avoid == spy.avoid, "mission_steps: avoid was given but is not used"
    assert steps.update == default.update and steps.add_landmark == default.add_landmark, (
        "mission_steps: the functions not given must keep the package's defaults"
    )


@pytest.mark.points(3)
def test_slam_step_predicts_then_updates_known_and_adds_new(ex):
    spy = Spy()
    x, P = np.zeros(5), np.eye(5)
    index = {7: 0}
    R = np.eye(2) * 0.01
    meas = [
        (None, np.array([1.0, 0.1]), R),  # an obstacle: not used
        (7, np.array([2.0, 0.2]), R),  # known: update landmark 0
        (9, np.array([3.0, -0.3]), R),  # new: add, becomes landmark 1
    ]
    x2, P2, idx2 = ex.slam_step(x, P, index, np.zeros(3), np.eye(3), meas, spy.steps())
    order = [c[0] for c in spy.calls]
    assert order == ["predict", "update", "add_landmark"], (
        f"slam_step called {order}; expected predict, update (id 7), add_landmark (id 9); an "
        "id None measurement is an obstacle"
    )
    assert spy.calls[1][1] == 0, (
        f"the update of id 7 should use j = index[7] = 0, got {spy.calls[1][1]}"
    )
    assert idx2 == {7: 0, 9: 1}, f"the index should become {{7: 0, 9: 1}}, got {idx2}"
    assert index == {7: 0}, "slam_step modified the index it was given: return a new dict"
    x2 = as_array(x2, (7,), "slam_step x")
    check_close(x2, [0.5] * 5 + [3.0, -0.3], "slam_step x (predict, then update, then add)")
    assert np.asarray(P2).shape == (7, 7), f"slam_step P: shape {np.asarray(P2).shape}"


@pytest.mark.points(3)
def test_control_step_decisions(ex):
    spy = Spy()
    steps = spy.steps()
    x = np.array([1.0, 0.0, 0.0])
    cmd, s, status = ex.control_step(x, np.array([1.02, 0.01]), 0.5, 1.0, 1.0, steps)
    assert status == "goal" and np.allclose(np.asarray(cmd, dtype=float), 0), (
        f"2 cm from the goal: stop with status 'goal'; got {status!r}, {fmt(cmd)}"
    )
    cmd, s, status = ex.control_step(x, np.array([3.0, 0.0]), 0.5, 0.2, 1.0, steps, security=0.3)
    assert status == "avoid" and ("avoid", (0.2, 1.0, 0.3)) in spy.calls, (
        f"sonar 0.2 m < security: call steps.avoid(0.2, 1.0, 0.3), status 'avoid'; got {status!r}"
    )
    check_close(cmd, [0.0, 0.0, -0.7], "the avoid command [vx, 0, vtheta]")
    assert s == pytest.approx(0.5), "the integral must not change while avoiding"
    spy.calls.clear()
    x = np.array([0.0, 0.0, 0.3])
    cmd, s, status = ex.control_step(x, np.array([1.0, 1.0]), 0.5, 2.0, 2.0, steps, T=0.2)
    e = np.pi / 4 - 0.3
    assert status == "navigate" and spy.calls and spy.calls[0][0] == "pi_step", (
        f"the way is clear: the PI law steers (status 'navigate'); got {status!r}, {spy.calls}"
    )
    got = spy.calls[0][1]
    check_close(
        got[:7], [e, 0.5, 0.8, 5.5, 0.2, 0.02, 0.0], "pi_step(e, integral, kp, Ti, T, eps, u0)"
    )
    check_close(cmd, [0.1 * np.cos(e), 0.0, 0.42], "the navigate command [speed cos e, 0, wz]")
    assert s == pytest.approx(0.5 + e), "control_step must return the PI law's new integral"
    cmd, _, _ = ex.control_step(
        np.array([0.0, 0.0, np.pi]), np.array([1.0, 0.0]), 0.0, 2.0, 2.0, steps
    )
    assert float(np.asarray(cmd)[0]) == pytest.approx(0.0), "facing away from the goal: vx = 0"


def _sigma(P2) -> float:
    """Largest standard deviation [m] of a 2 × 2 position covariance."""
    return float(np.sqrt(max(np.linalg.eigvalsh(0.5 * (P2 + P2.T)).max(), 0.0)))


class _MarkSizes:
    """The calls of the simulator's own service a robot program needs: the marks' sizes, the
    robot profile (which ``LandmarkDetected`` layout the robot serves) and the laser table as
    the typed buffer ``nao-teach serve`` offers (the numbers of ``Device/Laser/Value``)."""

    def __init__(self, sim):
        self.getMarkSizes = sim.getMarkSizes
        self.getRobot = sim.getRobot
        self.getLaserBuffer = sim.getLaserBuffer


class _WalkByCommands:
    """A robot service without its walk-to-a-pose calls (``moveTo``, ``navigateTo``): the loop
    of Fig. 7 walks by the commands of control_step (``move``), so a run() that hands the walk
    to NAOqi's own planner does not reach the goal by the exercise's loop."""

    HIDDEN = ("moveTo", "navigateTo")

    def __init__(self, name, service):
        self._name = name
        for attr in dir(service):
            if not attr.startswith("_") and attr not in self.HIDDEN:
                value = getattr(service, attr)
                if callable(value):
                    setattr(self, attr, value)

    def __getattr__(self, attr):
        if attr in type(self).HIDDEN:
            raise RuntimeError(
                f"{self._name}.{attr} is not offered to your run(): walk with the commands of "
                "control_step (robot.move(vx, vy, vtheta)), period by period"
            )
        raise AttributeError(attr)


class StudentSession:
    """What the student's ``run`` gets: the robot's NAOqi services and the clock, nothing more.

    The simulator stays in the grader's process (the student's code calls it back through the
    worker), so ``run`` must not reach the simulator's internals: no ``backend``, no teleport,
    no true pose; ``NaoTeachSim`` offers only the three calls of :class:`_MarkSizes`, ALMotion
    and ALNavigation no walk to a pose (:class:`_WalkByCommands`).
    """

    ROBOT_SERVICES = ("ALMotion", "ALMemory", "ALLaser", "ALSonar", "ALLandMarkDetection",
                      "ALRobotPosture", "ALVideoDevice", "ALNavigation")  # fmt: skip

    def __init__(self, session):
        names = set(session.services())
        self._services = {n: session.service(n) for n in self.ROBOT_SERVICES if n in names}
        for n in ("ALMotion", "ALNavigation"):
            if n in self._services:
                self._services[n] = _WalkByCommands(n, self._services[n])
        if "NaoTeachSim" in names:
            self._services["NaoTeachSim"] = _MarkSizes(session.service("NaoTeachSim"))
        self._session = session

    def service(self, name):
        if name not in self._services:
            raise RuntimeError(f"service({name!r}): not offered to your run()")
        return self._services[name]

    def services(self):
        return list(self._services)

    def sleep(self, dt):
        self._session.sleep(float(dt))


def _sim(obstacles: bool, seed: int):
    # The simulator is a hard dependency: a failure here is a test error, never a skip.
    from nao_teach.naoqi.services import SimSession
    from nao_teach.sim.world import load_scenario

    sc = load_scenario("aisl_lab")
    sc = sc if obstacles else sc.without_obstacles()
    return SimSession(sc, seed=seed), sc


@pytest.mark.points(3)
@pytest.mark.timeout(90)
def test_your_loop_walks_to_the_goal_in_the_simulator(ex):
    session, sc = _sim(obstacles=False, seed=2)
    base = _mission().MissionSteps()
    first_sigma = []  # each landmark's σ [m] when it entered the map (the package's add_landmark)

    updates: dict[int, int] = {}  # landmark index -> update calls

    def add_landmark(x, P, z, R):
        out = base.add_landmark(x, P, z, R)
        first_sigma.append(_sigma(np.asarray(out[1], dtype=float)[-2:, -2:]))
        return out

    def update(x, P, z, j, R):
        updates[int(j)] = updates.get(int(j), 0) + 1
        return base.update(x, P, z, j, R)

    steps = dataclasses.replace(base, add_landmark=add_landmark, update=update)
    out = ex.run(StudentSession(session), np.asarray(sc.goal), steps, max_time=90.0)
    assert out["status"] == "goal", f"run ended with {out['status']!r}: the goal was not reached"
    true = np.asarray(session.service("NaoTeachSim").getTruePose(), dtype=float)
    err = float(np.hypot(*(true[:2] - np.asarray(sc.goal)[:2])))
    assert err <= 0.4, f"the robot stopped {err:.2f} m from the goal (true pose {fmt(true)})"
    x, index = np.asarray(out["x"], dtype=float), out["index"]
    for lm in sc.landmarks:
        assert lm.id in index, f"landmark {lm.id} never entered the map (index {index})"
        j = index[lm.id]
        got = x[3 + 2 * j : 5 + 2 * j]
        d = float(np.hypot(*(got - np.asarray(lm.shape.center))))
        assert d <= 0.05, f"landmark {lm.id} mapped at {fmt(got)}, {d:.3f} m from the truth"
    # Seen again and again, a landmark is updated period after period (the solution: hundreds
    # of updates each), and its uncertainty never grows (it is a constant in the state).
    assert len(first_sigma) == len(index), (
        f"run(session, goal, steps) called steps.add_landmark {len(first_sigma)} times for "
        f"{len(index)} landmarks in the map: pass the steps given on to slam_step"
    )
    P = np.asarray(out["P"], dtype=float)
    for j, s0 in enumerate(first_sigma):
        n = updates.get(j, 0)
        assert n >= 20, (
            f"landmark {j} was updated {n} times after it entered the map: does slam_step "
            "update with the landmarks it sees again (through steps.update)?"
        )
        s1 = _sigma(P[3 + 2 * j : 5 + 2 * j, 3 + 2 * j : 5 + 2 * j])
        assert s1 <= s0 * 1.001, (
            f"landmark {j}'s uncertainty grew from σ = {s0:.4f} m to {s1:.4f} m: a landmark does "
            "not move, so neither predict nor update may add to its covariance"
        )


@pytest.mark.points(2)
@pytest.mark.timeout(120)
def test_your_pieces_in_the_package_mission(ex, load_exercise):
    """Your ex05, ex06 and ex07 inside the package's loop, with the obstacle on the path."""
    ex05 = load_exercise("ex05_ekf_slam")
    ex06 = load_exercise("ex06_pi")
    ex07 = load_exercise("ex07_avoidance")
    calls: dict[str, int] = {}

    def counted(name, fn):
        # The grader's own wrapper: the mission must run *these* (a mission_steps that swapped
        # them for the package's defaults would grade the package, not your pieces).
        def piece(*args, **kwargs):
            calls[name] = calls.get(name, 0) + 1
            return fn(*args, **kwargs)

        return piece

    pieces = {"predict": ex05.predict, "update": ex05.update, "add_landmark": ex05.add_landmark,
              "pi_step": ex06.pi_step, "avoid": ex07.avoid}  # fmt: skip
    steps = ex.mission_steps(**{n: counted(n, f) for n, f in pieces.items()})
    session, sc = _sim(obstacles=True, seed=1)
    result = _mission().run_mission(session, sc, steps=steps)
    assert result.status == "goal" and result.reached_goal, (
        f"the mission with your pieces ended {result.status!r}: {result.message}"
    )
    assert result.collisions == 0, f"the robot collided {result.collisions} times"
    unused = [n for n in pieces if calls.get(n, 0) == 0]
    assert not unused, (
        f"the mission never called your {', '.join(unused)}: mission_steps must plug in the "
        f"functions it is given (calls: {calls})"
    )
