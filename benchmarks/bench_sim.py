"""Simulator speed: the vectorised laser vs pymunk's per-beam queries, and a 120 s walk.

* One 682-beam URG-04LX scan on ``aisl_lab`` and ``office``: our caster
  (:func:`nao_teach.sim.sensors.laser_ranges`, numpy over all beams and shapes) against a loop of
  ``space.segment_query_first`` per beam on the same world (goal: ≥ 8× faster); and the full
  ``Device/Laser/Value`` rows (noise, filters, packing) against the same peer.
* 120 s of simulated walking on ``aisl_lab`` driving World/SimNao/sensors directly: a moveTo
  towards the goal, then walking on and turning, with laser rows and sonar at 10 Hz and camera
  detections at 5 Hz. Speed-up against real time (goal ≥ 200×; by wall-clock time and, as a
  load-insensitive check, by the process's CPU time) and peak memory
  (tracemalloc for Python allocations during the run; ru_maxrss for the whole process;
  goal < 300 MB).
"""

from __future__ import annotations

import resource
import sys
import time
import tracemalloc

import numpy as np

from nao_teach.bench import Result, median_time
from nao_teach.sim import sensors as S
from nao_teach.sim.nao import SimNao
from nao_teach.sim.world import World


def _fresh_scan(world: World):
    world.version += 1  # defeat the per-instant cache: time a real cast every call
    return S.laser_ranges(world)


def _fresh_rows(world: World, cfg: S.LaserConfig, rng: np.random.Generator):
    world.version += 1
    return S.laser_rows(world, cfg, rng)


def _interleaved(ours, peer, rounds: int, rep: int) -> tuple[float, float, float]:
    """Medians of ours, of the peer and of their per-round ratio, timed in alternating rounds.

    Alternating keeps a burst of load on the machine from landing on only one side.
    """
    a, b = [], []
    for _ in range(rounds):
        a.append(median_time(ours, repeat=rep, number=5))
        b.append(median_time(peer, repeat=max(3, rep // 3)))
    ratios = [y / x for x, y in zip(a, b, strict=True)]
    return float(np.median(a)), float(np.median(b)), float(np.median(ratios))


def bench_laser(quick: bool) -> list[Result]:
    out = []
    rounds, rep = (2, 5) if quick else (7, 9)
    for name in ("aisl_lab", "office"):
        w = World(name)
        if name == "office":
            w.set_true_pose([3.0, 1.0, 1.2])
        rng = np.random.default_rng(0)
        cfg = S.LaserConfig.paper()
        peer_fn = lambda w=w: S.laser_ranges_pymunk(w)  # noqa: E731
        ours, peer, ratio = _interleaved(lambda w=w: _fresh_scan(w), peer_fn, rounds, rep)
        out.append(
            Result(
                name=f"sim.laser_scan_682[{name}]",
                value=ours,
                peer="pymunk segment_query_first x682",
                peer_value=peer,
                ratio=ratio,
                goal=">= 8x",
                met=ratio >= 8,
                note="ratio: median of per-round ratios",
            )
        )
        rows_fn = lambda w=w, cfg=cfg, rng=rng: _fresh_rows(w, cfg, rng)  # noqa: E731
        rows, peer, ratio = _interleaved(rows_fn, peer_fn, rounds, rep)
        out.append(
            Result(
                name=f"sim.laser_rows_682[{name}]",
                value=rows,
                peer="pymunk segment_query_first x682",
                peer_value=peer,
                ratio=ratio,
                note="cast + noise + filters + packed rows (the peer only casts)",
            )
        )
    return out


def walk_120s(seed: int = 0, duration: float = 120.0) -> World:
    """120 s on aisl_lab: laser + sonar at 10 Hz, camera detections at 5 Hz."""
    w = World("aisl_lab", seed=seed)
    nao = SimNao(w)
    rng = np.random.default_rng(seed)
    cfg = S.LaserConfig.paper()
    cam = S.CameraModel()
    nao.move_to(2.7, 0.0, 0.0)
    n = int(round(duration / 0.1))
    for k in range(n):
        nao.step(0.1)
        if not nao.is_active():  # walk on and turn (and meet walls): keep the robot busy
            nao.move(0.08, 0.0, 0.3 if (k // 50) % 2 else -0.3)
        S.laser_rows(w, cfg, rng)
        S.sonar(w, rng)
        if k % 2 == 0:
            S.landmark_detected_value(w, cam, w.time, rng, X_WR=nao.odometry())
    return w


def bench_walk(quick: bool) -> list[Result]:
    reps = 1 if quick else 5
    times, cpu = [], []
    for r in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        w = walk_120s(seed=r)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    wall = float(np.median(times))
    speed = w.time / wall
    cpu_t = float(np.median(cpu))
    tracemalloc.start()
    walk_120s(seed=0)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rss_mb = rss / 2**20 if sys.platform == "darwin" else rss / 1024
    return [
        Result(
            name="sim.walk_120s_with_sensors[aisl_lab]",
            value=wall,
            peer="real time",
            peer_value=w.time,
            ratio=speed,
            goal=">= 200x real time",
            met=speed >= 200,
            note="laser+sonar 10 Hz, camera 5 Hz; World/SimNao/sensors directly",
        ),
        Result(
            name="sim.walk_120s_cpu_time[aisl_lab]",
            value=cpu_t,
            peer="real time",
            peer_value=w.time,
            ratio=w.time / cpu_t,
            goal=">= 200x real time",
            met=w.time / cpu_t >= 200,
            note="process CPU time: the same run, insensitive to other load on the machine",
        ),
        Result(
            name="sim.walk_120s_peak_python_alloc",
            value=peak / 2**20,
            unit="MB",
            goal="< 300 MB",
            met=peak / 2**20 < 300,
            note="tracemalloc peak during one run",
        ),
        Result(
            name="sim.process_max_rss",
            value=rss_mb,
            unit="MB",
            goal="< 300 MB",
            met=rss_mb < 300,
            note="ru_maxrss of the benchmark process",
        ),
    ]


def run(quick: bool = False) -> list[Result]:
    return bench_laser(quick) + bench_walk(quick)


if __name__ == "__main__":
    for r in run(quick="--quick" in sys.argv):
        print(r)
