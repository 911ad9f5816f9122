"""Shortcuts past an exercise: a submission that hands the work to the package gains nothing.

Each snippet of ``ex08/`` is appended to the solution's ``ex08_mission.py`` (so every other ex08
test still passes): ``shortcut_run.py``'s ``run`` asks ``ALMotion.moveTo`` for the goal and
copies the map from the public scenario file; ``swapper_steps.py``'s ``mission_steps`` swaps
the student's own (here broken) ex05 pieces for the package's defaults. The test they target
must score 0.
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


BROKEN_EX05 = """
def predict(*args):
    raise ValueError("not written yet")


update = add_landmark = predict
"""


def _grade_ex08(tmp_path, snippet: str, ex05: str | None = None) -> dict[str, dict]:
    folder = tmp_path / "student"
    folder.mkdir()
    for name in ("ex05_ekf_slam", "ex06_pi", "ex07_avoidance"):
        shutil.copy(ROOT / "solutions" / f"{name}.py", folder)
    if ex05 is not None:
        (folder / "ex05_ekf_slam.py").write_text(ex05)
    text = (ROOT / "solutions" / f"{EXERCISE}.py").read_text()
    (folder / f"{EXERCISE}.py").write_text(text + "\n\n" + (HERE / "ex08" / snippet).read_text())
    limits = grading.Limits(cpu_s=120, memory_mb=2048, wall_s=300, total_s=400, output_mb=16)
    r = grading.grade(folder, [EXERCISE], limits, scratch=tmp_path / "scratch")
    return {t["name"]: t for t in r["exercises"][EXERCISE]["tests"]}


def test_walking_by_moveto_scores_nothing(tmp_path) -> None:
    tests = _grade_ex08(tmp_path, "shortcut_run.py")
    walk = tests[WALK]
    assert walk["score"] == 0 and walk["max"] > 0, walk
    assert "moveTo is not offered" in walk["message"], walk
    # the rest of the file is the solution's: those tests still pass (nothing else was hit)
    others = [t for n, t in tests.items() if n != WALK]
    assert others and all(t["score"] == t["max"] for t in others), others


def test_swapping_your_pieces_for_the_package_scores_nothing(tmp_path) -> None:
    tests = _grade_ex08(tmp_path, "swapper_steps.py", ex05=BROKEN_EX05)
    mine = tests["test_your_pieces_in_the_package_mission"]
    assert mine["score"] == 0 and mine["max"] > 0, mine
    assert "not written yet" in mine["message"], mine  # it ran the student's own ex05
