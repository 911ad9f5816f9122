"""The mission filter's small helpers in Python floats, held to the numpy they replace."""

from __future__ import annotations

import math

import numpy as np

from nao_teach.mission.slam import wall_innovation


def _wall_innovation_numpy(alpha_R, directions, theta):
    cand = (np.asarray(directions) - alpha_R - theta + math.pi / 2) % math.pi - math.pi / 2
    return float(cand[np.argmin(np.abs(cand))])


def test_wall_innovation_is_the_numpy_formula_bit_for_bit():
    rng = np.random.default_rng(3)
    for _ in range(3000):
        dirs = rng.uniform(0.0, math.pi, size=int(rng.integers(1, 5)))
        alpha, theta = rng.uniform(-4.0, 4.0, size=2)
        if rng.random() < 0.2:  # ties and exact multiples of π/2
            dirs = np.array([0.0, math.pi / 2])
            alpha = -theta + rng.choice([0.0, math.pi / 4, math.pi / 2])
        got = wall_innovation(float(alpha), dirs, float(theta))
        assert got == _wall_innovation_numpy(alpha, dirs, theta)
        assert type(got) is float and -math.pi / 2 <= got < math.pi / 2
    # a list works as the array does, and a hand-worked case: wall 0.1 rad off the x axis
    assert abs(wall_innovation(0.1, [0.0, math.pi / 2], 0.0) + 0.1) < 1e-15
