"""``nao-teach grade``: points, scoreboard, gradebook and Gradescope ``results.json`` (DESIGN §7).

The graded tests live in ``tests/exercises/test_exNN_topic.py`` of the checkout (this package is
installed editable; ``$NAO_TEACH_TESTS`` points elsewhere). Grading an implementation runs pytest
on them **in a trusted subprocess** with ``--impl=FOLDER`` and reads the verdicts that the plugin
(:mod:`nao_teach.course.plugin`) writes line by line. That process never runs student code: the
student's files are imported in a sandboxed worker (:mod:`nao_teach.course.worker`, bubblewrap
where it works, :mod:`nao_teach.course.sandbox`), and every call returns plain data
(:mod:`nao_teach.course.wire`). A submission that loops forever, crashes Python (``os.abort``, a
segfault), calls ``sys.exit``/``os._exit``, does not compile, prints without end or attacks the
grader costs its own points only:

* the worker has CPU-time, memory and file-size limits, a cgroup where the host allows, no
  network, no view of other files or processes; each test's timeout fires here, in the trusted
  process, however the student's code blocks; a worker that dies costs the call that was
  running and the next call starts a fresh one;
* the trusted subprocess has rlimits and a wall-clock limit too: when it dies in the middle, the
  test that was running is charged, the rest of that exercise is marked not run, and the other
  exercises are graded in a fresh subprocess;
* the verdicts are decided here: a score only for a pass, never above the test's maximum, never
  a non-finite number; every message is stripped of control characters.

Python API
----------
``grade(impl, exercises=None, limits=Limits()) -> dict`` — the result in the JSON schema below.
``run_exercise_tests(exercise, impl=None) -> dict`` — one exercise, for a notebook's last cell.
``grade_class(submissions, jobs=2, limits=...) -> dict[str, dict]`` — one result per student.
``format_scoreboard``, ``to_gradescope``, ``write_gradebook_csv``.

Result schema (``--json``)::

    {"total": float, "max": float,
     "exercises": {"exNN_topic": {"score": float, "max": float,
                                  "tests": [{"name": str, "score": float, "max": float,
                                             "status": "passed|failed|not_attempted|error|timeout",
                                             "message": str}]}}}
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from nao_teach import environment
from nao_teach.course.plugin import resolve_impl
from nao_teach.course.sandbox import NOT_SANDBOXED, rlimit_preexec

__all__ = [
    "GradingError",
    "Limits",
    "grade",
    "grade_class",
    "run_exercise_tests",
    "load_exercise_module",
    "format_scoreboard",
    "to_gradescope",
    "write_gradebook_csv",
    "tests_dir",
    "main",
]

STATUSES = ("passed", "failed", "not_attempted", "error", "timeout")
_EX_NAME = re.compile(r"^ex\d\d_\w+$")


class GradingError(RuntimeError):
    """The grader itself cannot run (no tests found, pytest failed to collect them, ...)."""


@dataclass(frozen=True)
class Limits:
    """Resource limits of one grading subprocess (one student).

    Attributes
    ----------
    cpu_s : CPU seconds per pytest subprocess (``RLIMIT_CPU``)
    memory_mb : address-space limit (``RLIMIT_AS``) [MiB]
    wall_s : wall-clock limit of one pytest subprocess [s]
    total_s : wall-clock budget for grading one implementation, all re-runs included [s]
    output_mb : largest file (captured output, scratch files) it may write (``RLIMIT_FSIZE``)
    test_timeout_s : caps each graded test's own timeout (None: the tests' timeouts)
    max_file_kb : in class mode, submitted ``ex*.py`` files larger than this are not copied
    sandbox : the student's worker: ``"auto"`` (bubblewrap where it works, else rlimits only,
        said loudly in the scoreboard and gradebook), ``"bwrap"`` (required) or ``"none"``
    """

    cpu_s: float = 120.0
    memory_mb: int = 3072
    wall_s: float = 150.0
    total_s: float = 300.0
    output_mb: int = 64
    test_timeout_s: float | None = None
    max_file_kb: int = 512
    sandbox: str = "auto"

    def __post_init__(self) -> None:
        if self.sandbox not in ("auto", "bwrap", "none"):
            raise ValueError(f"Limits.sandbox: 'auto', 'bwrap' or 'none', got {self.sandbox!r}")
        for name in ("cpu_s", "memory_mb", "wall_s", "total_s", "output_mb", "max_file_kb"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and v > 0):
                raise ValueError(f"Limits.{name}: must be a number > 0, got {v!r}")
        if self.test_timeout_s is not None and not self.test_timeout_s > 0:
            raise ValueError(
                f"Limits.test_timeout_s: must be > 0 or None, got {self.test_timeout_s!r}"
            )


def tests_dir() -> Path:
    """The folder of graded tests: ``$NAO_TEACH_TESTS`` or the checkout's ``tests/exercises``."""
    path = environment.settings().tests
    if not path.is_dir() or not any(path.glob("test_ex*.py")):
        raise GradingError(
            f"no graded tests (test_exNN_*.py) in {path}: nao-teach grade needs the repository "
            "checkout (pip install -e .) or NAO_TEACH_TESTS=/path/to/tests/exercises"
        )
    return path


def exercise_names(tests: Path | None = None) -> list[str]:
    """Exercise keys that have graded tests, e.g. ``["ex01_motion", ...]``, sorted."""
    tests = tests or tests_dir()
    return sorted(p.stem.removeprefix("test_") for p in tests.glob("test_ex*.py"))


def _normalise_exercise(name: str | int, known: list[str]) -> str:
    """``"ex01_motion"``, ``"ex01"``, ``"01"``, ``"1"`` or ``1`` → ``"ex01_motion"``."""
    s = str(name).strip()
    if s in known:
        return s
    digits = s.removeprefix("ex").split("_")[0]
    if digits.isdigit():
        for k in known:
            if k[2:4] == f"{int(digits):02d}":
                return k
    raise GradingError(f"unknown exercise {name!r}; known: {', '.join(known)}")


# --------------------------------------------------------------------------- the subprocess


def _preexec(limits: Limits):
    """The trusted pytest process's pre-exec function: rlimits (its worker gets its own)."""
    return rlimit_preexec(limits.memory_mb, limits.cpu_s, limits.output_mb)


def _child_env(scratch: Path) -> dict[str, str]:
    env = {
        k: v
        for k, v in os.environ.items()
        if not k.startswith(("NAO_TEACH_IMPL", "PYTEST_", "COV_"))
    }
    home = scratch / "home"
    tmp = scratch / "tmp"
    home.mkdir(exist_ok=True)
    tmp.mkdir(exist_ok=True)
    env.update(
        HOME=str(home),
        TMPDIR=str(tmp),
        MPLCONFIGDIR=str(tmp),
        PYTHONDONTWRITEBYTECODE="1",  # never write __pycache__ into a student's folder
        MPLBACKEND="Agg",
        QI_LOG_LEVEL="error",
        OMP_NUM_THREADS="1",
        OPENBLAS_NUM_THREADS="1",
        MKL_NUM_THREADS="1",
        # Only the plugins grading needs (saves ~0.4 s of imports per run); loaded with -p.
        PYTEST_DISABLE_PLUGIN_AUTOLOAD="1",
    )
    return env


def _tail(path: Path, nbytes: int = 65536) -> str:
    try:
        with open(path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            size = fh.tell()
            fh.seek(max(0, size - nbytes))
            return fh.read().decode("utf-8", "replace")
    except OSError:
        return ""


def _run_pytest(
    args: list[str], impl: Path, scratch: Path, limits: Limits, timeout: float, tag: str
) -> tuple[list[dict], int | None, bool, str]:
    """Run pytest once; return (JSON records, returncode, killed for time, stderr tail)."""
    results = scratch / f"results-{tag}.jsonl"
    out = scratch / f"stdout-{tag}.txt"
    err = scratch / f"stderr-{tag}.txt"
    # -P: the cwd is not put on sys.path (a pytest.py planted in it is never imported)
    safe = ["-P"] if sys.version_info >= (3, 11) else []
    cmd = [
        sys.executable,
        *safe,
        "-m",
        "pytest",
        *args,
        f"--impl={impl}",
        f"--nao-teach-results={results}",
        "-o",
        "addopts=",
        "-p",
        "pytest_timeout",
        "-p",
        "nao_teach.pytest_plugin",
        "-p",
        "no:cacheprovider",
        "-q",
        "--tb=no",  # verdicts carry their own messages; tracebacks cost ~50 ms per failure
        "--timeout=60",
    ]
    if limits.test_timeout_s:
        cmd.append(f"--nao-teach-timeout={limits.test_timeout_s:g}")
    cmd += [
        f"--nao-teach-sandbox={limits.sandbox}",
        f"--nao-teach-memory={int(limits.memory_mb)}",
        f"--nao-teach-cpu={limits.cpu_s:g}",
        f"--nao-teach-output={int(limits.output_mb)}",
    ]
    killed = False
    with open(out, "wb") as fo, open(err, "wb") as fe:
        proc = subprocess.Popen(  # noqa: S603 (our own interpreter and arguments)
            cmd,
            cwd=scratch,
            env=_child_env(scratch),
            stdin=subprocess.DEVNULL,
            stdout=fo,
            stderr=fe,
            preexec_fn=_preexec(limits),  # noqa: PLW1509 (only setrlimit; see _preexec)
            start_new_session=True,  # its own process group: we can stop all it started
        )
        try:
            rc = proc.wait(timeout=max(timeout, 1.0))
        except subprocess.TimeoutExpired:
            killed = True
            _kill_group(proc)
            rc = proc.wait()
        else:
            _kill_group(proc)  # children a submission left behind
    records: list[dict] = []
    if results.exists():
        for line in results.read_text(encoding="utf-8", errors="replace").splitlines():
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:
                continue  # a line cut short by the crash
    return records, rc, killed, _tail(err)


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def _crash_line(stderr: str, impl: Path) -> str:
    """``", at ex02_kmeans.py line 12"`` from the last faulthandler dump in ``stderr``, if any."""
    i = stderr.rfind("Fatal Python error")
    if i < 0:
        return ""
    for m in re.finditer(r'File "([^"]+)", line (\d+)', stderr[i:]):
        try:
            if Path(m[1]).resolve().is_relative_to(impl):
                return f", at {Path(m[1]).name} line {m[2]}"
        except (OSError, ValueError):
            continue
    return ""


def _death(
    rc: int | None, killed: bool, limits: Limits, stderr: str, impl: Path
) -> tuple[str, str]:
    """(status, message) for a test during which the pytest process died."""
    if killed:
        return "timeout", (
            f"timed out: the grader stopped your code after {limits.wall_s:g} s (an endless loop?)"
        )
    if rc is not None and rc < 0:
        sig = -rc
        if sig == getattr(signal, "SIGXCPU", -1):
            return "timeout", f"timed out: used more than {limits.cpu_s:g} s of CPU time"
        if sig == getattr(signal, "SIGXFSZ", -1):
            return "error", f"printed or wrote far too much (more than {limits.output_mb} MB)"
        names = {
            signal.SIGABRT: "abort",
            signal.SIGSEGV: "segmentation fault",
            signal.SIGKILL: "killed, out of memory?",
        }
        try:
            name = names.get(sig, signal.Signals(sig).name)
        except ValueError:
            name = f"signal {sig}"
        return "error", f"your code crashed Python ({name}){_crash_line(stderr, impl)}"
    return "error", (
        f"your code ended the Python process (exit status {rc}, os._exit or similar) "
        f"during this test{_crash_line(stderr, impl)}"
    )


def grade(
    impl: str | os.PathLike[str] = "solutions",
    exercises: list[str | int] | None = None,
    limits: Limits | None = None,
    scratch: str | os.PathLike[str] | None = None,
) -> dict:
    """Grade one implementation in a subprocess and return the result (module docstring schema).

    Parameters
    ----------
    impl : ``"solutions"``, ``"exercises"`` or a folder of ``exNN_*.py`` files
    exercises : exercise keys (``"ex01_motion"``, ``"01"``, ``1``) to grade; all when None
    limits : resource limits of the subprocess
    scratch : working directory of the subprocess (a temporary one, removed, when None)

    Raises
    ------
    GradingError
        No graded tests, or pytest could not even collect them (the grader's fault, not the
        student's; the message carries pytest's output).
    FileNotFoundError
        ``impl`` is not a folder.
    """
    limits = limits or Limits()
    impl_path = resolve_impl(impl)
    tdir = tests_dir()
    known = exercise_names(tdir)
    chosen = known if exercises is None else [_normalise_exercise(e, known) for e in exercises]
    if not chosen:
        raise GradingError("no exercise to grade (an empty list was given)")
    chosen = list(dict.fromkeys(chosen))  # "01" and "ex01_motion" are one exercise
    own_scratch = scratch is None
    work = Path(tempfile.mkdtemp(prefix="nao-teach-grade-")) if own_scratch else Path(scratch)
    work.mkdir(parents=True, exist_ok=True)
    try:
        return _grade_in(impl_path, tdir, chosen, limits, work)
    finally:
        if own_scratch:
            shutil.rmtree(work, ignore_errors=True)


def _grade_in(impl: Path, tdir: Path, chosen: list[str], limits: Limits, work: Path) -> dict:
    deadline = time.monotonic() + limits.total_s
    collected: list[dict] | None = None
    verdicts: dict[str, dict] = {}
    sandbox: dict | None = None
    args = [str(tdir / f"test_{e}.py") for e in chosen]
    for attempt in range(len(chosen) + 2):
        left = deadline - time.monotonic()
        if left <= 0:
            break
        budget = min(left, limits.wall_s)
        records, rc, killed, stderr = _run_pytest(args, impl, work, limits, budget, str(attempt))
        if collected is None:
            col = [r for r in records if r.get("type") == "collected"]
            if not col:
                raise GradingError(
                    f"pytest could not collect the graded tests in {tdir} "
                    f"(exit status {rc}):\n{stderr[-3000:]}"
                )
            collected = col[0]["tests"]
        for r in records:
            if r.get("type") == "sandbox" and sandbox is None:
                sandbox = {"kind": clean(r.get("kind")), "note": clean(r.get("note"))}
        started = [r["nodeid"] for r in records if r.get("type") == "start"]
        for r in records:
            if r.get("type") == "result":
                verdicts[r["nodeid"]] = r
        if any(r.get("type") == "finished" for r in records):
            break
        # The process died: charge the running test, skip the rest of its exercise. When the
        # plugin's watchdog ended it, the test already has its "timeout" verdict and the rest
        # of the exercise is simply run again.
        by_id = {t["nodeid"]: t for t in collected}
        culprit = started[-1] if started else None
        if culprit is None or culprit not in by_id:
            break  # died outside any graded test: nothing to charge; do not loop on it
        crashed = culprit not in verdicts  # else the watchdog stopped a test that blocked
        if crashed:
            status, msg = _death(rc, killed, limits, stderr, impl)
            verdicts[culprit] = {"status": status, "score": 0.0, "message": msg}
        ex_name = by_id[culprit]["exercise"]
        for t in collected:
            if crashed and t["exercise"] == ex_name and t["nodeid"] not in verdicts:
                verdicts[t["nodeid"]] = {
                    "status": "error",
                    "score": 0.0,
                    "message": f"not run: your code stopped Python in {t_name(culprit)}",
                }
        pending = [t for t in collected if t["nodeid"] not in verdicts]
        if not pending:
            break
        args = [f"{t['path']}::{t['nodeid'].split('::', 1)[1]}" for t in pending]
    out = _assemble(collected or [], verdicts, chosen, limits)
    out["sandbox"] = sandbox or {"kind": "none", "note": "no student code ran"}
    return out


_CONTROL = re.compile(
    r"\x1b\[[0-?]*[ -/]*[@-~]|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)?|[\x00-\x08\x0b-\x1f\x7f-\x9f]"
)


def clean(text: object, limit: int = 2000) -> str:
    """``text`` without ANSI escape sequences and control characters (newlines and tabs kept),
    at most ``limit`` characters: what a student's message may put on an instructor's screen."""
    s = _CONTROL.sub("", str(text if text is not None else ""))
    return s if len(s) <= limit else s[: limit - 3] + "..."


def _points(x: object) -> float:
    """A number of points from the collection or a verdict: finite and >= 0, else 0."""
    if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x) or x < 0:
        return 0.0
    return float(x)


def t_name(nodeid: str) -> str:
    """The test's name in a node id (``path::test_x[p]`` → ``test_x[p]``)."""
    return nodeid.split("::", 1)[-1]


def _assemble(collected: list[dict], verdicts: dict[str, dict], chosen: list[str], limits) -> dict:
    exercises: dict[str, dict] = {e: {"score": 0.0, "max": 0.0, "tests": []} for e in chosen}
    skipped: list[dict] = []
    for t in collected:
        v = verdicts.get(t["nodeid"])
        if v is None:
            v = {"status": "timeout", "score": 0.0, "message": "not run: grading time ran out"}
        if v.get("status") == "skipped":
            # Only the plugin's ``requires`` check writes this (a module the environment lacks,
            # found before any student code ran); any other skip arrives as an error worth 0.
            skipped.append(
                {"exercise": t["exercise"], "name": t["name"], "message": str(v.get("message"))}
            )
            continue
        mx = _points(t.get("max"))
        # The trusted side's verdict: only a pass scores, never more than the test's maximum.
        score = min(_points(v.get("score")), mx) if v.get("status") == "passed" else 0.0
        ex = exercises.setdefault(t["exercise"], {"score": 0.0, "max": 0.0, "tests": []})
        ex["tests"].append(
            {
                "name": t["name"],
                "score": score,
                "max": mx,
                "status": v.get("status") if v.get("status") in STATUSES else "error",
                "message": clean(v.get("message", "")),
            }
        )
        ex["score"] += score
        ex["max"] += mx
    total = sum(e["score"] for e in exercises.values())
    mx = sum(e["max"] for e in exercises.values())
    out = {"total": float(total), "max": float(mx), "exercises": exercises}
    if skipped:
        out["skipped"] = skipped
    return out


# --------------------------------------------------------------------------- reports


def _lost_line(t: dict) -> str:
    pts = t["max"] - t["score"]
    msg = clean(t["message"]) or t["status"]
    if t["status"] == "not_attempted" and not msg.startswith("not attempted"):
        msg = f"not attempted yet: {msg}"
    return f"    - {t['name']} (-{pts:g}): {msg}"


def format_scoreboard(result: dict, title: str = "") -> str:
    """The scoreboard: points per exercise, then one line per lost point a student can act on."""
    lines = [clean(title)] if title else []
    box = result.get("sandbox") or {}
    if box.get("kind") == "rlimits":
        lines.append(f"!!! {clean(box.get('note')) or NOT_SANDBOXED} !!!")
    for name, ex in result["exercises"].items():
        mark = "ok" if ex["max"] and ex["score"] == ex["max"] else "  "
        lines.append(f"{mark} {name:<18} {ex['score']:>5g} / {ex['max']:<5g}")
        lines += [_lost_line(t) for t in ex["tests"] if t["score"] < t["max"]]
    pct = 100.0 * result["total"] / result["max"] if result["max"] else 0.0
    lines.append(f"   {'total':<18} {result['total']:>5g} / {result['max']:<5g} ({pct:.0f} %)")
    for t in result.get("skipped", ()):
        lines.append(f"   not counted: {t['exercise']} {t['name']}: {clean(t['message'])}")
    for note in result.get("notes", ()):
        lines.append(f"   note: {clean(note)}")
    return "\n".join(lines)


def to_gradescope(result: dict) -> dict:
    """Gradescope autograder ``results.json``: overall ``score`` and one entry per test."""
    tests = []
    for ex_name, ex in result["exercises"].items():
        for t in ex["tests"]:
            tests.append(
                {
                    "name": f"{ex_name}: {t['name']}",
                    "score": _points(t["score"]),
                    "max_score": _points(t["max"]),
                    "status": "passed" if t["status"] == "passed" else "failed",
                    "output": clean(t["message"]) or t["status"],
                    "visibility": "visible",
                }
            )
    box = result.get("sandbox") or {}
    warn = f" ({clean(box.get('note'))})" if box.get("kind") == "rlimits" else ""
    return {
        "score": _points(result["total"]),
        "output": f"{_points(result['total']):g} / {_points(result['max']):g} points{warn}",
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    }


def load_exercise_module(exercise: str | int, impl: str | os.PathLike[str] | None = None):
    """Import an implementation's exercise module by path (for notebooks: your functions).

    The one loader of the notebooks (:func:`nao_teach.course.notebook.load_exercise` prints which
    file it used) and of the graded tests (the ``load_exercise`` fixture), both through
    :func:`nao_teach.course.loader.load_impl_module`.

    Parameters
    ----------
    exercise : ``"ex02_kmeans"`` (or ``"ex02"``, ``"02"``, ``2``: the folder's ``ex02_*.py``)
    impl : ``"exercises"``, ``"solutions"`` or a folder; None → ``$NAO_TEACH_IMPL``, else
        ``"exercises"`` (as in :func:`run_exercise_tests`)

    Each call imports the file afresh, so edits made since the last call are seen.

    Raises
    ------
    FileNotFoundError
        The folder does not exist, or holds no such exercise file (naming both).
    nao_teach.course.loader.ImplLoadError
        The file does not compile, raises or calls ``sys.exit`` while imported (naming the line).
    """
    from nao_teach.course.loader import load_impl_module

    folder = resolve_impl(impl or environment.settings().impl)
    try:
        key = _normalise_exercise(exercise, sorted(p.stem for p in folder.glob("ex*.py")))
    except GradingError:
        s = str(exercise).strip()
        raise FileNotFoundError(f"load_exercise: no {s}.py or {s}_*.py in {folder}") from None
    return load_impl_module(folder, key)


def run_exercise_tests(exercise: str | int, impl: str | os.PathLike[str] | None = None) -> dict:
    """Grade one exercise (for a notebook's last cell): print its scoreboard, return its result.

    Parameters
    ----------
    exercise : ``"ex02_kmeans"`` (or ``"ex02"``, ``"02"``, ``2``)
    impl : the implementation; None → ``$NAO_TEACH_IMPL``, else ``"exercises"`` (your work)

    Returns
    -------
    dict : that exercise's entry of the result schema: ``{"score", "max", "tests": [...]}``.
    """
    impl = impl or environment.settings().impl
    key = _normalise_exercise(exercise, exercise_names())
    result = grade(impl, [key])
    ex = result["exercises"][key]
    skipped = [t for t in result.get("skipped", ()) if t["exercise"] == key]
    board = {"total": ex["score"], "max": ex["max"], "exercises": {key: ex}, "skipped": skipped}
    print(format_scoreboard(board))
    if ex["max"] and ex["score"] == ex["max"]:
        print("All tests pass: well done!")
    return ex


# --------------------------------------------------------------------------- class mode


def _copy_submission(src: Path, dst: Path, limits: Limits) -> tuple[list[str], dict[str, str]]:
    """Copy a student's ``ex*.py`` files (regular, not too large) into ``dst``.

    Each file is read once; the copy is written from, and hashed over, the same bytes (so what
    is graded is what is hashed). Returns the notes and ``{file name: sha256}``.
    """
    dst.mkdir(parents=True, exist_ok=True)
    notes: list[str] = []
    files = sorted(src.glob("ex*.py"))
    checkout = src / "exercises"
    if not files and checkout.is_dir() and not checkout.is_symlink():  # a whole checkout
        files = sorted(checkout.glob("ex*.py"))
        notes.append("graded the files in exercises/")
    elif not files and checkout.is_symlink():  # it could point at anyone's files (solutions/)
        notes.append("exercises: a symbolic link, not a folder of the submission, ignored")
    hashes: dict[str, str] = {}
    for p in files:
        if p.is_symlink() or not p.is_file():
            notes.append(f"{clean(p.name)}: not a regular file, ignored")
            continue
        if not re.fullmatch(r"ex\d\d_\w+\.py", p.name):
            notes.append(f"{clean(p.name)}: not an exercise file name, ignored")
            continue
        with open(p, "rb") as fh:
            data = fh.read(limits.max_file_kb * 1024 + 1)
        if len(data) > limits.max_file_kb * 1024:
            notes.append(f"{p.name}: larger than {limits.max_file_kb} kB, ignored")
            continue
        (dst / p.name).write_bytes(data)
        hashes[p.name] = hashlib.sha256(data).hexdigest()
    return notes, hashes


def submission_hash(files: dict[str, str]) -> str:
    """One sha256 over a submission's files (their names and their hashes, sorted)."""
    h = hashlib.sha256()
    for name, digest in sorted(files.items()):
        h.update(f"{name}\0{digest}\n".encode())
    return h.hexdigest()


@dataclass(frozen=True)
class _Copy:
    name: str  # the student (the subfolder's name, cleaned)
    folder: Path  # the private copy that is graded
    notes: tuple[str, ...]
    files: dict
    sha256: str


def _error_row(message: str, copy: _Copy | None = None) -> dict:
    row = {"total": 0.0, "max": 0.0, "exercises": {}, "error": clean(message)}
    if copy is not None:
        row.update(sha256=copy.sha256, files=copy.files)
    return row


def _grade_copy(copy: _Copy, limits: Limits, exercises: list[str] | None) -> dict:
    """Grade one student's private copy; whatever happens, return that student's row."""
    work = Path(tempfile.mkdtemp(prefix="nao-teach-grade-"))
    try:
        result = grade(copy.folder, exercises, limits, scratch=work / "scratch")
    except Exception as exc:  # the grader's trouble with this student: a line in the row
        return _error_row(f"{type(exc).__name__}: {exc}", copy)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if copy.notes:
        result["notes"] = list(copy.notes)
    result["sha256"] = copy.sha256
    result["files"] = copy.files
    return result


class Gradebook:
    """The class's CSV and JSON, rewritten atomically (write aside, then rename) after each row:
    whenever it is read, and whatever any student did, each file is complete and correct."""

    def __init__(self, csv_path: str | os.PathLike | None, json_path: str | os.PathLike | None):
        self.csv_path = Path(csv_path) if csv_path else None
        self.json_path = Path(json_path) if json_path else None
        self.rows: dict[str, dict] = {}
        self._lock = threading.Lock()

    def add(self, student: str, result: dict) -> None:
        with self._lock:
            self.rows[student] = result
            self.rows = dict(sorted(self.rows.items()))
            if self.csv_path is not None:
                _atomic_write(self.csv_path, gradebook_csv_text(self.rows))
            if self.json_path is not None:
                _atomic_write(self.json_path, json.dumps(self.rows, indent=1, allow_nan=False))


def _atomic_write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def prepare_class(root: Path, private: Path, limits: Limits) -> list[_Copy]:
    """Copy and hash every submission into ``private`` before any student code runs."""
    copies = []
    taken: set[str] = set()
    for p in sorted(root.iterdir()):
        if p.name.startswith(".") or p.is_symlink() or not p.is_dir():
            continue
        name = base = clean(p.name).replace(os.sep, "_") or "_"
        n = 1
        while name in taken:  # two folders that differ only by control characters: two rows
            n += 1
            name = f"{base}~{n}"
        taken.add(name)
        dst = private / f"s{len(copies):04d}"
        notes, files = _copy_submission(p, dst, limits)
        if name != p.name:
            notes.insert(0, f"the folder's name is {p.name!r} (shown as {name!r})")
        copies.append(_Copy(name, dst, tuple(notes), files, submission_hash(files)))
    return copies


def grade_class(
    submissions: str | os.PathLike[str],
    jobs: int = 2,
    limits: Limits | None = None,
    exercises: list[str | int] | None = None,
    progress: bool = False,
    csv_path: str | os.PathLike[str] | None = None,
    json_path: str | os.PathLike[str] | None = None,
) -> dict[str, dict]:
    """Grade each subfolder of ``submissions`` (one student each), ``jobs`` at a time.

    First every submission's ``ex*.py`` files are copied into a private folder and hashed (the
    row records ``sha256`` and each file's hash); then each copy is graded by :func:`grade` in its
    own processes and sandbox. The submissions folder is only read, never written, and no
    student's code sees it. One student's crash, timeout or garbage is a line in that student's
    row; the CSV and JSON (when asked for) are rewritten atomically as each row arrives.
    Returns ``{student: result}`` sorted by name.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"grade_class: jobs must be an integer >= 1, got {jobs!r}")
    limits = limits or Limits()
    root = Path(submissions)
    if not root.is_dir():
        raise GradingError(f"--submissions {root}: not a folder")
    tests_dir()  # fail early and clearly when the tests are missing
    ex = None if exercises is None else [str(e) for e in exercises]
    book = Gradebook(csv_path, json_path)
    private = Path(tempfile.mkdtemp(prefix="nao-teach-class-"))  # mode 0700
    try:
        copies = prepare_class(root, private, limits)
        if not copies:
            raise GradingError(f"--submissions {root}: no student subfolders")
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            futures = {c.name: (c, pool.submit(_grade_copy, c, limits, ex)) for c in copies}
            for name, (copy, fut) in futures.items():
                try:
                    r = fut.result()
                except Exception as exc:  # never lose the class for one student
                    r = _error_row(f"the grader failed on this submission: {exc}", copy)
                book.add(name, r)
                if progress:
                    print(f"{name:<24} {r['total']:>6g} / {r['max']:g}", flush=True)
    finally:
        shutil.rmtree(private, ignore_errors=True)
    return book.rows


def gradebook_csv_text(results: dict[str, dict]) -> str:
    """The CSV gradebook: ``student, <one column per exercise>, total, max, sandbox, sha256,
    note`` (the note: the grader's error for that student, else ``NOT SANDBOXED`` when so)."""
    names = sorted({e for r in results.values() for e in r.get("exercises", {})})
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["student", *names, "total", "max", "sandbox", "sha256", "note"])
    for student, r in results.items():
        box = r.get("sandbox") or {}
        note = clean(r.get("error", "")).splitlines()[0] if r.get("error") else ""
        if box.get("kind") == "rlimits":
            note = (note + "; " if note else "") + NOT_SANDBOXED
        w.writerow(
            [
                clean(student),
                *(
                    f"{_points(r['exercises'][n]['score']):g}" if n in r["exercises"] else ""
                    for n in names
                ),
                f"{_points(r.get('total')):g}",
                f"{_points(r.get('max')):g}",
                clean(box.get("kind", "")),
                r.get("sha256", ""),
                note,
            ]
        )
    return buf.getvalue()


def write_gradebook_csv(results: dict[str, dict], path: str | os.PathLike[str]) -> None:
    """Write the CSV gradebook (:func:`gradebook_csv_text`) atomically to ``path``."""
    _atomic_write(Path(path), gradebook_csv_text(results))


# --------------------------------------------------------------------------- CLI


def _positive(kind: type):
    """An argparse ``type``: ``kind(text)`` that must be > 0 (argparse then names the option)."""

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a{'n integer' if kind is int else ' number'}"
            ) from None
        if not value > 0 or (kind is float and value == float("inf")):
            raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number > 0")
        return value

    parse.__name__ = f"positive {kind.__name__}"
    return parse


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="nao-teach grade",
        description="Grade the exercises: one implementation, or a class of submissions.",
    )
    ap.add_argument(
        "--impl",
        default=None,
        help="'exercises' (default: $NAO_TEACH_IMPL or exercises), 'solutions' or a folder of "
        "exNN_*.py files",
    )
    ap.add_argument("--exercise", "-e", action="append", help="grade only this exercise (repeat)")
    ap.add_argument("--json", metavar="FILE", help="write the result as JSON")
    ap.add_argument("--gradescope", metavar="FILE", help="write Gradescope's results.json")
    ap.add_argument("--submissions", metavar="DIR", help="class mode: one subfolder per student")
    ap.add_argument(
        "-j", "--jobs", type=_positive(int), default=2, help="students graded in parallel"
    )
    ap.add_argument("--csv", metavar="FILE", help="class mode: write the gradebook CSV")
    ap.add_argument(
        "--feedback", metavar="DIR", help="class mode: write each student's scoreboard to DIR"
    )
    ap.add_argument(
        "--cpu", type=_positive(float), default=Limits.cpu_s, help="CPU seconds per run"
    )
    ap.add_argument(
        "--memory", type=_positive(int), default=Limits.memory_mb, help="memory limit [MiB]"
    )
    ap.add_argument(
        "--wall", type=_positive(float), default=Limits.wall_s, help="wall-clock per run [s]"
    )
    ap.add_argument(
        "--total",
        type=_positive(float),
        default=Limits.total_s,
        help="wall-clock per student, re-runs included [s]",
    )
    ap.add_argument(
        "--sandbox",
        choices=("auto", "bwrap", "none"),
        default="auto",
        help="where student code runs: bubblewrap when it works (auto; else rlimits only, said "
        "loudly), bubblewrap or nothing (bwrap), rlimits only (none)",
    )
    ap.add_argument(
        "--fail-under",
        type=float,
        default=None,
        metavar="PERCENT",
        help="exit 1 when the score is below PERCENT (single mode)",
    )
    args = ap.parse_args(argv)
    limits = Limits(
        cpu_s=args.cpu, memory_mb=args.memory, wall_s=args.wall, total_s=args.total,
        sandbox=args.sandbox,
    )  # fmt: skip
    try:
        if args.submissions:
            results = grade_class(
                args.submissions, args.jobs, limits, args.exercise, progress=True,
                csv_path=args.csv, json_path=args.json,
            )  # fmt: skip
            if args.csv:
                print(f"gradebook: {args.csv}")
            if args.feedback:
                fb = Path(args.feedback)
                fb.mkdir(parents=True, exist_ok=True)
                for student, r in results.items():
                    text = r.get("error") or format_scoreboard(r, title=f"grades of {student}")
                    (fb / f"{student}.txt").write_text(clean(text) + "\n", encoding="utf-8")
                print(f"feedback: {fb}/<student>.txt")
            return 0
        impl = args.impl or environment.settings().impl
        result = grade(impl, args.exercise, limits)
    except (GradingError, FileNotFoundError) as exc:
        print(f"nao-teach grade: {exc}", file=sys.stderr)
        return 2
    print(format_scoreboard(result, title=f"grading {impl}"))
    if args.json:
        _atomic_write(Path(args.json), json.dumps(result, indent=1, allow_nan=False))
    if args.gradescope:
        _atomic_write(
            Path(args.gradescope), json.dumps(to_gradescope(result), indent=1, allow_nan=False)
        )
    if args.fail_under is not None and result["max"]:
        if 100.0 * result["total"] / result["max"] < args.fail_under:
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
