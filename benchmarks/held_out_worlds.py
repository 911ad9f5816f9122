"""The mission in worlds it was never tuned on (``benchmarks/worlds/*.json``), seeds 0..n−1.

Every setting of the mission was chosen on aisl_lab and office. These five are not used for
tuning: ``sparse`` (6 m × 6 m, two landmarks, a square path), ``corridor`` (8 m × 1.6 m, five
landmarks, an obstacle in the middle), ``lroom`` (a 90° turn, four landmarks), ``aisl_rot30``
(aisl_lab turned by 30°, walls off the axes) and ``boxes`` (aisl_lab with a box landmark and a
box obstacle). For each: the share of seeds within 0.10 m of the goal, the median and worst
goal error, the mean NEES and the statuses, with the default ``MissionConfig`` (the paper's
sonar reflex) or ``--avoidance vfh``.

``python benchmarks/held_out_worlds.py [n_seeds] [--avoidance vfh] [names...]``
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from nao_teach.mission import MissionConfig, run_mission
from nao_teach.naoqi.services import SimSession
from nao_teach.sim.world import load_scenario

WORLDS = Path(__file__).resolve().parent / "worlds"


def measure(name: str, n_seeds: int = 10, avoidance: str = "reflex") -> dict:
    scen = load_scenario(WORLDS / f"{name}.json")
    goal, nees, status = [], [], []
    for seed in range(n_seeds):
        session = SimSession(scen, seed=seed)
        r = run_mission(
            session, scenario=scen, config=MissionConfig(avoidance=avoidance), seed=seed
        )
        session.close()
        goal.append(r.metrics["goal_error_m"])
        nees.append(r.metrics["nees_mean"])
        status.append(r.status)
    g = np.array(goal)
    return {
        "world": name,
        "avoidance": avoidance,
        "seeds": n_seeds,
        "within_0.10_m": float(np.mean(g <= 0.10)),
        "goal_median_m": float(np.median(g)),
        "goal_max_m": float(g.max()),
        "nees_mean": float(np.mean(nees)),
        "statuses": sorted(set(status)),
    }


if __name__ == "__main__":
    args = sys.argv[1:]
    avoidance = "reflex"
    if "--avoidance" in args:
        i = args.index("--avoidance")
        avoidance = args[i + 1]
        del args[i : i + 2]
    n = int(args.pop(0)) if args and args[0].isdigit() else 10
    for name in args or sorted(p.stem for p in WORLDS.glob("*.json")):
        print(json.dumps(measure(name, n, avoidance)), flush=True)
