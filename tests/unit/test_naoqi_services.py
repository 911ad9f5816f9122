"""The in-process NAOqi session: call shapes, units, layouts and errors (DESIGN.md §4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import nao_teach
from nao_teach.naoqi.client import ALProxy, parse_url
from nao_teach.naoqi.services import (
    LANDMARK_KEY,
    LASER_KEY,
    MOVE_FAILED_KEY,
    SERVICE_NAMES,
    SONAR_LEFT_KEY,
    SONAR_RIGHT_KEY,
    NAOqiError,
    SimBackend,
    SimSession,
    service_names,
    to_plain,
)
from nao_teach.sim import sensors

pytestmark = pytest.mark.timeout(60)

SCENARIO_OPEN = {
    "name": "open_room",
    "walls": [[[-3, -3], [5, -3]], [[5, -3], [5, 3]], [[5, 3], [-3, 3]], [[-3, 3], [-3, -3]]],
    "landmarks": [{"id": 7, "shape": "circle", "center": [2.0, 0.0], "radius": 0.1}],
    "obstacles": [],
    "robot": {"start": [0.0, 0.0, 0.0]},
    "goal": [1.0, 0.0, 0.0],
}


@pytest.fixture
def s() -> SimSession:
    return SimSession("aisl_lab", seed=3)


def _plain_types(v) -> bool:
    """Only what libqi can send: bool/int/float/str/bytes and lists of them."""
    if isinstance(v, list):
        return all(_plain_types(x) for x in v)
    return v is None or type(v) in (bool, int, float, str, bytes)


# ----------------------------------------------------------------------------- session, urls


def test_connect_sim_url_gives_a_session_with_all_services() -> None:
    s = nao_teach.connect("sim://aisl_lab", seed=1)
    assert isinstance(s, SimSession)
    for name in (
        "ALMotion",
        "ALNavigation",
        "ALLaser",
        "ALSonar",
        "ALMemory",
        "ALLandMarkDetection",
        "ALVideoDevice",
        "ALRobotPosture",
        "NaoTeachSim",
    ):
        assert name in s.services()
        assert s.service(name) is s.service(name)
    assert set(SERVICE_NAMES) == set(s.services())  # what the tcp server registers
    assert set(service_names(s.backend)) == set(s.services())
    with pytest.raises(NAOqiError, match=r"service\('ALSegmentation3D'\): no such service"):
        s.service("ALSegmentation3D")
    s.close()
    with pytest.raises(NAOqiError, match="closed"):
        s.service("ALMotion")


def test_to_plain_turns_numpy_into_what_libqi_sends() -> None:
    v = to_plain((np.float64(1.5), [np.int64(2), np.array([[1.0, 2.0]])], "a", None))
    assert v == [1.5, [2, [[1.0, 2.0]]], "a", None] and _plain_types(v)
    assert type(v[0]) is float and type(v[1][0]) is int


def test_parse_url_forms_and_errors() -> None:
    assert parse_url("sim://aisl_lab") == ("sim", "aisl_lab", None)
    assert parse_url("sim:///tmp/x.json") == ("sim", "/tmp/x.json", None)
    assert parse_url("tcp://nao.local:9559") == ("tcp", "nao.local", 9559)
    assert parse_url("tcp://10.0.0.2") == ("tcp", "10.0.0.2", 9559)
    for bad, msg in (
        ("nao.local", "not a session URL"),
        ("http://x:1", "unknown scheme"),
        ("tcp://:9559", "no host"),
        ("tcp://h:99999", "bad port"),
        ("sim://", "give a scenario"),
    ):
        with pytest.raises(ValueError, match=msg):
            parse_url(bad)


def test_connect_sim_file_and_bad_scenario(tmp_path) -> None:
    import json

    p = tmp_path / "room.json"
    p.write_text(json.dumps(SCENARIO_OPEN))
    s = nao_teach.connect(f"sim://{p}", seed=0)
    assert s.backend.scenario.name == "open_room"
    from nao_teach.sim.world import ScenarioError

    with pytest.raises(ScenarioError, match="unknown scenario"):
        nao_teach.connect("sim://no_such_room")


def test_sleep_advances_simulated_time_and_is_checked(s: SimSession) -> None:
    t0 = s.time()
    s.sleep(1.5)
    assert s.time() == pytest.approx(t0 + 1.5, abs=1e-9)
    assert s.service("NaoTeachSim").getTime() == pytest.approx(s.time())
    with pytest.raises(NAOqiError, match="sleep"):
        s.sleep(-1)
    with pytest.raises(NAOqiError, match="sleep"):
        s.sleep(float("nan"))


def test_alproxy_on_a_session_and_sim_string(s: SimSession) -> None:
    nav = ALProxy("ALNavigation", s)
    assert nav is s.service("ALNavigation")
    with pytest.raises(ValueError, match="share one simulated world"):
        ALProxy("ALNavigation", "sim://aisl_lab", 0)


# --------------------------------------------------------------------------------- ALMotion


def test_moveto_blocks_advances_time_and_odometry_reaches_target(s: SimSession) -> None:
    m = s.service("ALMotion")
    start = np.array(m.getRobotPosition(True))
    t0 = s.time()
    assert m.moveTo(0.4, 0.0, 0.0) is True  # 2.x: True when the target was reached
    # 0.4 m at 0.1 m/s: about 4 simulated seconds went by inside the call
    assert 3.5 < s.time() - t0 < 6.0
    odo = np.array(m.getRobotPosition(True))
    assert odo - start == pytest.approx([0.4, 0.0, 0.0], abs=5e-3)
    assert not m.moveIsActive()
    true = np.array(s.service("NaoTeachSim").getTruePose())
    assert np.hypot(*(true[:2] - start[:2])) == pytest.approx(0.4, abs=0.1)


def test_moveto_is_relative_to_the_robot_frame(s: SimSession) -> None:
    m = s.service("ALMotion")
    m.moveTo(0.0, 0.0, math.pi / 2)
    x0, y0, th0 = m.getRobotPosition(True)
    assert th0 == pytest.approx(math.pi / 2, abs=5e-3)
    m.moveTo(0.3, 0.0, 0.0)  # forward in R = +y in the world now
    x1, y1, _ = m.getRobotPosition(True)
    assert (x1 - x0, y1 - y0) == pytest.approx((0.0, 0.3), abs=5e-3)


def test_move_is_non_blocking_and_stopmove_stops(s: SimSession) -> None:
    m = s.service("ALMotion")
    t0 = s.time()
    m.move(0.05, 0.0, 0.0)
    assert s.time() == t0  # returned at once
    assert m.moveIsActive()
    assert m.getRobotVelocity() == pytest.approx([0.05, 0.0, 0.0])
    s.sleep(2.0)
    x, _, _ = m.getRobotPosition(True)
    assert x - 0.3 == pytest.approx(0.1, abs=5e-3)  # 2 s x 0.05 m/s from the start x = 0.3
    m.stopMove()
    assert not m.moveIsActive()
    s.sleep(1.0)
    assert m.getRobotPosition(True)[0] == pytest.approx(x, abs=2e-3)


def test_move_toward_is_normalised(s: SimSession) -> None:
    m = s.service("ALMotion")
    m.moveToward(0.5, 0.0, 0.0)
    assert m.getRobotVelocity()[0] == pytest.approx(0.5 * 0.1)
    with pytest.raises(NAOqiError, match=r"ALMotion.moveToward: x 1.5 outside \[-1, 1\]"):
        m.moveToward(1.5, 0.0, 0.0)


def test_move_config_slows_the_walk(s: SimSession) -> None:
    m = s.service("ALMotion")
    t0 = s.time()
    m.moveTo(0.2, 0.0, 0.0)
    full = s.time() - t0
    t0 = s.time()
    m.moveTo(0.2, 0.0, 0.0, [["MaxStepFrequency", 0.5]])
    half = s.time() - t0
    # half the normalised frequency: a step of 0.51 s instead of 0.42 s (the 1.14 periods)
    assert half == pytest.approx(full * 0.51 / 0.42, rel=0.1)
    with pytest.raises(NAOqiError, match="unknown moveConfig key 'Speed'"):
        m.moveTo(0.2, 0.0, 0.0, [["Speed", 0.5]])


def test_move_without_move_config_walks_at_the_default_gait(s: SimSession) -> None:
    """move() without a moveConfig takes the default gait's limits (worked out once), also
    after a call with a moveConfig changed them."""
    from nao_teach.naoqi.services.gait import gait_config, gait_limits

    m, b = s.service("ALMotion"), s.backend
    default = gait_limits(b.base_limits, gait_config("ALMotion.move", [], frequency_key=True))
    m.move(0.05, 0.0, 0.0)
    assert b.nao.limits == default
    m.move(0.05, 0.0, 0.0, [["MaxStepX", 0.02]])
    assert b.nao.limits.max_vx == pytest.approx(default.max_vx / 2)
    m.move(0.05, 0.0, 0.0)
    assert b.nao.limits == default


def test_call_arguments_of_exact_types_are_checked_too(s: SimSession) -> None:
    """Floats and strings take parse_args' shortcut; a non-finite float is still refused."""
    m, mem = s.service("ALMotion"), s.service("ALMemory")
    for bad in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(NAOqiError, match="ALMotion.move: argument 'y' must be finite"):
            m.move(0.05, bad, 0.0)
    with pytest.raises(NAOqiError, match="ALMemory.getData: argument 'key' must be a string"):
        mem.getData(1.5)
    assert isinstance(mem.getData("robotPosture"), str)


def test_wrong_motion_calls_name_the_call(s: SimSession) -> None:
    m = s.service("ALMotion")
    with pytest.raises(NAOqiError, match=r"ALMotion.moveTo: takes \(x, y, theta\)"):
        m.moveTo(1.0, 2.0)
    with pytest.raises(NAOqiError, match="ALMotion.moveTo: argument 'x' must be a number"):
        m.moveTo("1", 0.0, 0.0)
    with pytest.raises(NAOqiError, match="must be finite"):
        m.moveTo(float("inf"), 0.0, 0.0)
    with pytest.raises(NAOqiError, match="ALMotion.getRobotPosition"):
        m.getRobotPosition()
    # numpy numbers are numbers
    m.moveTo(np.float64(0.05), np.int64(0), 0.0)


def test_rest_and_wakeup(s: SimSession) -> None:
    m = s.service("ALMotion")
    assert m.robotIsWakeUp()
    m.rest()
    assert not m.robotIsWakeUp()
    assert s.service("ALRobotPosture").getPosture() == "Crouch"
    # walk protection: a resting robot does not walk, and says so only by the result
    t0, x0 = s.time(), m.getRobotPosition(True)
    assert m.moveTo(0.1, 0.0, 0.0) is False
    m.move(0.1, 0.0, 0.0)
    m.moveToward(1.0, 0.0, 0.0)
    assert not m.moveIsActive() and s.time() == t0
    s.sleep(1.0)
    assert m.getRobotPosition(True) == x0
    assert s.service("ALMemory").getData("robotIsWakeUp") is False
    m.wakeUp()
    assert m.robotIsWakeUp()
    m.moveInit()
    assert s.service("ALRobotPosture").getPosture() == "StandInit"
    m.moveTo(0.1, 0.0, 0.0)
    assert s.service("ALMemory").getData("robotPosture") == "Stand"


# ----------------------------------------------------------------------------- ALNavigation


def test_navigation_stops_at_the_security_distance_and_raises_movefailed() -> None:
    room = dict(SCENARIO_OPEN, landmarks=[])
    room["obstacles"] = [{"shape": "box", "center": [1.5, 0.0], "size": [0.2, 1.2]}]
    s = SimSession(room, seed=0, nao_kwargs={"errors": _perfect()})
    nav, mem = s.service("ALNavigation"), s.service("ALMemory")
    assert nav.getSecurityDistance() == pytest.approx(0.3)
    events = []
    mem.subscriber(MOVE_FAILED_KEY).signal.connect(events.append)
    assert nav.moveTo(3.0, 0.0, 0.0) is False
    x = s.service("NaoTeachSim").getTruePose()[0]
    # the chest (5 cm ahead of the origin) stopped within about one sonar period of 0.3 m
    gap = 1.4 - (x + sensors.SONAR_X)
    assert 0.2 < gap <= 0.31
    assert s.service("NaoTeachSim").getCollisions() == 0
    fail = mem.getData(MOVE_FAILED_KEY)
    assert fail[0] == "Safety" and fail[1] == 1 and len(fail[2]) == 2
    assert events == [fail]
    # in front of the obstacle, a new moveTo forward refuses at once (status 0)
    t0 = s.time()
    assert nav.moveTo(0.5, 0.0, 0.0) is False
    assert s.time() == t0
    assert mem.getData(MOVE_FAILED_KEY)[1] == 0
    # a free path succeeds
    nav.setSecurityDistance(0.1)
    assert nav.getSecurityDistance() == pytest.approx(0.1)
    assert nav.moveTo(0.0, 0.0, 0.3) is True
    with pytest.raises(NAOqiError, match="setSecurityDistance"):
        nav.setSecurityDistance(-0.1)


def _perfect():
    from nao_teach.sim.nao import WalkErrorModel

    return WalkErrorModel.perfect()


# ---------------------------------------------------------------------------------- ALLaser


def test_laser_rows_layout_units_and_packing(s: SimSession) -> None:
    rows = s.service("ALMemory").getData(LASER_KEY)
    assert len(rows) == sensors.N_BEAMS and all(len(r) == 4 for r in rows)
    assert _plain_types(rows)
    n = sum(1 for r in rows if r[0] > 0)
    assert 0 < n
    assert all(r == [0, 0, 0, 0] for r in rows[n:])  # padding only at the back
    for L, a, x, y in rows[:n]:
        # floats, as a robot's ALValue holds them; lengths and coordinates whole millimetres
        assert all(isinstance(v, float) for v in (L, a, x, y))
        assert L == round(L) and x == round(x) and y == round(y)
        assert 20 <= L <= 5600
        assert abs(math.hypot(x, y) - L) <= 1.5  # millimetres
    # straight ahead of the start (0.3, 0) stands the obstacle: centre x = 2.0, radius 0.12
    ahead = min(rows[:n], key=lambda r: abs(r[1]))
    assert ahead[0] == pytest.approx(1580, abs=25)


def test_laser_filters_and_limits(s: SimSession) -> None:
    laser, mem = s.service("ALLaser"), s.service("ALMemory")
    laser.setDetectingLength(20, 1500)
    laser.setOpeningAngle(-math.pi / 2, math.pi / 2)
    rows = [r for r in mem.getData(LASER_KEY) if r[0] > 0]
    assert rows
    assert all(20 <= r[0] <= 1500 for r in rows)
    assert all(-math.pi / 2 <= r[1] <= math.pi / 2 for r in rows)
    with pytest.raises(NAOqiError, match=r"ALLaser.setOpeningAngle: angle -3.0 outside"):
        laser.setOpeningAngle(-3.0, 1.0)
    with pytest.raises(NAOqiError, match=r"angle 2.5 outside \(-2.35619449, 2.092349795\)"):
        laser.setOpeningAngle(-1.0, 2.5)
    with pytest.raises(NAOqiError, match="angle_min 1.0 must be < angle_max"):
        laser.setOpeningAngle(1.0, 0.5)
    with pytest.raises(NAOqiError, match="'length_min' must be an integer"):
        laser.setDetectingLength("20", 1500)
    laser.setDetectingLength(20.0, 1500.7)  # numbers convert as in a typed NAOqi call
    assert max(r[0] for r in mem.getData(LASER_KEY)) <= 1500
    with pytest.raises(NAOqiError, match=r"min 10 outside \[20, 5600\] mm"):
        laser.setDetectingLength(10, 1500)
    with pytest.raises(NAOqiError, match=r"max 6000 outside"):
        laser.setDetectingLength(20, 6000)


def test_laser_refreshes_at_10hz_and_off_freezes(s: SimSession) -> None:
    mem, m = s.service("ALMemory"), s.service("ALMotion")
    a = mem.getData(LASER_KEY)
    assert mem.getData(LASER_KEY) == a  # same slot: the cached scan
    a[0][0] = -1  # a copy: editing it does not touch the next read
    assert mem.getData(LASER_KEY)[0][0] != -1
    m.move(0.1, 0.0, 0.0)
    s.sleep(0.5)
    b = mem.getData(LASER_KEY)
    assert b == mem.getData(LASER_KEY)  # same slot again
    assert b != a  # the robot walked: a new scan
    s.service("ALLaser").laserOFF()
    s.sleep(0.5)
    assert mem.getData(LASER_KEY) == b
    s.service("ALLaser").laserON()
    assert mem.getData(LASER_KEY) != b


# ------------------------------------------------------------------------------------ sonar


def test_sonar_keys_hold_floats_in_metres_while_subscribed(s: SimSession) -> None:
    mem, sonar = s.service("ALMemory"), s.service("ALSonar")
    sonar.subscribe("test")
    left, right = mem.getData(SONAR_LEFT_KEY), mem.getData(SONAR_RIGHT_KEY)
    assert type(left) is float and type(right) is float
    assert sensors.SONAR_MIN <= left <= sensors.SONAR_MAX
    assert sensors.SONAR_MIN <= right <= sensors.SONAR_MAX
    assert ["test", 100, 1.0] in sonar.getSubscribersInfo()
    sonar.unsubscribe("test")
    with pytest.raises(NAOqiError, match="ALSonar.unsubscribe: 'test' is not subscribed"):
        sonar.unsubscribe("test")
    with pytest.raises(NAOqiError, match="ALSonar.subscribe"):
        sonar.subscribe(3)


def test_sonar_sees_a_wall_in_front() -> None:
    room = dict(SCENARIO_OPEN, landmarks=[], robot={"start": [4.0, 0.0, 0.0]})
    s = SimSession(room, seed=0)
    s.service("ALSonar").subscribe("t")
    left = s.service("ALMemory").getData(SONAR_LEFT_KEY)
    # the wall at x = 5 is 1 m ahead; the chest is 5 cm ahead of the origin; cones are 60 deg
    # wide aimed 25 deg off axis, so the nearest echo is along the cone's inner edge at 1 m
    assert 0.9 < left < 1.0


# -------------------------------------------------------------------------------- landmarks


def test_landmark_detected_layout_and_range_from_size() -> None:
    s = SimSession(SCENARIO_OPEN, seed=0)
    mem = s.service("ALMemory")
    assert mem.getData(LANDMARK_KEY) == []  # nothing until subscribed
    s.service("ALLandMarkDetection").subscribe("t")
    v = mem.getData(LANDMARK_KEY)
    assert _plain_types(v)
    (ts, marks, cam_r, cam_w, name) = v
    assert len(ts) == 2 and name == "CameraTop" and len(cam_r) == 6 and len(cam_w) == 6
    assert len(marks) == 1
    shape, ids = marks[0]
    assert ids == [7] and shape[0] == 1 and len(shape) == 6
    alpha, sx = shape[1], shape[3]
    assert abs(alpha) < 0.03
    # d = size / (2 tan(sizeX / 2)): the 0.2 m mark 2 m away
    assert 0.2 / (2 * math.tan(sx / 2)) == pytest.approx(2.0, rel=0.08)


def test_landmark_signal_fires_while_subscribed() -> None:
    s = SimSession(SCENARIO_OPEN, seed=0)
    got = []
    s.service("ALMemory").subscriber(LANDMARK_KEY).signal.connect(got.append)
    s.sleep(1.0)
    assert got == []  # not subscribed to the extractor yet
    s.service("ALLandMarkDetection").subscribe("t")
    s.sleep(1.0)
    assert 4 <= len(got) <= 6  # 5 Hz
    assert got[-1][1][0][1] == [7]


# ------------------------------------------------------------------------------------ video


@pytest.mark.parametrize("res,size", [(0, (160, 120)), (1, (320, 240)), (2, (640, 480))])
def test_get_image_remote_layout(s: SimSession, res: int, size: tuple[int, int]) -> None:
    vd = s.service("ALVideoDevice")
    h = vd.subscribeCamera("t", 0, res, 11, 5)
    img = vd.getImageRemote(h)
    assert len(img) == 12
    w, hh, layers, cs, ts_s, ts_us, data, cam = img[:8]
    assert (w, hh, layers, cs, cam) == (*size, 3, 11, 0)
    assert isinstance(data, bytes) and len(data) == w * hh * 3
    assert isinstance(ts_s, int) and 0 <= ts_us < 1_000_000
    left, top, right, bottom = img[8:]
    assert left == pytest.approx(math.radians(60.9) / 2) and right == pytest.approx(-left)
    assert top == pytest.approx(math.radians(47.6) / 2) and bottom == pytest.approx(-top)
    pix = np.frombuffer(data, np.uint8).reshape(hh, w, 3)
    assert pix.std() > 5  # an image, not a blank
    assert vd.releaseImage(h) is True
    assert vd.unsubscribe(h) is True
    with pytest.raises(NAOqiError, match="unknown handle"):
        vd.getImageRemote(h)


def test_video_colour_spaces_and_errors(s: SimSession) -> None:
    vd = s.service("ALVideoDevice")
    rgb = vd.getImageRemote(vd.subscribeCamera("a", 0, 0, 11, 5))
    bgr = vd.getImageRemote(vd.subscribeCamera("b", 0, 0, 13, 5))
    a = np.frombuffer(rgb[6], np.uint8).reshape(120, 160, 3)
    b = np.frombuffer(bgr[6], np.uint8).reshape(120, 160, 3)
    assert np.array_equal(a, b[:, :, ::-1])
    y = vd.getImageRemote(vd.subscribeCamera("c", 0, 0, 0, 5))
    assert y[2] == 1 and len(y[6]) == 160 * 120
    with pytest.raises(NAOqiError, match="resolution 5 not in"):
        vd.subscribeCamera("d", 0, 5, 11, 5)
    with pytest.raises(NAOqiError, match=r"colorSpace 20 not in 0..13"):
        vd.subscribeCamera("d", 0, 0, 20, 5)
    with pytest.raises(NAOqiError, match=r"camera 2: NAO has cameras 0 \(top\) and 1 \(bottom\)"):
        vd.subscribeCamera("d", 2, 0, 11, 5)
    with pytest.raises(NAOqiError, match="subscribeCamera: takes"):
        vd.subscribeCamera("d", 0, 0, 11)


# ---------------------------------------------------------------------------------- posture


def test_posture(s: SimSession) -> None:
    p = s.service("ALRobotPosture")
    t0 = s.time()
    assert p.goToPosture("Crouch", 0.5) is True
    assert p.getPosture() == "Crouch"
    assert s.time() > t0  # it takes time
    assert "StandInit" in p.getPostureList()
    assert p.getPostureFamily() == "Crouching" and "Standing" in p.getPostureFamilyList()
    with pytest.raises(NAOqiError, match="unknown posture 'Dance'"):
        p.goToPosture("Dance", 0.5)
    with pytest.raises(NAOqiError, match=r"maxSpeedFraction 2.0 outside \(0, 1\]"):
        p.goToPosture("Stand", 2.0)


# ----------------------------------------------------------------------------------- memory


def test_memory_insert_raise_subscriber_and_lists(s: SimSession) -> None:
    mem = s.service("ALMemory")
    mem.insertData("my/key", [1, 2.5, "a"])
    assert mem.getData("my/key") == [1, 2.5, "a"]
    mem.insertData("np/key", np.array([1.0, 2.0]))
    assert mem.getData("np/key") == [1.0, 2.0] and _plain_types(mem.getData("np/key"))
    got = []
    link = mem.subscriber("MyEvent").signal.connect(got.append)
    mem.raiseEvent("MyEvent", 42)
    assert got == [42] and mem.getData("MyEvent") == 42
    mem.subscriber("MyEvent").signal.disconnect(link)
    mem.raiseEvent("MyEvent", 43)
    assert got == [42]
    assert "my/key" in mem.getDataList("my/")
    echoes = {SONAR_LEFT_KEY, SONAR_RIGHT_KEY}
    echoes |= {f"{k}{i}" for k in (SONAR_LEFT_KEY, SONAR_RIGHT_KEY) for i in range(1, 10)}
    assert set(mem.getDataList("US/")) == echoes
    assert mem.getListData(["my/key", "MyEvent"]) == [[1, 2.5, "a"], 43]
    with pytest.raises(NAOqiError, match="ALMemory.getData: no data named 'nope'"):
        mem.getData("nope")
    with pytest.raises(NAOqiError, match="is written by a device module"):
        mem.insertData(LASER_KEY, [])
    with pytest.raises(NAOqiError, match="ALMemory.getData: takes"):
        mem.getData()


# ------------------------------------------------------------------------------ NaoTeachSim


def test_naoteachsim_truth_and_buffer(s: SimSession) -> None:
    sim = s.service("NaoTeachSim")
    assert sim.getTruePose() == pytest.approx([0.3, 0.0, 0.0])
    assert sim.getCollisions() == 0 and sim.getObjectsMoved() == 0
    assert sim.getSpeed() == 0.0 and sim.getScenario() == "aisl_lab"
    assert sim.step(0.5) == pytest.approx(0.5)
    buf = sim.getLaserBuffer()
    rows = np.frombuffer(buf, "<f8").reshape(-1, 4)
    assert rows.tolist() == [
        [float(v) for v in r] for r in s.service("ALMemory").getData(LASER_KEY)
    ]
    assert dict(sim.getMarkSizes()) == {1: pytest.approx(0.12), 2: pytest.approx(0.12)}


def test_every_result_is_plain_python(s: SimSession) -> None:
    """What the server sends must be libqi-compatible: no numpy values anywhere."""
    m, mem = s.service("ALMotion"), s.service("ALMemory")
    s.service("ALSonar").subscribe("t")
    s.service("ALLandMarkDetection").subscribe("t")
    m.moveTo(0.2, 0.0, 0.1)
    for v in (
        m.getRobotPosition(True),
        m.getRobotVelocity(),
        m.moveIsActive(),
        m.getMoveConfig("Max"),
        mem.getData(SONAR_LEFT_KEY),
        mem.getData(LANDMARK_KEY),
        s.service("NaoTeachSim").getTruePose(),
        s.service("NaoTeachSim").getCollisions(),
        s.service("ALNavigation").getSecurityDistance(),
    ):
        assert _plain_types(v), v


def test_seed_determinism() -> None:
    def run(seed: int) -> list:
        s = SimSession("aisl_lab", seed=seed)
        s.service("ALMotion").moveTo(0.5, 0.1, 0.2)
        return s.service("NaoTeachSim").getTruePose() + s.service("ALMemory").getData(LASER_KEY)[0]

    assert run(5) == run(5)
    assert run(5) != run(6)


def test_backend_checks_its_settings() -> None:
    with pytest.raises(ValueError, match="SimBackend: speed: must be > 0"):
        SimBackend("aisl_lab", speed=0)
    b = SimBackend("aisl_lab", seed=0)
    with pytest.raises(RuntimeError, match="only in real-time mode"):
        b.start()


def test_real_time_backend_runs_by_itself_and_blocking_calls_wait() -> None:
    s = SimSession("aisl_lab_no_obstacle", seed=0, realtime=True, speed=50.0)
    try:
        assert s.service("NaoTeachSim").getSpeed() == 50.0
        s.sleep(1.0)  # waits for the clock thread
        t1 = s.time()
        assert t1 >= 1.0
        m = s.service("ALMotion")
        m.moveTo(0.2, 0.0, 0.0)  # blocks until the thread has walked it
        assert not m.moveIsActive()
        assert m.getRobotPosition(True)[0] == pytest.approx(0.5, abs=5e-3)
        assert s.time() >= t1 + 1.9  # 0.2 m at 0.1 m/s
    finally:
        s.close()
    t = s.backend.time
    import time as _t

    _t.sleep(0.05)
    assert s.backend.time == t  # the clock stopped with the session


def test_connect_tcp_rejects_sim_only_keywords() -> None:
    with pytest.raises(TypeError, match=r"\['seed'\] only apply to sim://"):
        nao_teach.connect("tcp://127.0.0.1:9", seed=1)


# ------------------------------------------------- documented behaviours (NAOqi 1.14 / 2.x pages)


def test_get_move_config_documented_tables(s: SimSession) -> None:
    m = s.service("ALMotion")
    tables = {n: dict(m.getMoveConfig(n)) for n in ("Min", "Max", "Default")}
    assert tables["Default"]["MaxStepX"] == 0.04 and tables["Max"]["MaxStepX"] == 0.08
    assert tables["Default"]["MaxStepY"] == 0.14 and tables["Max"]["MaxStepY"] == 0.16
    assert tables["Default"]["MaxStepTheta"] == 0.349 and tables["Max"]["MaxStepTheta"] == 0.524
    for key in tables["Default"]:
        assert tables["Min"][key] <= tables["Default"][key] <= tables["Max"][key], key
    assert tables["Min"] != tables["Max"]
    with pytest.raises(NAOqiError, match="ALMotion.getMoveConfig: config must be Min, Max or"):
        m.getMoveConfig("Fast")


def _top_speed(s: SimSession, cfg: list) -> list[float]:
    m = s.service("ALMotion")
    m.move(10.0, 0.0, 0.0, cfg)
    vx = m.getRobotVelocity()[0]
    m.move(0.0, 10.0, 0.0, cfg)
    vy = m.getRobotVelocity()[1]
    m.move(0.0, 0.0, 10.0, cfg)
    wz = m.getRobotVelocity()[2]
    m.stopMove()
    return [vx, vy, wz]


def test_walk_speed_follows_the_gait(s: SimSession) -> None:
    default = _top_speed(s, [])
    assert default == pytest.approx([0.1, 0.07, 0.5])  # DESIGN §4's top speeds
    # the documented default gait is the default walk, not half of it
    assert _top_speed(s, [["MaxStepX", 0.04]]) == pytest.approx(default)
    assert _top_speed(s, [["MaxStepX", 0.08]])[0] == pytest.approx(2 * default[0])
    assert _top_speed(s, [["MaxStepTheta", 0.524]])[2] == pytest.approx(default[2] * 0.524 / 0.349)
    # the step rate follows the documented periods: 0.42 s at frequency 1, 0.6 s at 0
    slower = [v * 0.42 / 0.51 for v in default]
    assert _top_speed(s, [["MaxStepFrequency", 0.5]]) == pytest.approx(slower)
    assert _top_speed(s, [["Frequency", 0.5]]) == pytest.approx(slower)
    lowest = [v * 0.42 / 0.6 for v in default]
    assert _top_speed(s, [["MaxStepFrequency", 0.0]]) == pytest.approx(lowest)
    assert _top_speed(s, [["MaxStepFrequency", 0.5], ["Frequency", 0.0]]) == pytest.approx(lowest)
    # per foot: the simulated walk takes the mean stride; one foot alone keeps the other default
    lr = _top_speed(s, [["LeftMaxStepX", 0.06], ["RightMaxStepX", 0.02]])
    assert lr[0] == pytest.approx(default[0])
    assert _top_speed(s, [["LeftMaxStepX", 0.08]])[0] == pytest.approx(1.5 * default[0])
    # outside [Min, Max] is clipped as NAOqi clips it
    assert _top_speed(s, [["MaxStepX", 0.5]]) == pytest.approx(_top_speed(s, [["MaxStepX", 0.08]]))
    m = s.service("ALMotion")
    with pytest.raises(NAOqiError, match="unknown moveConfig key 'Speed'"):
        m.move(0.1, 0.0, 0.0, [["Speed", 1.0]])
    with pytest.raises(NAOqiError, match="unknown moveConfig key 'Frequency'"):
        m.moveTo(0.1, 0.0, 0.0, [["Frequency", 1.0]])  # moveTo's config has no Frequency


def test_speed_cap_config_scales_every_top_speed(s: SimSession) -> None:
    from nao_teach.naoqi.services.gait import speed_cap_config

    default = _top_speed(s, [])
    for cap in (0.3, 0.5, 1.0):
        assert _top_speed(s, speed_cap_config(cap)) == pytest.approx([cap * v for v in default])
    for bad in (0.0, 1.5, float("nan"), "x"):
        with pytest.raises(ValueError, match="speed_cap_config: cap must be in"):
            speed_cap_config(bad)


def test_step_period_between_the_documented_periods() -> None:
    from nao_teach.naoqi.services.gait import MAX_STEP_PERIOD, MIN_STEP_PERIOD, step_period

    assert (MIN_STEP_PERIOD, MAX_STEP_PERIOD) == (0.42, 0.6)  # 1.14 gait parameters table
    assert step_period(1.0) == pytest.approx(0.42)
    assert step_period(0.0) == pytest.approx(0.6)
    periods = [step_period(f / 10) for f in range(11)]
    assert all(a > b for a, b in zip(periods, periods[1:], strict=False))


def test_set_walk_target_velocity_low_frequency_still_walks(s: SimSession) -> None:
    m = s.service("ALMotion")
    default = _top_speed(s, [])
    m.setWalkTargetVelocity(1.0, 0.0, 0.0, 1.0)
    assert m.moveIsActive()
    assert m.getRobotVelocity()[0] == pytest.approx(default[0])
    # the SDK example's "Frequency = 0.0 # low speed": the slowest steps, still a walk
    m.setWalkTargetVelocity(-0.5, 0.0, 0.0, 0.0)
    assert m.moveIsActive()
    assert m.getRobotVelocity()[0] == pytest.approx(-0.5 * 0.06 * 0.42 / 0.6)
    m.setWalkTargetVelocity(0.0, 1.0, -1.0, 0.0, [["MaxStepTheta", 0.524]])
    v = m.getRobotVelocity()
    assert v[1] == pytest.approx(default[1] * 0.7)
    assert v[2] == pytest.approx(-default[2] * 0.524 / 0.349 * 0.7)
    # 1.14's per-foot overload: the walk takes the mean stride (as Left/Right moveConfig keys)
    m.setWalkTargetVelocity(1.0, 0.0, 0.0, 1.0, [["MaxStepX", 0.08]], [["MaxStepX", 0.04]])
    assert m.getRobotVelocity()[0] == pytest.approx(default[0] * 1.5)
    # a walk, then time passes: the odometry moves at that speed
    m.setWalkTargetVelocity(1.0, 0.0, 0.0, 0.0)
    x0 = m.getRobotPosition(False)
    s.sleep(2.0)
    x1 = m.getRobotPosition(False)
    assert math.hypot(x1[0] - x0[0], x1[1] - x0[1]) == pytest.approx(2.0 * 0.07, rel=0.15)
    # zero velocity stops, whatever the frequency
    m.setWalkTargetVelocity(0.0, 0.0, 0.0, 0.0)
    assert not m.moveIsActive()
    assert m.getRobotVelocity() == pytest.approx([0.0, 0.0, 0.0])
    m.setWalkTargetVelocity(1.0, 0.0, 0.0, 0.5)
    m.setWalkTargetVelocity(0.0, 0.0, 0.0, 1.0)
    assert not m.moveIsActive()


def test_set_walk_target_velocity_bad_arguments_name_the_argument(s: SimSession) -> None:
    m = s.service("ALMotion")
    with pytest.raises(NAOqiError, match=r"setWalkTargetVelocity: frequency 1.5 outside \[0, 1\]"):
        m.setWalkTargetVelocity(1.0, 0.0, 0.0, 1.5)
    with pytest.raises(NAOqiError, match=r"setWalkTargetVelocity: frequency -0.1 outside"):
        m.setWalkTargetVelocity(1.0, 0.0, 0.0, -0.1)
    with pytest.raises(NAOqiError, match=r"setWalkTargetVelocity: theta 2.0 outside \[-1, 1\]"):
        m.setWalkTargetVelocity(0.0, 0.0, 2.0, 1.0)
    with pytest.raises(NAOqiError, match="setWalkTargetVelocity"):
        m.setWalkTargetVelocity(1.0, 0.0, 0.0)
    with pytest.raises(NAOqiError, match="unknown leftFootGaitConfig key 'Speed'"):
        m.setWalkTargetVelocity(1.0, 0.0, 0.0, 1.0, [["Speed", 0.5]], [])
    with pytest.raises(NAOqiError, match="setWalkTargetVelocity: the gait config has no Freq"):
        m.setWalkTargetVelocity(1.0, 0.0, 0.0, 1.0, [["Frequency", 0.5]])
    with pytest.raises(NAOqiError, match="unknown moveConfig key 'Speed'"):
        m.setWalkTargetVelocity(1.0, 0.0, 0.0, 1.0, [["Speed", 0.5]])
    with pytest.raises(NAOqiError, match=r"moveToward: x -1.5 outside \[-1, 1\]"):
        m.moveToward(-1.5, 0.0, 0.0)
    assert not m.moveIsActive()


def test_get_foot_steps_layout_follows_the_robot(s: SimSession) -> None:
    m = s.service("ALMotion")
    (left, right), unchangeable, changeable = m.getFootSteps()
    x, y, t = m.getRobotPosition(False)
    # each foot 0.05 m beside the robot (FootSeparation 0.1 m), left at +y of FRAME_ROBOT
    assert left == pytest.approx([x - 0.05 * math.sin(t), y + 0.05 * math.cos(t), t])
    assert right == pytest.approx([x + 0.05 * math.sin(t), y - 0.05 * math.cos(t), t])
    assert unchangeable == [] and changeable == []
    assert m.moveTo(0.1, 0.0, math.pi / 2)
    (left, right), *_ = m.getFootSteps()
    x, y, t = m.getRobotPosition(False)
    assert math.dist(left[:2], right[:2]) == pytest.approx(0.1)
    assert [(a + b) / 2 for a, b in zip(left, right, strict=True)] == pytest.approx([x, y, t])
    assert left[0] == pytest.approx(x - 0.05 * math.sin(t))
    with pytest.raises(NAOqiError, match="getFootSteps"):
        m.getFootSteps(1)


def test_moveto_control_points_and_bool_results(s: SimSession) -> None:
    m = s.service("ALMotion")
    start = np.array(m.getRobotPosition(True))
    # each control point is relative to the robot at the start of the call
    assert m.moveTo([[0.2, 0.0, 0.0], [0.2, 0.2, math.pi / 2]]) is True
    end = np.array(m.getRobotPosition(True))
    c, si = math.cos(start[2]), math.sin(start[2])
    assert end[:2] - start[:2] == pytest.approx([0.2 * c - 0.2 * si, 0.2 * si + 0.2 * c], abs=5e-3)
    assert m.getNextRobotPosition() == pytest.approx(list(end))
    assert m.stopMove() is True
    # a walk cut short by stopMove returns False
    task = m.post.moveTo(1.0, 0.0, 0.0)
    s.sleep(0.0)
    import time as _t

    deadline = _t.monotonic() + 5
    while not m.moveIsActive() and _t.monotonic() < deadline:
        _t.sleep(0.01)
    m.stopMove()
    assert m.wait(task, 5000) is True and not m.isRunning(task)


def test_base_module_methods(s: SimSession) -> None:
    m = s.service("ALMotion")
    assert m.ping() is True and m.version() == "1.14.5" and m.getBrokerName() == "NAOqi"
    names = m.getMethodList()
    assert {"moveTo", "move", "moveToward", "getMoveConfig", "ping", "wait"} <= set(names)
    assert "start_task" not in names and "post" not in names
    name, doc = m.getMethodHelp("moveTo")
    assert name == "moveTo" and "FRAME_ROBOT" in doc
    with pytest.raises(NAOqiError, match="ALMotion.getMethodHelp: ALMotion has no method 'fly'"):
        m.getMethodHelp("fly")
    with pytest.raises(NAOqiError, match=r"ALMotion.post.fly: no such method"):
        m.post.fly()
    assert SimSession("aisl_lab", robot="nao6").service("ALMemory").version().startswith("2.8")


def test_numbers_convert_as_naoqi_converts(s: SimSession) -> None:
    s.service("ALSonar").subscribe("p", 100.0, 1.0)  # period given as a float
    s.service("ALLaser").setDetectingLength(500.0, 3000.0)
    rows = [r for r in s.service("ALMemory").getData(LASER_KEY) if r[0] > 0]
    assert rows and all(500 <= r[0] <= 3000 for r in rows)
    with pytest.raises(NAOqiError, match="ALSonar.subscribe: argument 'period' must be"):
        s.service("ALSonar").subscribe("p", "100", 1.0)


def test_laser_opening_limits_exactly_as_documented(s: SimSession) -> None:
    laser, mem = s.service("ALLaser"), s.service("ALMemory")
    assert len(mem.getData(LASER_KEY)) == 683  # "683 points" (1.14 ALLaser page)
    laser.setOpeningAngle(-2.0923, 2.0923)  # the overview page's range
    for lo, hi in ((-2.35619449, 1.0), (-1.0, 2.092349795)):  # "upper than" / "lower than"
        with pytest.raises(NAOqiError, match="outside"):
            laser.setOpeningAngle(lo, hi)
    laser.setOpeningAngle(-2.356194, 2.092349)
    s.sleep(0.1)
    angles = [r[1] for r in mem.getData(LASER_KEY) if r[0] > 0]
    assert max(angles) < 2.092349795 and len(angles) <= 682


def test_sonar_echo_keys_events_and_profiles() -> None:
    room = dict(SCENARIO_OPEN, landmarks=[], robot={"start": [4.55, 0.0, 0.0]})
    for robot, (lo, hi) in (("nao4", (0.25, 2.55)), ("nao6", (0.20, 3.0))):
        s = SimSession(room, seed=0, robot=robot, nao_kwargs={"errors": _perfect()})
        mem = s.service("ALMemory")
        events: list = []
        s.service("ALSonar").subscribe("t")
        mem.subscriber("SonarLeftDetected").signal.connect(lambda v, e=events: e.append(("L", v)))
        mem.subscriber("SonarLeftNothingDetected").signal.connect(
            lambda v, e=events: e.append(("none", v))
        )
        s.sleep(0.35)
        left = [mem.getData(SONAR_LEFT_KEY)] + [
            mem.getData(f"{SONAR_LEFT_KEY}{i}") for i in range(1, 10)
        ]
        assert all(lo <= e <= hi for e in left) and left == sorted(left)
        assert left[0] < 0.5  # the wall at x = 5 is 0.4 m ahead of the chest
        assert events and all(k == "L" for k, _ in events)
        assert events[-1][1] == pytest.approx(left[0], abs=0.05)
        s.service("ALMotion").moveTo(-1.5, 0.0, 0.0)
        s.sleep(0.3)
        assert events[-1][0] == "none" and [k for k, _ in events].count("none") == 1


def test_landmark_layout_follows_the_robot_profile() -> None:
    from nao_teach.robot import Robot

    ranges = {}
    for robot, layout in (("nao4", "1.14"), ("nao6", "2.x")):
        s = SimSession(SCENARIO_OPEN, seed=0, robot=robot)
        s.service("ALLandMarkDetection").subscribe("t")
        v = s.service("ALMemory").getData(LANDMARK_KEY)
        cam = sensors.CameraModel()
        if layout == "1.14":  # CameraPoseInNAOSpace, CameraPoseInWorldSpace
            assert v[2] == cam.pose_robot() and v[3][5] == pytest.approx(0.0)
        else:  # CameraPoseInFrameTorso, CameraPoseInFrameRobot
            assert v[3] == cam.pose_robot() and v[2][2] == pytest.approx(0.5 - 0.333)
        r = Robot(s)
        assert r.landmark_layout == layout
        ranges[robot] = [(mk.id, round(mk.range, 6)) for mk in r.landmarks()]
    assert ranges["nao4"] == ranges["nao6"]  # the same marks, read through either layout
    assert "ALLaser" not in SimSession("aisl_lab", robot="nao5").services()
    with pytest.raises(ValueError, match="robot: must be one of"):
        SimSession("aisl_lab", robot="nao3")


def test_landmark_event_only_when_marks_are_seen() -> None:
    s = SimSession(SCENARIO_OPEN, seed=0, nao_kwargs={"errors": _perfect()})
    got = []
    s.service("ALMemory").subscriber(LANDMARK_KEY).signal.connect(got.append)
    s.service("ALLandMarkDetection").subscribe("t")
    s.sleep(0.5)
    assert got and all(v for v in got)
    s.service("ALMotion").moveTo(0.0, 0.0, math.pi)  # the mark behind the robot
    n = len(got)
    s.sleep(1.0)
    assert len(got) == n and all(v for v in got)  # no [] events
    assert s.service("ALMemory").getData(LANDMARK_KEY) == []


def test_subscribe_to_event_with_modules_in_process(s: SimSession) -> None:
    from nao_teach.naoqi.client import ALBroker, ALModule, ALProxy

    class Three(ALModule):
        def __init__(self, name):
            ALModule.__init__(self, name)
            self.got = []

        def onEvent(self, key, value, message):  # noqa: N802
            self.got.append((key, value, message))

    class Star(ALModule):
        def __init__(self, name):
            ALModule.__init__(self, name)
            self.got = []

        def onEvent(self, *_args):  # noqa: N802
            self.got.append(_args)

    broker = ALBroker("b", "0.0.0.0", 0, s)
    try:
        three, star = Three("Three"), Star("Star")
        mem = ALProxy("ALMemory")  # no address: through the broker
        assert mem is s.service("ALMemory")
        mem.subscribeToEvent("MyEvent", "Three", "onEvent")
        mem.subscribeToEvent("MyEvent", "Star", "onEvent")
        assert mem.getSubscribers("MyEvent") == ["Star", "Three"]
        mem.raiseEvent("MyEvent", [1, 2])
        assert three.got == [("MyEvent", [1, 2], "Three")]
        assert star.got == [("MyEvent", [1, 2], "Star")]
        mem.unsubscribeToEvent("MyEvent", "Three")
        mem.raiseEvent("MyEvent", 3)
        assert len(three.got) == 1 and len(star.got) == 2
        with pytest.raises(NAOqiError, match="'Three' is not subscribed to 'MyEvent'"):
            mem.unsubscribeToEvent("MyEvent", "Three")
    finally:
        broker.shutdown()
    mem.raiseEvent("MyEvent", 4)  # the module left: its subscription goes, nothing fails
    assert len(star.got) == 2 and mem.getSubscribers("MyEvent") == []
    with pytest.raises(NAOqiError, match="no ALBroker"):
        Star("Orphan")


def test_memory_timestamps_history_and_on_change(s: SimSession) -> None:
    mem = s.service("ALMemory")
    s.sleep(1.25)
    mem.insertData("k", 1)
    t = s.time()
    assert mem.getTimestamp("k") == [1, int(t), round((t - int(t)) * 1e6)]
    for v in range(3):
        mem.raiseEvent("E", v)
    assert [h[0] for h in mem.getEventHistory("E")] == [0, 1, 2]
    t0 = s.time()
    s.service("ALSonar").subscribe("t")
    v = mem.getDataOnChange(SONAR_LEFT_KEY, 0)  # blocks until the next sonar refresh
    assert isinstance(v, float) and 0.0 < s.time() - t0 <= 0.1 + 1e-6


def test_text_to_speech_and_autonomous_life(s: SimSession) -> None:
    tts, life = s.service("ALTextToSpeech"), s.service("ALAutonomousLife")
    done = []
    s.service("ALMemory").subscriber("ALTextToSpeech/TextDone").signal.connect(done.append)
    t0 = s.time()
    tts.say("Hello, world!")
    assert tts.getSaid() == ["Hello, world!"] and done == [1]
    assert s.time() - t0 == pytest.approx(0.07 * 13, rel=0.05)  # it takes time to say
    with pytest.raises(NAOqiError, match="language 'Klingon' not installed"):
        tts.say("x", "Klingon")
    assert life.getState() == "solitary"
    life.setState("disabled")
    assert life.getState() == "disabled"
    with pytest.raises(NAOqiError, match="state must be one of solitary"):
        life.setState("sleepy")


def test_joints_stiffness_and_transforms(s: SimSession) -> None:
    m = s.service("ALMotion")
    m.setAngles(["HeadYaw", "HeadPitch"], [0.3, -0.2], 0.1)
    assert m.getAngles("Head", True) == [0.3, -0.2]
    m.changeAngles("HeadYaw", 0.1, 0.1)
    assert m.getAngles("HeadYaw", True) == pytest.approx([0.4])
    assert len(m.getBodyNames("Body")) == 26
    t0 = s.time()
    m.angleInterpolation("HeadYaw", [0.1, 0.5], [1.0, 2.0], True)  # one joint, two keys
    assert m.getAngles("HeadYaw", True) == [0.5] and s.time() - t0 == pytest.approx(2.0, abs=0.03)
    m.angleInterpolation(["HeadYaw", "HeadPitch"], [[0.2, 0.3], [0.1]], [[1.0, 1.5], [0.5]], True)
    assert m.getAngles("Head", True) == [0.3, 0.1]
    with pytest.raises(NAOqiError, match="unknown joint or chain 'Tail'"):
        m.getAngles("Tail", True)
    m.setStiffnesses("Body", 0.0)
    assert not m.robotIsWakeUp() and m.getStiffnesses("LArm") == [0.0] * 6
    m.wakeUp()
    T = m.getTransform("CameraTop", 1, True)
    x, y, th = m.getRobotPosition(True)
    assert len(T) == 16 and T[3] == pytest.approx(x) and T[7] == pytest.approx(y)
    assert T[0] == pytest.approx(math.cos(th)) and T[11] == pytest.approx(0.5)
    assert "Walk" in m.getSummary()


def test_almath_matches_the_geometry_module() -> None:
    from nao_teach.geometry import compose, inverse
    from nao_teach.naoqi import almath

    rng = np.random.default_rng(0)
    for _ in range(20):
        a, b = rng.normal(size=3), rng.normal(size=3)
        pa, pb = almath.Pose2D(a.tolist()), almath.Pose2D(list(b))
        ab = pa * pb
        ref = compose(a, b)
        assert [ab.x, ab.y, almath.modulo2PI(ab.theta)] == pytest.approx(
            [ref[0], ref[1], ref[2]], abs=1e-12
        ) or abs(abs(ref[2]) - math.pi) < 1e-9
        inv = almath.pose2DInverse(pa)
        assert [inv.x, inv.y] == pytest.approx(inverse(a)[:2], abs=1e-12)
        p6 = almath.Position6D(*rng.normal(size=3), *rng.uniform(-1, 1, size=3))
        back = almath.position6DFromTransform(almath.transformFromPosition6D(p6))
        assert back.toVector() == pytest.approx(p6.toVector(), abs=1e-9)
        T = almath.transformFromPosition6D(p6)
        ident = (T * almath.transformInverse(T)).toVector()
        assert ident == pytest.approx(almath.Transform().toVector(), abs=1e-12)
    assert -math.pi < almath.modulo2PI(3 * math.pi) <= math.pi
    assert almath.modulo2PI(math.pi) == pytest.approx(math.pi)


def test_almath_is_importable_only_when_the_real_one_is_absent(tmp_path) -> None:
    import subprocess
    import sys

    from nao_teach.naoqi.compat import SDK_PATH

    def names(code: str, *path: str) -> list[str]:
        out = subprocess.run(
            [sys.executable, "-c", f"import sys; sys.path[:0] = {list(path)!r}; " + code],
            capture_output=True,
            text=True,
            timeout=60,
        )
        return out.stdout.split() or [out.stderr[-300:]]

    hook = "import nao_teach.naoqi.compat as c; c.install(); "
    code = "import almath, naoqi; print(almath.__name__, naoqi.__name__)"
    shim = ["nao_teach.naoqi.almath", "nao_teach.naoqi.client"]
    assert names(hook + code) == shim  # the explicit switch
    assert names(code, str(SDK_PATH)) == shim  # the shim's folder on the path
    (tmp_path / "almath.py").write_text("REAL = True\n")
    assert names(hook + code, str(tmp_path))[0] == "almath"  # a real almath wins
    assert names(code, str(tmp_path), str(SDK_PATH))[0] == "almath"  # ... when first on the path


def test_almath_rotations_and_vectors_hand_worked() -> None:
    from nao_teach.naoqi import almath

    d, wy, wz = 1.5, 0.2, -0.4
    # the landmark localization example: rotate towards the mark, then go d along the ray
    T = almath.Transform_from3DRotation(0, wy, wz) * almath.Transform(d, 0, 0)
    assert [T.r1_c4, T.r2_c4, T.r3_c4] == pytest.approx(
        [d * math.cos(wy) * math.cos(wz), d * math.cos(wy) * math.sin(wz), -d * math.sin(wy)]
    )
    assert almath.Transform.from3DRotation(0, wy, wz).toVector() == pytest.approx(
        (almath.Transform_fromRotZ(wz) * almath.Transform_fromRotY(wy)).toVector()
    )
    assert almath.transformFromPosition3D(almath.Position3D(1, 2, 3)).r2_c4 == 2.0
    assert almath.Transform_fromPosition(1, 2, 3, 0, 0, wz).toVector() == pytest.approx(
        almath.transformFromPosition6D(almath.Position6D(1, 2, 3, 0, 0, wz)).toVector()
    )
    assert almath.vectorFloat((1, 2.5)) == [1.0, 2.5]
    p = almath.Pose2D(almath.vectorFloat([0.1, 0.2, 0.3]))
    assert (p.x, p.y, p.theta) == pytest.approx((0.1, 0.2, 0.3))
    with pytest.raises(TypeError, match="almath.vectorFloat: expected numbers"):
        almath.vectorFloat(["a"])


def test_video_cameras_resolutions_colour_spaces_and_the_six_subscriber_limit(
    s: SimSession,
) -> None:
    vd = s.service("ALVideoDevice")
    for res, (w, h) in ((8, (40, 30)), (7, (80, 60))):
        img = vd.getImageRemote(vd.subscribeCamera(f"r{res}", 1, res, 11, 5))
        assert (img[0], img[1], img[7], len(img[6])) == (w, h, 1, w * h * 3)
    rgb = np.frombuffer(vd.getImageRemote(vd.subscribeCamera("rgb", 0, 0, 11, 5))[6], np.uint8)
    rgb = rgb.reshape(120, 160, 3).astype(float)
    for cs, layers in ((3, 1), (9, 2), (10, 3), (12, 3)):
        img = vd.getImageRemote(vd.subscribeCamera(f"cs{cs}", 0, 0, cs, 5))
        assert img[2] == layers and len(img[6]) == 160 * 120 * layers
    red = np.frombuffer(vd.getImageRemote(vd.subscribeCamera("red", 0, 0, 3, 5))[6], np.uint8)
    assert np.array_equal(red, rgb[..., 0].ravel().astype(np.uint8))  # kRgbColorSpace: R only
    handles = [vd.subscribeCamera("same", 0, 0, 11, 5) for _ in range(6)]
    assert len(set(handles)) == 6 and handles[0] == "same"
    with pytest.raises(NAOqiError, match="'same' is subscribed 6 times already"):
        vd.subscribeCamera("same", 0, 0, 11, 5)
    vd.unsubscribe(handles[2])
    assert vd.subscribeCamera("same", 0, 0, 11, 5) == handles[2]
    with pytest.raises(NAOqiError, match=r"resolution 4 not in"):
        vd.subscribeCamera("big", 0, 4, 11, 5)  # k16VGA: NAO6 only
    nao6 = SimSession("aisl_lab", robot="nao6").service("ALVideoDevice")
    assert nao6.getCameraModel(0) == 3 and nao6.subscribeCamera("big", 0, 4, 11, 5) == "big"


def test_video_handle_settings(s: SimSession) -> None:
    vd = s.service("ALVideoDevice")
    h = vd.subscribeCamera("cfg", 0, 1, 11, 5)
    assert (vd.getResolution(h), vd.getColorSpace(h), vd.getFrameRate(h)) == (1, 11, 5)
    assert vd.setResolution(h, 0) is True and vd.getImageRemote(h)[:3] == [160, 120, 3]
    assert vd.setColorSpace(h, 0) is True and vd.getImageRemote(h)[2:4] == [1, 0]
    assert vd.setFrameRate(h, 15) is True and vd.getFrameRate(h) == 15
    assert vd.setActiveCamera(h, 1) is True and vd.getActiveCamera(h) == 1
    assert vd.getImageRemote(h)[7] == 1 and vd.getActiveCamera() == 0
    with pytest.raises(NAOqiError, match=r"ALVideoDevice.setResolution: resolution 4 not in"):
        vd.setResolution(h, 4)  # k16VGA: a NAO6 only
    with pytest.raises(NAOqiError, match=r"ALVideoDevice.setFrameRate: fps 60 outside"):
        vd.setFrameRate(h, 60)
    with pytest.raises(NAOqiError, match=r"ALVideoDevice.getResolution: unknown handle 'x'"):
        vd.getResolution("x")
    assert vd.getResolution(h) == 0  # a refused change changes nothing


def test_sdk_constant_modules() -> None:
    from nao_teach.naoqi import motion_definitions as motion
    from nao_teach.naoqi import vision_definitions as vd
    from nao_teach.naoqi.services.video import COLORSPACES, RESOLUTION_NAO6, RESOLUTIONS

    sizes = {**RESOLUTIONS, **RESOLUTION_NAO6}
    assert sizes[vd.kQVGA] == (320, 240) and sizes[vd.kQQQQVGA] == (40, 30)
    assert sizes[vd.k4VGA] == (1280, 960) and sizes[vd.k16VGA] == (2560, 1920)
    assert COLORSPACES[vd.kRGBColorSpace] == 3 and COLORSPACES[vd.kYUV422ColorSpace] == 2
    assert COLORSPACES[vd.kYuvColorSpace] == 1 and vd.kBGRColorSpace == 13
    assert (motion.FRAME_TORSO, motion.FRAME_WORLD, motion.FRAME_ROBOT) == (0, 1, 2)
    assert motion.AXIS_MASK_ALL == motion.AXIS_MASK_VEL | motion.AXIS_MASK_ROT == 63


def test_deprecated_walk_calls_on_1_14_only() -> None:
    old = SimSession("aisl_lab", seed=0, robot="nao4").service("ALMotion")
    old.walkInit()
    old.walkTo(0.2, 0.0, 0.0)
    assert old.getRobotPosition(False)[0] == pytest.approx(0.5, abs=5e-3)  # 0.3 + 0.2
    old.setWalkArmsEnabled(True, False)
    assert old.getWalkArmsEnabled() == [True, False] and old.walkIsActive() is False
    with pytest.raises(NAOqiError, match=r"ALMotion.walkTo: argument 'x' must be a number"):
        old.walkTo("far", 0.0, 0.0)
    new = SimSession("aisl_lab", seed=0, robot="nao6").service("ALMotion")
    with pytest.raises(NAOqiError, match=r"walkTo: not in NAOqi 2.8.* use ALMotion.moveTo"):
        new.walkTo(0.2, 0.0, 0.0)
    assert new.getRobotPosition(False)[0] == pytest.approx(0.3)  # nothing moved


# ------------------------------------------------ LEDs, awareness, system, reflexes, extractors


def test_leds_fade_rgb_forms_agree_and_time_passes(s: SimSession) -> None:
    leds, mem = s.service("ALLeds"), s.service("ALMemory")
    t0 = s.time()
    leds.fadeRGB("FaceLeds", 0x336699, 0.5)
    assert s.time() - t0 == pytest.approx(0.5, abs=0.05)  # a fade blocks for its duration
    by_int = leds.getIntensity("FaceLeds")
    leds.fadeRGB("FaceLeds", 0x33 / 255, 0x66 / 255, 0x99 / 255, 0.0)
    assert leds.getIntensity("FaceLeds") == pytest.approx(by_int, abs=1e-12)
    key = "Device/SubDeviceList/Face/Led/Blue/Right/45Deg/Actuator/Value"
    assert mem.getData(key) == pytest.approx(0x99 / 255)  # one home: ALMemory's device key
    with pytest.raises(NAOqiError, match=r"ALLeds.fadeRGB: unknown colour 'purple'"):
        leds.fadeRGB("FaceLeds", "purple", 0.1)
    with pytest.raises(NAOqiError, match=r"ALLeds.setIntensity: intensity 1.5 outside \[0, 1\]"):
        leds.setIntensity("ChestLeds", 1.5)
    with pytest.raises(NAOqiError, match=r"ALLeds.fadeListRGB: timeList must increase"):
        leds.fadeListRGB("ChestLeds", [0xFF0000, 0x00FF00], [1.0, 0.5])


def test_basic_awareness_follows_life() -> None:
    s6 = SimSession("aisl_lab", seed=0, robot="nao6")
    ba, life = s6.service("ALBasicAwareness"), s6.service("ALAutonomousLife")
    assert ba.isEnabled() and ba.isRunning()
    life.setState("disabled")
    assert not ba.isEnabled()
    life.setState("interactive")
    life.setAutonomousAbilityEnabled("BasicAwareness", False)
    assert not ba.isEnabled() and life.getAutonomousAbilityEnabled("AutonomousBlinking")
    with pytest.raises(NAOqiError, match=r"setEngagementMode: modeName must be one of"):
        ba.setEngagementMode("Engaged")


def test_motion_reflexes_stored_and_checked(s: SimSession) -> None:
    m = s.service("ALMotion")
    assert m.getExternalCollisionProtectionEnabled("All")
    m.setExternalCollisionProtectionEnabled("Arms", False)
    assert m.getExternalCollisionProtectionEnabled("Move")
    assert not m.getExternalCollisionProtectionEnabled("LArm")
    assert not m.getExternalCollisionProtectionEnabled("All")
    with pytest.raises(NAOqiError, match=r"setFallManagerEnabled: argument 'enable' must be"):
        m.setFallManagerEnabled("no")
    with pytest.raises(NAOqiError, match=r"openHand: handName must be LHand or RHand"):
        m.openHand("LArm")
    m.wbEnableEffectorControl("Head", True)
    m.wbSetEffectorControl("Head", [0.0, 0.1, 0.2])
    with pytest.raises(NAOqiError, match=r"wbSetEffectorControl: effectorName must be one of"):
        m.wbSetEffectorControl("LLeg", [0.0, 0.1, 0.2])
    m.setAngles("LElbowRoll", 0.5, 0.1)  # positive: beyond the left elbow's range
    assert m.getAngles("LElbowRoll", True) == [pytest.approx(-0.0349066)]


def test_extractor_periods_and_subscribers(s: SimSession) -> None:
    lm = s.service("ALLandMarkDetection")
    lm.subscribe("a", 500, 0.5)
    lm.subscribe("b", 300, 0.1)
    assert lm.getCurrentPeriod() == 300 and lm.getCurrentPrecision() == 0.5
    lm.updatePeriod("a", 100)
    assert lm.getCurrentPeriod() == 100 and lm.getMyPeriod("b") == 300
    lm.unsubscribe("a")
    assert lm.getSubscribersInfo() == [["b", 300, 0.1]]
    with pytest.raises(NAOqiError, match=r"updatePeriod: 'a' is not subscribed"):
        lm.updatePeriod("a", 100)
    with pytest.raises(NAOqiError, match=r"subscribe: argument 'period' must be > 0 ms"):
        lm.subscribe("c", 0, 1.0)


def test_system_battery_and_joint_keys(s: SimSession) -> None:
    mem = s.service("ALMemory")
    assert s.service("ALBattery").getBatteryCharge() == 100
    assert s.service("ALSystem").systemVersion() == s.backend.profile.naoqi
    s.service("ALMotion").setStiffnesses("HeadYaw", 0.5)
    assert mem.getData("Device/SubDeviceList/HeadYaw/Stiffness/Actuator/Value") == 0.5
    assert "Device/SubDeviceList/HeadYaw/Position/Sensor/Value" in mem.getDataList("HeadYaw")
    s.service("ALSystem").reboot()
    assert not s.service("ALMotion").robotIsWakeUp()  # the simulation rests instead


def test_tracker_locates_the_mark_where_the_scenario_has_it() -> None:
    """getTargetPosition from LandmarkDetected and the documented range: the mark's face, 0.06 m
    (its radius) in front of the landmark's centre (1.5, 0.5) as seen from the start."""
    s6 = SimSession("aisl_lab", seed=0, robot="nao6")
    tr = s6.service("ALTracker")
    with pytest.raises(NAOqiError, match=r"registerTarget: LandMark needs \[size_m, \[markID"):
        tr.registerTarget("LandMark", 0.12)
    tr.registerTarget("LandMark", [0.12, [1]])
    assert tr.getTargetPosition(1) == []  # not tracked yet
    tr.track("LandMark")
    s6.sleep(0.5)
    assert not tr.isTargetLost()
    x, y, z = tr.getTargetPosition(1)
    ray = math.atan2(0.5, 1.5 - 0.3)
    face = (1.5 - 0.06 * math.cos(ray), 0.5 - 0.06 * math.sin(ray))
    assert math.dist((x, y), face) < 0.05
    assert tr.getTargetPosition(2)[0] == pytest.approx(x - 0.3, abs=1e-9)  # robot at (0.3, 0, 0)
    assert tr.getTargetPosition(0)[2] == pytest.approx(z - 0.333, abs=1e-9)
    tr.stopTracker()
    assert not tr.isActive()


def test_face_and_red_ball_detection_run_and_see_nothing(s: SimSession) -> None:
    mem, faces = s.service("ALMemory"), s.service("ALFaceDetection")
    faces.subscribe("f", 500, 0.0)
    s.service("ALRedBallDetection").subscribe("b")
    s.sleep(1.0)
    assert mem.getData("FaceDetected") == [] and mem.getData("redBallDetected") == []
    assert mem.getEventHistory("FaceDetected") == []  # never raised: nothing is seen
    assert faces.getSubscribersInfo() == [["f", 500, 0.0]]
    assert faces.learnFace("Ada") is False and faces.getLearnedFacesList() == []
    assert mem.getExtractorEvent("ALRedBallDetection") == ["redBallDetected"]


def test_tts_tags_are_not_said_and_animated_speech_drops_annotations(s: SimSession) -> None:
    tts = s.service("ALTextToSpeech")
    t0 = s.time()
    tts.say("\\rspd=80\\ Hello \\pau=500\\ world")
    said_in = s.time() - t0
    s.service("ALAnimatedSpeech").say("^start(animations/Stand/Gestures/Hey_1) Hello world")
    assert tts.getSaid()[-2:] == ["Hello world", "Hello world"]
    assert said_in == pytest.approx(0.07 * len("Hello world"), abs=0.05)  # timed on the words
    with pytest.raises(NAOqiError, match=r"ALAnimatedSpeech.say: configuration must be a dict"):
        s.service("ALAnimatedSpeech").say("Hi", 3)


def test_behavior_manager_has_none_and_refuses_to_run_one(s: SimSession) -> None:
    bm = s.service("ALBehaviorManager")
    assert bm.getInstalledBehaviors() == [] and not bm.isBehaviorInstalled("dance")
    with pytest.raises(NAOqiError, match=r"runBehavior: behavior 'dance' is not installed"):
        bm.runBehavior("dance")


def test_speech_recognition_keeps_its_settings_and_hears_nothing(s: SimSession) -> None:
    asr, mem = s.service("ALSpeechRecognition"), s.service("ALMemory")
    asr.setVocabulary(["yes", "no"], False)
    asr.setParameter("Sensitivity", 0.3)
    asr.subscribe("asr")
    s.sleep(1.0)
    assert mem.getData("WordRecognized") == [] and asr.getParameter("Sensitivity") == 0.3
    with pytest.raises(NAOqiError, match=r"setVocabulary: vocabulary must be a list of words"):
        asr.setVocabulary([], False)
    with pytest.raises(NAOqiError, match=r"setOutputVolume: volume 120 outside \[0, 100\]"):
        s.service("ALAudioDevice").setOutputVolume(120)


def test_arm_effector_by_forward_kinematics_and_its_transform(s: SimSession) -> None:
    """Hand positions from the joint angles, checked against a hand-worked case and against
    getTransform's matrix (the same pose, Rz(wz) Ry(wy) Rx(wx))."""
    from nao_teach.naoqi import almath

    m = s.service("ALMotion")
    m.setAngles(["LShoulderPitch", "LShoulderRoll", "LElbowRoll"], [0.0, 0.5, -0.0349066], 0.1)
    x, y, z, *_ = m.getPosition("LArm", 0, True)
    # the upper arm (0.105 m, elbow 0.015 m to the left) turned 0.5 rad left by the shoulder
    # roll, then forearm and hand (0.05595 + 0.05775 m) turned 0.0349066 rad back by the elbow
    fore, a = 0.05595 + 0.05775, 0.5 - 0.0349066
    assert x == pytest.approx(0.105 * math.cos(0.5) - 0.015 * math.sin(0.5) + fore * math.cos(a))
    assert y == pytest.approx(
        0.098 + 0.105 * math.sin(0.5) + 0.015 * math.cos(0.5) + fore * math.sin(a)
    )
    assert z == pytest.approx(0.1 - 0.01231, abs=1e-6)
    back = almath.position6DFromTransform(almath.Transform(m.getTransform("LArm", 0, True)))
    assert back.toVector() == pytest.approx(m.getPosition("LArm", 0, True), abs=1e-9)


def test_foot_steps_are_relative_to_the_other_foot(s: SimSession) -> None:
    m = s.service("ALMotion")
    # a quarter turn on the left foot's step: the left foot lands 0.1 m left of the right one,
    # turned pi/2; the body's heading is the mean of the feet's, pi/4
    assert m._plan("t", ["LLeg"], [[0.0, 0.1, math.pi / 2]]) == pytest.approx(
        [0.0, 0.0, math.pi / 4]
    )
    with pytest.raises(NAOqiError, match=r"setFootSteps: legName must be LLeg or RLeg"):
        m.setFootSteps(["LArm"], [[0.0, 0.1, 0.0]], [0.6], False)
