"""Robot: SI-unit calls, NAOmark ranges, with and without the laser head, lab safety."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from nao_teach.naoqi.services import LASER_KEY, NAOqiError, SimSession
from nao_teach.naoqi.services.base import method_names
from nao_teach.robot import MAX_SPEED, Robot, mark_range, parse_landmarks

pytestmark = pytest.mark.timeout(60)

ROOM = {
    "name": "room",
    "walls": [[[-3, -3], [5, -3]], [[5, -3], [5, 3]], [[5, 3], [-3, 3]], [[-3, 3], [-3, -3]]],
    "landmarks": [
        {"id": 3, "shape": "circle", "center": [2.0, 0.5], "radius": 0.08},
        {"id": 4, "shape": "circle", "center": [1.5, -0.6], "radius": 0.05},
    ],
    "obstacles": [],
    "robot": {"start": [0.0, 0.0, 0.0]},
    "goal": [1.0, 0.0, 0.0],
}


class RealLike:
    """A simulated session that hides what only the simulator has (a robot stand-in)."""

    def __init__(self, inner: SimSession, *, laser: bool = True) -> None:
        self.inner = inner
        self.hidden = {"NaoTeachSim"} | (set() if laser else {"ALLaser"})
        # as connect(url, robot=...) says which robot answers (its LandmarkDetected layout)
        self.robot = inner.robot

    def services(self) -> list[str]:
        return [n for n in self.inner.services() if n not in self.hidden]

    def service(self, name: str):
        if name in self.hidden:
            raise NAOqiError(f"service({name!r}): not offered")
        return self.inner.service(name)


class Served:
    """A simulated session as a libqi client of ``nao-teach serve`` sees it: every service,
    NaoTeachSim included, but only the methods the server registers (no in-process ones)."""

    def __init__(self, inner: SimSession) -> None:
        self.inner = inner
        self.robot = inner.robot

    def services(self) -> list[str]:
        return self.inner.services()

    def service(self, name: str):
        return _Proxy(self.inner.service(name))


class _Proxy:
    def __init__(self, svc) -> None:
        self._svc, self._names = svc, set(method_names(svc))

    def __getattr__(self, name: str):
        if name not in self._names:
            raise AttributeError(name)
        return getattr(self._svc, name)


@pytest.fixture
def sim() -> SimSession:
    return SimSession(ROOM, seed=4)


def test_defaults_on_sim_and_on_a_robot(sim: SimSession) -> None:
    r = Robot(sim)
    assert r.simulated and r.speed_cap == 1.0 and r.has_laser
    real = Robot(RealLike(sim))
    assert not real.simulated and real.speed_cap == 0.5
    with pytest.raises(RuntimeError, match="only the simulator knows"):
        real.true_pose()
    assert Robot(sim, speed_cap=0.3).speed_cap == 0.3
    with pytest.raises(ValueError, match=r"speed_cap must be in \(0, 1\]"):
        Robot(sim, speed_cap=1.5)
    with pytest.raises(TypeError, match="need a NAOqi session"):
        Robot(None)


def test_laser_scan_is_the_mm_rows_in_metres(sim: SimSession) -> None:
    r = Robot(sim)
    scan = r.laser_scan()
    rows = [row for row in sim.service("ALMemory").getData(LASER_KEY) if row[0] > 0]
    assert scan.points.shape == (len(rows), 2)
    assert scan.ranges == pytest.approx([row[0] / 1000 for row in rows])
    assert scan.angles == pytest.approx([row[1] for row in rows])
    assert scan.points == pytest.approx(np.array([[row[2], row[3]] for row in rows]) / 1000)
    assert np.hypot(*scan.points.T) == pytest.approx(scan.ranges, abs=2e-3)
    assert scan.rows.shape == (683, 4)


def test_laser_scan_in_process_builds_no_naoqi_row_list(sim: SimSession) -> None:
    """In process the scan stays numpy end to end; the row list is built only for getData."""
    r = Robot(sim)
    sim.sleep(0.1)
    scan = r.laser_scan()
    assert sim.backend._laser_rows is None  # this scan's row list was never built
    rows = sim.service("ALMemory").getData(LASER_KEY)
    assert isinstance(sim.backend._laser_rows, list)
    assert np.array_equal(scan.rows, np.array(rows, dtype=float))
    # same numbers through a robot-like session, which can only use getData
    real = Robot(RealLike(sim)).laser_scan()
    assert np.array_equal(real.rows, scan.rows) and np.array_equal(real.points, scan.points)


def test_in_process_reads_are_the_naoqi_calls(sim: SimSession) -> None:
    """In process, Robot reads NaoTeachSim's in-process methods; the numbers are those of the
    NAOqi calls a served client makes (getRobotPosition, getData, getLaserBuffer, getTruePose)."""
    fast, served = Robot(sim), Robot(Served(sim))
    assert fast.in_process and served.simulated and not served.in_process
    assert not Robot(RealLike(sim)).in_process
    for r in (fast, served):  # subscribe first (a new subscription refreshes the device)
        r.sonar(), r.landmarks()
    fast.move(0.08, 0.02, 0.25)
    seen = 0
    for k in range(30):
        sim.sleep(0.1)
        # either reader may be the first of a period (the one whose read refreshes a device)
        a, b = (fast, served) if k % 2 else (served, fast)
        pairs = [
            (r.odometry(), r.true_pose(), r.sonar(), r.landmarks(), r.laser_scan()) for r in (a, b)
        ]
        (odo1, true1, son1, marks1, scan1), (odo2, true2, son2, marks2, scan2) = pairs
        assert np.array_equal(odo1, odo2) and np.array_equal(true1, true2)
        assert son1 == son2 and all(type(v) is float for v in son1 + son2)
        assert marks1 == marks2
        seen += len(marks1)
        for name in ("points", "ranges", "angles", "rows"):
            assert np.array_equal(getattr(scan1, name), getattr(scan2, name)), name
    assert seen > 0  # the marks were compared while some were in view


def test_odometry_move_to_and_true_pose(sim: SimSession) -> None:
    r = Robot(sim)
    assert r.move_to(0.5, 0.0, 0.0) is True
    assert r.odometry() == pytest.approx([0.5, 0.0, 0.0], abs=5e-3)
    assert r.true_pose()[0] == pytest.approx(0.5, abs=0.1)
    assert r.true_pose().shape == (3,)


def test_landmarks_from_marks_match_the_geometry(sim: SimSession) -> None:
    r = Robot(sim)
    marks = {m.id: m for m in r.landmarks()}
    assert set(marks) == {3, 4}
    for mid, (x, y) in ((3, (2.0, 0.5)), (4, (1.5, -0.6))):
        assert marks[mid].range == pytest.approx(math.hypot(x, y), rel=0.06)
        assert marks[mid].bearing == pytest.approx(math.atan2(y, x), abs=0.02)


def test_landmarks_without_the_laser_head(sim: SimSession) -> None:
    r = Robot(RealLike(sim, laser=False), mark_sizes={3: 0.16, 4: 0.10})
    assert not r.has_laser
    with pytest.raises(RuntimeError, match="no laser head"):
        r.laser_scan()
    marks = {m.id: m for m in r.landmarks()}
    # on a "real" robot the size gives the slanted camera distance; its horizontal part is the
    # range; the simulated camera sits 0.5 m up, so the range comes out a little short
    assert marks[3].range == pytest.approx(math.hypot(2.0, 0.5), rel=0.1)
    with pytest.raises(ValueError, match="no ALLaser"):
        Robot(RealLike(sim, laser=False), laser=True)
    assert not Robot(sim, laser=False).has_laser


def test_mark_range_and_parse_landmarks_by_hand() -> None:
    # a 0.1 m mark spanning 2 atan(0.05 / 1) rad is 1 m away
    assert mark_range(0.1, 2 * math.atan(0.05)) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="angular size"):
        mark_range(0.1, 0.0)
    value = [
        [1, 0],
        [[[0, 0.3, 0.0, 2 * math.atan(0.05 / 2.0), 0.1, 0.0], [9]]],
        [0.1, 0.0, 0.5, 0.0, 0.0, 0.0],  # camera 10 cm ahead of R's origin
        [0.0] * 6,
        "CameraTop",
    ]
    (m,) = parse_landmarks(value, 0.1)
    p = np.array([0.1 + 2.0 * math.cos(0.3), 2.0 * math.sin(0.3)])
    assert m.id == 9 and m.range == pytest.approx(np.hypot(*p))
    assert m.bearing == pytest.approx(math.atan2(p[1], p[0]))
    assert parse_landmarks([]) == []
    with pytest.raises(ValueError, match="unexpected layout"):
        parse_landmarks([1])


def test_sonar_and_image(sim: SimSession) -> None:
    r = Robot(sim)
    left, right = r.sonar()
    assert isinstance(left, float) and 0.25 <= left <= 2.55 and 0.25 <= right <= 2.55
    img = r.image()
    assert img.shape == (240, 320, 3) and img.dtype == np.uint8
    r.close()
    assert sim.service("ALSonar").getSubscribersInfo() == []


def test_move_is_clamped_by_the_speed_cap(sim: SimSession) -> None:
    r = Robot(sim, speed_cap=0.5)
    sent = r.move(1.0, -1.0, 2.0)
    assert sent == pytest.approx(0.5 * MAX_SPEED * np.array([1, -1, 1]))
    assert sim.service("ALMotion").getRobotVelocity() == pytest.approx(sent.tolist())
    with pytest.raises(ValueError, match="vx: must be a finite number"):
        r.move(float("nan"), 0, 0)


def test_move_to_with_a_cap_walks_slower(sim: SimSession) -> None:
    t0 = sim.time()
    Robot(sim).move_to(0.3, 0.0, 0.0)
    full = sim.time() - t0
    t0 = sim.time()
    Robot(sim, speed_cap=0.5).move_to(0.3, 0.0, 0.0)
    assert sim.time() - t0 == pytest.approx(2 * full, rel=0.1)


def test_dry_run_prints_and_does_not_move(sim: SimSession) -> None:
    out = io.StringIO()
    r = Robot(sim, dry_run=True, out=out)
    with r.session():
        r.move_to(1.0, 0.0, 0.5)
        r.move(0.05, 0.0, 0.0)
    text = out.getvalue()
    assert "[dry-run] ALMotion.wakeUp()" in text
    assert "[dry-run] ALMotion.moveTo(1.000, 0.000, 0.500)" in text
    assert "[dry-run] ALMotion.move(0.050, 0.000, 0.000)" in text
    assert "[dry-run] ALMotion.stopMove()" in text
    assert "goToPosture('Crouch'" in text
    assert sim.service("NaoTeachSim").getTruePose() == pytest.approx([0, 0, 0])
    assert sim.time() == 0.0


def test_session_makes_safe_on_exception_and_ctrl_c(sim: SimSession) -> None:
    posture = sim.service("ALRobotPosture")
    motion = sim.service("ALMotion")
    motion.rest()
    r = Robot(sim)
    with pytest.raises(ZeroDivisionError):
        with r.session():
            assert motion.robotIsWakeUp()  # woken on entry
            r.move(0.1, 0.0, 0.0)
            assert motion.moveIsActive()
            1 / 0  # noqa: B018
    assert not motion.moveIsActive()
    assert posture.getPosture() == "Crouch"

    r2 = Robot(sim, safe_posture="StandInit")
    with pytest.raises(KeyboardInterrupt):
        with r2.session():
            r2.move(0.1, 0.0, 0.0)
            raise KeyboardInterrupt
    assert not motion.moveIsActive()
    assert posture.getPosture() == "StandInit"
    with pytest.raises(ValueError, match="safe_posture"):
        Robot(sim, safe_posture="LyingBack")


def test_safety_failures_are_reported_not_raised(sim: SimSession) -> None:
    out = io.StringIO()
    r = Robot(sim, out=out)

    def broken(*a):
        raise NAOqiError("ALMotion.stopMove: connection lost")

    r.stop = broken  # type: ignore[method-assign]
    with pytest.raises(RuntimeError, match="original"):
        with r.session():
            raise RuntimeError("original")
    assert "safety stopMove failed: ALMotion.stopMove: connection lost" in out.getvalue()
    assert sim.service("ALRobotPosture").getPosture() == "Crouch"  # the rest still ran


def test_ctrl_c_while_making_safe_finishes_the_steps_then_is_raised(sim: SimSession) -> None:
    """A Ctrl-C that lands in the safety steps (as when a walk ends just as the user presses
    it) neither skips the posture nor is swallowed: the program still stops."""
    out = io.StringIO()
    r = Robot(sim, out=out)
    motion = sim.service("ALMotion")
    plain_stop = r.stop

    def stop_then_ctrl_c(*a):
        plain_stop()
        raise KeyboardInterrupt

    r.stop = stop_then_ctrl_c  # type: ignore[method-assign]
    with pytest.raises(KeyboardInterrupt):
        with r.session():
            r.move(0.1, 0.0, 0.0)
    assert not motion.moveIsActive()
    assert sim.service("ALRobotPosture").getPosture() == "Crouch"  # the rest still ran
    assert "stopMove interrupted" in out.getvalue()
