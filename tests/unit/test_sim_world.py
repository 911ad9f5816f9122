"""sim/world.py: scenario files (good and each kind of bad), the shipped rooms, physics."""

from __future__ import annotations

import colorsys
import copy
import json
import math

import numpy as np
import pytest

from nao_teach.sim import sensors as S
from nao_teach.sim.world import (
    LANDMARK_PALETTE,
    MAX_STEP_DURATION,
    OBSTACLE_PALETTE,
    ROBOT_RADIUS,
    Scenario,
    ScenarioError,
    ScenarioWarning,
    World,
    landmark_color,
    load_scenario,
    scenario_names,
)

pytestmark = pytest.mark.timeout(60)

BASE = {
    "name": "t",
    "walls": [
        [[0.0, -1.0], [4.0, -1.0]],
        [[4.0, -1.0], [4.0, 1.0]],
        [[4.0, 1.0], [0.0, 1.0]],
        [[0.0, 1.0], [0.0, -1.0]],
    ],
    "landmarks": [{"id": 1, "shape": "circle", "center": [1.5, 0.8], "radius": 0.06}],
    "obstacles": [
        {"shape": "circle", "center": [1.0, 0.0], "radius": 0.12, "movable": True},
        {"shape": "box", "center": [2.5, -0.6], "size": [0.3, 0.2], "angle": 0.0},
    ],
    "robot": {"start": [0.3, 0.0, 0.0]},
    "goal": [3.0, 0.0, 0.0],
    "waypoints": [[1.0, 0.5], [2.0, 0.0]],
}


def _bad(tmp_path, mutate, name="bad.json"):
    d = copy.deepcopy(BASE)
    mutate(d)
    p = tmp_path / name
    p.write_text(json.dumps(d))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    return str(ei.value)


# ------------------------------------------------------------------------------------ loading


def test_shipped_scenarios_load():
    names = scenario_names()
    assert {"aisl_lab", "aisl_lab_no_obstacle", "office"} <= set(names)
    for n in names:
        sc = load_scenario(n)
        assert isinstance(sc, Scenario) and sc.name == n
        assert sc.walls.shape[1:] == (2, 2) and sc.start.shape == (3,) and sc.goal.shape == (3,)


def test_design_example_dict_and_path_load(tmp_path):
    sc = load_scenario(BASE)
    assert len(sc.landmarks) == 1 and len(sc.obstacles) == 2
    assert sc.obstacles[0].movable and not sc.obstacles[1].movable
    assert sc.waypoints.shape == (2, 2) and sc.source == "<dict>"
    p = tmp_path / "mine.json"
    p.write_text(json.dumps(BASE))
    sc2 = load_scenario(p)
    assert sc2.source == str(p) and np.array_equal(sc2.walls, sc.walls)
    assert load_scenario(str(p)).name == "t"
    # round trip through to_dict
    sc3 = load_scenario(sc.to_dict())
    assert sc3.landmarks == sc.landmarks and sc3.obstacles == sc.obstacles


def test_shipped_and_round_tripped_scenarios_have_no_unknown_keys(recwarn):
    for n in scenario_names():
        load_scenario(load_scenario(n).to_dict())
    load_scenario(BASE)
    assert not [w for w in recwarn if issubclass(w.category, ScenarioWarning)]


@pytest.mark.parametrize(
    ("mutate", "said"),
    [
        (
            lambda d: d.update(landmark=d.pop("landmarks")),
            "landmark: unknown key, ignored (did you mean 'landmarks'?)",
        ),
        (
            lambda d: d["obstacles"][0].update(moveable=True),
            "obstacles[0].moveable: unknown key, ignored (did you mean 'movable'?)",
        ),
        (
            lambda d: d["landmarks"][0].update(colour=[1, 2, 3]),
            "landmarks[0].colour: unknown key, ignored (did you mean 'color'?)",
        ),
        (lambda d: d["robot"].update(pose=[0, 0, 0]), "robot.pose: unknown key, ignored"),
    ],
)
def test_unknown_keys_load_with_a_warning_naming_file_and_field(tmp_path, mutate, said):
    """A file of the format with more in it still loads (DESIGN §5), but a misspelt key,
    which would silently leave out what it holds, is named."""
    d = copy.deepcopy(BASE)
    mutate(d)
    p = tmp_path / "typo.json"
    p.write_text(json.dumps(d))
    with pytest.warns(ScenarioWarning) as got:
        sc = load_scenario(p)
    assert [str(w.message) for w in got] == [f"{p}: {said}"]
    assert isinstance(sc, Scenario)


def test_without_obstacles():
    sc = load_scenario("aisl_lab")
    bare = sc.without_obstacles()
    assert bare.obstacles == () and bare.landmarks == sc.landmarks
    assert len(sc.obstacles) == 1  # the original is untouched


def test_bad_missing_field(tmp_path):
    msg = _bad(tmp_path, lambda d: d.pop("goal"))
    assert "bad.json" in msg and "goal" in msg and "missing" in msg
    msg = _bad(tmp_path, lambda d: d["landmarks"][0].pop("radius"))
    assert "landmarks[0].radius" in msg
    msg = _bad(tmp_path, lambda d: d["robot"].pop("start"))
    assert "robot.start" in msg


def test_bad_mistyped_fields(tmp_path):
    assert "obstacles[0].center" in _bad(tmp_path, lambda d: d["obstacles"][0].update(center="x"))
    assert "landmarks[0].id" in _bad(tmp_path, lambda d: d["landmarks"][0].update(id="one"))
    assert "obstacles[0].movable" in _bad(tmp_path, lambda d: d["obstacles"][0].update(movable=1))
    assert "walls[1]" in _bad(tmp_path, lambda d: d["walls"].__setitem__(1, [1, 2]))
    assert "goal" in _bad(tmp_path, lambda d: d.update(goal=[1.0, 2.0]))
    assert "landmarks[0].color" in _bad(
        tmp_path, lambda d: d["landmarks"][0].update(color=[300, 0, 0])
    )
    assert "obstacles[1].height" in _bad(tmp_path, lambda d: d["obstacles"][1].update(height=0))


def test_bad_negative_radius_names_file_and_field(tmp_path):
    msg = _bad(tmp_path, lambda d: d["obstacles"][0].update(radius=-0.1), name="aisl_lab.json")
    assert msg == "aisl_lab.json: obstacles[0].radius: must be > 0, got -0.1".replace(
        "aisl_lab.json", str(tmp_path / "aisl_lab.json")
    )
    assert "obstacles[1].size" in _bad(tmp_path, lambda d: d["obstacles"][1].update(size=[0.3, 0]))


def test_bad_unknown_shape(tmp_path):
    msg = _bad(tmp_path, lambda d: d["obstacles"][1].update(shape="triangle"))
    assert "obstacles[1].shape" in msg and "triangle" in msg


def test_bad_start_inside_object_or_wall(tmp_path):
    msg = _bad(tmp_path, lambda d: d["robot"].update(start=[1.0, 0.1, 0.0]))
    assert "robot.start" in msg and "obstacles[0]" in msg
    msg = _bad(tmp_path, lambda d: d["robot"].update(start=[0.05, 0.0, 0.0]))
    assert "robot.start" in msg and "walls[3]" in msg
    msg = _bad(tmp_path, lambda d: d.update(goal=[2.5, -0.6, 0.0]))
    assert "goal" in msg and "obstacles[1]" in msg


@pytest.mark.parametrize(
    ("mutate", "field"),
    [
        (lambda d: d.update(goal=[5.0, 0.0, 0.0]), "goal"),
        (lambda d: d.update(goal=[3.0, -1.5, 0.0]), "goal"),
        (lambda d: d["robot"].update(start=[-0.5, 0.0, 0.0]), "robot.start"),
        (lambda d: d.update(waypoints=[[1.0, 0.5], [2.0, 1.2]]), "waypoints[1]"),
    ],
)
def test_bad_point_outside_the_walls_names_file_and_field(tmp_path, mutate, field):
    # Before: accepted, and the mission then walked until its budget ran out.
    msg = _bad(tmp_path, mutate)
    assert "bad.json" in msg and f"{field}:" in msg and "outside the walls" in msg


def test_points_outside_are_fine_without_walls():
    d = copy.deepcopy(BASE)
    d["walls"] = []
    d["goal"] = [5.0, 0.0, 0.0]
    assert load_scenario(d).goal[0] == 5.0


def test_bad_duplicate_landmark_ids(tmp_path):
    def dup(d):
        d["landmarks"].append({"id": 1, "shape": "circle", "center": [3.0, 0.6], "radius": 0.05})

    msg = _bad(tmp_path, dup)
    assert "landmarks[1].id" in msg and "duplicate" in msg


def test_bad_json_syntax_reports_line(tmp_path):
    p = tmp_path / "broken.json"
    p.write_text('{\n  "name": "x",\n  "walls": [,]\n}\n')
    with pytest.raises(ScenarioError, match=r"broken\.json: line 3 column \d+: invalid JSON"):
        load_scenario(p)


def test_bad_name_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="unknown scenario name"):
        load_scenario("no_such_room")
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "absent.json")
    with pytest.raises(ScenarioError, match="dict"):
        load_scenario({"walls": []})  # robot missing, named for a dict source


@pytest.mark.parametrize(
    ("mutate", "field", "shown"),
    [
        (lambda d: d["obstacles"][0].update(center=[1, "0.5"]), "obstacles[0].center", "'0.5'"),
        (lambda d: d["obstacles"][0].update(center=[1, True]), "obstacles[0].center", "True"),
        (lambda d: d["obstacles"][0].update(radius="0.1"), "obstacles[0].radius", "'0.1'"),
        (lambda d: d.update(goal=[1.0, math.nan, 0.0]), "goal", "NaN"),
        (lambda d: d["walls"].__setitem__(1, [[4.0, -1.0], [4.0]]), "walls[1][1]", "[4.0]"),
        (lambda d: d.update(waypoints=[[1.0, 0.5, 0.0]]), "waypoints[0]", "[1.0, 0.5, 0.0]"),
        (lambda d: d["obstacles"][1].update(angle=None), "obstacles[1].angle", "None"),
    ],
)
def test_bad_numbers_name_file_field_and_value(tmp_path, mutate, field, shown):
    # numbers and vectors are nao_teach.checks' (name "FILE: FIELD"); numpy alone would
    # have turned "0.5" and True into numbers
    msg = _bad(tmp_path, mutate)
    assert msg.startswith(f"{tmp_path / 'bad.json'}: {field}: must be ") and shown in msg


def test_scenario_module_is_the_schema_and_world_reexports_it():
    import ast

    from nao_teach.sim import scenario, world

    for name in scenario.__all__:  # every schema name is still importable from sim.world
        assert getattr(world, name) is getattr(scenario, name), name
    # the schema needs no physics: sim/scenario.py imports no pymunk
    tree = ast.parse(open(scenario.__file__, encoding="utf-8").read())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert "numpy" in imported and not any(m.split(".")[0] == "pymunk" for m in imported)


# ------------------------------------------------------------------------------------ colours


def _saturation(rgb):
    return colorsys.rgb_to_hsv(*(c / 255 for c in rgb))[1]


def test_palettes_distinct_saturated_and_dull():
    assert len(set(LANDMARK_PALETTE)) == len(LANDMARK_PALETTE) >= 7
    assert min(_saturation(c) for c in LANDMARK_PALETTE) > 0.7
    assert max(_saturation(c) for c in OBSTACLE_PALETTE) < 0.45
    assert not set(OBSTACLE_PALETTE) & set(LANDMARK_PALETTE)
    sc = load_scenario("office")
    assert len({lm.color for lm in sc.landmarks}) == len(sc.landmarks)
    assert all(lm.color == landmark_color(lm.id) for lm in sc.landmarks)
    assert all(ob.color in OBSTACLE_PALETTE for ob in sc.obstacles)
    custom = copy.deepcopy(BASE)
    custom["landmarks"][0]["color"] = [10, 20, 30]
    custom["landmarks"][0]["height"] = 0.3
    lm = load_scenario(custom).landmarks[0]
    assert lm.color == (10, 20, 30) and lm.height == 0.3


# ------------------------------------------------------------------------- the shipped rooms


def _path_points(sc, step=0.05):
    pts = [sc.start[:2]] + ([] if sc.waypoints is None else list(sc.waypoints)) + [sc.goal[:2]]
    out = []
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(2, int(np.hypot(*(b - a)) / step))
        th = math.atan2(b[1] - a[1], b[0] - a[0])
        for s in np.linspace(0, 1, n):
            out.append([*(a + s * (b - a)), th])
    return np.array(out)


def test_aisl_lab_layout_as_in_the_paper():
    sc = load_scenario("aisl_lab")
    lo, hi = sc.walls.reshape(-1, 2).min(axis=0), sc.walls.reshape(-1, 2).max(axis=0)
    assert (hi - lo) == pytest.approx([4.0, 2.0])  # about 2 m x 4 m
    assert len(sc.landmarks) == 2 and len(sc.obstacles) == 1
    walk = np.hypot(*(sc.goal[:2] - sc.start[:2]))
    assert 2.0 <= walk <= 3.0
    # the obstacle blocks the straight path: its distance to the start-goal line < r + robot
    ob = sc.obstacles[0].shape
    a, b = sc.start[:2], sc.goal[:2]
    t = np.dot(np.asarray(ob.center) - a, b - a) / np.dot(b - a, b - a)
    dist = np.hypot(*(a + t * (b - a) - ob.center))
    assert 0 < t < 1 and dist < ob.radius + ROBOT_RADIUS
    assert load_scenario("aisl_lab_no_obstacle").landmarks == sc.landmarks


@pytest.mark.parametrize("name", ["aisl_lab", "aisl_lab_no_obstacle", "office"])
def test_every_landmark_seen_by_laser_and_camera_from_the_path(name):
    sc = load_scenario(name)
    if name == "office":
        assert len(sc.landmarks) >= 6 and len(sc.obstacles) >= 3 and sc.waypoints is not None
    w = World(sc.without_obstacles())  # the path itself goes through obstacles (avoided live)
    seen_cam, seen_laser = set(), set()
    cfg = S.LaserConfig.paper()
    for X in _path_points(sc):
        w.set_true_pose(X)
        seen_cam |= {m[1][0] for m in S.landmark_detections(w)}
        g = w.geometry()
        r, hit = S._true_scan(w)
        inside = (S._LASER_ANGLES >= cfg.min_angle) & (S._LASER_ANGLES <= cfg.max_angle)
        inside &= r <= cfg.max_length_mm / 1000
        seen_laser |= {g.owners[h][1] for h in hit[inside] if g.owners[h][0] == "landmark"}
    ids = {lm.id for lm in sc.landmarks}
    assert seen_cam == ids
    assert seen_laser == ids


# ------------------------------------------------------------------------------------ physics


def test_world_step_time_and_remainder():
    w = World("aisl_lab", dt=0.02)
    for _ in range(7):
        w.step(0.03)
    assert w.time == pytest.approx(0.2)  # 10 steps of 0.02, 0.01 carried
    w.step(0.01)
    assert w.time == pytest.approx(0.22)
    with pytest.raises(ValueError, match="duration"):
        w.step(-1.0)


@pytest.mark.parametrize("duration", [float("nan"), float("inf"), -1e-3, "1"])
def test_world_step_rejects_non_finite_or_negative_duration(duration):
    w = World("aisl_lab_no_obstacle")
    with pytest.raises(ValueError, match=r"duration must be a finite number >= 0"):
        w.step(duration)
    assert w.time == 0.0


@pytest.mark.parametrize(
    "duration",
    [np.int64(1), np.int32(1), np.uint8(1), np.float32(1.0), np.float64(1.0), np.array(1.0), 1],
    ids=lambda d: type(d).__name__,
)
def test_world_step_accepts_any_real_number(duration):
    # Before: np.int64(1), np.float32(1) and 0-d arrays were refused as "not a finite number".
    w, ref = World("aisl_lab_no_obstacle"), World("aisl_lab_no_obstacle")
    for x in (w, ref):
        x.set_body_velocity([0.1, 0.0, 0.2])
    w.step(duration)
    ref.step(1.0)
    assert w.time == ref.time == pytest.approx(1.0)  # 50 steps of 0.02 s, as a float 1.0
    np.testing.assert_array_equal(w.true_pose(), ref.true_pose())
    assert type(w.time) is float


@pytest.mark.parametrize(
    "duration",
    [True, np.bool_(True), np.float32("nan"), np.float64("inf"), np.int64(-1), 10**400, [1.0]],
    ids=lambda d: type(d).__name__ + repr(d)[:12],
)
def test_world_step_still_rejects_bools_non_finite_negative_and_huge(duration):
    w = World("aisl_lab_no_obstacle")
    with pytest.raises(ValueError, match=r"World.step: duration must be a finite number >= 0"):
        w.step(duration)
    with pytest.raises(ValueError, match="smaller chunks"):
        w.step(np.int64(int(MAX_STEP_DURATION) + 1))  # numpy ints meet the same limit
    assert w.time == 0.0


def test_world_step_too_long_says_to_step_in_chunks():
    # Before: step(1e9) ran 5e10 physics steps (a hang).
    w = World("aisl_lab_no_obstacle")
    with pytest.raises(ValueError, match="smaller chunks"):
        w.step(MAX_STEP_DURATION * 1.001)
    assert w.time == 0.0
    w.step(0.5)  # the world is still usable
    assert w.time == pytest.approx(0.5)


@pytest.mark.parametrize(
    "pose", [[math.nan, 0.0, 0.0], [1.0, math.inf, 0.0], [1.0, 0.0, -math.inf], [1.0, 2.0], "x"]
)
def test_set_true_pose_rejects_non_finite_or_malformed_pose(pose):
    w = World("aisl_lab_no_obstacle")
    before = w.true_pose()
    with pytest.raises(
        ValueError,
        match=r"World.set_true_pose: X_WR \[x, y, theta\]: must be a vector of 3 finite numbers",
    ):
        w.set_true_pose(pose)
    np.testing.assert_array_equal(w.true_pose(), before)  # nothing reached pymunk
    with pytest.raises(ValueError, match="dt"):
        World("aisl_lab", dt=0.0)


@pytest.mark.parametrize(
    "pose",
    [
        [np.int64(1), np.int64(0), np.int64(0)],
        (np.float32(1.0), 0, np.float64(0.0)),
        np.array([1, 0, 0], dtype=np.int64),
        np.array([[1.0], [0.0], [0.0]], dtype=np.float32),
        [np.array(1.0), 0.0, 0],
    ],
    ids=["np.int64", "mixed-scalars", "int-array", "float32-(3,1)", "0-d-array"],
)
def test_set_true_pose_accepts_real_numbers(pose):
    w = World("aisl_lab_no_obstacle")
    w.set_true_pose(pose)
    np.testing.assert_array_equal(w.true_pose(), [1.0, 0.0, 0.0])


@pytest.mark.parametrize(
    "pose",
    [["1", "0", "0"], [True, 0.0, 0.0], np.array([True, False, False]), [np.int64(10**18)] * 2],
    ids=["strings", "bool", "bool-array", "two"],
)
def test_set_true_pose_rejects_strings_and_bools(pose):
    # Before: ["1", "0", "0"] and [True, 0, 0] were converted silently (np.asarray(dtype=float)).
    w = World("aisl_lab_no_obstacle")
    with pytest.raises(
        ValueError,
        match=r"World.set_true_pose: X_WR \[x, y, theta\]: must be a vector of 3 finite numbers",
    ):
        w.set_true_pose(pose)
    np.testing.assert_array_equal(w.true_pose(), w.scenario.start)


def test_set_body_velocity_takes_numpy_scalars_and_rejects_bools_and_strings():
    w, ref = World("aisl_lab_no_obstacle"), World("aisl_lab_no_obstacle")
    w.set_body_velocity((np.float32(0.125), np.int64(0), np.float64(0.25)))
    ref.set_body_velocity([0.125, 0.0, 0.25])
    w.step(1.0)
    ref.step(1.0)
    np.testing.assert_allclose(w.true_pose(), ref.true_pose(), atol=1e-12)
    bads = (
        [True, 0.0, 0.0],
        ["0.1", "0", "0"],
        np.array(["1", "2", "3"]),
        (0.1, 0.0, True),  # a tuple of floats but the last (the fast path's fallback)
        (math.nan, 0.0, 0.0),
        (0.1, 0.0),
    )
    for bad in bads:
        with pytest.raises(
            ValueError, match=r"World.set_body_velocity: v_R \[vx, vy, wz\]: must be a vector of 3"
        ):
            w.set_body_velocity(bad)


@pytest.mark.parametrize(
    ("dt", "n"), [(np.float32(0.0625), 16), (np.float64(0.02), 50), (np.array(0.04), 25)]
)
def test_world_dt_accepts_numpy_scalars(dt, n):
    # (0.0625 is exact in float32: a float32 0.05 is 0.0500000007 s, so 1 s would be 19 steps)
    w = World("aisl_lab_no_obstacle", dt=dt)
    assert w.dt == float(dt) and type(w.dt) is float
    w.step(1.0)
    assert w._steps == n and w.time == pytest.approx(1.0)


@pytest.mark.parametrize("dt", [True, np.float64("nan"), "0.02", np.int64(0)])
def test_world_dt_rejects_bools_nan_strings_and_zero(dt):
    with pytest.raises(ValueError, match=r"World: dt must be in \(0, 0.1\] s"):
        World("aisl_lab_no_obstacle", dt=dt)


def test_true_pose_follows_body_velocity():
    w = World("aisl_lab_no_obstacle")
    w.set_body_velocity([0.1, 0.0, 0.0])
    w.step(5.0)
    # 0.5 m in 5 s from the start x = 0.3: the body takes the new velocity at once (without
    # the kick it lagged one physics step, 2 mm, behind the odometry)
    assert w.true_pose() == pytest.approx([0.8, 0.0, 0.0], abs=1e-4)
    w.set_body_velocity([0.0, 0.0, 0.5])
    w.step(2 * math.pi)  # half a turn at 0.5 rad/s
    # 314 steps of 0.02 s = 6.28 s: 0.5 * 6.28 = 3.14 rad (the lag cost 0.01 rad)
    assert abs(w.true_pose()[2]) == pytest.approx(3.14, abs=1e-3)
    # and it stops at once: a stop does not coast one more step
    w.set_body_velocity([0.0, 0.0, 0.0])
    before = w.true_pose()
    w.step(0.1)
    np.testing.assert_allclose(w.true_pose(), before, atol=1e-9)
    assert w.collisions == 0 and w.objects_moved() == 0


def test_walls_stop_the_robot_and_count_one_collision():
    w = World("aisl_lab_no_obstacle")
    w.set_true_pose([3.5, 0.0, 0.0])
    w.set_body_velocity([0.1, 0.0, 0.0])
    w.step(15.0)  # 1.5 m of walking into the wall at x = 4
    x = w.true_pose()[0]
    assert 4.0 - ROBOT_RADIUS - 0.02 < x < 4.0 - ROBOT_RADIUS + 0.01
    assert w.collisions == 1


def test_robot_pushes_movable_obstacle():
    w = World("aisl_lab")
    w.set_body_velocity([0.1, 0.0, 0.0])
    w.step(20.0)  # from x = 0.3 through the obstacle at x = 2.0
    assert w.collisions >= 1 and w.objects_moved() == 1
    assert w.obstacle_poses()[0, 0] > 2.05
    g = w.geometry()  # the laser sees the obstacle where it is now
    circ = [c for c, o in zip(g.circles, g.circ_owner, strict=True) if o == ("obstacle", 0)]
    assert circ[0][0] == pytest.approx(w.obstacle_poses()[0, 0])


def test_static_obstacle_blocks_and_never_moves():
    d = copy.deepcopy(BASE)
    d["obstacles"] = [{"shape": "box", "center": [1.5, 0.0], "size": [0.3, 0.6]}]
    w = World(d)
    w.set_body_velocity([0.1, 0.0, 0.0])
    w.step(20.0)
    assert w.true_pose()[0] < 1.5 - 0.15 - ROBOT_RADIUS + 0.01
    assert w.collisions == 1 and w.objects_moved() == 0


def test_movable_box_pushed_and_counted():
    d = copy.deepcopy(BASE)
    d["obstacles"] = [
        {"shape": "box", "center": [1.2, 0.0], "size": [0.2, 0.2], "movable": True, "mass": 1.5}
    ]
    w = World(d)
    w.set_body_velocity([0.1, 0.0, 0.0])
    w.step(12.0)
    assert w.objects_moved() == 1 and w.collisions >= 1
    assert w.geometry().segments.shape == (4 + 4, 2, 2)


def test_world_deterministic():
    def run():
        w = World("office", seed=3)
        w.set_body_velocity([0.1, 0.03, 0.2])
        w.step(30.0)
        return w.true_pose(), w.collisions, w.obstacle_poses()

    a, b = run(), run()
    assert np.array_equal(a[0], b[0]) and a[1] == b[1] and np.array_equal(a[2], b[2])


@pytest.mark.parametrize("name", ["aisl_lab", "aisl_lab_no_obstacle", "office"])
def test_planned_path_clears_walls_and_landmarks(name):
    # only obstacles may block the way (avoidance is for them); walls and landmarks never do
    sc = load_scenario(name)
    for p in _path_points(sc, step=0.02)[:, :2]:
        for lm in sc.landmarks:
            assert lm.shape.distance(p) > ROBOT_RADIUS + 0.05, (lm.id, p)
        for i, (a, b) in enumerate(sc.walls):
            ab = b - a
            t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0, 1)
            assert np.hypot(*(p - (a + t * ab))) > ROBOT_RADIUS + 0.05, (i, p)


def test_geometry_shared_until_a_movable_obstacle_moves():
    w = World("aisl_lab")
    g0 = w.geometry()
    w.step(0.1)  # nothing touched the obstacle: the same outlines (and derived arrays)
    assert w.geometry() is g0
    assert g0.points.shape == (2 * len(g0.segments) + len(g0.circles), 2)
    assert np.array_equal(g0.points[len(g0.segments) * 2 :], g0.circles[:, :2])
    assert np.array_equal(g0.heights, np.concatenate([g0.seg_height, g0.circ_height]))
    ids = [i if k == "landmark" else -1 for k, i in g0.owners]
    assert g0.landmark_ids.tolist() == ids
    body = w._movable[0][2]
    body.position = (body.position.x + 0.05, body.position.y)
    w.step(0.02)
    g1 = w.geometry()
    assert g1 is not g0
    moved = [j for j, o in enumerate(g1.circ_owner) if o[0] == "obstacle"][0]
    assert g1.circles[moved, 0] == pytest.approx(g0.circles[moved, 0] + 0.05, abs=1e-3)
    calls = []
    assert w.static_memo("k", lambda: calls.append(1) or 42) == 42
    assert w.static_memo("k", lambda: calls.append(1) or 43) == 42 and calls == [1]
