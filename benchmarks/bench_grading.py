"""Grading speed: one student's full set, and a class (DESIGN §7; issue goals 30 s and 10 min).

* one student: ``nao_teach.grading.grade("solutions")`` — every graded test, in a limited
  subprocess, with the verdict bookkeeping. Peer: a plain ``pytest tests/exercises`` subprocess
  on the same tests (what the grader's isolation and bookkeeping add).
* a class: ``grade_class`` over 6 students (copies of ``solutions/``, so every test runs in
  full) with ``-j 2``, extrapolated linearly to a class of 30 (each student is independent, so
  the time grows with the number of students divided by the jobs). Peer: 6 × the one-student
  median (grading them one after another); the ratio is the speed-up of ``-j 2``.

Wall-clock times: on a machine shared with other work they include its load.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from nao_teach.bench import Result, median_time
from nao_teach.grading import grade, grade_class, tests_dir
from nao_teach.pytest_plugin import repo_root


def _plain_pytest() -> None:
    env = dict(os.environ, MPLBACKEND="Agg", QI_LOG_LEVEL="error", NAO_TEACH_IMPL="solutions")
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(
            [sys.executable, "-m", "pytest", str(tests_dir()), "-q", "-p", "no:cacheprovider"],
            cwd=tmp,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            check=False,
        )


def run(quick: bool = False) -> list[Result]:
    repeat = 1 if quick else 3
    one = median_time(lambda: grade("solutions"), repeat=repeat)
    check = grade("solutions")
    plain = median_time(_plain_pytest, repeat=repeat)
    n_class, jobs = 6, 2
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(n_class):
            shutil.copytree(repo_root() / "solutions", Path(tmp) / f"student{i:02d}")
        t0 = time.perf_counter()
        results = grade_class(tmp, jobs=jobs)
        t_class = time.perf_counter() - t0
    full = all(r["total"] == r["max"] > 0 for r in results.values())
    per30 = t_class * 30 / n_class
    return [
        Result(
            name="grade one student's full set (solutions)",
            value=one,
            peer="plain pytest tests/exercises",
            peer_value=plain,
            ratio=plain / one,
            goal="<= 30 s",
            met=one <= 30.0,
            note=f"{check['total']:g}/{check['max']:g} points",
        ),
        Result(
            name=f"grade a class of {n_class}, -j {jobs}",
            value=t_class,
            peer=f"{n_class} x one student, serial",
            peer_value=n_class * one,
            ratio=n_class * one / t_class,
            goal="",
            met=None,
            note="all 100 %" if full else "NOT all 100 %",
        ),
        Result(
            name="grade a class of 30, -j 2 (extrapolated from 6)",
            value=per30,
            goal="<= 600 s",
            met=per30 <= 600.0,
            note="linear in students / jobs",
        ),
    ]
