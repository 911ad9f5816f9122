"""``nao-teach bench``: speed benchmarks beside their peers (DESIGN.md §10).

Each ``benchmarks/bench_*.py`` defines ``run(quick: bool = False) -> list[Result]``. Every
result is a median of repeated timings and, where a peer exists (pymunk's per-beam queries,
filterpy, scikit-learn, real time), the ratio to that peer measured in the same run. Benchmarks
are not tests: nothing here asserts a wall-clock time; the ``goal`` column says what we aim for.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["Result", "median_time", "main"]


@dataclass
class Result:
    """One benchmark line.

    ``value`` is the measured figure in ``unit`` (a median time in seconds unless the unit says
    otherwise); ``peer_value`` the peer's figure in the same unit; ``ratio`` peer/value for times
    (so > 1 means we are faster) or as documented by the benchmark; ``goal`` a human-readable target
    and ``met`` whether it is reached (None when there is no goal).
    """

    name: str
    value: float
    unit: str = "s"
    peer: str = ""
    peer_value: float | None = None
    ratio: float | None = None
    goal: str = ""
    met: bool | None = None
    note: str = ""


def median_time(fn: Callable[[], object], repeat: int = 21, number: int = 1) -> float:
    """Median over ``repeat`` runs of the time of ``number`` calls of ``fn``, per call [s]."""
    fn()  # warm-up: imports, caches, first-call allocation
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def _bench_dir() -> Path:
    return Path(__file__).resolve().parents[1] / "benchmarks"


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(f"nao_teach_bench_{path.stem}", path)
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    return mod


def _fmt(v: float | None, unit: str) -> str:
    if v is None:
        return "-"
    if unit == "s":
        return f"{v * 1e3:.3f} ms" if v < 1 else f"{v:.2f} s"
    return f"{v:.4g} {unit}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="nao-teach bench", description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON list on the last line")
    ap.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    ap.add_argument("-k", default="", help="only benchmark files whose name contains this")
    args = ap.parse_args(argv)
    bdir = _bench_dir()
    files = sorted(p for p in bdir.glob("bench_*.py") if args.k in p.stem)
    if not files:
        where = f"matching -k {args.k!r} " if args.k else ""
        print(f"nao-teach bench: no benchmarks {where}found in {bdir}", file=sys.stderr)
        return 1
    results: list[Result] = []
    for f in files:
        try:
            out = _load(f).run(quick=args.quick)
        except Exception as exc:  # one broken benchmark must not hide the others
            out = [Result(name=f.stem, value=float("nan"), note=f"failed: {exc!r}")]
        for r in out:
            results.append(r)
            if not args.json:
                mark = {True: "yes", False: "NO", None: ""}[r.met]
                ratio = "" if r.ratio is None else f"{r.ratio:.1f}x"
                print(
                    f"{r.name:<46} {_fmt(r.value, r.unit):>14}  {r.peer:<28} "
                    f"{_fmt(r.peer_value, r.unit):>14}  "
                    f"{ratio:>8}  {r.goal:<22} {mark} {r.note}",
                    flush=True,
                )
    if args.json:
        print(json.dumps([asdict(r) for r in results]))
    return 0
