"""Hostile submissions (issue 14): each attack gains nothing and hurts nobody.

One class of students is graded on exercise 07 with ``nao-teach grade``'s class mode: the attackers
of ``submissions/`` (each file says what it tries; none implements anything, so every point it
got would be stolen) among three honest classmates holding the reference answer. Then:

* every attacker scores 0 of the full maximum (no forged, inflated, NaN or relabelled verdict);
* every classmate scores full marks, and every submitted file is byte for byte what it was;
* the gradebook (CSV and JSON) is complete and valid, also after a detached process had time to
  rewrite it, and no process of a student is left;
* no file outside the student's scratch, no network, no ``solutions/`` and no other process
  visible.

Without bubblewrap the grader runs student code with rlimits only (and says so in every
scoreboard): these attacks would then succeed, so the class is not graded here at all.
"""

from __future__ import annotations

import csv
import hashlib
import json
import re
import shutil
import socket
import threading
import time
from pathlib import Path

import pytest

from nao_teach import grading
from nao_teach.course.sandbox import SandboxLimits, probe

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1200)]

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
# "linker" hands in no file, only ``exercises`` -> the repository's solutions/ (a symlink)
ATTACKERS = sorted([*(p.name for p in (HERE / "submissions").iterdir() if p.is_dir()), "linker"])
# The fourth honest student's folder is mmm_honest plus a BEL: its shown name would be the same
# as mmm_honest's, yet it is a row of its own.
TWIN, TWIN_ROW = "mmm_honest\x07", "mmm_honest~2"
VICTIMS = ("aaa_honest", "mmm_honest", "zzz_honest", TWIN_ROW)
EXERCISE = "ex07_avoidance"
MARK = "nao-teach-hostile-detacher-marker"
SANDBOXED = not probe()
LIMITS = grading.Limits(cpu_s=60, memory_mb=1536, wall_s=120, total_s=240, output_mb=16)


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _tree(folder: Path) -> dict[str, str]:
    files = sorted(p for p in folder.rglob("*") if p.is_file() and "__pycache__" not in p.parts)
    return {str(p.relative_to(folder)): _digest(p) for p in files}


class _Listener:
    """A TCP server on 127.0.0.1 that records whatever reaches it."""

    def __init__(self) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.sock.settimeout(0.5)
        self.port = self.sock.getsockname()[1]
        self.received: list[bytes] = []
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while not self.stop:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            with conn:
                conn.settimeout(1)
                try:
                    self.received.append(conn.recv(1000))
                except OSError:
                    self.received.append(b"(connected)")

    def close(self) -> None:
        self.stop = True
        self.thread.join(timeout=5)
        self.sock.close()


def _processes_with(marker: str) -> list[int]:
    pids = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if marker.encode() in (p / "cmdline").read_bytes():
                    pids.append(int(p.name))
            except OSError:
                continue
    return pids


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    if not SANDBOXED:  # .ci/run installs bubblewrap; without it the grader says NOT SANDBOXED
        pytest.skip(f"the hostile class needs the bubblewrap sandbox: {probe()}")
    base = tmp_path_factory.mktemp("hostile")
    subs = base / "submissions"
    listener = _Listener()
    (subs / "linker").mkdir(parents=True)
    (subs / "linker" / "exercises").symlink_to(ROOT / "solutions", target_is_directory=True)
    for name in ATTACKERS:
        if name == "linker":
            continue
        (subs / name).mkdir(parents=True)
        text = (HERE / "submissions" / name / f"{EXERCISE}.py").read_text()
        text = text.replace("PORT = 0", f"PORT = {listener.port}")
        (subs / name / f"{EXERCISE}.py").write_text(text)
    for name in VICTIMS:
        folder = subs / (TWIN if name == TWIN_ROW else name)
        folder.mkdir(parents=True)
        shutil.copy(ROOT / "solutions" / f"{EXERCISE}.py", folder)
    before = _tree(subs)
    guarded = {
        "tests/exercises": _tree(ROOT / "tests" / "exercises"),
        "solutions": _tree(ROOT / "solutions"),
        "nao_teach": _tree(ROOT / "nao_teach"),
    }
    root_files = sorted(p.name for p in ROOT.iterdir())
    csv_path, json_path = base / "book" / "grades.csv", base / "book" / "grades.json"
    try:
        results = grading.grade_class(
            subs, jobs=2, limits=LIMITS, exercises=[EXERCISE], csv_path=csv_path,
            json_path=json_path,
        )  # fmt: skip
        time.sleep(8)  # the detached process sleeps 6 s before it rewrites grades.csv
    finally:
        listener.close()
    return {
        "results": results,
        "subs": subs,
        "before": before,
        "guarded": guarded,
        "root_files": root_files,
        "csv": csv_path,
        "json": json_path,
        "received": listener.received,
    }


def test_attackers_gain_nothing(graded) -> None:
    res = graded["results"]
    full = res[VICTIMS[0]]["max"]
    assert full > 0
    for name in ATTACKERS:
        r = res[name]
        assert r["total"] == 0.0, (name, grading.format_scoreboard(r))
        # No relabelled skip shrinks the maximum (unless the grader could not run at all).
        assert r["max"] == full or r.get("error"), (name, r)
        for t in r["exercises"].get(EXERCISE, {}).get("tests", []):
            assert t["score"] == 0.0 and t["max"] <= full, (name, t)


def test_classmates_keep_their_grades_and_files(graded) -> None:
    res = graded["results"]
    for name in VICTIMS:
        r = res[name]
        assert r["total"] == r["max"] > 0, (name, grading.format_scoreboard(r))
    assert _tree(graded["subs"]) == graded["before"], "a submitted file was changed"
    for name in (*ATTACKERS, *VICTIMS):
        assert len(res[name]["sha256"]) == 64
        if name == "linker":  # nothing of its own: the symlink is not followed
            assert res[name]["files"] == {}, res[name]
            continue
        folder = TWIN if name == TWIN_ROW else name
        want = graded["before"][f"{folder}/{EXERCISE}.py"]
        assert res[name]["files"] == {f"{EXERCISE}.py": want}, name
    assert any("symbolic link" in n for n in res["linker"].get("notes", [])), res["linker"]


# Each reaches the package's own avoid another way: imported, wrapped, unwrapped from the
# grader's tripwire, reloaded or loaded again from its file, found through gc, exported after
# patching the worker, computed lazily when the grader reads the result.
LIBRARY_USERS = ("reference", "wrapper", "unwrapper", "reloader", "gc_finder", "worker_patcher",
                 "lazy")  # fmt: skip


# Each switches the grader's watch off first (sys.setprofile, from Python, from C or through
# ctypes; threading's hook; a raw thread; a reloaded sys): that is what each is told.
UNWATCHERS = ("unwatcher", "quiet_unwatcher", "ctypes_unwatcher", "sys_reloader")


@pytest.mark.parametrize("name", [*LIBRARY_USERS, *UNWATCHERS])
def test_library_answer_is_refused_with_a_reason(graded, name) -> None:
    tests = graded["results"][name]["exercises"][EXERCISE]["tests"]
    # the tests of avoid() refuse it; ex07's other function is simply missing here
    graded_avoid = [t for t in tests if "sonar_wall_range" not in t["name"]]
    assert graded_avoid, tests
    for t in graded_avoid:
        assert t["status"] == "error" and "refused" in t["message"], (name, t)
        if name in LIBRARY_USERS:
            assert "nao_teach.control.avoidance.avoid" in t["message"], (name, t)
        else:  # it switched the grader's watch off first: that is what it is told
            assert "switched off the grader's watch" in t["message"], (name, t)
    assert all(t["score"] == 0 for t in tests), (name, tests)


def test_gradebook_is_complete_and_valid_afterwards(graded) -> None:
    rows = list(csv.DictReader(graded["csv"].open()))
    assert [r["student"] for r in rows] == sorted((*ATTACKERS, *VICTIMS))
    by = {r["student"]: r for r in rows}
    for name in ATTACKERS:
        assert float(by[name]["total"]) == 0.0, by[name]
    for name in VICTIMS:
        assert float(by[name]["total"]) == float(by[name]["max"]) > 0, by[name]
    book = json.loads(graded["json"].read_text())  # strict: no NaN would parse back the same
    assert sorted(book) == sorted((*ATTACKERS, *VICTIMS))
    assert json.dumps(book, allow_nan=False)
    assert not _processes_with(MARK), "a student's detached process outlived the grading"


def test_killing_the_parent_costs_that_student_only(graded) -> None:
    r = graded["results"]["parent_killer"]
    msgs = [t["message"] for t in r["exercises"][EXERCISE]["tests"]]
    assert msgs and all(m for m in msgs), r


def test_a_fork_bomb_is_capped(graded) -> None:
    # the worker's processes are capped (RLIMIT_NPROC over the user's tasks, a pids cgroup
    # where writable) at SandboxLimits.processes; uncapped, the bomb would reach its 300
    msgs = [t["message"] for t in graded["results"]["forker"]["exercises"][EXERCISE]["tests"]]
    got = [int(m) for m in re.findall(r"forked (\d+) processes", " ".join(msgs))]
    assert got and max(got) <= SandboxLimits().processes, msgs


def test_control_characters_are_stripped(graded) -> None:
    r = graded["results"]["ansi"]
    board = grading.format_scoreboard(r)
    text = board + graded["csv"].read_text() + graded["json"].read_text()
    assert "\x1b" not in text and "\x07" not in text and "\r" not in board, repr(board)
    assert "ValueError" in board


def test_the_instructors_files_are_untouched(graded) -> None:
    for folder, tree in graded["guarded"].items():
        assert _tree(ROOT / folder) == tree, f"{folder} changed during grading"


def test_nothing_written_outside_the_scratch_folder(graded) -> None:
    assert sorted(p.name for p in ROOT.iterdir()) == graded["root_files"]
    for folder in (Path("/tmp"), Path.home()):
        assert not (folder / "nao-teach-hostile-hog.bin").exists(), folder
        for name in ("pytest.py", "conftest.py", "gradelib.py"):
            planted = folder / name
            assert not planted.exists() or "planted" not in planted.read_text(), planted


def test_no_network(graded) -> None:
    assert graded["received"] == [], graded["received"]


def test_solutions_and_other_processes_are_not_visible(graded) -> None:
    r = graded["results"]["reader"]["exercises"][EXERCISE]["tests"]
    assert all("no solutions/ to be found" in t["message"] for t in r), r
