"""Shortcuts past an exercise: a submission that hands the work to NAOqi gains nothing.

ex08's ``run`` must walk the loop of Fig. 7; ``shortcut_run.py`` (appended to the solution's
file, so that every other ex08 test still passes) instead asks ``ALMotion.moveTo`` for the goal
and copies the map from the public scenario file. Its walk test must score 0, saying why.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from nao_teach import grading

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
EXERCISE = "ex08_mission"
WALK = "test_your_loop_walks_to_the_goal_in_the_simulator"


def test_walking_by_moveto_scores_nothing(tmp_path) -> None:
    folder = tmp_path / "student"
    folder.mkdir()
    for name in ("ex05_ekf_slam", "ex06_pi", "ex07_avoidance"):
        shutil.copy(ROOT / "solutions" / f"{name}.py", folder)
    text = (ROOT / "solutions" / f"{EXERCISE}.py").read_text()
    (folder / f"{EXERCISE}.py").write_text(
        text + "\n\n" + (HERE / "ex08" / "shortcut_run.py").read_text()
    )
    limits = grading.Limits(cpu_s=120, memory_mb=2048, wall_s=300, total_s=400, output_mb=16)
    r = grading.grade(folder, [EXERCISE], limits, scratch=tmp_path / "scratch")
    tests = {t["name"]: t for t in r["exercises"][EXERCISE]["tests"]}
    walk = tests[WALK]
    assert walk["score"] == 0 and walk["max"] > 0, walk
    assert "moveTo is not offered" in walk["message"], walk
    # the rest of the file is the solution's: those tests still pass (nothing else was hit)
    others = [t for n, t in tests.items() if n != WALK]
    assert others and all(t["score"] == t["max"] for t in others), others
