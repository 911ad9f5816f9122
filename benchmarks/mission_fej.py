"""FEJ in the mission: the office tour (no obstacles) with and without the wall-heading updates.

For each of (wall_heading, fej) in {off, on}²: 20 seeds of ``run_mission`` on ``office``
without its obstacles; the mean NEES over the seeds against the two-sided 95 % χ² band of an
average of 3-dof NEES, the share of seeds whose true final position is within 0.10 m of the
goal, the median and worst goal error and the mean estimation RMSE, and the NEES split into the
heading's part (1 dof) and the position's given the heading (2 dof,
:func:`~nao_teach.estimation.stats.pose_nees_parts`), which says which part is over-confident.
Not a ``bench_*`` file: 80 missions take ~6 CPU minutes.
``python benchmarks/mission_fej.py [n_seeds] [--no-wall] [--known-map]`` (``--no-wall``: only the
tour without wall-heading updates, half the time).

``--known-map``: an information bound. The same missions, but the filter starts with every
landmark at its true position with no uncertainty (in the state, so that unlabelled laser
objects are still matched to them): the map is known, not estimated, and nothing else changes
(sensors, association, controller). No SLAM filter on the same data has more information than
this one, so a goal it misses is out of reach of any SLAM filter on this tour, consistent or not.

"""

from __future__ import annotations

import json
import sys
import time

import numpy as np
from scipy.stats import chi2

from nao_teach.estimation import ekf_slam
from nao_teach.estimation.ekf_slam import FilterSteps
from nao_teach.estimation.stats import pose_nees_parts
from nao_teach.mission import MissionConfig, MissionRun
from nao_teach.naoqi.services import SimSession
from nao_teach.sim.world import load_scenario


def seed_true_map(run: MissionRun) -> None:
    """Put every landmark of ``run``'s scenario in its filter at the true position, exact.

    Uses the filter's own landmark insertion (so that its bookkeeping is the one SLAM uses),
    then sets the landmark's mean to the truth and its rows and columns of P to zero but a
    1e-12 m² diagonal: no error and no correlation with the pose.
    """
    f = run.slam.f
    X = f.pose
    for lm in run.scen.landmarks:
        m = np.asarray(lm.shape.center, dtype=float)
        d = m - X[:2]
        z = np.array([np.hypot(*d), np.arctan2(d[1], d[0]) - X[2]])
        f._add(int(lm.id), z, np.eye(2) * 1e-12)
        f._x[-2:] = m
        f._P[-2:, :] = 0.0
        f._P[:, -2:] = 0.0
        f._P[-2:, -2:] = np.eye(2) * 1e-12
        f._m_first[-1] = m


_J = np.array([[0.0, -1.0], [1.0, 0.0]])


def predict_fej(x, P, delta_R, Q, pose_lin):
    """Eq. 2 with ``F_x``'s heading column from the propagated poses (FEJ's, hence OC's)."""
    x_new, _ = ekf_slam.predict_odometry(x, P, delta_R, Q)
    n = x.size
    F = np.eye(n)
    F[:2, 2] = _J @ (x_new[:2] - pose_lin[:2])
    c, s = np.cos(x[2]), np.sin(x[2])
    G = np.zeros((n, 3))
    G[:3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    P_new = F @ P @ F.T + G @ Q @ G.T
    return x_new, 0.5 * (P_new + P_new.T)


def observe_oc(x, j, pose_lin, m_first):
    """``z_hat`` and ``H`` at the estimate, ``H`` projected so that ``H N = 0`` (OC-EKF)."""
    z_hat, H = ekf_slam.observe(x, j)
    cols = [0, 1, 2, 3 + 2 * j, 4 + 2 * j]
    N = np.zeros((5, 3))
    N[0:2, 0:2] = N[3:5, 0:2] = np.eye(2)
    N[0:2, 2] = _J @ pose_lin[:2]
    N[2, 2] = 1.0
    N[3:5, 2] = _J @ m_first
    H = H.copy()
    H[:, cols] -= H[:, cols] @ N @ np.linalg.solve(N.T @ N, N.T)
    return z_hat, H


def _mission(scen, seed: int, cfg: MissionConfig, known_map: bool, oc: bool = False):
    session = SimSession(scen, seed=seed)
    run = MissionRun(session, scenario=scen, config=cfg, seed=seed)
    if known_map:
        seed_true_map(run)
    if oc:  # the filter was built with fej=True, so its FEJ bookkeeping runs; swap the hooks
        f = run.slam.f
        f.steps = FilterSteps(
            ekf_slam.predict_odometry,
            ekf_slam.update,
            ekf_slam.add_landmark,
            predict_fej,
            observe_oc,
        )
    while run.step():
        pass
    r = run.finish()
    m = dict(r.metrics)
    head, pos = pose_nees_parts(r.true_path - r.est_path, r.est_cov)
    m["nees_heading"], m["nees_position_given_heading"] = float(head.mean()), float(pos.mean())
    session.close()
    return m


def measure(
    n_seeds: int = 20,
    walls: tuple[bool, ...] = (False, True),
    known_map: bool = False,
    oc: bool = False,
) -> list[dict]:
    scen = load_scenario("office").without_obstacles()
    lo, hi = chi2.ppf([0.025, 0.975], df=3 * n_seeds) / n_seeds
    out = []
    for wall in walls:
        for fej in (True,) if oc else (False, True):
            t0 = time.process_time()
            nees, goal, rmse, head, pos = [], [], [], [], []
            for seed in range(n_seeds):
                cfg = MissionConfig(wall_heading=wall, fej=fej)
                m = _mission(scen, seed, cfg, known_map, oc)
                nees.append(m["nees_mean"])
                goal.append(m["goal_error_m"])
                rmse.append(m["estimation_rmse_m"])
                head.append(m["nees_heading"])
                pos.append(m["nees_position_given_heading"])
            out.append(
                {
                    "wall_heading": wall,
                    "fej": fej,
                    "known_map": known_map,
                    "oc": oc,
                    "nees_mean": float(np.mean(nees)),
                    "band": [float(lo), float(hi)],
                    "inside": bool(lo <= np.mean(nees) <= hi),
                    # the NEES split (stats.pose_nees_parts): χ²(1) and χ²(2) means if consistent
                    "nees_heading": float(np.mean(head)),
                    "nees_position_given_heading": float(np.mean(pos)),
                    "within_0.10_m": float(np.mean(np.array(goal) <= 0.10)),
                    "goal_median_m": float(np.median(goal)),
                    "goal_max_m": float(np.max(goal)),
                    "rmse_mean_m": float(np.mean(rmse)),
                    "cpu_s": time.process_time() - t0,
                }
            )
            print(json.dumps(out[-1]), flush=True)
    return out


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    measure(
        int(args[0]) if args else 20,
        (False,) if "--no-wall" in sys.argv else (False, True),
        known_map="--known-map" in sys.argv,
        oc="--oc" in sys.argv,
    )
