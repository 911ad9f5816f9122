"""How close could any estimator get? The Cramér–Rao bound of the mission's final pose.

Issue 13 asks that, on the office tour without the wall-heading updates, the robot end within
0.10 m of its goal in ≥ 95 % of seeds. The closed loop steers the *estimate* to the goal, so the
true goal error is about the estimate's error there, and that error has a floor: the Bayesian
(posterior) Cramér–Rao bound (Van Trees 1968; Tichavský, Muravchik & Nehorai 1998), the inverse
of the Fisher information of the data plus the priors. For SLAM with Gaussian noise it is the
batch information of the run at the truth (:func:`nao_teach.estimation.bounds.slam_crlb`):

* the start pose prior (``pose_sigma0``) and the walk-bias prior (``walk_bias_prior``, the
  distribution the simulator draws each seed's walk biases from);
* every odometry increment the filter predicted with, with the covariance ``Q_k`` it gave it;
* every landmark measurement the filter accepted (labelled by the camera or matched by its
  gate) with its ``R``; never the wall headings.

Averaged over seeds, the mean squared final-position error of any estimator of these data is at
least the mean of ``trace(C_xy)``. The per-seed ``best_chance_within_0.10`` is the share of an
estimator whose errors were Gaussian at the bound (an indication, not itself a bound).

The data depend on the run (the closed loop walks where the estimate leads it), so the bound is
for the data of the runs measured: with FEJ and no walls (the tour in question), or
``--walls``: the runs with the wall-heading updates, which stay on the reference path, with
the walls left out of the bound (what the landmarks alone could have given along that path).

``python benchmarks/mission_crlb.py [n_seeds] [--walls]`` (office, no obstacles, FEJ on). Not
a ``bench_*`` file: 20 missions take ~2 CPU minutes.
"""

from __future__ import annotations

import json
import math
import sys
import time

import numpy as np

from nao_teach.estimation.bounds import slam_crlb
from nao_teach.mission import MissionConfig, MissionRun
from nao_teach.mission.models import walk_bias_jacobian, walk_bias_prior
from nao_teach.naoqi.services import SimSession
from nao_teach.sim.world import load_scenario

ACCEPTED = ("updated", "initialised")


def record_mission(scen, seed: int, cfg: MissionConfig) -> tuple[dict, dict]:
    """Run one mission and log what its filter used: (metrics, log).

    ``log``: ``truth`` (T+1, 3) true poses at each prediction (the first: the start),
    ``odo`` [(δ (3,), Q (3, 3))] per prediction, ``meas`` [(k, id, z (2,), R (2, 2))] with ``k``
    the index of the pose the measurement was taken at.
    """
    session = SimSession(scen, seed=seed)
    run = MissionRun(session, scenario=scen, config=cfg, seed=seed)
    f, sim = run.slam.f, run.sim
    log: dict = {"truth": [np.asarray(sim.getTruePose(), dtype=float)], "odo": [], "meas": []}
    predict, update_landmark, update_unknown = (
        f.predict_odometry,
        f.update_landmark,
        f.update_unknown,
    )

    def predict_logged(delta_R, Q):
        log["odo"].append((np.array(delta_R, dtype=float), np.array(Q, dtype=float)))
        log["truth"].append(np.asarray(sim.getTruePose(), dtype=float))
        return predict(delta_R, Q)

    def landmark_logged(lid, z, R):
        status = update_landmark(lid, z, R)
        if status in ACCEPTED:
            log["meas"].append((len(log["odo"]), int(lid), np.array(z, float), np.array(R, float)))
        return status

    def unknown_logged(z, R, **kw):
        out = update_unknown(z, R, **kw)
        if out[1] in ACCEPTED:  # the refit may have changed z a little; R is the gate's
            log["meas"].append((len(log["odo"]), int(out[0]), np.array(z, float), np.array(R)))
        return out

    f.predict_odometry, f.update_landmark, f.update_unknown = (
        predict_logged,
        landmark_logged,
        unknown_logged,
    )
    while run.step():
        pass
    result = run.finish()
    metrics = dict(result.metrics, final_cov=result.est_cov[-1])
    session.close()
    return metrics, log


def final_pose_crlb(log: dict, true_map: dict[int, np.ndarray], cfg: MissionConfig) -> np.ndarray:
    """(3, 3) Cramér–Rao bound of the last pose (``estimation.bounds.slam_crlb``)."""
    return slam_crlb(
        np.array(log["truth"]),
        [Q for _, Q in log["odo"]],
        [(k, lid, R) for k, lid, _z, R in log["meas"]],
        true_map,
        np.diag(np.square(cfg.pose_sigma0)),
        B=[walk_bias_jacobian(delta) for delta, _ in log["odo"]],
        extra_cov0=np.diag(np.square(walk_bias_prior(cfg))),
    )


def chance_within(C_xy: np.ndarray, radius: float, n: int = 200_000) -> float:
    """``P(|e| ≤ radius)`` for ``e ~ N(0, C_xy)`` (Monte Carlo, fixed seed: ±0.002)."""
    e = np.random.default_rng(0).multivariate_normal(np.zeros(2), C_xy, size=n)
    return float(np.mean(np.hypot(e[:, 0], e[:, 1]) <= radius))


def measure(n_seeds: int = 20, walls: bool = False) -> dict:
    scen = load_scenario("office").without_obstacles()
    true_map = {int(lm.id): np.asarray(lm.shape.center, dtype=float) for lm in scen.landmarks}
    cfg = MissionConfig(wall_heading=walls, fej=True)
    t0 = time.process_time()
    rows = []
    for seed in range(n_seeds):
        m, log = record_mission(scen, seed, cfg)
        C = final_pose_crlb(log, true_map, cfg)
        rows.append(
            {
                "seed": seed,
                "crlb_sigma_xy_m": float(math.sqrt(np.trace(C[:2, :2]))),
                "crlb_sigma_theta_rad": float(math.sqrt(C[2, 2])),
                "filter_sigma_xy_m": float(math.sqrt(np.trace(m["final_cov"][:2, :2]))),
                "best_chance_within_0.10": chance_within(C[:2, :2], 0.10),
                "goal_error_m": m["goal_error_m"],
                "measurements": len(log["meas"]),
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    best = float(np.mean([r["best_chance_within_0.10"] for r in rows]))
    got = float(np.mean([r["goal_error_m"] <= 0.10 for r in rows]))
    out = {
        "walls": walls,
        "seeds": n_seeds,
        "best_share_within_0.10_m": best,
        "filter_share_within_0.10_m": got,
        "median_crlb_sigma_xy_m": float(np.median([r["crlb_sigma_xy_m"] for r in rows])),
        "rms_crlb_sigma_xy_m": float(np.sqrt(np.mean([r["crlb_sigma_xy_m"] ** 2 for r in rows]))),
        "rms_goal_error_m": float(np.sqrt(np.mean([r["goal_error_m"] ** 2 for r in rows]))),
        "cpu_s": time.process_time() - t0,
    }
    print(json.dumps(out), flush=True)
    return out


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    measure(int(args[0]) if args else 20, walls="--walls" in sys.argv)
