"""Perception benchmarks: k-means vs scikit-learn, the perception step, vision, Intel stability.

* k-means on one 682-beam scan of the simulated room (k = 2…6, n_init = 10 each), beside
  scikit-learn's ``KMeans`` on the same points with the same settings (goal: ≥ 10× faster).
* The whole perception step ``perceive(rows, detections)`` (laser rows with the paper's filters
  + NAOmark detections → landmark measurements) on seeded poses along the paper's path, median
  over poses (goal: ≤ 1 ms), beside the URG-04LX's 100 ms scan period.
* The mission's own perception path (``MissionSteps().perceive``: points in R + the robot's
  marks → measurements, obstacles, walls) on the mission's own scans: every period of one
  closed-loop mission on aisl_lab and on office (seed 0), median and mean per period beside
  the 100 ms control period.
* The choice of k on the mission's own inputs (``choose_k`` as the mission's perception calls
  it on office scans without camera counts): its fits sharing one set-up and one k-means++
  seeding, beside the same fits one k after the other (the same answers; goal ≥ 1.2×).
* Camera recognition ``recognise`` on 160×120 and 320×240 rendered images.
* Intel lab: segmentation + k-means over all 910 real scans; the median displacement of matched
  object centres between consecutive scans after compensating the pose change (corrected poses;
  the raw-odometry figure is the peer).
"""

from __future__ import annotations

import dataclasses
import functools
import os
import statistics
import time
import warnings

import numpy as np

from nao_teach.bench import Result, median_time
from nao_teach.perception import (
    FusionConfig,
    KMeans,
    PerceptionConfig,
    RecognitionDB,
    detections_from_landmark_detected,
    learn,
    learn_background,
    perceive,
    recognise,
    rows_to_scan,
)


def _sim():
    from nao_teach.sim import sensors, world

    return sensors, world


def _scan_points() -> np.ndarray:
    sensors, world = _sim()
    w = world.World(world.load_scenario("aisl_lab"), seed=0)
    w.set_true_pose([0.8, 0.1, 0.2])
    rows = sensors.laser_rows(w, sensors.LaserConfig(), np.random.default_rng(0))
    return rows_to_scan(rows).points


# scikit-learn timed in a child process with one thread for OpenMP and BLAS (its best case on
# small data: no thread pool to start or spin). It prints the median wall and CPU time of one
# call of all the fits, then the inertias, as JSON.
_SKLEARN_ONE_THREAD = """
import json, statistics, sys, time
import numpy as np
from sklearn.cluster import KMeans
X = np.load(sys.argv[1])
rep = int(sys.argv[2])
def peer():
    return [KMeans(k, n_init=10, random_state=0).fit(X) for k in range(2, 7)]
peer()
wall, cpu = [], []
for _ in range(rep):
    t0, c0 = time.perf_counter(), time.process_time()
    peer()
    cpu.append(time.process_time() - c0)
    wall.append(time.perf_counter() - t0)
print(json.dumps({"wall": statistics.median(wall), "cpu": statistics.median(cpu),
                  "inertia": [m.inertia_ for m in peer()]}))
"""


def _median_cpu(fn, repeat: int) -> float:
    """Median CPU time (``time.process_time``) of one call of ``fn`` [s] (after a warm-up)."""
    fn()
    times = []
    for _ in range(repeat):
        c0 = time.process_time()
        fn()
        times.append(time.process_time() - c0)
    return statistics.median(times)


def _sklearn_one_thread(X: np.ndarray, repeat: int) -> dict:
    """scikit-learn's ``KMeans`` on ``X`` (k = 2…6, n_init = 10) in a one-thread child process."""
    import json
    import subprocess
    import sys
    import tempfile

    env = dict(os.environ)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = "1"
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "scan.npy")
        np.save(path, X)
        out = subprocess.run(
            [sys.executable, "-c", _SKLEARN_ONE_THREAD, path, str(repeat)],
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
            check=True,
        )
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_kmeans(quick: bool) -> list[Result]:
    """k-means on one laser scan (k = 2…6, n_init = 10) beside scikit-learn's ``KMeans``.

    Headline: scikit-learn with one thread (``OMP_NUM_THREADS=1`` in a child process), its best
    case on 681 points. Both sides run in alternating blocks (peer, ours, peer, ours) and each
    figure is the median of its blocks; CPU times (``time.process_time``) are in the note, as
    they are less disturbed by other processes on a loaded machine. A second line compares with
    scikit-learn's default thread pools, in this process.
    """
    X = _scan_points()
    ks = range(2, 7)
    name = f"k-means {X.shape[0]}-pt scan k=2..6 n_init=10"

    def ours():
        return [KMeans(k, n_init=10, random_state=0).fit(X) for k in ks]

    try:
        from sklearn.cluster import KMeans as SKKMeans
    except ImportError:
        return [
            Result(
                name=name,
                value=median_time(ours, repeat=5 if quick else 21),
                note="scikit-learn not installed",
            )
        ]

    rep = 5 if quick else 15
    wall_a, cpu_a, wall_b, cpu_b = [], [], [], []
    ref = None
    for _ in range(2):
        ref = _sklearn_one_thread(X, rep)
        wall_b.append(ref["wall"])
        cpu_b.append(ref["cpu"])
        wall_a.append(median_time(ours, repeat=rep))
        cpu_a.append(_median_cpu(ours, repeat=rep))
    a, b = statistics.median(wall_a), statistics.median(wall_b)
    ca, cb = statistics.median(cpu_a), statistics.median(cpu_b)
    ia = np.array([m.inertia_ for m in ours()])
    ib = np.array(ref["inertia"])
    rel = float(np.max(np.abs(ia - ib) / ib))
    ratio = b / a
    res = [
        Result(
            name=name,
            value=a,
            peer="sklearn KMeans, 1 thread",
            peer_value=b,
            ratio=ratio,
            goal=">= 10x faster",
            met=ratio >= 10,
            note=f"CPU time {1e3 * ca:.2f} ms vs {1e3 * cb:.2f} ms = {cb / ca:.1f}x; "
            f"max inertia diff vs sklearn {100 * rel:.3f} %; peer in a child process with "
            f"OMP/OPENBLAS_NUM_THREADS=1; load avg {os.getloadavg()[0]:.1f} on "
            f"{os.cpu_count()} CPUs",
        )
    ]

    def peer():
        return [SKKMeans(k, n_init=10, random_state=0).fit(X) for k in ks]

    # scikit-learn as installed (default thread pools), in this process. On a loaded machine its
    # OpenMP threads can wait on each other for seconds a call: then one timed call is enough.
    t0 = time.perf_counter()
    peer()
    one = time.perf_counter() - t0
    rep2 = rep if one < 0.2 else 1
    t_ours, t_peer = [], []
    for _ in range(2 if rep2 > 1 else 1):
        t_peer.append(median_time(peer, repeat=rep2))
        t_ours.append(median_time(ours, repeat=rep))
    a2, b2 = statistics.median(t_ours), statistics.median(t_peer)
    res.append(
        Result(
            name=name,
            value=a2,
            peer="sklearn KMeans, default threads",
            peer_value=b2,
            ratio=b2 / a2,
            goal=">= 10x faster",
            met=b2 / a2 >= 10,
            note="peer in this process with its own thread pools (they spin, so noisier)"
            + ("" if rep2 > 1 else f"; first call {one:.2f} s: one timed call"),
        )
    )
    return res


def _poses_and_inputs(n: int):
    sensors, world = _sim()
    sc = world.load_scenario("aisl_lab")
    w = world.World(sc, seed=0)
    rng = np.random.default_rng(1)
    cam = sensors.CameraModel()
    items = []
    objs = [np.array(o.shape.center) for o in (*sc.landmarks, *sc.obstacles)]
    while len(items) < n:
        x, y = rng.uniform([0.3, -0.5], [3.0, 0.5])
        if any(np.hypot(x - c[0], y - c[1]) < 0.35 for c in objs):
            continue
        w.set_true_pose([x, y, rng.uniform(-0.6, 0.6)])
        rows = sensors.laser_rows(w, sensors.LaserConfig.paper(), rng)
        dets = detections_from_landmark_detected(
            sensors.landmark_detected_value(w, cam, 0.0, rng), mark_size=0.12
        )
        items.append((rows, dets))
    return items


def bench_perceive(quick: bool) -> list[Result]:
    items = _poses_and_inputs(10 if quick else 40)
    cfg = PerceptionConfig(fusion=FusionConfig(landmark_radius=0.06))
    per_pose = [
        median_time(lambda r=r, d=d: perceive(r, d, cfg), repeat=7 if quick else 21)
        for r, d in items
    ]
    med = statistics.median(per_pose)
    n_meas = sum(len(perceive(r, d, cfg)[0]) for r, d in items)
    return [
        Result(
            name="perceive(rows, NAOmarks) paper filters",
            value=med,
            peer="URG-04LX scan period",
            peer_value=0.1,
            ratio=0.1 / med,
            goal="<= 1 ms median",
            met=med <= 1e-3,
            note=f"median over {len(items)} poses (max {1e3 * max(per_pose):.2f} ms); "
            f"{n_meas} landmark measurements",
        )
    ]


@functools.lru_cache(maxsize=4)  # one mission per scenario for the benchmarks that read it
def _mission_readings(name: str, max_steps: int | None = None):
    """The mission's own inputs of perception: every period's reading of one mission."""
    from nao_teach.mission import MissionConfig, MissionRun
    from nao_teach.naoqi.services import SimSession

    _, world = _sim()
    scen = world.load_scenario(name).without_obstacles()
    session = SimSession(scen, seed=0)
    run = MissionRun(session, scen, MissionConfig(max_steps=max_steps), seed=0)
    readings, sense = [], run.sense

    def recording_sense():
        readings.append(sense())
        return readings[-1]

    run.sense = recording_sense
    while run.step():
        pass
    sizes = {lm.id: float(lm.shape.diameter) for lm in scen.landmarks}
    session.close()
    return readings, sizes, run.cfg


def bench_mission_perceive(quick: bool) -> list[Result]:
    from nao_teach.mission import MissionSteps

    out = []
    for name in ("aisl_lab", "office"):
        readings, sizes, cfg = _mission_readings(name, 60 if quick else None)
        perceive_step = MissionSteps().perceive
        times = []
        for r in readings:
            t0 = time.perf_counter()
            perceive_step(r.points, r.marks, sizes.__getitem__, cfg)
            times.append(time.perf_counter() - t0)
        med = statistics.median(times)
        out.append(
            Result(
                name=f"mission perception path, {name} scans",
                value=med,
                peer="control period",
                peer_value=0.1,
                ratio=0.1 / med,
                note=f"{len(readings)} periods of one mission (seed 0); mean "
                f"{1e3 * statistics.fmean(times):.2f} ms, max {1e3 * max(times):.2f} ms",
            )
        )
    return out


def _mission_choose_k_inputs(quick: bool) -> list[tuple]:
    """``choose_k``'s arguments, each time the mission's perception asks it (office, seed 0)."""
    from nao_teach.mission import MissionSteps
    from nao_teach.perception import fusion

    readings, sizes, cfg = _mission_readings("office", 150 if quick else None)
    calls, choose = [], fusion.choose_k

    def recording(X, ks, **kw):
        calls.append((np.array(X), list(ks), kw))
        return choose(X, ks, **kw)

    fusion.choose_k = recording
    try:
        perceive_step = MissionSteps().perceive
        for r in readings:
            perceive_step(r.points, r.marks, sizes.__getitem__, cfg)
    finally:
        fusion.choose_k = choose
    return calls


def bench_choose_k(quick: bool) -> list[Result]:
    """``choose_k`` on the mission's inputs beside its fits one k after the other (CPU time)."""
    from nao_teach.perception.kmeans import (
        EmptyClusterWarning,
        _n_distinct,
        choose_k,
        silhouette_score,
        squared_distances,
    )

    calls = _mission_choose_k_inputs(quick)
    if not calls:
        return [Result(name="choose_k on the mission's office scans", value=float("nan"))]

    def one_at_a_time(X, ks, object_size, n_init, random_state):
        # choose_k as it was: every k fitted from scratch (same skips, same rule)
        D = np.sqrt(squared_distances(X, X))
        if D.max() <= object_size:
            return 1
        best_k, best_s = 1, -np.inf
        n_distinct = _n_distinct(X, at_least=max(ks) + 1)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", EmptyClusterWarning)
            for k in ks:
                if 2 <= k < n_distinct:
                    labels = KMeans(k, n_init=n_init, random_state=random_state).fit(X).labels_
                    s = silhouette_score(X, labels, D)
                    if s > best_s:
                        best_k, best_s = k, s
        return best_k if best_s >= 0.5 else 1

    ours = [choose_k(X, ks, **kw) for X, ks, kw in calls]
    same = ours == [one_at_a_time(X, ks, **kw) for X, ks, kw in calls]
    repeat = 3 if quick else 5
    blocks = {"ours": [], "peer": []}
    for _ in range(repeat):  # alternating blocks: both sides see the same load
        blocks["peer"].append(
            _median_cpu(lambda: [one_at_a_time(X, ks, **kw) for X, ks, kw in calls], 1)
        )
        blocks["ours"].append(
            _median_cpu(lambda: [choose_k(X, ks, **kw) for X, ks, kw in calls], 1)
        )
    t_ours = statistics.median(blocks["ours"]) / len(calls)
    t_peer = statistics.median(blocks["peer"]) / len(calls)
    return [
        Result(
            name="choose_k on the mission's office scans",
            value=t_ours,
            peer="its fits one k after the other",
            peer_value=t_peer,
            ratio=t_peer / t_ours,
            goal=">= 1.2x",
            met=same and t_peer / t_ours >= 1.2,
            note=f"{len(calls)} calls (CPU time per call, median of {repeat} alternating "
            f"blocks); answers {'the same' if same else 'DIFFER'}",
        )
    ]


def bench_vision(quick: bool) -> list[Result]:
    sensors, world = _sim()
    sc = world.load_scenario("aisl_lab")
    w = world.World(sc, seed=0)
    cam = sensors.CameraModel()
    db = RecognitionDB()
    for lm in sc.landmarks:
        c = np.array(lm.shape.center)
        w.set_true_pose([c[0] - 1.0, c[1], 0.0])
        db = db.add(learn(sensors.render_image(w, cam, 160, 120), lm.id, width_m=0.12))
    empty = world.World(sc.without_obstacles())
    db = dataclasses.replace(db, background=learn_background(sensors.render_image(empty, cam)))
    w.set_true_pose([0.8, 0.0, 0.0])
    out = []
    for W, H in ((160, 120), (320, 240)):
        img = sensors.render_image(w, cam, W, H)
        t = median_time(lambda img=img: recognise(img, db), repeat=5 if quick else 21)
        out.append(
            Result(
                name=f"recognise {W}x{H}",
                value=t,
                peer="camera frame period 15 fps",
                peer_value=1 / 15,
                ratio=(1 / 15) / t,
                note=f"{sum(d.is_landmark for d in recognise(img, db))} landmarks found",
            )
        )
    return out


def bench_intel(quick: bool) -> list[Result]:
    from nao_teach.datasets import intel

    if not intel.intel_path().is_file():
        return [Result(name="Intel stability", value=float("nan"), note="data not found")]
    log = intel.load()
    limit = 200 if quick else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        res = intel.stability(log, limit=limit)
        raw = intel.stability(log, limit=limit, use_odometry=True)
        wall = time.perf_counter() - t0
    return [
        Result(
            name=f"Intel {res.n_scans} scans: median centre displacement",
            value=res.median_displacement,
            unit="m",
            peer="same with raw ODOM poses",
            peer_value=raw.median_displacement,
            note=f"p90 {res.p90_displacement:.3f} m; matched {100 * res.matched_fraction:.0f} % "
            f"of {res.n_objects} objects; {res.ms_per_scan:.1f} ms/scan; both runs {wall:.1f} s",
        ),
        Result(
            name=f"Intel {res.n_scans} scans: segmentation + k-means time",
            value=res.ms_per_scan / 1e3,
            peer="scan spacing (median 3.35 s)",
            peer_value=3.35,
            ratio=3.35 / (res.ms_per_scan / 1e3),
            note="per scan, k by silhouette (no camera)",
        ),
    ]


def run(quick: bool = False) -> list[Result]:
    return [
        *bench_kmeans(quick),
        *bench_perceive(quick),
        *bench_mission_perceive(quick),
        *bench_choose_k(quick),
        *bench_vision(quick),
        *bench_intel(quick),
    ]


if __name__ == "__main__":
    for r in run():
        print(r)
