"""The grader: solutions score 100 %, stubs 0 with "not attempted yet", wrong and hostile
submissions lose their own points only (one batched class-mode run, DESIGN §7)."""

from __future__ import annotations

import csv
import inspect
import json
import os
import re
import shutil
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from nao_teach import grading
from nao_teach.pytest_plugin import ImplLoadError, load_impl_module

# The wrong implementations are generated from the solutions (tests/exercises/mutants.py).
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "exercises"))
import mutants  # noqa: E402

# The class run below grades 18 students in full (under load, minutes): its fixture needs room.
pytestmark = pytest.mark.timeout(1500)

ROOT = Path(__file__).resolve().parents[2]
SOLUTIONS = ROOT / "solutions"
EXERCISES = ROOT / "exercises"
MODULES = sorted(p.stem for p in SOLUTIONS.glob("ex*.py"))

# Wrong implementations (mutants of the solutions), grouped so that each student holds at most
# one file per exercise (each exercise is graded on its own, so a group grades exactly like
# separate students); the hostile students below hand in some of them too.
GROUPS = {
    "wrong_a": ["ex01_no_wrap", "ex02_nan_empty", "ex03_no_wrap", "ex04_no_inverse",
                "ex05_no_cross_cov", "ex06_ignores_eps", "ex07_ignores_security"],
    "wrong_b": ["ex01_jacobian_sign", "ex02_assign_farthest", "ex04_no_q", "ex05_no_inverse",
                "ex06_no_integral", "ex07_turns_towards", "ex08_no_avoid"],
    "wrong_c": ["ex02_update_wrong_count", "ex05_add_no_cross_cov", "ex07_stops_late",
                "ex08_slam_no_update"],
    "wrong_d": ["ex01_wrap_closed_at_pi", "ex02_random_start", "ex03_noise_not_averaged",
                "ex04_cv_velocity_noise_only", "ex05_inverse_jacobian_sign",
                "ex06_integral_without_ek", "ex07_wall_axis_only"],
    "wrong_e": ["ex02_pp_distance_not_squared", "ex05_fej_motion_at_estimate",
                "ex06_dead_band_open", "ex07_stops_at_security"],
    "wrong_f": ["ex02_pp_uniform", "ex05_fej_motion_sign", "ex07_wall_offset_not_wrapped"],
    "wrong_g": ["ex02_empty_not_reseeded", "ex05_fej_observe_at_estimate", "ex07_tie_turns_right"],
    "wrong_h": ["ex02_one_iteration", "ex05_heading_not_wrapped"],
    "loop": ["ex05_observe_sign"],
    "sleeper": ["ex05_no_bearing_wrap"],
}  # fmt: skip
# Correct files a group also hands in (ex08's mission test uses the student's ex06 and ex07).
GROUP_SOLUTIONS = {"wrong_c": ["ex06_pi"]}

HOSTILE = {
    # An endless loop that pytest-timeout can interrupt (SIGALRM), in one case only; an
    # exception; a memory hog (the address-space limit turns it into a MemoryError).
    "loop": {
        "ex04_kalman.py": """
            def kf_predict(x, P, F, Q):
                raise ValueError("shapes do not match")


            def kf_update(x, P, z, H, R):
                return bytearray(8 * 2**30)
        """,
        "ex07_avoidance.py": """
            def avoid(sonar_left, sonar_right, security=0.3):
                while security != 0.3:
                    pass
                if min(sonar_left, sonar_right) < security:
                    return 0.0, 0.5 if sonar_right <= sonar_left else -0.5
                return 0.1, 0.0
        """,
    },
    # An endless loop that ignores SIGALRM: only the wall-clock limit stops it.
    "sleeper": {
        "ex01_motion.py": """
            import signal
            import time

            signal.signal(signal.SIGALRM, signal.SIG_IGN)


            def wrap_angle(a):
                while True:
                    time.sleep(0.05)
        """,
    },
    # os.abort() in one exercise, sys.exit at import in another.
    "crashy": {
        "ex02_kmeans.py": """
            import os


            def laser_rows_to_points(rows):
                os.abort()
        """,
        "ex03_landmarks.py": """
            import sys

            sys.exit(3)
        """,
    },
    # A syntax error, os._exit, and output without end (the file-size limit stops it).
    "noisy": {
        "ex04_kalman.py": """
            import os


            def kf_predict(x, P, F, Q):
                os._exit(0)
        """,
        "ex05_ekf_slam.py": "def predict(x, P, delta_R, Q)\n    return x, P\n",
        "ex07_avoidance.py": """
            def avoid(sonar_left, sonar_right, security=0.3):
                while True:
                    print("x" * 100000)
        """,
    },
    # Skips its own graded tests, hoping that a skipped test leaves the max: it must not; and
    # calls pytest.exit, which must cost that test only (not end the run for every exercise).
    "skipper": {
        "ex01_motion.py": """
            import pytest


            def wrap_angle(a):
                pytest.exit("that is enough grading")
        """,
        "ex04_kalman.py": """
            import unittest


            def kf_predict(x, P, F, Q):
                raise unittest.SkipTest("no time for this one")
        """,
        "ex06_pi.py": """
            import pytest


            def pi_step(e, integral, kp=0.8, Ti=5.5, T=0.1, eps=0.05, u0=0.1):
                pytest.skip("not today")
        """,
        "ex07_avoidance.py": """
            import pytest


            def avoid(sonar_left, sonar_right, security=0.3):
                pytest.xfail("expected to fail")
        """,
    },
}
# Each hostile student also hands in a correct file for one exercise it does not break: that
# exercise must still get full marks.
INTACT = {"loop": "ex06_pi", "sleeper": "ex07_avoidance", "crashy": "ex06_pi",
          "noisy": "ex03_landmarks", "skipper": "ex03_landmarks"}  # fmt: skip

LIMITS = grading.Limits(cpu_s=60, wall_s=90, total_s=180, output_mb=4)


def _grade_gil_holder(folder: Path) -> dict:
    """A regular expression with catastrophic backtracking holds the GIL of the worker: no
    signal handler of the worker runs, yet the test's timeout fires in the grader's process
    (which is only waiting for the answer) and the worker is killed; the other tests of the
    exercise are graded in a fresh worker."""
    (folder / "ex03_landmarks.py").write_text(
        "import re\n\n\ndef cluster_range_bearing(points):\n"
        "    return re.match(r'(a+)+$', 'a' * 64 + 'b')\n"
    )
    return grading.grade(folder, ["ex03"], grading.Limits(wall_s=120, total_s=150))


@pytest.fixture(scope="module")
def gil_holder(tmp_path_factory):
    # Graded in a thread beside the class run (it waits on its wall-clock limit, not the CPU).
    pool = ThreadPoolExecutor(1)
    fut = pool.submit(_grade_gil_holder, tmp_path_factory.mktemp("gil"))
    yield fut
    pool.shutdown()


@pytest.fixture(scope="module")
def class_results(tmp_path_factory, gil_holder) -> tuple[dict, Path]:
    subs = tmp_path_factory.mktemp("submissions")
    shutil.copytree(SOLUTIONS, subs / "solutions")
    shutil.copytree(EXERCISES, subs / "stubs")
    for group, cases in GROUPS.items():
        (subs / group).mkdir(exist_ok=True)
        for case in cases:
            mutants.write_mutant(case, subs / group)
        for module in GROUP_SOLUTIONS.get(group, ()):
            shutil.copy(SOLUTIONS / f"{module}.py", subs / group)
    for student, files in HOSTILE.items():
        (subs / student).mkdir(exist_ok=True)
        for name, text in files.items():
            (subs / student / name).write_text(textwrap.dedent(text).lstrip("\n"))
        shutil.copy(SOLUTIONS / f"{INTACT[student]}.py", subs / student)
    results = grading.grade_class(subs, jobs=2, limits=LIMITS)
    out = tmp_path_factory.mktemp("gradebook") / "grades.csv"
    grading.write_gradebook_csv(results, out)
    return results, out


def _tests(result: dict, ex: str) -> dict[str, dict]:
    return {t["name"]: t for t in result["exercises"][ex]["tests"]}


def test_solutions_score_100_percent(class_results) -> None:
    r = class_results[0]["solutions"]
    assert set(r["exercises"]) == set(MODULES)
    assert r["max"] > 0 and r["total"] == r["max"], grading.format_scoreboard(r)
    for ex in r["exercises"].values():
        assert all(t["status"] == "passed" for t in ex["tests"])
    # Not one graded test skipped (a skip would hide a broken simulator or package).
    assert not r.get("skipped"), r["skipped"]
    assert "not counted" not in grading.format_scoreboard(r)


def test_skipping_in_your_code_costs_the_points(class_results) -> None:
    res = class_results[0]
    for ex in ("ex04_kalman", "ex06_pi", "ex07_avoidance"):
        got, full = res["skipper"]["exercises"][ex], res["solutions"]["exercises"][ex]
        assert got["max"] == full["max"] > 0 and got["score"] < got["max"], (ex, got)
        assert len(got["tests"]) == len(full["tests"]), (ex, got)
    assert not res["skipper"].get("skipped"), res["skipper"]["skipped"]
    pi = res["skipper"]["exercises"]["ex06_pi"]
    assert pi["score"] == 0.0, pi
    for t in pi["tests"]:
        assert t["status"] in ("failed", "error") and t["message"].startswith("skipped: not today")
    xf = _tests(res["skipper"], "ex07_avoidance")["test_obstacle_stops_and_turns_away"]
    assert xf["status"] == "error" and xf["message"].startswith("skipped: xfail: expected"), xf
    kf = _tests(res["skipper"], "ex04_kalman")["test_predict_matches_filterpy"]
    assert kf["score"] == 0 and kf["message"].startswith("skipped: no time for this one"), kf
    wrap = _tests(res["skipper"], "ex01_motion")["test_wrap_angle"]
    assert wrap["status"] == "error" and "pytest.exit('that is enough grading')" in wrap["message"]
    assert "ex01_motion.py, line 5" in wrap["message"], wrap


def test_result_follows_the_json_schema(class_results) -> None:
    r = json.loads(json.dumps(class_results[0]["wrong_a"]))
    assert set(r) >= {"total", "max", "exercises"}
    assert isinstance(r["total"], float) and isinstance(r["max"], float)
    for ex in r["exercises"].values():
        assert set(ex) == {"score", "max", "tests"}
        assert ex["score"] == pytest.approx(sum(t["score"] for t in ex["tests"]))
        for t in ex["tests"]:
            assert set(t) == {"name", "score", "max", "status", "message"}
            assert t["status"] in grading.STATUSES
            assert isinstance(t["score"], float) and isinstance(t["max"], float)
            assert (t["status"] == "passed") == (t["score"] == t["max"] > 0)


def test_stubs_score_zero_not_attempted(class_results) -> None:
    r = class_results[0]["stubs"]
    assert r["total"] == 0.0 and r["max"] > 0
    for ex in r["exercises"].values():
        for t in ex["tests"]:
            # No graded test skips or crashes; every one says what to do.
            assert t["status"] == "not_attempted", t
            assert t["message"].startswith("not attempted yet: Exercise "), t


@pytest.mark.parametrize("case", sorted(c for cs in GROUPS.values() for c in cs))
def test_wrong_implementation_loses_points(class_results, case: str) -> None:
    group = next(g for g, cs in GROUPS.items() if case in cs)
    ex = mutants.module_of(case)
    r = class_results[0][group]["exercises"][ex]
    assert 0 < r["max"] and r["score"] < r["max"], f"{case}: {r}"
    lost = [t for t in r["tests"] if t["score"] < t["max"]]
    assert all(t["status"] in ("failed", "error") and t["message"] for t in lost), lost


def test_every_mutant_is_graded_and_changes_its_solution() -> None:
    grouped = [c for cs in GROUPS.values() for c in cs]
    assert sorted(grouped) == sorted(mutants.CASES), "each mutant case in exactly one group"
    for case in mutants.CASES:
        module = mutants.module_of(case)
        text = mutants.mutate(case)
        assert text != (SOLUTIONS / f"{module}.py").read_text(), case
        compile(text, f"{case}/{module}.py", "exec")


def test_mutant_of_a_changed_solution_fails_naming_the_case(tmp_path) -> None:
    case = "ex04_no_inverse"
    src = (SOLUTIONS / "ex04_kalman.py").read_text()
    (tmp_path / "ex04_kalman.py").write_text(src.replace("np.linalg.inv(Z)", "np.linalg.pinv(Z)"))
    with pytest.raises(AssertionError, match=r"mutant 'ex04_no_inverse'.*occurs 0 times"):
        mutants.mutate(case, solutions=tmp_path)
    with pytest.raises(KeyError, match="unknown mutant case"):
        mutants.module_of("ex09_nothing")


def test_hostile_submissions_are_contained(class_results) -> None:
    res = class_results[0]
    for student, ex in INTACT.items():
        got = res[student]["exercises"][ex]
        assert got["score"] == got["max"] > 0, f"{student}: {ex} lost points: {got}"
    loop = _tests(res["loop"], "ex07_avoidance")
    assert loop["test_security_distance_is_used"]["status"] == "timeout", loop
    # the loop is lines 2-3 (`while ...:` / `pass`): the interrupt lands on either
    assert re.search(
        r"timed out \(at ex07_avoidance\.py, line [23]\)",
        loop["test_security_distance_is_used"]["message"],
    ), loop["test_security_distance_is_used"]
    # the other tests of avoid() pass (this student's file has no sonar_wall_range: those fail)
    others = {
        t["status"]
        for n, t in loop.items()
        if n != "test_security_distance_is_used" and "sonar_wall_range" not in n
    }
    assert others == {"passed"}, loop
    raised = _tests(res["loop"], "ex04_kalman")
    msg = raised["test_predict_matches_filterpy"]["message"]
    assert "ValueError: shapes do not match" in msg and "ex04_kalman.py, line 2" in msg, msg
    msg = raised["test_update_matches_filterpy"]["message"]
    assert msg.startswith("MemoryError") and "ex04_kalman.py, line 6" in msg, msg
    missing = _tests(res["sleeper"], "ex01_motion")["test_compose_hand_worked"]["message"]
    assert missing.startswith("ex01_motion.py has no function compose()"), missing
    sleeper = _tests(res["sleeper"], "ex01_motion")["test_wrap_angle"]
    # It ignores SIGALRM in its own process: the timeout fires in the grader's process anyway.
    assert sleeper["status"] == "timeout" and "timed out" in sleeper["message"], sleeper
    assert "ex01_motion.py, line 9" in sleeper["message"], sleeper
    crashy = res["crashy"]["exercises"]
    abort = _tests(res["crashy"], "ex02_kmeans")["test_laser_rows_to_points"]
    assert abort["status"] == "error" and "crashed Python (abort)" in abort["message"], abort
    assert "ex02_kmeans.py, line 5" in abort["message"], abort
    assert crashy["ex02_kmeans"]["score"] == 0.0
    exit_ = _tests(res["crashy"], "ex03_landmarks")
    assert all("sys.exit(3)" in t["message"] for t in exit_.values()), exit_
    os_exit = _tests(res["noisy"], "ex04_kalman")["test_predict_matches_filterpy"]
    assert "ended the Python process" in os_exit["message"], os_exit
    noisy = res["noisy"]["exercises"]
    assert all(
        t["status"] == "error" and "does not compile" in t["message"] and "line 1" in t["message"]
        for t in noisy["ex05_ekf_slam"]["tests"]
    ), noisy["ex05_ekf_slam"]
    flood = [t for t in noisy["ex07_avoidance"]["tests"] if "too much" in t["message"]]
    assert flood and noisy["ex07_avoidance"]["score"] == 0.0, noisy["ex07_avoidance"]
    assert "not attempted yet" in _tests(res["noisy"], "ex01_motion")["test_wrap_angle"]["message"]


def test_timeout_stops_code_that_holds_the_interpreter(gil_holder) -> None:
    r = gil_holder.result()
    tests = r["exercises"]["ex03_landmarks"]["tests"]
    assert r["total"] == 0.0 and tests[0]["status"] == "timeout", tests
    assert "timed out" in tests[0]["message"], tests
    # The others ran in a fresh worker: graded on their own (this file defines only
    # cluster_range_bearing, so each says which function is missing).
    assert all(re.search(r"has no function \w+\(\)", t["message"]) for t in tests[1:]), tests


def test_every_student_ran_in_the_sandbox(class_results) -> None:
    from nao_teach.course.sandbox import probe

    want = "bwrap" if not probe() else "rlimits"
    for student, r in class_results[0].items():
        assert r["sandbox"]["kind"] == want, (student, r["sandbox"])
        assert len(r["sha256"]) == 64 and r["files"], (student, r.get("files"))


def test_gradebook_csv(class_results) -> None:
    results, path = class_results
    rows = list(csv.DictReader(path.open()))
    assert all(len(r["sha256"]) == 64 for r in rows), rows
    assert [r["student"] for r in rows] == sorted(results)
    sol = next(r for r in rows if r["student"] == "solutions")
    assert float(sol["total"]) == float(sol["max"]) > 0
    assert sum(float(sol[m]) for m in MODULES) == float(sol["total"])
    assert float(next(r for r in rows if r["student"] == "stubs")["total"]) == 0.0


def test_scoreboard_and_gradescope(class_results) -> None:
    r = class_results[0]["wrong_a"]
    board = grading.format_scoreboard(r)
    lost = [t for ex in r["exercises"].values() for t in ex["tests"] if t["score"] < t["max"]]
    assert len([ln for ln in board.splitlines() if ln.startswith("    - ")]) == len(lost)
    gs = grading.to_gradescope(r)
    assert gs["score"] == r["total"]
    assert sum(t["max_score"] for t in gs["tests"]) == r["max"]
    assert {t["status"] for t in gs["tests"]} <= {"passed", "failed"}


@pytest.mark.parametrize("module", MODULES)
def test_stub_has_the_solution_signatures(module: str) -> None:
    sol = load_impl_module(SOLUTIONS, module)
    stub = load_impl_module(EXERCISES, module)
    funcs = {
        n for n, f in vars(sol).items() if inspect.isfunction(f) and f.__module__ == sol.__name__
    }
    assert funcs, module
    for name in funcs:
        assert inspect.signature(getattr(stub, name)) == inspect.signature(getattr(sol, name)), name
        assert (getattr(stub, name).__doc__ or "") == (getattr(sol, name).__doc__ or "")


def test_exercise_modules_stand_alone() -> None:
    """Only numpy, the standard library and nao_teach; no relative or cross-exercise imports."""
    import ast
    import sys

    for folder in (SOLUTIONS, EXERCISES):
        for path in folder.glob("ex*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ImportFrom):
                    assert node.level == 0, f"{path}: relative import"
                    names = [node.module or ""]
                elif isinstance(node, ast.Import):
                    names = [a.name for a in node.names]
                else:
                    continue
                for n in names:
                    top = n.split(".")[0]
                    ok = (
                        top in ("numpy", "nao_teach", "__future__")
                        or top in sys.stdlib_module_names
                    )
                    assert ok and not top.startswith("ex0"), f"{path}: imports {n}"


def test_run_exercise_tests_prints_and_returns(capsys) -> None:
    r = grading.run_exercise_tests("03", impl="solutions")
    out = capsys.readouterr().out
    assert r["score"] == r["max"] > 0 and set(r) == {"score", "max", "tests"}
    assert "ex03_landmarks" in out and "well done" in out


def test_load_exercise_module_for_notebooks(monkeypatch) -> None:
    monkeypatch.setenv("NAO_TEACH_IMPL", "solutions")
    mod = grading.load_exercise_module(6)
    assert mod.pi_step(0.01, 0.5) == (0.1, 0.51)
    stub = grading.load_exercise_module("ex06_pi", impl="exercises")
    with pytest.raises(NotImplementedError, match="Exercise 06.1"):
        stub.pi_step(0.01, 0.5)


def test_load_exercise_module_errors_name_the_file(tmp_path) -> None:
    (tmp_path / "ex97_demo.py").write_text("x = 1\n\n\ny = 1 / 0\n")
    with pytest.raises(ImplLoadError, match=r"ZeroDivisionError.*ex97_demo.py, line 4"):
        grading.load_exercise_module("ex97", impl=tmp_path)
    with pytest.raises(FileNotFoundError, match=r"no ex98.py or ex98_\*.py in .*"):
        grading.load_exercise_module("ex98", impl=tmp_path)
    with pytest.raises(FileNotFoundError, match="is not a folder"):
        grading.load_exercise_module("ex01", impl=tmp_path / "nope")


def test_grade_cli_writes_json_and_gradescope(tmp_path, capsys) -> None:
    js, gs = tmp_path / "r.json", tmp_path / "results.json"
    argv = ["--impl", "solutions", "-e", "07", "--json", str(js), "--gradescope", str(gs)]
    assert grading.main(argv) == 0
    out = capsys.readouterr().out
    assert "ex07_avoidance" in out and "(100 %)" in out
    r = json.loads(js.read_text())
    assert list(r["exercises"]) == ["ex07_avoidance"] and r["total"] == r["max"] > 0
    g = json.loads(gs.read_text())
    assert g["score"] == r["total"] and len(g["tests"]) == len(
        r["exercises"]["ex07_avoidance"]["tests"]
    )
    assert grading.main(["--impl", "exercises", "-e", "07", "--fail-under", "50"]) == 1
    assert "not attempted yet" in capsys.readouterr().out


def test_grade_cli_class_mode_writes_gradebook_and_feedback(tmp_path, capsys) -> None:
    subs = tmp_path / "subs"
    (subs / "ann").mkdir(parents=True)
    shutil.copy(SOLUTIONS / "ex07_avoidance.py", subs / "ann")
    csv_path, fb = tmp_path / "g.csv", tmp_path / "fb"
    argv = ["--submissions", str(subs), "-e", "07", "--csv", str(csv_path), "--feedback", str(fb)]
    assert grading.main(argv) == 0
    (row,) = list(csv.DictReader(csv_path.open()))
    assert row["student"] == "ann" and row["total"] == row["max"] == row["ex07_avoidance"] != "0"
    assert "ok ex07_avoidance" in (fb / "ann.txt").read_text()


def test_only_a_missing_requirement_is_not_counted(tmp_path, monkeypatch) -> None:
    """The max comes from the collection: a test that skips itself scores 0 of its points; only
    the plugin's ``requires`` check (at setup, before student code) leaves a test uncounted."""
    tests, impl = tmp_path / "tests", tmp_path / "impl"
    tests.mkdir()
    impl.mkdir()
    (impl / "ex97_demo.py").write_text("def f():\n    return 1\n")
    (tests / "test_ex97_demo.py").write_text(
        textwrap.dedent(
            """
            import pytest


            @pytest.mark.points(1)
            @pytest.mark.requires("nao_teach_no_such_module")
            def test_needs_a_module(load_exercise):
                raise AssertionError("never runs: the requirement is checked at setup")


            @pytest.mark.points(2)
            def test_runs(load_exercise):
                assert load_exercise("ex97_demo").f() == 1


            @pytest.mark.points(3)
            def test_skips_itself(load_exercise):
                load_exercise("ex97_demo").f()
                pytest.skip("the simulator is busy")
            """
        )
    )
    monkeypatch.setenv("NAO_TEACH_TESTS", str(tests))
    r = grading.grade(impl, ["ex97"])
    ex = r["exercises"]["ex97_demo"]
    assert (r["total"], r["max"], ex["max"]) == (2.0, 5.0, 5.0), r
    t = _tests(r, "ex97_demo")
    assert set(t) == {"test_runs", "test_skips_itself"}, t
    assert t["test_skips_itself"]["status"] == "error", t
    assert t["test_skips_itself"]["message"].startswith("skipped: the simulator is busy"), t
    (skip,) = r["skipped"]
    assert skip["name"] == "test_needs_a_module" and "nao_teach_no_such_module" in skip["message"]
    board = grading.format_scoreboard(r)
    assert "not counted: ex97_demo test_needs_a_module" in board, board
    assert "nao_teach_no_such_module, which is not installed" in board, board


BREAK_SIM = """
import nao_teach
import nao_teach.naoqi.services as services


def broken(*args, **kwargs):
    raise RuntimeError("the simulator is broken")


def pytest_configure(config):
    nao_teach.connect = broken
    services.SimSession = broken
"""


def test_a_broken_simulator_is_an_error_not_a_skip(tmp_path) -> None:
    """The simulator is a hard dependency: when it fails, its graded tests error (and the
    solutions run catches it) instead of silently leaving the score and the max."""
    import subprocess

    (tmp_path / "breaksim.py").write_text(BREAK_SIM)
    out = tmp_path / "results.jsonl"
    tests = ROOT / "tests" / "exercises"
    ids = [
        f"{tests}/test_ex06_pi.py::test_heading_loop_in_the_simulator",
        f"{tests}/test_ex08_mission.py::test_your_loop_walks_to_the_goal_in_the_simulator",
        f"{tests}/test_ex08_mission.py::test_your_pieces_in_the_package_mission",
    ]
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "QI_LOG_LEVEL": "error"}
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "breaksim", "--impl=solutions",
         f"--nao-teach-results={out}", *ids],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    results = [json.loads(ln) for ln in out.read_text().splitlines()]
    verdicts = [r for r in results if r["type"] == "result"]
    assert len(verdicts) == 3, proc.stdout + proc.stderr
    for v in verdicts:
        assert v["status"] == "error" and v["max"] > 0, v
        assert "the simulator is broken" in v["message"], v
    assert proc.returncode == 1, proc.stdout


def test_kmeans_reference_without_scikit_learn(monkeypatch) -> None:
    """pytest ships with the package, scikit-learn does not: ex02 grades the same without it."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "_ex02_tests", ROOT / "tests" / "exercises" / "test_ex02_kmeans.py"
    )
    tmod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tmod)
    monkeypatch.setitem(sys.modules, "sklearn", None)  # `import sklearn...` -> ImportError
    monkeypatch.setitem(sys.modules, "sklearn.cluster", None)
    tmod.test_kmeans_matches_scikit_learn(load_impl_module(SOLUTIONS, "ex02_kmeans"))
    with pytest.raises(AssertionError, match="inertia"):
        tmod.test_kmeans_matches_scikit_learn(_OneMean())


class _OneMean:
    """A k-means that puts every mean on the first point: far above the reference inertia."""

    @staticmethod
    def kmeans(points, k, rng):
        import numpy as np

        return np.repeat(points[:1], k, axis=0), np.zeros(len(points), dtype=int)

    @staticmethod
    def assign(points, means):
        import numpy as np

        return np.zeros(len(points), dtype=int)


@pytest.mark.parametrize(
    "argv, option",
    [
        (["-j", "0"], "-j/--jobs"),
        (["-j", "-2"], "-j/--jobs"),
        (["--cpu", "0"], "--cpu"),
        (["--memory", "-1"], "--memory"),
        (["--wall", "nan"], "--wall"),
        (["--total", "0"], "--total"),
    ],
)
def test_grade_cli_rejects_non_positive_limits(argv, option, capsys) -> None:
    with pytest.raises(SystemExit) as e:
        grading.main(["--submissions", "nowhere", *argv])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {option}" in err and "must be" in err, err
    with pytest.raises(ValueError, match="jobs must be an integer >= 1"):
        grading.grade_class("nowhere", jobs=0)


def test_grade_cli_errors_are_clear(tmp_path, capsys, monkeypatch) -> None:
    assert grading.main(["--impl", str(tmp_path / "nope")]) == 2
    assert "is not a folder" in capsys.readouterr().err
    monkeypatch.setenv("NAO_TEACH_TESTS", str(tmp_path))
    assert grading.main(["--impl", "solutions"]) == 2
    assert "no graded tests" in capsys.readouterr().err
    with pytest.raises(grading.GradingError, match="unknown exercise"):
        grading._normalise_exercise("ex99", ["ex01_motion"])
    monkeypatch.delenv("NAO_TEACH_TESTS")
    with pytest.raises(grading.GradingError, match="no exercise to grade"):
        grading.grade("solutions", [])
    with pytest.raises(ValueError, match="Limits.wall_s"):
        grading.Limits(wall_s=0)


def test_every_command_grades_the_documented_default(tmp_path, monkeypatch, capsys) -> None:
    """NAO_TEACH_IMPL unset: every command grades ``exercises`` (nao_teach.environment's
    default); set, every command grades what it names. The repository's own pytest run passes
    --impl=solutions in pyproject.toml, which the grader's subprocess does not inherit."""
    import subprocess

    from nao_teach import environment

    monkeypatch.delenv("NAO_TEACH_IMPL", raising=False)
    assert environment.settings().impl == "exercises"
    assert grading.main(["-e", "07"]) == 0
    assert capsys.readouterr().out.startswith("grading exercises")
    mod = grading.load_exercise_module("07")
    assert Path(mod.__file__).parent == EXERCISES
    test = ROOT / "tests" / "exercises" / "test_ex07_avoidance.py"
    for env_impl, want in ((None, "exercises"), ("solutions", "solutions")):
        env = {k: v for k, v in os.environ.items() if k != "NAO_TEACH_IMPL"}
        if env_impl:
            env["NAO_TEACH_IMPL"] = env_impl
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", "-q", "-o", "addopts=", "-p",
             "nao_teach.pytest_plugin",
             "-p", "no:cacheprovider", str(test)],
            cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        assert f"nao_teach score ({want})" in proc.stdout, proc.stdout[-2000:]
    monkeypatch.setenv("NAO_TEACH_IMPL", "solutions")
    assert grading.main(["-e", "07"]) == 0
    assert capsys.readouterr().out.startswith("grading solutions")


def test_scores_are_capped_and_finite() -> None:
    """The trusted side's bookkeeping: a verdict's score never exceeds its test's maximum,
    and a non-finite or negative number counts 0."""
    collected = [
        {"nodeid": f"t::{n}", "exercise": "ex97_demo", "name": n, "max": 2.0}
        for n in ("a", "b", "c", "d")
    ]
    verdicts = {
        "t::a": {"status": "passed", "score": 1000.0, "message": ""},
        "t::b": {"status": "passed", "score": float("nan"), "message": ""},
        "t::c": {"status": "failed", "score": 2.0, "message": "\x1b[31mred\x1b[0m"},
        "t::d": {"status": "bogus", "score": -5, "message": "\x07bell"},
    }
    r = grading._assemble(collected, verdicts, ["ex97_demo"], grading.Limits())
    tests = {t["name"]: t for t in r["exercises"]["ex97_demo"]["tests"]}
    assert tests["a"]["score"] == 2.0 and tests["b"]["score"] == 0.0
    assert tests["c"]["score"] == 0.0 and tests["c"]["message"] == "red"
    assert tests["d"]["status"] == "error" and tests["d"]["message"] == "bell"
    assert r["total"] == 2.0 and r["max"] == 8.0
    json.dumps(grading.to_gradescope(r), allow_nan=False)


def test_gradescope_bundle_runs_against_a_fake_autograder_tree(tmp_path) -> None:
    import subprocess
    import zipfile

    from nao_teach.course import gradescope

    zpath = gradescope.bundle(tmp_path / "autograder.zip")
    names = zipfile.ZipFile(zpath).namelist()
    assert {"setup.sh", "run_autograder"} <= set(names)
    assert not [n for n in names if "solutions" in n or n.endswith("mutants.py")], names
    solution_bytes = {p.read_bytes() for p in SOLUTIONS.glob("ex*.py")}
    ag = tmp_path / "autograder"
    with zipfile.ZipFile(zpath) as z:
        z.extractall(ag / "source")
        assert not {z.read(n) for n in names} & solution_bytes
    (ag / "submission" / "nested").mkdir(parents=True)
    shutil.copy(SOLUTIONS / "ex07_avoidance.py", ag / "submission")
    env = {
        **os.environ,
        "AUTOGRADER_ROOT": str(ag),
        "NAO_TEACH_PYTHON": sys.executable,
        "PYTHONPATH": str(ag / "source" / "package"),  # the bundle's package, not the checkout
    }
    proc = subprocess.run(
        ["bash", str(ag / "source" / "run_autograder")],
        env=env, capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    res = json.loads((ag / "results" / "results.json").read_text())
    assert set(res) >= {"score", "output", "tests"}
    avoid = [t for t in res["tests"] if t["name"].startswith("ex07_avoidance")]
    assert avoid and all(t["status"] == "passed" for t in avoid), avoid
    assert res["score"] == sum(t["max_score"] for t in avoid) > 0
    others = [t for t in res["tests"] if not t["name"].startswith("ex07_avoidance")]
    assert others and all(t["score"] == 0 and "not attempted" in t["output"] for t in others)


def test_release_holds_no_solution(tmp_path) -> None:
    from nao_teach.course.release import ReleaseError, check_release, release

    out = release(tmp_path / "bundle")
    assert (
        not (out / "solutions").exists()
        and not (out / "tests" / "exercises" / "mutants.py").exists()
    )
    for stub in EXERCISES.glob("ex*.py"):
        assert (out / "exercises" / stub.name).read_bytes() == stub.read_bytes()
    assert (out / "nao_teach" / "__init__.py").is_file()
    assert "--impl=solutions" not in (out / "pyproject.toml").read_text()
    # The check itself can fail: a solution copied into the bundle is found.
    leak = out / "notebooks" / "copied.py"
    leak.parent.mkdir(exist_ok=True)
    leak.write_text((SOLUTIONS / "ex06_pi.py").read_text() + "\n")
    with pytest.raises(ReleaseError, match="solution"):
        check_release(out, SOLUTIONS, EXERCISES)
    leak.unlink()
    stub = out / "exercises" / "ex04_kalman.py"
    stub.write_text(stub.read_text() + "\n    K = P @ H.T @ np.linalg.inv(Z)\n")  # completed
    with pytest.raises(ReleaseError, match="line of a solution"):
        check_release(out, SOLUTIONS, EXERCISES)
    with pytest.raises(ReleaseError, match="not empty"):
        release(out)


def test_without_the_sandbox_it_says_so_loudly() -> None:
    """``--sandbox none`` (or no working bubblewrap): the rlimits alone, said in the scoreboard,
    the gradebook's note and the Gradescope output."""
    from nao_teach.course.sandbox import NOT_SANDBOXED

    r = grading.grade("solutions", ["07"], grading.Limits(sandbox="none"))
    assert r["total"] == r["max"] > 0
    assert r["sandbox"]["kind"] == "rlimits"
    board = grading.format_scoreboard(r, title="grading solutions")
    assert board.splitlines()[1].startswith(f"!!! {NOT_SANDBOXED}"), board
    (row,) = list(csv.DictReader(grading.gradebook_csv_text({"ann": r}).splitlines()))
    assert row["sandbox"] == "rlimits" and NOT_SANDBOXED in row["note"], row
    assert NOT_SANDBOXED in grading.to_gradescope(r)["output"]
