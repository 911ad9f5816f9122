"""The mission's targets over many seeds, and its speed beside real time.

For each seed (20, or 3 with ``quick``), on ``aisl_lab`` (obstacles removed for the runs without
avoidance) and on the larger ``office`` (20 seeds; 10 for its obstacle runs):

* closed loop (EKF-SLAM + PI): fraction of seeds whose true final position is within 0.10 m of
  the goal (goal ≥ 95 %), median goal error beside the open loop's (peer; goal ratio ≥ 3);
* estimation RMSE (worst seed; goal ≤ 0.05 m) and mean NEES averaged over the seeds, against
  the two-sided 95 % χ² bounds of an average of 3-dof NEES over the seeds;
* the obstacle world with the paper's sonar reflex and with VFH+: collisions (goal 0), path
  length, time and minimum clearance, side by side;
* wall time of one closed-loop mission beside its simulated duration (peer: real time).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.stats import chi2

from nao_teach.bench import Result
from nao_teach.mission import MissionConfig, run_mission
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
            note=f"per-seed range {nees.min():.2f}-{nees.max():.2f}",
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
                        f"{len(rs)} seeds; path {np.median([_length(r) for r in rs]):.2f} m, "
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
    # Speed: one closed-loop mission, wall time beside the simulated time it covers.
    free = load_scenario("aisl_lab").without_obstacles()
    walls = []
    for s in range(3):
        r = _run(free, s)
        walls.append((r.metrics["wall_s"], r.metrics["duration_s"]))
    w, d = (float(np.median([a for a, _ in walls])), float(np.median([b for _, b in walls])))
    results.append(
        Result(
            name="mission aisl_lab: one closed-loop run",
            value=w,
            unit="s",
            peer="real time of the walk",
            peer_value=d,
            ratio=d / w,
            goal="demo's 4 runs < 60 s",
            met=4 * w < 60,
        )
    )
    return results
