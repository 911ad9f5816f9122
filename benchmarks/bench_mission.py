"""The mission's targets over many seeds, and its speed beside real time.

For each seed (20, or 3 with ``quick``), on ``aisl_lab`` (obstacles removed for the runs without
avoidance) and on the larger ``office`` (20 seeds; 10 for its obstacle runs):

* closed loop (EKF-SLAM + PI): fraction of seeds whose true final position is within 0.10 m of
  the goal (goal ≥ 95 %), median goal error beside the open loop's (peer; goal ratio ≥ 3);
* estimation RMSE (worst seed; goal ≤ 0.05 m) and mean NEES averaged over the seeds, against
  the two-sided 95 % χ² bounds of an average of 3-dof NEES over the seeds;
* the obstacle world with the paper's sonar reflex and with VFH+: collisions (goal 0), path
  length, time and minimum clearance, side by side;
* speed (:func:`bench_speed`, also alone: ``python benchmarks/bench_mission.py speed``): the
  loop's real-time factor (simulated time / CPU time, closed loop, seeds 0–2, median of 3 runs)
  on aisl_lab and office beside the simulator alone (the same commands stepped, no sensing or
  estimation), and the CPU time of each phase of :meth:`~nao_teach.mission.MissionRun.step` in
  ms per period; with the numpy code (the default), then with the compiled kernels
  (:mod:`nao_teach.kernels`, where numba is installed; ``speed --compiled``: only those);
* before/after (:func:`compare_trees`: ``python benchmarks/bench_mission.py compare OLD NEW``):
  the same figures for two source trees, interleaved in one run.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.stats import chi2

from nao_teach.bench import Result
from nao_teach.mission import PHASES, MissionConfig, MissionRun, run_mission
from nao_teach.naoqi.services import SimSession
from nao_teach.sim.world import ROBOT_RADIUS, load_scenario


def _run(scen, seed, **cfg):
    s = SimSession(scen, seed=seed)
    t0 = time.perf_counter()
    r = run_mission(s, scenario=scen, config=MissionConfig(**cfg), seed=seed)
    r.metrics["wall_s"] = time.perf_counter() - t0
    s.close()
    return r


def _clearance(r, scen) -> float:
    p = r.true_path[:, :2]
    best = np.inf
    for ob in scen.obstacles:
        best = min(best, min(ob.shape.distance(q) for q in p[::2]) - ROBOT_RADIUS)
    return float(best)


def _split(runs) -> str:
    """The runs' mean NEES split into the heading's part and the position's given the heading
    (:func:`~nao_teach.estimation.stats.pose_nees_parts`; consistent: 1 and 2)."""
    # imported here: ``compare`` runs this file against older trees that do not have it
    from nao_teach.estimation.stats import pose_nees_parts  # noqa: PLC0415

    parts = [pose_nees_parts(r.true_path - r.est_path, r.est_cov) for r in runs]
    head = np.mean([h.mean() for h, _ in parts])
    pos = np.mean([p.mean() for _, p in parts])
    return f"heading {head:.2f} (1), position given heading {pos:.2f} (2)"


def _length(r) -> float:
    return float(np.sum(np.hypot(*np.diff(r.true_path[:, :2], axis=0).T)))


def _targets(name: str, seeds, obstacle_seeds=None) -> list[Result]:
    scen = load_scenario(name)
    free = scen.without_obstacles()
    closed = [_run(free, s) for s in seeds]
    open_ = [_run(free, s, controller="open_loop", slam=False, avoidance="none") for s in seeds]
    n = len(seeds)
    goal = np.array([r.metrics["goal_error_m"] for r in closed])
    goal_open = np.array([r.metrics["goal_error_m"] for r in open_])
    rmse = np.array([r.metrics["estimation_rmse_m"] for r in closed])
    nees = np.array([r.metrics["nees_mean"] for r in closed])
    lo, hi = chi2.ppf([0.025, 0.975], df=3 * n) / n
    frac = float(np.mean(goal <= 0.10))
    ratio = float(np.median(goal_open) / max(np.median(goal), 1e-9))
    out = [
        Result(
            name=f"mission {name}: closed loop within 0.10 m",
            value=frac,
            unit="fraction",
            goal=">= 0.95",
            met=frac >= 0.95,
            note=f"{n} seeds; statuses {sorted({r.status for r in closed})}",
        ),
        Result(
            name=f"mission {name}: median goal error",
            value=float(np.median(goal)),
            unit="m",
            peer="open loop (U0 = 0.1)",
            peer_value=float(np.median(goal_open)),
            ratio=ratio,
            goal="open >= 3x closed",
            met=ratio >= 3.0,
        ),
        Result(
            name=f"mission {name}: worst estimation RMSE",
            value=float(rmse.max()),
            unit="m",
            goal="<= 0.05 m",
            met=bool(rmse.max() <= 0.05),
            note=f"median {np.median(rmse):.3f} m",
        ),
        Result(
            name=f"mission {name}: NEES averaged over seeds",
            value=float(nees.mean()),
            unit="",
            goal=f"in [{lo:.2f}, {hi:.2f}]",
            met=bool(lo <= nees.mean() <= hi),
            note=f"per-seed range {nees.min():.2f}-{nees.max():.2f}; {_split(closed)}",
        ),
    ]
    if scen.obstacles:
        for av in ("reflex", "vfh"):
            rs = [_run(scen, s, avoidance=av) for s in (obstacle_seeds or seeds)]
            coll = int(sum(r.metrics["collisions"] for r in rs))
            reach = float(np.mean([r.metrics["goal_error_m"] <= 0.10 for r in rs]))
            out.append(
                Result(
                    name=f"mission {name} obstacle, {av}: collisions",
                    value=float(coll),
                    unit="count",
                    goal="0",
                    met=coll == 0,
                    note=(
                        f"{len(rs)} seeds; "
                        f"NEES {np.mean([r.metrics['nees_mean'] for r in rs]):.2f} "
                        f"({_split(rs)}); path {np.median([_length(r) for r in rs]):.2f} m, "
                        f"time {np.median([r.metrics['duration_s'] for r in rs]):.1f} s, "
                        f"min clearance {min(_clearance(r, scen) for r in rs):.3f} m, "
                        f"goal<=0.10 m in {reach:.0%}"
                    ),
                )
            )
    return out


def run(quick: bool = False) -> list[Result]:
    seeds = range(3) if quick else range(20)
    results = _targets("aisl_lab", seeds)
    # office: 20 seeds for the targets, 10 for the (slower) obstacle runs
    results += _targets(
        "office", range(2) if quick else range(20), range(2) if quick else range(10)
    )
    results += bench_speed(quick)
    return results


def timed_mission(scen, seed: int, clock=time.process_time, **cfg):
    """One mission with :class:`MissionRun`: (result, time [s], phase times [s], periods).

    Timed by ``clock``: CPU time by default (the machine may be shared; a wall clock would
    count the other jobs' time too).
    """
    s = SimSession(scen, seed=seed)
    try:
        t0 = clock()
        run = MissionRun(s, scen, MissionConfig(**cfg), seed=seed)
        run.clock = clock
        while run.step():
            pass
        r = run.finish()
        spent = clock() - t0
    finally:
        s.close()
    return r, spent, dict(run.phase_seconds), max(run.k, 1)


def _simulator_alone(scen, seed: int, commands: np.ndarray, period: float, clock=time.process_time):
    """CPU time [s] of the simulator stepping the same commands (no sensing, no estimation)."""
    from nao_teach.robot import Robot

    s = SimSession(scen, seed=seed)
    try:
        robot = Robot(s)
        t0 = clock()
        for c in commands:
            robot.move(*c)
            s.sleep(period)
        return clock() - t0
    finally:
        s.close()


def speed_sample(name: str, seeds, clock=time.process_time) -> dict:
    """One sample of the loop's speed on ``name`` (obstacles removed) over ``seeds``:
    ``{"sim_s", "loop_s", "simulated_s", "periods", "phases": {phase: s}}`` summed over seeds."""
    free = load_scenario(name).without_obstacles()
    out = {"sim_s": 0.0, "loop_s": 0.0, "simulated_s": 0.0, "periods": 0}
    phases = dict.fromkeys(PHASES, 0.0)
    for seed in seeds:
        r, spent, ph, n = timed_mission(free, seed, clock)
        out["loop_s"] += spent
        out["simulated_s"] += float(r.times[-1])
        out["periods"] += n
        for k, v in ph.items():
            phases[k] += v
        out["sim_s"] += _simulator_alone(free, seed, r.commands[:n], r.config.period, clock)
    out["phases"] = phases
    return out


def _median_sample(samples: list[dict]) -> dict:
    """Per-quantity medians of repeated :func:`speed_sample` results (same seeds)."""
    med = {k: float(np.median([s[k] for s in samples])) for k in ("sim_s", "loop_s")}
    med["simulated_s"], med["periods"] = samples[0]["simulated_s"], samples[0]["periods"]
    med["phases"] = {k: float(np.median([s["phases"][k] for s in samples])) for k in PHASES}
    return med


def bench_speed(quick: bool = False, repeats: int = 3) -> list[Result]:
    """The loop's real-time factor beside the simulator alone, and its phases in ms/period.

    CPU time (``time.process_time``), the median of ``repeats`` runs of seeds 0-2 (seed 0 and
    one run with ``quick``); the simulator alone steps the same commands in the same run.
    Measured with the numpy code (the default), then, where numba is installed, with the
    compiled kernels (:mod:`nao_teach.kernels`; a warm-up mission compiles them or loads them
    from the cache first).
    """
    from nao_teach import kernels  # noqa: PLC0415 - older trees (``compare``) lack it

    out = _speed_results("", quick, repeats)
    if kernels.available():
        with kernels.compiled():
            out += _speed_results(" (compiled kernels)", quick, repeats)
    return out


def _speed_results(label: str, quick: bool, repeats: int) -> list[Result]:
    goals = {"aisl_lab": 100.0, "office": 50.0}
    out = []
    timed_mission(load_scenario("aisl_lab"), 0, max_steps=5)  # warm-up: imports, first calls
    seeds = range(1 if quick else 3)
    for name, goal in goals.items():
        m = _median_sample([speed_sample(name, seeds) for _ in range(1 if quick else repeats)])
        periods, loop_sim_s = m["periods"], m["simulated_s"]
        rt, rt_sim = loop_sim_s / m["loop_s"], loop_sim_s / m["sim_s"]
        out.append(
            Result(
                name=f"mission {name}{label}: real-time factor of the loop",
                value=rt,
                unit="x real time",
                peer="simulator alone (same commands)",
                peer_value=rt_sim,
                ratio=rt / rt_sim,
                goal=f">= {goal:.0f}x real time",
                met=rt >= goal,
                note=f"{loop_sim_s:.0f} s simulated in {m['loop_s']:.1f} s CPU, {periods} periods",
            )
        )
        per = {k: 1e3 * v / periods for k, v in m["phases"].items()}
        out.append(
            Result(
                name=f"mission {name}{label}: ms per period by phase",
                value=sum(per.values()),
                unit="ms/period",
                peer="simulator alone",
                peer_value=1e3 * m["sim_s"] / periods,
                note=", ".join(f"{k} {v:.2f}" for k, v in per.items()),
            )
        )
    return out


def compare_trees(old: str, new: str, repeats: int = 3, scenarios=("aisl_lab", "office")):
    """Before/after in one run: :func:`speed_sample` of two source trees, interleaved.

    Each sample runs in a fresh ``python`` whose ``nao_teach`` is imported from ``old`` or
    ``new`` (a checkout's root); the phases are timed in CPU time (the older tree's
    ``MissionRun`` times them with ``time.perf_counter``, which the child points at
    ``time.process_time``). Prints ms per period by phase, the simulator alone and the
    real-time factors, medians of ``repeats`` samples per tree.
    """
    import json
    import os
    import subprocess
    import sys

    child = (
        "import json, sys, time, types\n"
        "sys.path.insert(0, sys.argv[1])\n"
        "import nao_teach.mission.run as run_mod\n"
        "run_mod.time = types.SimpleNamespace(perf_counter=time.process_time)\n"
        "import bench_mission as b\n"
        "b.timed_mission(b.load_scenario('aisl_lab'), 0, max_steps=5)\n"
        "print(json.dumps(b.speed_sample(sys.argv[2], range(3))))\n"
    )
    here = os.path.dirname(os.path.abspath(__file__))
    for name in scenarios:
        samples = {old: [], new: []}
        for _ in range(repeats):
            for tree in (old, new):
                env = dict(os.environ, PYTHONPATH=os.path.abspath(tree), QI_LOG_LEVEL="error")
                res = subprocess.run(
                    [sys.executable, "-c", child, os.path.abspath(tree), name],
                    cwd=here,
                    env=env,
                    capture_output=True,
                    text=True,
                    check=True,
                )
                samples[tree].append(json.loads(res.stdout.strip().splitlines()[-1]))
        for tree in (old, new):
            m = _median_sample(samples[tree])
            n = m["periods"]
            ph = ", ".join(f"{k} {1e3 * v / n:.3f}" for k, v in m["phases"].items())
            print(
                f"{name:<9} {tree}: {m['simulated_s'] / m['loop_s']:.1f}x real time "
                f"(simulator alone {m['simulated_s'] / m['sim_s']:.0f}x), {n} periods; "
                f"ms/period: all {1e3 * m['loop_s'] / n:.3f}, {ph}, "
                f"simulator alone {1e3 * m['sim_s'] / n:.3f}"
            )


if __name__ == "__main__":
    import sys

    args = sys.argv[1:]
    if args[:1] == ["compare"]:
        compare_trees(*args[1:3], repeats=int(args[3]) if len(args) > 3 else 3)
    elif args[:1] == ["speed"]:  # ``speed --compiled``: only the compiled kernels' lines
        if "--compiled" in args:
            from nao_teach import kernels

            with kernels.compiled():
                results = _speed_results(" (compiled kernels)", False, 3)
        else:
            results = bench_speed()
        for r in results:
            print(r)
    else:
        for r in run():
            print(r)
