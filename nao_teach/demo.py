"""``nao-teach demo``: the paper's experiments in simulation (DESIGN.md §6).

Interim version: walks the NAO through the scenario open loop at the paper's constant input
U = 0.1 m/s and saves a picture of the world with the true path beside the odometry path.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

__all__ = ["main", "open_loop_walk"]


def open_loop_walk(scenario="aisl_lab", seed: int = 0, speed: float = 0.1, period: float = 0.1):
    """Walk from the start straight at ``speed`` for the start–goal distance; return the paths.

    Returns ``(scenario, truth (N, 3), odometry (N, 3))``.
    """
    from nao_teach.naoqi.services import SimSession

    session = SimSession(scenario, seed=seed)
    scen = session.backend.scenario
    motion = session.service("ALMotion")
    sim = session.service("NaoTeachSim")
    dist = float(np.hypot(*(np.asarray(scen.goal[:2]) - np.asarray(scen.start[:2]))))
    truth, odo = [sim.getTruePose()], [motion.getRobotPosition(True)]
    motion.move(speed, 0.0, 0.0)
    for _ in range(int(round(dist / speed / period))):
        session.sleep(period)
        truth.append(sim.getTruePose())
        odo.append(motion.getRobotPosition(True))
    motion.stopMove()
    session.close()
    return scen, np.array(truth), np.array(odo)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="nao-teach demo", description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="aisl_lab", help="shipped name or a JSON file")
    ap.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    os.environ.setdefault("MPLBACKEND", "Agg")
    from nao_teach.sim.world import ScenarioError

    try:
        scen, truth, odo = open_loop_walk(args.scenario, args.seed)
    except ScenarioError as exc:
        print(f"nao-teach demo: {exc}", file=sys.stderr)
        return 2
    import matplotlib.pyplot as plt

    from nao_teach.viz.plots import plot_trajectories
    from nao_teach.viz.world import draw_world, world_axes

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ax = world_axes(scen, figsize=(8, 5))
    draw_world(ax, scen)
    plot_trajectories(ax, {"truth": truth, "odometry": odo})
    ax.set_title("Open loop (paper Fig. 2): the true path drifts away from the odometry")
    path = out / "fig02_open_loop.png"
    ax.figure.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(ax.figure)
    err = float(np.hypot(*(truth[-1, :2] - odo[-1, :2])))
    print(f"open loop: odometry end {odo[-1, :2].round(3)}, true end {truth[-1, :2].round(3)},")
    print(f"drift {err:.3f} m; wrote {path}")
    return 0
