"""``nao-teach serve`` over real libqi: raw NAOqi calls, a walk through connect + Robot, faults.

The server runs as a subprocess on a free loopback port, faster than real time (``--speed``)
to keep these tests short; the conftest's fixtures kill every server they start.
"""

from __future__ import annotations

import math
import signal
import threading
import time

import numpy as np
import pytest

import nao_teach
from nao_teach.naoqi.client import ALProxy, NAOqiConnectionError, NAOqiTimeout
from nao_teach.naoqi.services import LASER_KEY, SERVICE_NAMES, NAOqiError
from nao_teach.robot import Robot

pytestmark = pytest.mark.timeout(120)

LASER = "Device/Laser/Value"
US_L = "Device/SubDeviceList/US/Left/Sensor/Value"
US_R = "Device/SubDeviceList/US/Right/Sensor/Value"


# ----------------------------------------------------------------- (a) raw NAOqi calls over qi


def test_services_are_registered(raw_client) -> None:
    # Every service of the in-process session (their list is checked against DESIGN §4 in
    # tests/unit/test_naoqi_services.py) is served over qi.
    names = {s["name"] for s in raw_client.services()}
    assert len(SERVICE_NAMES) >= 9 and set(SERVICE_NAMES) <= names, sorted(names)


def test_laser_rows_honour_detecting_length_and_opening_angle(raw_client) -> None:
    laser, mem = raw_client.service("ALLaser"), raw_client.service("ALMemory")
    try:
        rows = mem.getData(LASER)
        assert len(rows) == 683 and all(len(r) == 4 for r in rows)
        full = [r for r in rows if r[0] > 0]
        # a list of lists of floats, as a robot's ALMemory sends its ALValue (whole mm)
        assert type(rows) is list and all(type(r) is list for r in rows)
        assert all(type(v) is float for v in full[0]) and full[0][0] == round(full[0][0])
        assert max(abs(r[1]) for r in full) > 1.9  # the full 240 degrees by default
        laser.setDetectingLength(20, 1500)
        laser.setOpeningAngle(-math.pi / 2, math.pi / 2)
        rows = mem.getData(LASER)
        kept = [r for r in rows if r[0] > 0]
        assert kept and len(kept) < len(full)
        assert all(20 <= r[0] <= 1500 for r in kept)
        assert all(-math.pi / 2 <= r[1] <= math.pi / 2 for r in kept)
        assert all(r == [0, 0, 0, 0] for r in rows[len(kept) :])
    finally:
        laser.setDetectingLength(20, 5600)
        laser.setOpeningAngle(-2.356, 2.092)


def test_sonar_keys_hold_floats_in_metres(raw_client) -> None:
    raw_client.service("ALSonar").subscribe("it")
    try:
        mem = raw_client.service("ALMemory")
        for key in (US_L, US_R):
            v = mem.getData(key)
            assert isinstance(v, float) and 0.25 <= v <= 2.55
    finally:
        raw_client.service("ALSonar").unsubscribe("it")


def test_landmark_detected_layout(raw_client) -> None:
    raw_client.service("ALLandMarkDetection").subscribe("it")
    try:
        value = raw_client.service("ALMemory").getData("LandmarkDetected")
        # from aisl_lab's start both landmarks are in view
        assert len(value) == 5
        ts, marks, cam_r, cam_w, name = value
        assert len(ts) == 2 and name == "CameraTop" and len(cam_r) == len(cam_w) == 6
        assert marks
        for shape, ids in marks:
            assert len(shape) == 6 and shape[0] == 1 and ids[0] in (1, 2)
            assert all(isinstance(v, float) for v in shape[1:5])
    finally:
        raw_client.service("ALLandMarkDetection").unsubscribe("it")


def test_get_image_remote_layout(raw_client) -> None:
    vd = raw_client.service("ALVideoDevice")
    h = vd.subscribeCamera("it", 0, 1, 11, 5)
    try:
        img = vd.getImageRemote(h)
        assert len(img) == 12
        w, hh, layers, cs = img[:4]
        assert (w, hh, layers, cs) == (320, 240, 3, 11)
        data = img[6]
        assert isinstance(data, (bytes, bytearray)) and len(data) == 320 * 240 * 3
        assert np.frombuffer(bytes(data), np.uint8).std() > 5
        assert vd.releaseImage(h) is True
    finally:
        vd.unsubscribe(h)


def test_navigation_moveto_blocks_and_moves(serve, qi_mod) -> None:
    srv = serve("--speed", "20", "--scenario", "aisl_lab_no_obstacle", "--seed", "2")
    c = qi_mod.Session()
    c.connect(srv.url)
    try:
        nav, motion = c.service("ALNavigation"), c.service("ALMotion")
        sim = c.service("NaoTeachSim")
        t0 = sim.getTime()
        x0 = sim.getTruePose()[0]
        ok = nav.moveTo(0.5, 0.0, 0.0)
        # it returned only once the walk was over: 0.5 m at 0.1 m/s is about 5 s of robot time
        assert ok is True
        assert sim.getTime() - t0 >= 4.5
        assert not motion.moveIsActive()
        assert motion.getRobotPosition(True)[0] == pytest.approx(x0 + 0.5, abs=0.01)
        assert sim.getTruePose()[0] - x0 == pytest.approx(0.5, abs=0.1)
    finally:
        c.close()


def test_navigation_stops_at_the_obstacle_and_raises_movefailed(serve, qi_mod) -> None:
    srv = serve("--speed", "20", "--seed", "3")
    c = qi_mod.Session()
    c.connect(srv.url)
    try:
        mem = c.service("ALMemory")
        got = []
        sub = mem.subscriber("ALMotion/MoveFailed")
        sub.signal.connect(got.append)
        ok = c.service("ALNavigation").moveTo(2.5, 0.0, 0.0)  # the obstacle stands at x = 2.0
        assert ok is False
        x = c.service("NaoTeachSim").getTruePose()[0]
        assert x < 2.0 - 0.12 - 0.15
        fail = mem.getData("ALMotion/MoveFailed")
        assert fail[0] == "Safety" and len(fail[2]) == 2
        deadline = time.monotonic() + 2
        while not got and time.monotonic() < deadline:
            time.sleep(0.02)
        assert got and got[0][0] == "Safety"
    finally:
        c.close()


def test_blocking_moveto_does_not_freeze_other_calls(serve, qi_mod) -> None:
    srv = serve("--speed", "5", "--scenario", "aisl_lab_no_obstacle")
    a, b = qi_mod.Session(), qi_mod.Session()
    a.connect(srv.url)
    b.connect(srv.url)
    try:
        done = threading.Event()

        def walk() -> None:
            a.service("ALMotion").moveTo(0.5, 0.0, 0.0)  # ~1 s wall at 5x
            done.set()

        th = threading.Thread(target=walk)
        th.start()
        mem = b.service("ALMemory")
        n = 0
        while not done.is_set():
            mem.getData(LASER)
            n += 1
        th.join(30)
        assert n >= 5  # reads went on during the blocking call
    finally:
        a.close()
        b.close()


# ------------------------------------------------------ (b) connect("tcp://...") + Robot walk


def test_scripted_walk_through_connect_and_robot(serve) -> None:
    srv = serve("--speed", "20", "--scenario", "aisl_lab_no_obstacle", "--seed", "5")
    session = nao_teach.connect(srv.url)
    try:
        assert session.is_simulated()
        robot = Robot(session)
        assert robot.speed_cap == 1.0 and robot.has_laser
        target = np.array([2.0, 0.3])
        with robot.session():
            for _ in range(12):
                # closed loop on the truth (a stand-in for the mission's estimate)
                X = robot.true_pose()
                d = target - X[:2]
                if np.hypot(*d) < 0.08:
                    break
                c, s = math.cos(X[2]), math.sin(X[2])
                dx, dy = c * d[0] + s * d[1], -s * d[0] + c * d[1]
                step = min(0.5, float(np.hypot(dx, dy)))
                heading = math.atan2(dy, dx)
                robot.move_to(step * math.cos(heading), step * math.sin(heading), 0.0)
                scan = robot.laser_scan()
                assert scan.points.shape[1] == 2 and len(scan.ranges) > 0
                left, right = robot.sonar()
                assert 0.25 <= left <= 2.55
        assert np.hypot(*(robot.true_pose()[:2] - target)) < 0.08
        assert session.service("ALRobotPosture").getPosture() == "Crouch"
        marks = robot.landmarks()
        assert all(m.range > 0 for m in marks)
        assert robot.image().shape == (240, 320, 3)
        robot.close()
    finally:
        session.close()


def test_alproxy_runs_the_papers_code(serve) -> None:
    srv = serve("--speed", "20", "--scenario", "aisl_lab_no_obstacle")
    robotIP, PORT = "127.0.0.1", srv.port  # noqa: N806 (the paper's names)
    navigationProxy = ALProxy("ALNavigation", robotIP, PORT)  # noqa: N806
    assert navigationProxy.moveTo(0.3, 0.0, 0.0) is True
    motion = ALProxy("ALMotion", f"tcp://{robotIP}:{PORT}")
    assert motion.getRobotPosition(True)[0] == pytest.approx(0.6, abs=0.01)


def test_mission_through_tcp_matches_in_process(serve) -> None:
    """The mission loop runs unchanged over tcp and, lockstepped, gives the in-process numbers."""
    mission = pytest.importorskip("nao_teach.mission")
    if not hasattr(mission, "run_mission"):
        pytest.skip("nao_teach.mission.run_mission not written yet")
    srv = serve("--lockstep", "--seed", "1")
    session = nao_teach.connect(srv.url)
    try:
        remote = mission.run_mission(session)
    finally:
        session.close()
    assert remote.status == "goal", remote.message
    assert remote.reached_goal
    local = mission.run_mission(nao_teach.connect("sim://aisl_lab", seed=1))
    assert remote.est_path.shape == local.est_path.shape
    assert np.array_equal(remote.est_path, local.est_path)
    assert np.array_equal(remote.true_path, local.true_path)


def test_lockstep_sleep_advances_the_simulated_clock(serve) -> None:
    srv = serve("--lockstep")
    session = nao_teach.connect(srv.url)
    try:
        t0 = session.time()
        session.sleep(30.0)  # 30 s of robot time, at once (how fast is no concern of this test)
        assert session.time() == pytest.approx(t0 + 30.0, abs=1e-6)
    finally:
        session.close()


# ----------------------------------------------------------------------------------- (c) faults


def test_bad_arguments_give_an_error_and_the_server_goes_on(raw_client) -> None:
    laser, motion = raw_client.service("ALLaser"), raw_client.service("ALMotion")
    with pytest.raises(RuntimeError, match=r"ALLaser.setOpeningAngle: angle -3.0 outside"):
        laser.setOpeningAngle(-3.0, 1.0)
    with pytest.raises(RuntimeError, match=r"ALMotion.moveTo: takes \(x, y, theta\)"):
        motion.moveTo(1.0)
    with pytest.raises(RuntimeError, match="'length_min' must be an integer"):
        laser.setDetectingLength("20", 1500)
    with pytest.raises(RuntimeError, match=r"min 10 outside \[20, 5600\] mm"):
        laser.setDetectingLength(10.0, 1500.0)  # converted to int first, as NAOqi does
    with pytest.raises(RuntimeError, match="no data named 'Nope'"):
        raw_client.service("ALMemory").getData("Nope")
    assert len(motion.getRobotPosition(True)) == 3  # still serving


def test_bad_arguments_name_the_call_and_the_argument_without_a_server_stack(raw_client) -> None:
    """What a plain qi client reads: the call, the argument, the value; at most the adapter's
    own frames of the server (libqi-python always appends some), never the service modules."""
    mem, motion = raw_client.service("ALMemory"), raw_client.service("ALMotion")
    cases = [
        (lambda: mem.getData(LASER, "x"), "ALMemory.getData: argument 'deprecatedParameter'"),
        (lambda: mem.getData(5), "ALMemory.getData: argument 'key' must be a string, got int 5"),
        (lambda: motion.moveTo("a", 0, 0), "ALMotion.moveTo: argument 'x' must be a number"),
        (lambda: motion.moveTo(math.nan, 0, 0), "ALMotion.moveTo: argument 'x' must be finite"),
        (lambda: motion.setAngles("HeadYaw", "x", 0.1), "ALMotion.setAngles: angles must be"),
        (
            lambda: raw_client.service("ALLandMarkDetection").subscribe("t", -5, 0.0),
            "ALLandMarkDetection.subscribe: argument 'period' must be > 0 ms, got -5",
        ),
        (
            lambda: raw_client.service("ALSonar").subscribe("t", 100, 2.0),
            "ALSonar.subscribe: argument 'precision' must be in [0, 1], got 2.0",
        ),
        (lambda: mem.subscriber(3), "ALMemory.subscriber: argument 'name' must be a string"),
    ]
    for call, msg in cases:
        with pytest.raises(RuntimeError) as ei:
            call()
        text = str(ei.value)
        assert msg in text
        assert "services/" not in text and "errors.py" not in text, text
    assert motion.getRobotPosition(True)  # still serving


def test_client_errors_are_clean_naoqi_errors(shared_server) -> None:
    s = nao_teach.connect(shared_server.url)
    try:
        with pytest.raises(NAOqiError) as ei:
            s.service("ALLaser").setOpeningAngle(-3.0, 1.0)
        msg = "ALLaser.setOpeningAngle: angle -3.0 outside (-2.35619449, 2.092349795)"
        assert str(ei.value) == msg
        with pytest.raises(NAOqiError, match="not offered"):
            s.service("ALSegmentation3D")
        # qi's _async idiom passes through: a future
        fut = s.service("ALMotion").getRobotPosition(True, _async=True)
        assert len(fut.value(3000)) == 3
        # numpy arguments are converted for libqi
        assert s.service("ALNavigation").getSecurityDistance() == pytest.approx(0.3)
        s.service("ALNavigation").setSecurityDistance(np.float64(0.3))
    finally:
        s.close()


def test_wrong_port_gives_a_clear_error_quickly(qi_mod, free_port) -> None:
    port = free_port()
    t0 = time.monotonic()
    with pytest.raises(NAOqiConnectionError) as ei:
        nao_teach.connect(f"tcp://127.0.0.1:{port}", timeout=3.0)
    assert time.monotonic() - t0 < 5.0
    msg = str(ei.value)
    assert f"tcp://127.0.0.1:{port}" in msg and "9559" in msg and "nao-teach serve" in msg


def test_server_killed_mid_run_gives_a_clear_error(serve) -> None:
    srv = serve("--speed", "1", "--scenario", "aisl_lab_no_obstacle")
    session = nao_teach.connect(srv.url, call_timeout=3.0, motion_timeout=10.0)
    robot = Robot(session)
    errors: list[BaseException] = []

    def walk() -> None:
        try:
            robot.move_to(2.0, 0.0, 0.0)  # 20 s at real time: killed long before
        except BaseException as exc:  # noqa: BLE001
            errors.append(exc)

    th = threading.Thread(target=walk)
    th.start()
    time.sleep(0.5)
    t0 = time.monotonic()
    srv.proc.send_signal(signal.SIGKILL)
    th.join(15)
    assert not th.is_alive()
    assert time.monotonic() - t0 < 11.0
    assert errors and isinstance(errors[0], (NAOqiConnectionError, NAOqiTimeout))
    assert srv.url in str(errors[0])
    t0 = time.monotonic()
    with pytest.raises((NAOqiConnectionError, NAOqiTimeout)):
        robot.odometry()
    assert time.monotonic() - t0 < 4.0
    session.close()


def test_ctrl_c_during_a_blocking_walk_stops_the_robot(serve) -> None:
    import _thread

    srv = serve("--speed", "2", "--scenario", "aisl_lab_no_obstacle")
    session = nao_teach.connect(srv.url)
    # A terminal's Ctrl-C reaches Python's own handler. A suite started as a background job
    # of a non-interactive shell (`make test &`) inherits SIGINT ignored, and then
    # interrupt_main would do nothing: give the test the handler a terminal gives.
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        robot = Robot(session, speed_cap=1.0)
        x0 = robot.odometry()[0]
        timer = threading.Timer(0.5, _thread.interrupt_main)
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            with robot.session():
                robot.move_to(2.5, 0.0, 0.0)  # 25 s of robot time if not interrupted
        timer.cancel()
        motion = session.service("ALMotion")
        assert not motion.moveIsActive()
        assert session.service("ALRobotPosture").getPosture() == "Crouch"
        assert motion.getRobotPosition(True)[0] - x0 < 1.0  # stopped long before 2.5 m
    finally:
        signal.signal(signal.SIGINT, before)
        session.close()


def test_sigterm_and_sigint_stop_within_2s(serve) -> None:
    for sig in (signal.SIGTERM, signal.SIGINT):
        srv = serve("--speed", "10")
        t0 = time.monotonic()
        srv.proc.send_signal(sig)
        rc = srv.proc.wait(5)
        assert time.monotonic() - t0 < 2.0
        assert rc == 0, srv.proc.stderr.read()


def test_serve_reports_a_port_in_use(shared_server) -> None:
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "nao_teach.cli", "serve", "--port", str(shared_server.port)],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert out.returncode == 2
    assert f"cannot listen on tcp://127.0.0.1:{shared_server.port}" in out.stderr
    assert "Address already in use" in out.stderr


def test_serve_rejects_a_bad_scenario(qi_mod) -> None:
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "nao_teach.cli", "serve", "--scenario", "nope", "--port", "0"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert out.returncode == 2
    assert "nope: unknown scenario name" in out.stderr


# ----------------------------------------- (d) documented behaviours over raw qi and ALProxy


def test_raw_qi_documented_results(raw_client) -> None:
    motion, mem = raw_client.service("ALMotion"), raw_client.service("ALMemory")
    assert dict(motion.getMoveConfig("Default"))["MaxStepX"] == pytest.approx(0.04)
    assert dict(motion.getMoveConfig("Max"))["MaxStepX"] == pytest.approx(0.08)
    assert motion.stopMove() is True
    assert motion.ping() is True and "moveTo" in motion.getMethodList()
    raw_client.service("ALSonar").subscribe("raw", 100.0, 1.0)  # a float period converts
    time.sleep(0.1)
    echoes = [mem.getData(f"{US_L}{i}") for i in range(1, 10)]
    assert all(isinstance(e, float) and 0.25 <= e <= 2.55 for e in echoes)
    # The keys stop refreshing once the last subscriber leaves, so the two reads below see one
    # sample (while subscribed, a 100 ms refresh can land between them).
    raw_client.service("ALSonar").unsubscribe("raw")
    assert mem.getTimestamp(US_L)[0] == mem.getData(US_L)
    raw_client.service("ALTextToSpeech").say("Hello")
    assert raw_client.service("ALTextToSpeech").getSaid()[-1] == "Hello"
    raw_client.service("ALAutonomousLife").setState("disabled")
    assert raw_client.service("ALAutonomousLife").getState() == "disabled"


def test_raw_qi_subscribe_to_event_calls_a_client_module(raw_client) -> None:
    """A module registered by a plain qi client gets (eventName, value, subscriberIdentifier)."""
    got = []
    done = threading.Event()

    class Module:
        def onMyEvent(self, key, value, message):  # noqa: N802
            got.append((key, value, message))
            done.set()

    sid = raw_client.registerService("RawModule", Module())
    mem = raw_client.service("ALMemory")
    try:
        mem.subscribeToEvent("RawEvent", "RawModule", "onMyEvent")
        assert mem.getSubscribers("RawEvent") == ["RawModule"]
        mem.raiseEvent("RawEvent", [1, "a"])
        assert done.wait(5.0)
        assert got == [("RawEvent", [1, "a"], "RawModule")]
    finally:
        mem.unsubscribeToEvent("RawEvent", "RawModule")
        raw_client.unregisterService(sid)


def test_alproxy_post_albroker_and_almodule_over_tcp(shared_server) -> None:
    from nao_teach.naoqi.client import ALBroker, ALModule

    host, port = shared_server.url[len("tcp://") :].rsplit(":", 1)
    motion = ALProxy("ALMotion", host, int(port))
    task = motion.post.moveTo(0.0, 0.0, 0.2)
    assert isinstance(task, int) and motion.wait(task, 0) is True
    assert not motion.isRunning(task)

    class Counter(ALModule):
        def __init__(self, name):
            ALModule.__init__(self, name)
            self.values = []

        def onTick(self, key, value):  # noqa: N802 (two of the three arguments)
            self.values.append(value)

    broker = ALBroker("testBroker", "0.0.0.0", 0, host, int(port))
    try:
        counter = Counter("TcpCounter")
        mem = ALProxy("ALMemory")  # through the broker
        mem.subscribeToEvent("Tick", "TcpCounter", "onTick")
        for v in range(3):
            mem.raiseEvent("Tick", v)
        deadline = time.monotonic() + 5
        while len(counter.values) < 3 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert sorted(counter.values) == [0, 1, 2]
        mem.unsubscribeToEvent("Tick", "TcpCounter")
    finally:
        broker.shutdown()


def test_nao6_profile_over_qi(serve, qi_mod) -> None:
    srv = serve("--robot", "nao6", "--speed", "10", "--seed", "0")
    raw = qi_mod.Session()
    raw.connect(srv.url)
    try:
        names = {s["name"] for s in raw.services()}
        assert "ALLaser" not in names and "ALMotion" in names  # no laser head on a NAO6
        assert raw.service("ALMotion").version().startswith("2.8")
        raw.service("ALSonar").subscribe("t")
        time.sleep(0.1)
        assert 0.20 <= raw.service("ALMemory").getData(US_L) <= 3.0
    finally:
        raw.close()
    s = nao_teach.connect(srv.url)
    try:
        assert s.robot == "nao6" and Robot(s).landmark_layout == "2.x" and not Robot(s).has_laser
    finally:
        s.close()
    with pytest.raises(
        NAOqiError, match=r"serves 'nao6' \(start it with `nao-teach serve --robot nao4`\)"
    ):
        nao_teach.connect(srv.url, robot="nao4")


def test_posted_walk_wait_is_bounded_and_stops_the_robot(serve) -> None:
    srv = serve("--speed", "1", "--seed", "0")
    s = nao_teach.connect(srv.url, motion_timeout=0.5)
    try:
        motion = s.service("ALMotion")
        task = motion.post.moveTo(3.0, 0.0, 0.0)  # 30 s of walking
        assert motion.wait(task, 100) is False  # a timeout in ms: NAOqi's answer
        t0 = time.monotonic()
        with pytest.raises(NAOqiTimeout, match=r"ALMotion.wait\(\d+\): moveTo not finished"):
            motion.wait(task, 0)  # "no limit" is bounded by motion_timeout on this client
        assert time.monotonic() - t0 < 3.0
        deadline = time.monotonic() + 3.0
        while motion.moveIsActive() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not motion.moveIsActive()  # the walk was stopped
    finally:
        s.close()


def test_laser_rows_over_qi_are_the_in_process_rows_scan_by_scan(serve, qi_mod) -> None:
    """The served value (one libqi value per scan) is the in-process scan, at every scan."""
    from nao_teach.naoqi.services import SimSession

    srv = serve("--lockstep", "--seed", "3")
    raw = qi_mod.Session()
    raw.connect(srv.url)
    local = SimSession("aisl_lab", seed=3)
    try:
        mem, sim = raw.service("ALMemory"), raw.service("NaoTeachSim")
        lmem = local.service("ALMemory")
        raw.service("ALMotion").move(0.05, 0.0, 0.3)
        local.service("ALMotion").move(0.05, 0.0, 0.3)
        seen = []
        for _ in range(4):
            rows = mem.getData(LASER)
            assert rows == mem.getData(LASER) == lmem.getData(LASER_KEY)  # the same scan
            assert rows == mem.getData(LASER, 0)  # the 1.14 overload, same value
            seen.append(rows)
            sim.step(0.1)  # the next laser period: a new scan
            local.sleep(0.1)
        assert all(a != b for a, b in zip(seen[:-1], seen[1:], strict=True))  # a scan each
        raw.service("ALLaser").setOpeningAngle(-0.5, 0.5)  # a setting: the same period recast
        local.service("ALLaser").setOpeningAngle(-0.5, 0.5)
        narrow = mem.getData(LASER)
        assert narrow == lmem.getData(LASER_KEY) and narrow != seen[-1]
        assert all(abs(r[1]) <= 0.5 for r in narrow if r[0] > 0)
    finally:
        raw.close()
        local.close()
