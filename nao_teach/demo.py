"""``nao-teach demo``: the paper's experiments in simulation (DESIGN.md §6).

Four runs of the mission loop (:mod:`nao_teach.mission`) on one scenario, with the same seed
(the same robot, the same walking errors):

* ``open_loop`` — no SLAM, the paper's constant input U = 0.1 along the path (Fig. 2);
* ``slam_open_loop`` — EKF-SLAM running, still the constant input (Fig. 9);
* ``slam_closed_loop`` — EKF-SLAM and the PI controller (Figs. 4, 8 and 10);
* ``slam_closed_loop_obstacle`` — the same with the scenario's obstacles and avoidance
  (Figs. 11–12).

The first three use the world with its obstacles removed. The robot follows the scenario's
``waypoints`` when given, else goes straight for its ``goal``. Writes ``DIR/metrics.json``
(DESIGN §6), one PNG per paper figure, ``avoidance_comparison.json``/``.png`` (the paper's
sonar reflex beside VFH+ on the obstacle world) and prints a summary table.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["main", "RUNS", "run_demo", "metrics_document", "validate_metrics"]

RUNS = ("open_loop", "slam_open_loop", "slam_closed_loop", "slam_closed_loop_obstacle")
METRIC_KEYS = {
    "reached_goal": bool,
    "goal_error_m": float,
    "estimation_rmse_m": float,
    "tracking_rmse_m": float,
    "collisions": int,
    "objects_moved": int,
    "duration_s": float,
    "nees_mean": float,
}


def _configs(avoidance: str, fast: bool = False):
    from nao_teach.mission import MissionConfig

    return {
        "open_loop": MissionConfig.open_loop(slam=False, avoidance="none", fast=fast),
        "slam_open_loop": MissionConfig.open_loop(slam=True, avoidance="none", fast=fast),
        "slam_closed_loop": MissionConfig(controller="pi", avoidance="none", fast=fast),
        "slam_closed_loop_obstacle": MissionConfig(avoidance=avoidance, fast=fast),
    }


def run_demo(
    scenario="aisl_lab",
    seed: int = 0,
    avoidance: str = "vfh",
    compare: bool = True,
    fast: bool | None = None,
):
    """Run the four experiments; returns ``(scenario, runs, comparison)``.

    ``fast`` shortens the default time budget of a run that does not arrive
    (:class:`~nao_teach.mission.ExperimentSettings`); None: ``NAO_TEACH_FAST``.

    ``runs`` maps :data:`RUNS` to :class:`~nao_teach.mission.MissionResult`; ``comparison``
    maps ``"reflex"``/``"vfh"`` to the obstacle run with each avoidance (one of them is the
    ``slam_closed_loop_obstacle`` run itself), or is empty when ``compare`` is False.
    """
    from nao_teach.mission import MissionConfig, run_mission
    from nao_teach.naoqi.services import SimSession
    from nao_teach.sim.world import load_scenario

    if fast is None:
        from nao_teach.environment import flag

        fast = flag("NAO_TEACH_FAST")
    scen = load_scenario(scenario)
    free = scen.without_obstacles()
    runs = {}
    for name, cfg in _configs(avoidance, fast).items():
        world = scen if name == "slam_closed_loop_obstacle" else free
        session = SimSession(world, seed=seed)
        try:
            runs[name] = run_mission(session, scenario=world, config=cfg, seed=seed)
        finally:
            session.close()
    comparison = {}
    if compare and scen.obstacles:
        comparison[avoidance] = runs["slam_closed_loop_obstacle"]
        other = "reflex" if avoidance == "vfh" else "vfh"
        session = SimSession(scen, seed=seed)
        try:
            comparison[other] = run_mission(
                session, scenario=scen, config=MissionConfig(avoidance=other, fast=fast), seed=seed
            )
        finally:
            session.close()
    return scen, runs, comparison


def _finite(v: float) -> float:
    v = float(v)
    return v if math.isfinite(v) else -1.0


def metrics_document(scenario_name: str, seed: int, runs) -> dict:
    """The ``metrics.json`` document of DESIGN §6 (plain JSON types, finite numbers)."""
    out = {"scenario": str(scenario_name), "seed": int(seed), "runs": {}}
    for name in RUNS:
        m = runs[name].metrics
        out["runs"][name] = {
            "reached_goal": bool(m["reached_goal"]),
            "goal_error_m": _finite(m["goal_error_m"]),
            "estimation_rmse_m": _finite(m["estimation_rmse_m"]),
            "tracking_rmse_m": _finite(m["tracking_rmse_m"]),
            "collisions": int(m["collisions"]),
            "objects_moved": int(m["objects_moved"]),
            "duration_s": _finite(m["duration_s"]),
            "nees_mean": _finite(m["nees_mean"]),
        }
    return out


def validate_metrics(doc) -> None:
    """Raise ValueError naming the field unless ``doc`` has exactly the DESIGN §6 shape."""
    if not isinstance(doc, dict) or set(doc) != {"scenario", "seed", "runs"}:
        raise ValueError(f"metrics.json: top-level keys must be scenario, seed, runs: {doc!r:.80}")
    if not isinstance(doc["scenario"], str):
        raise ValueError("metrics.json: scenario must be a string")
    if not isinstance(doc["seed"], int) or isinstance(doc["seed"], bool):
        raise ValueError("metrics.json: seed must be an integer")
    if not isinstance(doc["runs"], dict) or set(doc["runs"]) != set(RUNS):
        raise ValueError(f"metrics.json: runs must be exactly {list(RUNS)}")
    for run, m in doc["runs"].items():
        if not isinstance(m, dict) or set(m) != set(METRIC_KEYS):
            raise ValueError(f"metrics.json: runs.{run} must have exactly {list(METRIC_KEYS)}")
        for key, typ in METRIC_KEYS.items():
            v = m[key]
            if typ is bool:
                ok = isinstance(v, bool)
            elif typ is int:
                ok = isinstance(v, int) and not isinstance(v, bool) and v >= 0
            else:
                ok = (
                    isinstance(v, (int, float))
                    and not isinstance(v, bool)
                    and math.isfinite(v)
                    and v >= 0
                )
            if not ok:
                raise ValueError(f"metrics.json: runs.{run}.{key}: bad value {v!r}")


def _table(doc: dict) -> str:
    head = (
        f"{'run':<27} {'goal':>5} {'goal err':>9} {'est RMSE':>9} {'track RMSE':>10} "
        f"{'coll':>4} {'moved':>5} {'time':>7} {'NEES':>6}"
    )
    lines = [head, "-" * len(head)]
    for name, m in doc["runs"].items():
        lines.append(
            f"{name:<27} {'yes' if m['reached_goal'] else 'no':>5} {m['goal_error_m']:>8.3f}m "
            f"{m['estimation_rmse_m']:>8.3f}m {m['tracking_rmse_m']:>9.3f}m {m['collisions']:>4} "
            f"{m['objects_moved']:>5} {m['duration_s']:>6.1f}s {m['nees_mean']:>6.2f}"
        )
    return "\n".join(lines)


def _comparison_doc(comparison, scen) -> dict:
    """The avoidance comparison's numbers per planner; ``scen`` the obstacle world they ran in."""
    out = {}
    for name, r in comparison.items():
        m = r.metrics
        tp = r.true_path
        length = float(np.sum(np.hypot(*np.diff(tp[:, :2], axis=0).T))) if tp is not None else 0.0
        out[name] = {
            "reached_goal": bool(m["reached_goal"]),
            "goal_error_m": _finite(m["goal_error_m"]),
            "path_length_m": length,
            "duration_s": _finite(m["duration_s"]),
            "min_sonar_m": _finite(r.min_clearance),
            "min_clearance_m": _finite(_min_clearance(r, scen)),
            "collisions": int(m["collisions"]),
            "objects_moved": int(m["objects_moved"]),
            "avoid_events": int(r.avoid_events),
        }
    return out


def _min_clearance(r, scen) -> float:
    """Smallest true distance between the robot's body and an obstacle of ``scen`` [m]
    (simulation; the world the run was in, a shipped one or a file)."""
    if r.true_path is None:
        return float("nan")
    from nao_teach.sim.world import ROBOT_RADIUS

    best = float("inf")
    p = r.true_path[:, :2]
    for ob in scen.obstacles:
        d = np.array([ob.shape.distance(q) for q in p[:: max(1, len(p) // 400)]])
        best = min(best, float(d.min()) - ROBOT_RADIUS)
    return best


def _seed(text: str) -> int:
    """argparse type of ``--seed``: a non-negative integer (numpy's seeds cannot be negative)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value}")
    return value


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="nao-teach demo", description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="aisl_lab", help="shipped name or a JSON file")
    ap.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    ap.add_argument(
        "--seed", type=_seed, default=0, help="seed of the simulation, >= 0 (default 0)"
    )
    ap.add_argument(
        "--avoidance",
        choices=("vfh", "reflex"),
        default="vfh",
        help="avoidance of the obstacle run: laser VFH+ (default) or the paper's sonar reflex",
    )
    ap.add_argument("--no-compare", action="store_true", help="skip the avoidance comparison")
    args = ap.parse_args(argv)
    os.environ.setdefault("MPLBACKEND", "Agg")
    from nao_teach.sim.world import ScenarioError

    t0 = time.perf_counter()
    try:
        scen, runs, comparison = run_demo(
            args.scenario, args.seed, args.avoidance, compare=not args.no_compare
        )
    except ScenarioError as exc:
        print(f"nao-teach demo: {exc}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:
        print(f"nao-teach demo: {exc}", file=sys.stderr)
        return 2
    t_runs = time.perf_counter() - t0
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"nao-teach demo: cannot create {out}: {exc}", file=sys.stderr)
        return 2
    doc = metrics_document(scen.name, args.seed, runs)
    validate_metrics(doc)
    (out / "metrics.json").write_text(json.dumps(doc, indent=2) + "\n")
    comparison_doc = _comparison_doc(comparison, scen) if comparison else {}
    if comparison:
        (out / "avoidance_comparison.json").write_text(json.dumps(comparison_doc, indent=2) + "\n")
    from nao_teach.viz.figures import save_paper_figures

    written = save_paper_figures(
        runs,
        scen.without_obstacles(),
        out,
        scenario_obstacle=scen,
        comparison=comparison or None,
    )
    print(f"nao-teach demo: scenario {scen.name}, seed {args.seed}")
    print(_table(doc))
    for name in RUNS:
        r = runs[name]
        if r.status not in ("goal", "last_landmark"):
            print(f"  {name}: {r.message}")
    if comparison:
        print("avoidance on the obstacle world (path length, time, min clearance, collisions):")
        for name, c in comparison_doc.items():
            print(
                f"  {name:<7} {c['path_length_m']:.2f} m  {c['duration_s']:.1f} s  "
                f"min clearance {c['min_clearance_m']:.3f} m  collisions {c['collisions']}"
            )
    print(
        f"wrote {out / 'metrics.json'} and {len(written)} figures to {out}/ "
        f"(runs {t_runs:.1f} s, total {time.perf_counter() - t0:.1f} s)"
    )
    return 0
