"""EKF-SLAM step speed: one predict + one range-bearing update with 20 landmarks.

Ours: the functional core (``predict_odometry`` + ``update``, which touch only the robot rows
and the five non-zero columns of H, O(n²)) and the ``EKFSLAM`` class (with the χ² gate). Peer:
filterpy's ``ExtendedKalmanFilter.predict`` + ``update`` (full matrices, O(n³)) on the same
state and the same linearisation, measured in the same run; the results are checked equal
first. A second line at 100 landmarks shows how the two scale (no goal there).
"""

from __future__ import annotations

import time

import numpy as np

from nao_teach.bench import Result, median_time
from nao_teach.estimation import ekf_slam as es
from nao_teach.geometry import range_bearing


def _problem(n_landmarks: int = 20, seed: int = 0):
    rng = np.random.default_rng(seed)
    x = np.concatenate(([0.0, 0.0, 0.1], rng.uniform(-5, 5, 2 * n_landmarks)))
    A = rng.normal(size=(x.size, x.size))
    P = 1e-3 * (A @ A.T) / (x.size / 43) + 1e-2 * np.eye(x.size)
    delta = np.array([0.05, 0.0, 0.02])
    Q = np.diag([1e-4, 1e-4, 4e-4])
    R = np.diag([0.1**2, 0.02**2])
    j = 7
    z = range_bearing(es.motion_odometry(x[:3], delta), x[es.landmark_slice(j)]) + [0.05, 0.01]
    return x, P, delta, Q, R, j, z


def _cpu_time(fn, repeat: int, number: int) -> float:
    """Best per-call CPU time of ``fn`` (process_time: not inflated while other processes run)."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(number):
            fn()
        best = min(best, (time.process_time() - t0) / number)
    return best


def _contenders(n_landmarks: int):
    """(ours, ours_class, peer) callables on the same problem, after checking equal results."""
    from filterpy.kalman import ExtendedKalmanFilter

    x, P, delta, Q, R, j, z = _problem(n_landmarks)

    def ours():
        x1, P1 = es.predict_odometry(x, P, delta, Q)
        return es.update(x1, P1, z, j, R)

    slam = es.EKFSLAM(x[:3], P[:3, :3], es.SLAMSettings(confirm_sightings=1, gate_prob=0.99999))
    slam._x, slam._P = x.copy(), P.copy()  # the same state, landmarks with ids 100, 101, ...
    slam.id_to_index = {100 + i: i for i in range(n_landmarks)}

    def ours_class():
        s_x, s_P = slam._x, slam._P
        slam.predict_odometry(delta, Q)
        slam.update_landmark(100 + j, z, R)
        slam._x, slam._P = s_x, s_P  # keep every repetition on the same problem

    n = x.size
    F_x, F_u = es.jacobians_odometry(x[:3], delta)
    F = np.eye(n)
    F[:3, :3] = F_x
    Qf = np.zeros((n, n))
    Qf[:3, :3] = F_u @ Q @ F_u.T
    x_pred = np.concatenate((es.motion_odometry(x[:3], delta), x[3:]))
    fp = ExtendedKalmanFilter(dim_x=n, dim_z=2)
    fp.F, fp.Q, fp.R = F, Qf, R
    # filterpy predicts x = F x + B u; with B = I and u = f(x) − F x that is the odometry
    # model's f(x): the same linearisation as ours
    fp.B = np.eye(n)
    u = (x_pred - F @ x).reshape(n, 1)

    def hx(s):
        return es.observe(s.ravel(), j)[0].reshape(2, 1)

    def HJ(s):
        return es.observe(s.ravel(), j)[1]

    def residual(a, b):
        d = a - b
        d[1] = (d[1] + np.pi) % (2 * np.pi) - np.pi
        return d

    zc = z.reshape(2, 1)

    def peer():
        fp.x = x.reshape(n, 1).copy()
        fp.P = P.copy()
        fp.predict(u)
        fp.update(zc, HJ, hx, residual=residual)

    # the same answer (filterpy's Joseph form vs eq. 6 differ by rounding only), or the
    # timing means nothing
    peer()
    xo, Po, _ = ours()
    assert np.allclose(fp.x.ravel(), xo, atol=1e-9) and np.allclose(fp.P, Po, atol=1e-9)
    ours_class()
    return ours, ours_class, peer


def _measure(fns, quick: bool, number: int):
    repeat = 7 if quick else 21
    number = max(1, number // 6) if quick else number
    # interleaved rounds, best median of each: other processes on the machine disturb ours and
    # the peer's alike, and the least disturbed round is the most faithful figure
    best = [float("inf")] * len(fns)
    for _ in range(1 if quick else 3):
        for i, f in enumerate(fns):
            best[i] = min(best[i], median_time(f, repeat=repeat, number=number))
    cpu = [_cpu_time(f, 3 if quick else 5, number) for f in fns]
    return best, cpu


def run(quick: bool = False) -> list[Result]:
    out = []
    for L, goal, number in ((20, 1e-4, 300), (100, None, 20)):
        (t_ours, t_class, t_peer), cpu = _measure(_contenders(L), quick, number)
        note = (
            f"CPU time (best): ours {cpu[0] * 1e6:.0f} us, class {cpu[1] * 1e6:.0f} us, "
            f"filterpy {cpu[2] * 1e6:.0f} us; results equal to 1e-9"
        )
        for name, t in (
            (f"ekf_slam predict+update, {L} landmarks", t_ours),
            (f"EKFSLAM predict_odometry+update_landmark, {L} lm", t_class),
        ):
            out.append(
                Result(
                    name=name,
                    value=t,
                    peer="filterpy ExtendedKalmanFilter",
                    peer_value=t_peer,
                    ratio=t_peer / t,
                    goal="<= 0.1 ms median" if goal else "(scaling)",
                    met=(t <= goal) if goal else None,
                    note=note,
                )
            )
    return out


if __name__ == "__main__":
    for r in run():
        print(r)
