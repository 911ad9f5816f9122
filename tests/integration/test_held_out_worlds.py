"""The mission in worlds it was not tuned on: a larger room, and aisl_lab turned by 30°.

Every setting of the mission was chosen on aisl_lab and office. A 6 m × 6 m room with two
landmarks and a square path is bigger than either: the laser sees two walls and their corner
as one segment, and before walls were split at corners the run lost its heading updates, then
gated the walls out for good and ended 0.89 m from its goal, boxed in ("stuck"). Turned by 30°,
aisl_lab's walls are no longer along the axes, which the wall-heading update must not assume.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from nao_teach.mission import MissionConfig, run_mission
from nao_teach.naoqi.services import SimSession
from nao_teach.sim.world import load_scenario

pytestmark = pytest.mark.timeout(300)

WORLDS = Path(__file__).resolve().parents[2] / "benchmarks" / "worlds"  # held_out_worlds.py's


def _run(name: str, seed: int):
    scen = load_scenario(WORLDS / f"{name}.json")
    session = SimSession(scen, seed=seed)
    try:
        return run_mission(session, scenario=scen, config=MissionConfig(), seed=seed)
    finally:
        session.close()


def test_a_room_larger_than_the_laser_segment_keeps_its_heading():
    r = _run("sparse", 0)
    assert r.status == "goal", r.message
    assert r.metrics["goal_error_m"] <= 0.10
    assert r.metrics["nees_mean"] < 6.0  # it was 142 with the walls gated out


def test_walls_off_the_axes():
    r = _run("aisl_rot30", 1)
    assert r.status == "goal", r.message
    assert r.metrics["goal_error_m"] <= 0.10
    assert r.collisions == 0
