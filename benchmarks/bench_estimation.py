"""EKF-SLAM step speed: one predict + one range-bearing update with 20 landmarks.

Ours: the functional core (``predict_odometry`` + ``update``, which touch only the robot rows
and the five non-zero columns of H) and the ``EKFSLAM`` class (with gating). Peer: filterpy's
``ExtendedKalmanFilter.predict`` + ``update`` on the same state size and the same
linearisation, measured in the same run.
"""

from __future__ import annotations

import time

import numpy as np

from nao_teach.bench import Result, median_time
from nao_teach.estimation import ekf_slam as es
from nao_teach.geometry import range_bearing

N_LANDMARKS = 20


def _problem(seed: int = 0):
    rng = np.random.default_rng(seed)
    L = N_LANDMARKS
    x = np.concatenate(([0.0, 0.0, 0.1], rng.uniform(-5, 5, 2 * L)))
    A = rng.normal(size=(x.size, x.size))
    P = 1e-3 * (A @ A.T) + 1e-2 * np.eye(x.size)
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


def run(quick: bool = False) -> list[Result]:
    repeat, number = (7, 50) if quick else (31, 300)
    x, P, delta, Q, R, j, z = _problem()

    def ours():
        x1, P1 = es.predict_odometry(x, P, delta, Q)
        return es.update(x1, P1, z, j, R)

    slam = es.EKFSLAM(x[:3], P[:3, :3], es.SLAMSettings(confirm_sightings=1, gate_prob=0.99999))
    slam._x, slam._P = x.copy(), P.copy()  # the same 20-landmark state
    slam.id_to_index = {100 + i: i for i in range(N_LANDMARKS)}

    def ours_class():
        s_x, s_P = slam._x, slam._P
        slam.predict_odometry(delta, Q)
        slam.update_landmark(100 + j, z, R)
        slam._x, slam._P = s_x, s_P  # keep every repetition on the same problem

    from filterpy.kalman import ExtendedKalmanFilter

    n = x.size
    F_x, F_u = es.jacobians_odometry(x[:3], delta)
    F = np.eye(n)
    F[:3, :3] = F_x
    Qf = np.zeros((n, n))
    Qf[:3, :3] = F_u @ Q @ F_u.T
    x_pred = np.concatenate((es.motion_odometry(x[:3], delta), x[3:]))
    fp = ExtendedKalmanFilter(dim_x=n, dim_z=2)
    fp.F, fp.Q, fp.R = F, Qf, R
    # filterpy predicts x = F x + B u; with B = I and u = f(x) − F x that is the arc/odometry
    # model's f(x) (the same linearisation as ours)
    fp.B = np.eye(n)
    u = (x_pred - F @ x).reshape(n, 1)

    def hx(s):
        zh, _ = es.observe(s.ravel(), j)
        return zh.reshape(2, 1)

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

    # the same answer (Joseph vs eq. 6 differ by rounding only), or the timing means nothing
    peer()
    xo, Po, _ = ours()
    assert np.allclose(fp.x.ravel(), xo, atol=1e-9) and np.allclose(fp.P, Po, atol=1e-9)

    # interleaved rounds, best median of each: other processes on the machine disturb ours and
    # the peer's alike, and the least disturbed round is the most faithful figure
    rounds = 1 if quick else 3
    t_ours = t_class = t_peer = float("inf")
    for _ in range(rounds):
        t_ours = min(t_ours, median_time(ours, repeat=repeat, number=number))
        t_class = min(t_class, median_time(ours_class, repeat=repeat, number=number))
        t_peer = min(t_peer, median_time(peer, repeat=repeat, number=number))
    cpu = {
        k: _cpu_time(f, 5, number)
        for k, f in (("ours", ours), ("class", ours_class), ("peer", peer))
    }
    cpu_note = (
        f"CPU time best of 5: ours {cpu['ours'] * 1e6:.0f} us, class {cpu['class'] * 1e6:.0f} us, "
        f"filterpy {cpu['peer'] * 1e6:.0f} us"
    )
    goal = 1e-4
    return [
        Result(
            name="ekf_slam predict+update, 20 landmarks",
            value=t_ours,
            peer="filterpy ExtendedKalmanFilter",
            peer_value=t_peer,
            ratio=t_peer / t_ours,
            goal="<= 0.1 ms median",
            met=t_ours <= goal,
            note="functional core; same result as filterpy to 1e-9; " + cpu_note,
        ),
        Result(
            name="EKFSLAM.predict_odometry+update_landmark, 20 lm",
            value=t_class,
            peer="filterpy ExtendedKalmanFilter",
            peer_value=t_peer,
            ratio=t_peer / t_class,
            goal="<= 0.1 ms median",
            met=t_class <= goal,
            note="class API with chi2 gate",
        ),
    ]


if __name__ == "__main__":
    for r in run():
        print(r)
