"""The mission in worlds it was not tuned on: a larger room, and aisl_lab turned by 30°.

Every setting of the mission was chosen on aisl_lab and office. A 6 m × 6 m room with two
landmarks and a square path is bigger than either: the laser sees two walls and their corner
as one segment, and before walls were split at corners the run lost its heading updates, then
gated the walls out for good and ended 0.89 m from its goal, boxed in ("stuck"). Turned by 30°,
aisl_lab's walls are no longer along the axes, which the wall-heading update must not assume.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from nao_teach.mission import MissionConfig, run_mission
from nao_teach.naoqi.services import SimSession
from nao_teach.sim.world import load_scenario

pytestmark = pytest.mark.timeout(300)

SCENARIOS = Path(__file__).resolve().parents[2] / "nao_teach" / "sim" / "scenarios"


def _rect(x0, y0, x1, y1):
    return [[[x0, y0], [x1, y0]], [[x1, y0], [x1, y1]], [[x1, y1], [x0, y1]], [[x0, y1], [x0, y0]]]


SPARSE = {
    "name": "sparse_room",
    "description": "6 m x 6 m, two landmarks, a square path",
    "walls": _rect(0, 0, 6, 6),
    "landmarks": [
        {"id": 1, "shape": "circle", "center": [2.0, 1.6], "radius": 0.06},
        {"id": 2, "shape": "circle", "center": [4.4, 4.0], "radius": 0.06},
    ],
    "obstacles": [],
    "robot": {"start": [1.0, 1.0, 0.0]},
    "goal": [1.0, 5.0, math.pi],
    "waypoints": [[5.0, 1.0], [5.0, 5.0], [1.0, 5.0]],
}


def _rotated_aisl(deg: float) -> dict:
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)

    def rot(p):
        return [c * p[0] - s * p[1], s * p[0] + c * p[1]]

    base = json.loads((SCENARIOS / "aisl_lab.json").read_text())
    return {
        "name": f"aisl_lab_rot{deg:g}",
        "description": f"aisl_lab turned by {deg:g} degrees",
        "walls": [[rot(p), rot(q)] for p, q in base["walls"]],
        "landmarks": [dict(lm, center=rot(lm["center"])) for lm in base["landmarks"]],
        "obstacles": [dict(ob, center=rot(ob["center"])) for ob in base["obstacles"]],
        "robot": {"start": [*rot(base["robot"]["start"][:2]), base["robot"]["start"][2] + a]},
        "goal": [*rot(base["goal"][:2]), base["goal"][2] + a],
        "waypoints": [rot(p) for p in base["waypoints"]],
    }


def _run(doc: dict, seed: int):
    scen = load_scenario(doc)
    session = SimSession(scen, seed=seed)
    try:
        return run_mission(session, scenario=scen, config=MissionConfig(), seed=seed)
    finally:
        session.close()


def test_a_room_larger_than_the_laser_segment_keeps_its_heading():
    r = _run(SPARSE, 0)
    assert r.status == "goal", r.message
    assert r.metrics["goal_error_m"] <= 0.10
    assert r.metrics["nees_mean"] < 6.0  # it was 142 with the walls gated out


def test_walls_off_the_axes():
    r = _run(_rotated_aisl(30.0), 1)
    assert r.status == "goal", r.message
    assert r.metrics["goal_error_m"] <= 0.10
    assert r.collisions == 0
