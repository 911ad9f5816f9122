"""Client scripts written the way the NAOqi documentation writes them, against nao-teach serve.

Each script (``scripts/``, see its README for the documentation example it follows) runs in a
process of its own with ``python -m nao_teach.naoqi SCRIPT --ip 127.0.0.1 --port PORT``, as a
lab user would run it, and must exit 0 and print what the documentation says it prints:
the numbers are checked, not only the exit code. Some also run as a plain ``python SCRIPT``
with the shim's folder on ``PYTHONPATH`` (``python -m nao_teach.naoqi --sdk-path``), the other
documented way, and ``import nao_teach`` alone must not make ``import naoqi`` work.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from nao_teach.naoqi.server import spawn_server

pytest.importorskip("qi")
pytestmark = pytest.mark.timeout(120)

HERE = Path(__file__).resolve().parent
SCRIPTS = HERE / "scripts"
REPO = HERE.parents[1]


def _serve(*args: str):
    proc, url = spawn_server("--speed", "10", "--seed", "0", *args, cwd=REPO)
    try:
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


@pytest.fixture(scope="module")
def server():
    """A server for the scripts that walk (the robot ends wherever they leave it)."""
    yield from _serve()


@pytest.fixture(scope="module")
def still():
    """A server for the scripts that only look: the robot stays at its start, marks in view."""
    yield from _serve()


def _env(*path: str) -> dict:
    env = dict(os.environ, QI_LOG_LEVEL="error", MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join([*path, str(REPO), env.get("PYTHONPATH", "")])
    return env


def python(*args: str) -> subprocess.CompletedProcess:
    """``python ARGS`` in a child with this tree on PYTHONPATH (and nothing more)."""
    return subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, timeout=60, env=_env(), cwd=REPO
    )


def sdk_path() -> str:
    """What the README tells a user to put on PYTHONPATH (asked the way it says)."""
    out = python("-m", "nao_teach.naoqi", "--sdk-path")
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


@pytest.fixture(scope="module")
def nao6():
    """A NAO6 (NAOqi 2.8 layouts, no laser head) that only looks."""
    yield from _serve("--robot", "nao6")


def run(script: str, url: str, *, plain: bool = False, positional: bool = False) -> str:
    """Run ``scripts/SCRIPT --ip HOST --port PORT`` (``positional``: ``SCRIPT HOST PORT``, as
    the 1.14 SDK's examples take them): with ``python -m nao_teach.naoqi``, or (``plain``) as
    ``python SCRIPT`` with the shim's folder on ``PYTHONPATH``."""
    host, port = url[len("tcp://") :].rsplit(":", 1)
    env = _env(sdk_path()) if plain else _env()
    runner = [] if plain else ["-m", "nao_teach.naoqi"]
    where = [host, port] if positional else ["--ip", host, "--port", port]
    out = subprocess.run(
        [sys.executable, *runner, str(SCRIPTS / script), *where],
        capture_output=True,
        text=True,
        timeout=90,
        env=env,
        cwd=SCRIPTS if plain else REPO,
    )
    assert out.returncode == 0, f"{script} failed ({out.returncode}):\n{out.stdout}\n{out.stderr}"
    return out.stdout


def test_v114_motion_walk(server) -> None:
    out = run("v114_motion_walk.py", server)
    assert "moveTo returned True" in out and "OK walk" in out


def test_plain_python_with_the_shim_on_pythonpath(server) -> None:
    # from naoqi import ALProxy (1.14) and import almath (2.5), no runner
    out = run("v114_motion_walk.py", server, plain=True)
    assert "moveTo returned True" in out and "OK walk" in out
    out = run("v25_robot_position.py", server, plain=True)
    assert "OK position" in out


def test_importing_nao_teach_does_not_fake_an_sdk() -> None:
    probe = (
        "import importlib.util, nao_teach, nao_teach.naoqi.client;"
        "print(*(importlib.util.find_spec(m) for m in ('naoqi', 'almath', 'motion',"
        " 'vision_definitions')))"
    )
    out = python("-c", probe)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["None"] * 4
    # the explicit switch, for a program
    switch = (
        "import nao_teach.naoqi.compat as c; c.install(); import naoqi, almath;"
        "print(naoqi.ALProxy.__module__, almath.Pose2D.__module__); c.uninstall()"
    )
    out = python("-c", switch)
    assert out.stdout.split() == ["nao_teach.naoqi.client", "nao_teach.naoqi.almath"], out.stderr


def test_runner_refuses_a_missing_script() -> None:
    out = python("-m", "nao_teach.naoqi", "no_such_example.py")
    assert out.returncode == 2 and "no script 'no_such_example.py'" in out.stderr


def test_v114_post_walk(server) -> None:
    out = run("v114_post_walk.py", server)
    assert "running True" in out and "running after wait False" in out and "OK post" in out


def test_v114_sonar_has_ten_echoes(still) -> None:
    out = run("v114_sonar.py", still)
    m = re.search(r"left (\S+) right (\S+) further echoes \[(.*)\]", out)
    assert m, out
    left, right = float(m.group(1)), float(m.group(2))
    echoes = [float(v) for v in m.group(3).split(",")]
    assert 0.25 <= left <= 2.55 and 0.25 <= right <= 2.55  # NAO V4 (the default robot)
    assert len(echoes) == 9 and echoes == sorted(echoes) and echoes[0] >= left - 0.05


def test_v114_landmark_prints_marks(still) -> None:
    out = run("v114_landmark.py", still)
    assert re.search(r"mark  ID: [12]\n  alpha -?\d\.\d+ - beta -?\d\.\d+", out), out
    assert int(re.search(r"OK landmark (\d+)", out).group(1)) > 0


def test_v114_laser_683_rows_and_filters(still) -> None:
    out = run("v114_laser.py", still)
    counts = [tuple(map(int, m)) for m in re.findall(r"rows (\d+) valid (\d+)", out)]
    assert counts[0][0] == counts[1][0] == 683
    assert counts[1][1] < counts[0][1]  # ±90°, 1.5 m keep fewer beams
    assert "OK laser" in out


def test_v114_events_with_albroker_and_almodule(still) -> None:
    out = run("v114_tts_events.py", still)
    assert "said ['I see a mark']" in out and "OK events 2" in out


def test_v25_robot_position_with_almath(server) -> None:
    out = run("v25_robot_position.py", server)
    x, y, t = map(float, re.search(r"OK position (\S+) (\S+) (\S+)", out).groups())
    # the odometry reports the commanded displacement of moveTo(0.3, 0.1, 0.5)
    assert (x, y, t) == pytest.approx((0.3, 0.1, 0.5), abs=5e-3)


def test_v25_move_config(server) -> None:
    out = run("v25_move_config.py", server)
    assert "Default [['MaxStepX', 0.04], ['MaxStepY', 0.14], ['MaxStepTheta', 0.349]" in out
    assert "Max [['MaxStepX', 0.08], ['MaxStepY', 0.16], ['MaxStepTheta', 0.524]" in out
    assert "moveTo with config: True" in out and "stopMove: True" in out
    assert "arms False" in out and "OK moveConfig" in out


def test_v25_memory_signal_with_qi_application(still) -> None:
    out = run("v25_memory_signal.py", still)
    assert "OK signal True" in out


def test_v25_video_with_pil(still) -> None:
    pytest.importorskip("PIL")
    out = run("v25_video.py", still)
    assert "OK video 640 480 True" in out


def test_v25_life_tts_and_transform(still) -> None:
    out = run("v25_life_tts.py", still)
    assert "life was solitary" in out and "OK life disabled" in out
    assert "camera height 0.500" in out and "head [0.2, -0.1]" in out


@pytest.mark.slow
def test_v25_movetoward_speeds_follow_the_gait(server) -> None:
    """The default walk (MaxStepX 0.04 m) and the 'speed walk' (0.06 m): 1.5 x faster."""
    out = run("v25_movetoward.py", server)
    speeds = [float(v) for v in re.findall(r"walk Speed X : (\S+)", out)]
    assert speeds[0] == pytest.approx(0.1, abs=1e-6)
    assert speeds[1] / speeds[0] == pytest.approx(0.06 / 0.04, rel=1e-6)


def test_v114_laser_settings_with_a_string_port(still) -> None:
    out = run("v114_laser_settings.py", still, positional=True)
    assert "Opening angle set at -90/90 degrees" in out
    rows, valid = map(int, re.search(r"rows (\d+) valid (\d+)", out).groups())
    longest, lo, hi = re.search(r"max length (\d+) min angle (\S+) max angle (\S+)", out).groups()
    assert rows == 683 and 0 < valid < 683
    assert 20 <= int(longest) <= 1500  # setDetectingLength(20, 1500)
    assert -math.pi / 2 - 1e-3 <= float(lo) and float(hi) <= math.pi / 2 + 1e-3


def test_v114_next_robot_position_displacement(server) -> None:
    out = run("v114_next_robot_position.py", server, positional=True)
    x, y, t = map(float, re.search(r"OK move (\S+) (\S+) (\S+)", out).groups())
    # the second moveTo(0.1, 0.0, 0.2), measured from where the first one had brought it
    assert (x, y, t) == pytest.approx((0.1, 0.0, 0.2), abs=5e-3)


def test_v25_posture_pose_init(server) -> None:
    out = run("v25_posture.py", server)
    assert "goToPosture True" in out and "posture StandInit family Standing" in out
    assert "awake True" in out and "awake after rest False" in out
    assert "'Crouch'" in out and "OK posture Crouching" in out


def test_v25_joints_and_stiffness(still) -> None:
    out = run("v25_joints.py", still)
    assert "stiffness head [1.0, 1.0]" in out
    cmd = [float(v) for v in re.search(r"Command angles: \[(.*)\]", out).group(1).split(",")]
    assert cmd == pytest.approx([math.radians(30), math.radians(15)], abs=1e-4)
    assert "head now [0.2, -0.2]" in out and "OK joints [0.0]" in out
    assert "head yaw clipped 2.0857" in out  # 150 degrees is beyond HeadYaw's 119.5


def test_v25_sonar_on_a_nao6(nao6) -> None:
    out = run("v25_sonar.py", nao6)
    left, right = map(float, re.search(r"left (\S+) right (\S+)", out).groups())
    assert 0.20 <= left and 0.20 <= right  # NAO V5/V6: 0.20 m and up
    assert "echoes 9" in out and "OK sonar" in out


def _true_marks(url: str) -> dict:
    """Mark id -> (x, y) in FRAME_ROBOT of the served robot now (from the simulator's truth)."""
    import json

    import qi

    s = qi.Session()
    s.connect(url)
    try:
        X = s.service("NaoTeachSim").getTruePose()
        name = s.service("NaoTeachSim").getScenario()
    finally:
        s.close()
    sc = json.loads((REPO / "nao_teach" / "sim" / "scenarios" / f"{name}.json").read_text())
    c, si = math.cos(X[2]), math.sin(X[2])
    out = {}
    for lm in sc["landmarks"]:
        dx, dy = lm["center"][0] - X[0], lm["center"][1] - X[1]
        out[lm["id"]] = (c * dx + si * dy, -si * dx + c * dy)
    return out


@pytest.mark.parametrize("robot", ["nao6", "nao4"])
def test_v25_landmark_localization(robot, nao6, still) -> None:
    """The 2.5 example's mark positions in FRAME_ROBOT (getTransform of the camera) are the
    true ones; the event's field 3 is the camera in FRAME_ROBOT on a 2.x robot only."""
    url = nao6 if robot == "nao6" else still
    out = run("v25_landmark_localization.py", url)
    truth = _true_marks(url)
    found = re.findall(r"mark (\d+) x (\S+) y (\S+) z", out)
    assert found, out
    for mid, x, y in found:
        tx, ty = truth[int(mid)]
        # the mark is on the landmark's face (radius 6 cm) and the example's range is along
        # the ray (a few % longer than the horizontal one the 2-D simulator measures)
        assert math.hypot(float(x) - tx, float(y) - ty) < 0.1 + 0.05 * math.hypot(tx, ty)
    pattern = r"event mark (\d+) x (\S+) y (\S+)"
    event = {m: (float(x), float(y)) for m, x, y in re.findall(pattern, out)}
    same = all(event[m] == pytest.approx((float(x), float(y)), abs=1e-3) for m, x, y in found)
    assert same == (robot == "nao6")  # 1.14's field 3 is the camera in FRAME_WORLD


def test_v114_video_with_vision_definitions(still) -> None:
    out = run("v114_video_definitions.py", still)
    assert "local 320x240 layers 3 colorspace 10" in out  # kQVGA, kYUVColorSpace
    assert "remote 160x120 bytes 57600" in out  # setResolution(kQQVGA): 160 x 120 x 3
    assert "resolution 0 colorspace 10" in out and "end of gvm_getImageLocal" in out


def test_v114_motion_frames_with_the_motion_module(still) -> None:
    out = run("v114_motion_frames.py", still)
    torso, robot, world = (
        [float(v) for v in line.split()] for line in re.findall(r"is:\n(.*)\n", out)
    )
    assert robot[2] == pytest.approx(0.5) and torso[2] == pytest.approx(0.5 - 0.333, abs=1e-3)
    assert world[:2] == pytest.approx([0.3, 0.0], abs=1e-3)  # aisl_lab's start, still there
    assert "height in robot 0.500" in out and "masks 7 63 deg 57.3" in out


def test_v114_deprecated_walk_calls(server) -> None:
    out = run("v114_walkto_deprecated.py", server, positional=True)
    assert "arms [False, False]" in out
    x, y, t = map(float, re.search(r"walked (\S+) (\S+) (\S+)", out).groups())
    # walkTo(0.2, 0.2, pi/2) from wherever the robot stood (its own frame): the distance
    assert math.hypot(x, y) == pytest.approx(math.hypot(0.2, 0.2), abs=5e-3)
    assert math.remainder(t, 2 * math.pi) == pytest.approx(math.pi / 2, abs=5e-3)
    assert "walkIsActive True" in out and "walkIsActive after killWalk False" in out


def test_v114_walk_target_velocity_low_frequency_walks(server) -> None:
    """setWalkTargetVelocity: frequency 1 the default walk, 0 the SDK's "low speed" (steps of
    0.6 s instead of 0.42 s), zero velocity stops; a bad frequency names the argument."""
    out = run("v114_walk_target_velocity.py", server, positional=True)
    speeds = [float(v) for v in re.findall(r"walk Speed X : (\S+)", out)]
    assert speeds[0] == pytest.approx(0.1, abs=1e-6)
    assert speeds[1] / speeds[0] == pytest.approx(0.06 / 0.04, rel=1e-6)
    assert speeds[2] == pytest.approx(-0.5 * 0.06 * 0.42 / 0.6, rel=1e-6)
    assert "walking True" in out and "walking after zero velocity False" in out
    assert "setWalkTargetVelocity: frequency 2.0 outside [0, 1]" in out
    assert "OK target velocity" in out


def test_v114_foot_steps_beside_the_robot(server) -> None:
    """getFootSteps' 1.14 layout: the feet 0.1 m apart around the robot's pose (read while it
    walks, so only their spacing and heading are compared), and the two step lists."""
    out = run("v114_foot_steps.py", server, positional=True)
    rows = re.findall(r"(?:left|right)FootWorldPosition:\n(.*)\n", out)
    left, right = ([float(v) for v in row.split()] for row in rows)
    assert math.dist(left[:2], right[:2]) == pytest.approx(0.1, abs=1e-3)
    assert left[2] == pytest.approx(right[2])
    # the left foot is at +y of FRAME_ROBOT: left - right points along the heading + pi/2
    heading = math.atan2(left[1] - right[1], left[0] - right[0])
    assert math.remainder(heading - left[2] - math.pi / 2, 2 * math.pi) == pytest.approx(
        0, abs=1e-3
    )
    assert "Unchangeable: []" in out and "Changeable: []" in out and "OK foot steps" in out


def test_set_walk_target_velocity_over_plain_qi(server) -> None:
    """A plain qi client: libqi's own conversions (ints for floats), the low-frequency walk,
    the stop, and an error naming the call and the argument that leaves the server going."""
    import qi

    s = qi.Session()
    s.connect(server)
    try:
        m = s.service("ALMotion")
        m.wakeUp()
        m.setWalkTargetVelocity(1, 0, 0, 0)  # ints, as a script may send them
        assert m.moveIsActive()
        assert m.getRobotVelocity()[0] == pytest.approx(0.1 * 0.42 / 0.6, rel=1e-6)
        with pytest.raises(RuntimeError, match="setWalkTargetVelocity: y 3.0 outside"):
            m.setWalkTargetVelocity(0.0, 3.0, 0.0, 1.0)
        m.setWalkTargetVelocity(0.0, 0.0, 0.0, 0.5)
        assert not m.moveIsActive()
        (left, right), unchangeable, changeable = m.getFootSteps()
        assert math.dist(left[:2], right[:2]) == pytest.approx(0.1, abs=1e-6)
        assert unchangeable == [] and changeable == []
    finally:
        s.close()


def _said(url: str) -> list[str]:
    """What the simulated robot has said so far (ALTextToSpeech.getSaid, simulator only)."""
    import qi

    s = qi.Session()
    s.connect(url)
    try:
        return list(s.service("ALTextToSpeech").getSaid())
    finally:
        s.close()


def test_v28_leds_colours_groups_and_post(still) -> None:
    out = run("v28_leds.py", still, positional=True)
    assert "eyes red 1.00 green 0.00" in out  # fadeRGB(r, g, b): each LED takes its channel
    assert "chest blue 1.00" in out and "foot green 1.00" in out  # 0x0000FF and "green"
    assert "left ear [" + ", ".join(["0.25"] * 10) + "]" in out  # ten ear LEDs
    assert "face off 0.0" in out and "my group [0.5, 0.5]" in out
    assert "posted fade done green 1.00" in out
    assert "ears lit 6.0" in out  # 0, 36, ..., 180 degrees: six of the ten LEDs
    assert "groups True True 48" in out  # 2 eyes x 8 LEDs x 3 colours
    assert "refused True" in out and "OK leds" in out
    assert "Watch my eyes!" in _said(still)


def test_v25_reflexes_before_a_walk_and_a_head_touch(server) -> None:
    out = run("v25_reflexes_walk.py", server)
    assert "fall manager True" in out
    assert "move protection False arms True all False" in out  # All: every member on
    assert "breath False idle False" in out
    assert "distances 0.30 0.00" in out  # a negative tangential distance is 0 m
    assert "cycle 10 ms" in out and "touch before 0.0" in out
    assert "tasks while walking 1 legs free False" in out
    assert "touched [1.0] walking False" in out  # the event reached the signal; stopMove
    assert "hands 1.0 0.0" in out and "head yaw 0.30" in out  # joint keys follow ALMotion
    assert "OK reflexes []" in out


@pytest.mark.parametrize("robot", ["nao6", "nao4"])
def test_v25_basic_awareness_on_every_profile(robot, nao6, still) -> None:
    """A 2.x script runs against the default nao4 server too (the module is served there)."""
    out = run("v25_basic_awareness.py", nao6 if robot == "nao6" else still)
    assert ("version 2.8" if robot == "nao6" else "version 1.14") in out
    assert "has setEnabled True has fooBar False" in out  # hasattr works on a proxy
    assert out.count("Running:True") == 2 and "Running:False" in out
    assert "Touch Stimulus:False" in out and "TrackingMode:BodyRotation" in out
    assert "paused True running False" in out
    assert "life disabled, enabled: False" in out and "life solitary, enabled: True" in out
    assert "ability off, enabled: False False True" in out
    assert "abilities on, enabled: True" in out
    assert "refused True" in out and "OK awareness" in out


def test_v25_system_battery_and_animated_speech(nao6) -> None:
    out = run("v25_system_battery.py", nao6)
    assert "robot nao naoqi 2.8.6.23" in out
    assert "battery 100 %" in out and "battery key 1.00" in out
    assert "body language 0 disabled" in out and "no ALSegmentation3D: True" in out
    # the annotations are not said
    assert "Hello, I am nao my battery is at 100 percent" in _said(nao6)


def test_v114_extractor_periods_bottom_camera_and_bezier(still) -> None:
    out = run("v114_extractors_camera.py", still, positional=True)
    assert "landmark period 500 mine 500 precision 0.0" in out  # subscribe(name, 500, 0.0)
    assert "updated [['Test_LandMark', 250, 0.0]]" in out
    assert "outputs ['LandmarkDetected'] 20" in out  # ten echo keys per sonar
    assert "sonar events ['SonarLeftDetected', 'SonarRightDetected'," in out
    assert "after []" in out
    assert "camera 1 active 1 size 320 240" in out and "fov 60.9 47.6" in out
    assert "head ['0.25', '-0.40']" in out  # the timeline's last keys
    assert out.count("No face detected") == 3 and "face seen" not in out
    assert "micro ['MyMicroEvent'] 42" in out and "OK extractors" in out


def test_v25_whole_body_kick(server) -> None:
    """The documentation's wbKick example: the balancer calls, the right foot's transform in
    FRAME_WORLD (0.05 m right of the robot), and a transformInterpolations that blocks."""
    out = run("v25_wb_kick.py", server)
    assert "not allowed on this robot" not in out
    assert "path 3" in out and "kick blocked True" in out and "OK kick False" in out
    fx, fy = map(float, re.search(r"foot (\S+) (\S+)", out).groups())
    x, y, th = map(float, re.search(r"robot (\S+) (\S+) (\S+)", out).groups())
    # the right sole is 0.05 m to the right of the robot frame, in FRAME_WORLD
    assert fx == pytest.approx(x + 0.05 * math.sin(th), abs=2e-4)
    assert fy == pytest.approx(y - 0.05 * math.cos(th), abs=2e-4)


def test_v114_camera_select_and_parameters(still) -> None:
    out = run("v114_camera_select.py", still, positional=True)
    assert "top 0 320 240" in out and "after select 1 param 1" in out  # setParam(18, 1)
    assert "auto exposure 1" in out and "manual exposure 0 200" in out
    assert "resolution 640 480 2" in out  # kCameraResolutionID acts as setResolution
    assert "default 1" in out and "refused True" in out
    assert "subscribers ['eyes', 'eyes_1']" in out and "after cleanup []" in out
    assert "OK camera select" in out


@pytest.fixture(scope="module")
def nao6_walker():
    """A NAO6 for the tracker's walk (it ends where the walk leaves it)."""
    yield from _serve("--robot", "nao6")


def test_v25_tracker_walks_to_the_mark(nao6_walker) -> None:
    out = run("v25_tracker_landmark.py", nao6_walker)
    assert "registered ['LandMark']" in out and "active True LandMark Move" in out
    assert "new target True again False" in out
    mx, my = map(float, re.search(r"mark in world frame (\S+) (\S+)", out).groups())
    rx, ry = map(float, re.search(r"robot at (\S+) (\S+)", out).groups())
    # setRelativePosition([-0.4, 0, 0, 0.05, 0.05, 0.1]): 0.4 m in front, within the threshold
    assert math.hypot(mx - rx, my - ry) == pytest.approx(0.4, abs=0.05 + 0.02)
    assert "OK tracker False []" in out


def test_v25_get_limits_of_the_body(still) -> None:
    out = run("v25_get_limits.py", still)
    rows = re.findall(
        r"(\w+):\nminAngle (\S+) maxAngle (\S+) maxVelocity (\S+) maxTorque (\S+)", out
    )
    assert len(rows) == 26  # NAO H25 with hands
    table = {r[0]: tuple(map(float, r[1:])) for r in rows}
    assert table["HeadYaw"] == (-2.08567, 2.08567, 8.26797, 1.547)
    assert table["LElbowRoll"][:2] == (-1.54462, -0.0349066)  # mirrored by RElbowRoll
    assert table["RElbowRoll"][:2] == (0.0349066, 1.54462)
    assert all(lo < hi and v > 0 and t > 0 for lo, hi, v, t in table.values())


def test_v25_behavior_manager_has_no_behaviors(still) -> None:
    out = run("v25_behavior_manager.py", still)
    assert "Behaviors on the robot:\n[]\nRunning behaviors:\n[]" in out
    assert out.count("Behavior not found.") == 2 and "Default behaviors:\n[]" in out


def test_v25_speech_recognition_hears_only_played_words(still) -> None:
    out = run("v25_speech_recognition.py", still)
    assert "volume 70 muted False" in out and "Speech recognition engine started" in out
    assert "word [] heard []" in out  # the simulated robot hears nothing by itself
    assert "heard [['yes', 0.62]]" in out and "OK asr []" in out


def test_v25_cartesian_arm(server) -> None:
    """The arms' effectors by forward kinematics of the stored joint angles (ros-naoqi's NAO V5
    link offsets): arms stretched forward at 0 rad, the hand 0.2186 m ahead of the shoulder."""
    out = run("v25_cartesian_arm.py", server)
    x0, x1 = map(float, re.search(r"hand x (\S+) -> (\S+)", out).groups())
    assert x1 == pytest.approx(x0 + 0.03, abs=1e-4)  # t.r1_c4 += 0.03 moved the copy
    left = [float(v) for v in re.search(r"LArm at (\S+) (\S+) (\S+)", out).groups()]
    right = [float(v) for v in re.search(r"RArm at (\S+) (\S+) (\S+)", out).groups()]
    assert left[0] == pytest.approx(right[0]) and left[1] == pytest.approx(-right[1])
    assert left[1] > 0.098  # beside the left shoulder (0.098 m) and its elbow offset
    down = float(re.search(r"arm down z (\S+)", out).group(1))
    assert down == pytest.approx(0.1 - (0.105 + 0.05595 + 0.05775), abs=2e-3)
    assert "OK cartesian" in out


def test_v25_foot_steps_move_the_body_between_the_last_feet(server) -> None:
    """Each step is relative to the other foot: two 0.04 m steps put the feet 0.04 and 0.08 m
    ahead, the body between them (0.06 m); a 0.14 m then a -0.1 m side step, 0.04 m left.
    Odometry drifts as the walk does (a few per cent)."""
    out = run("v25_foot_steps_speed.py", server)
    assert float(re.search(r"moved (\S+)", out).group(1)) == pytest.approx(0.06, abs=0.01)
    assert float(re.search(r"sidestep (\S+)", out).group(1)) == pytest.approx(0.04, abs=0.01)
    assert "refused True" in out and "OK footsteps" in out
