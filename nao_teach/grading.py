"""``nao-teach grade``: points, scoreboard, gradebook and Gradescope ``results.json`` (DESIGN §7).

The graded tests live in ``tests/exercises/test_exNN_topic.py`` of the checkout (this package is
installed editable; ``$NAO_TEACH_TESTS`` points elsewhere). Grading an implementation runs pytest
on them **in a subprocess** with ``--impl=FOLDER`` and reads the verdicts that
:mod:`nao_teach.pytest_plugin` writes line by line, so a submission that loops forever, crashes
Python (``os.abort``, a segfault), calls ``sys.exit``/``os._exit``, does not compile or prints
without end costs its own points only:

* the subprocess has CPU-time, memory and file-size limits (``resource.setrlimit``), a
  wall-clock limit, its own scratch directory (cwd, ``HOME``, ``TMPDIR``) and process group;
* when it dies in the middle, the test that was running is charged (``timeout`` or ``error``
  with what happened and, after a crash, the line of the student's file), the rest of that
  exercise is marked not run, and the other exercises are graded in a fresh subprocess.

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
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

try:  # POSIX only; without it the limits other than wall-clock are not applied
    import resource
except ImportError:  # pragma: no cover
    resource = None  # type: ignore[assignment]

from nao_teach.pytest_plugin import repo_root, resolve_impl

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
    """

    cpu_s: float = 120.0
    memory_mb: int = 3072
    wall_s: float = 150.0
    total_s: float = 300.0
    output_mb: int = 64
    test_timeout_s: float | None = None
    max_file_kb: int = 512

    def __post_init__(self) -> None:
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
    env = os.environ.get("NAO_TEACH_TESTS")
    path = Path(env) if env else repo_root() / "tests" / "exercises"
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
    """Return the child's pre-exec function: set the rlimits (runs between fork and exec)."""
    cpu = max(1, int(limits.cpu_s))
    mem = int(limits.memory_mb) * 1024 * 1024
    fsize = int(limits.output_mb) * 1024 * 1024

    def apply() -> None:  # keep minimal: it runs in the forked child
        if resource is None:
            return
        resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 5))
        resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
        resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))

    return apply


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
    cmd = [
        sys.executable,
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
    return _assemble(collected or [], verdicts, chosen, limits)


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
        mx = float(t["max"])
        score = float(v.get("score", 0.0)) if v.get("status") == "passed" else 0.0
        ex = exercises.setdefault(t["exercise"], {"score": 0.0, "max": 0.0, "tests": []})
        ex["tests"].append(
            {
                "name": t["name"],
                "score": score,
                "max": mx,
                "status": v["status"] if v["status"] in STATUSES else "error",
                "message": str(v.get("message", "")),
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
    msg = t["message"] or t["status"]
    if t["status"] == "not_attempted" and not msg.startswith("not attempted"):
        msg = f"not attempted yet: {msg}"
    return f"    - {t['name']} (-{pts:g}): {msg}"


def format_scoreboard(result: dict, title: str = "") -> str:
    """The scoreboard: points per exercise, then one line per lost point a student can act on."""
    lines = [title] if title else []
    for name, ex in result["exercises"].items():
        mark = "ok" if ex["max"] and ex["score"] == ex["max"] else "  "
        lines.append(f"{mark} {name:<18} {ex['score']:>5g} / {ex['max']:<5g}")
        lines += [_lost_line(t) for t in ex["tests"] if t["score"] < t["max"]]
    pct = 100.0 * result["total"] / result["max"] if result["max"] else 0.0
    lines.append(f"   {'total':<18} {result['total']:>5g} / {result['max']:<5g} ({pct:.0f} %)")
    for t in result.get("skipped", ()):
        lines.append(f"   not counted: {t['exercise']} {t['name']}: {t['message']}")
    return "\n".join(lines)


def to_gradescope(result: dict) -> dict:
    """Gradescope autograder ``results.json``: overall ``score`` and one entry per test."""
    tests = []
    for ex_name, ex in result["exercises"].items():
        for t in ex["tests"]:
            tests.append(
                {
                    "name": f"{ex_name}: {t['name']}",
                    "score": t["score"],
                    "max_score": t["max"],
                    "status": "passed" if t["status"] == "passed" else "failed",
                    "output": t["message"] or t["status"],
                    "visibility": "visible",
                }
            )
    return {
        "score": result["total"],
        "output": f"{result['total']:g} / {result['max']:g} points",
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    }


def load_exercise_module(exercise: str | int, impl: str | os.PathLike[str] | None = None):
    """Import an implementation's exercise module by path (for notebooks: your functions).

    The one loader of the notebooks (:func:`nao_teach.viz.widgets.load_exercise` prints which
    file it used) and of the graded tests (the ``load_exercise`` fixture), both through
    :func:`nao_teach.pytest_plugin.load_impl_module`.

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
    nao_teach.pytest_plugin.ImplLoadError
        The file does not compile, raises or calls ``sys.exit`` while imported (naming the line).
    """
    from nao_teach.pytest_plugin import load_impl_module

    folder = resolve_impl(impl or os.environ.get("NAO_TEACH_IMPL") or "exercises")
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
    impl = impl or os.environ.get("NAO_TEACH_IMPL") or "exercises"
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


def _copy_submission(src: Path, dst: Path, limits: Limits) -> list[str]:
    """Copy a student's ``ex*.py`` files (regular, not too large) into ``dst``; return notes."""
    dst.mkdir(parents=True, exist_ok=True)
    notes = []
    files = sorted(src.glob("ex*.py"))
    if not files and (src / "exercises").is_dir():  # a whole checkout handed in
        files = sorted((src / "exercises").glob("ex*.py"))
        notes.append("graded the files in exercises/")
    for p in files:
        if p.is_symlink() or not p.is_file():
            notes.append(f"{p.name}: not a regular file, ignored")
            continue
        if p.stat().st_size > limits.max_file_kb * 1024:
            notes.append(f"{p.name}: larger than {limits.max_file_kb} kB, ignored")
            continue
        shutil.copyfile(p, dst / p.name)
    return notes


def _grade_student(folder: Path, limits: Limits, exercises: list[str] | None) -> dict:
    work = Path(tempfile.mkdtemp(prefix=f"nao-teach-{folder.name[:20]}-"))
    try:
        sub = work / "submission"
        notes = _copy_submission(folder, sub, limits)
        result = grade(sub, exercises, limits, scratch=work)
        if notes:
            result["notes"] = notes
        return result
    except GradingError as exc:
        return {"total": 0.0, "max": 0.0, "exercises": {}, "error": str(exc)}
    finally:
        shutil.rmtree(work, ignore_errors=True)


def grade_class(
    submissions: str | os.PathLike[str],
    jobs: int = 2,
    limits: Limits | None = None,
    exercises: list[str | int] | None = None,
    progress: bool = False,
) -> dict[str, dict]:
    """Grade each subfolder of ``submissions`` (one student each), ``jobs`` at a time.

    Each student is graded by :func:`grade` in their own subprocess(es) and scratch directory,
    from a copy of their ``ex*.py`` files. Returns ``{student: result}`` sorted by name.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"grade_class: jobs must be an integer >= 1, got {jobs!r}")
    limits = limits or Limits()
    root = Path(submissions)
    if not root.is_dir():
        raise GradingError(f"--submissions {root}: not a folder")
    students = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    if not students:
        raise GradingError(f"--submissions {root}: no student subfolders")
    tests_dir()  # fail early and clearly when the tests are missing
    ex = None if exercises is None else [str(e) for e in exercises]
    out: dict[str, dict] = {}
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {s.name: pool.submit(_grade_student, s, limits, ex) for s in students}
        for name, fut in futures.items():
            out[name] = fut.result()
            if progress:
                r = out[name]
                print(f"{name:<24} {r['total']:>6g} / {r['max']:g}", flush=True)
    return dict(sorted(out.items()))


def write_gradebook_csv(results: dict[str, dict], path: str | os.PathLike[str]) -> None:
    """CSV gradebook: ``student, <one column per exercise>, total, max, note``."""
    names = sorted({e for r in results.values() for e in r["exercises"]})
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["student", *names, "total", "max", "note"])
        for student, r in results.items():
            w.writerow(
                [
                    student,
                    *(
                        f"{r['exercises'][n]['score']:g}" if n in r["exercises"] else ""
                        for n in names
                    ),
                    f"{r['total']:g}",
                    f"{r['max']:g}",
                    r.get("error", "").splitlines()[0] if r.get("error") else "",
                ]
            )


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
        "--fail-under",
        type=float,
        default=None,
        metavar="PERCENT",
        help="exit 1 when the score is below PERCENT (single mode)",
    )
    args = ap.parse_args(argv)
    limits = Limits(cpu_s=args.cpu, memory_mb=args.memory, wall_s=args.wall, total_s=args.total)
    try:
        if args.submissions:
            results = grade_class(args.submissions, args.jobs, limits, args.exercise, progress=True)
            if args.csv:
                write_gradebook_csv(results, args.csv)
                print(f"gradebook: {args.csv}")
            if args.json:
                Path(args.json).write_text(json.dumps(results, indent=1), encoding="utf-8")
            if args.feedback:
                fb = Path(args.feedback)
                fb.mkdir(parents=True, exist_ok=True)
                for student, r in results.items():
                    text = r.get("error") or format_scoreboard(r, title=f"grades of {student}")
                    (fb / f"{student}.txt").write_text(text + "\n", encoding="utf-8")
                print(f"feedback: {fb}/<student>.txt")
            return 0
        impl = args.impl or os.environ.get("NAO_TEACH_IMPL") or "exercises"
        result = grade(impl, args.exercise, limits)
    except (GradingError, FileNotFoundError) as exc:
        print(f"nao-teach grade: {exc}", file=sys.stderr)
        return 2
    print(format_scoreboard(result, title=f"grading {impl}"))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1), encoding="utf-8")
    if args.gradescope:
        Path(args.gradescope).write_text(
            json.dumps(to_gradescope(result), indent=1), encoding="utf-8"
        )
    if args.fail_under is not None and result["max"]:
        if 100.0 * result["total"] / result["max"] < args.fail_under:
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
