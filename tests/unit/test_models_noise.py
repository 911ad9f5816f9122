"""``mission.models.odometry_noise`` (Q of every prediction) and ``walk_bias_jacobian``, held
bit for bit to the numpy formulas they were written as, for a MissionConfig and its noise group
alike."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_teach.mission import MissionConfig
from nao_teach.mission.config import NoiseSettings
from nao_teach.mission.models import odometry_noise, walk_bias_jacobian


def _q_numpy(deltas, c, bias_states):
    """Q of every increment (K, 3) at once, as numpy arrays: (K, 3, 3)."""
    D = np.asarray(deltas, dtype=float)
    d = np.array([np.hypot(a, b) for a, b in D[:, :2]])
    turn = np.abs(D[:, 2])
    slip = (d > 1e-6) | (turn > 1e-6)  # the feet slip only while walking
    if bias_states:
        f_xy, f_th, per_m = c.odo_white_frac, c.odo_white_frac, 0.0
    else:
        f_xy, f_th, per_m = c.odo_frac_xy, c.odo_frac_theta, c.odo_theta_per_m
    out = np.zeros((len(D), 3, 3))
    out[:, 0, 0] = out[:, 1, 1] = np.square(f_xy * d) + np.where(slip, c.odo_xy_per_step**2, 0.0)
    th = np.square(f_th * turn) + np.square(per_m * d)
    out[:, 2, 2] = th + np.where(slip, c.odo_theta_per_step**2, 0.0)
    return out + 1e-12 * np.eye(3)


@pytest.mark.parametrize("bias_states", [False, True])
def test_odometry_noise_is_the_numpy_formula_bit_for_bit(bias_states):
    rng = np.random.default_rng(6)
    cfg = MissionConfig(odo_frac_xy=0.07, odo_white_frac=0.02)
    deltas = rng.normal(0.0, 0.05, size=(500, 3))
    deltas[::5] = 0.0  # standing still now and then
    for delta, ref in zip(deltas, _q_numpy(deltas, cfg, bias_states), strict=True):
        for config in (cfg, cfg.noise):
            for arg in (delta, delta.tolist()):
                Q = odometry_noise(arg, config, bias_states=bias_states)
                assert Q.dtype == np.float64 and np.array_equal(Q, ref)
    assert odometry_noise([0.0, 0.0, 0.0], NoiseSettings())[0, 0] == 1e-12  # still: no slip


def test_walk_bias_jacobian_hand_worked():
    B = walk_bias_jacobian(np.array([0.3, 0.4, -0.2]))
    assert np.array_equal(B, [[0.3, 0, 0, 0], [0.4, 0.5, 0, 0], [0, 0, 0.5, -0.2]])
    assert math.isclose(walk_bias_jacobian([3, 4, 0, 99])[1, 1], 5.0)  # ints, a longer vector
