"""Walls that meet at a corner in one laser segment are still walls (held-out worlds).

In a room larger than aisl_lab the laser sees a wall and, continuously past the corner, the
next one: one segment, not straight, so it used to give no wall direction at all, the
mission lost its heading updates for tens of seconds and then gated the walls out for good
(a 6 m × 6 m room with two landmarks ended 0.89 m from the goal). The segment is split at its
corners first (iterative end-point fit), and each straight piece counts.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_teach.perception.fusion import perceive_points
from nao_teach.perception.scan import wall_directions

STEP = math.radians(0.36)


def _corner_scan(rng, sigma=0.005, theta=0.0):
    """Rays from the origin onto the walls y = -1 (x in [-2, 3]) and x = 3 (y in [-1, 2]), the
    whole picture turned by ``theta``; ranges up to 4 m, ordered by bearing."""
    pts = []
    for a in np.arange(-2.0, 2.0, STEP):
        c, s = math.cos(a), math.sin(a)
        hits = []
        if s < -1e-9:
            t = -1.0 / s
            if -2.0 <= t * c <= 3.0:
                hits.append(t)
        if c > 1e-9:
            t = 3.0 / c
            if -1.0 <= t * s <= 2.0:
                hits.append(t)
        if hits and min(hits) <= 4.0:
            r = min(hits) + sigma * rng.standard_normal()
            pts.append((r * math.cos(a + theta), r * math.sin(a + theta)))
    return np.array(pts)


def _dirs(walls):
    return sorted(float(w) % math.pi for w in walls[:, 0])


@pytest.mark.parametrize("theta", [0.0, 0.4, -1.1])
def test_two_walls_in_one_segment_give_both_directions(theta):
    pts = _corner_scan(np.random.default_rng(1), theta=theta)
    walls = wall_directions(pts, [np.arange(len(pts))])
    assert len(walls) == 2, walls
    want = sorted([theta % math.pi, (theta + math.pi / 2) % math.pi])
    np.testing.assert_allclose(_dirs(walls), want, atol=0.01)
    # lengths: the two pieces of the corner, each as long as its visible part of its wall
    assert walls[:, 1].min() > 1.5


def test_the_mission_perception_sees_both_walls_too():
    pts = _corner_scan(np.random.default_rng(2))
    walls = perceive_points(pts, [], lambda i: 0.06).walls
    assert len(walls) == 2, walls
    np.testing.assert_allclose(_dirs(walls), [0.0, math.pi / 2], atol=0.01)


def test_a_straight_wall_is_one_piece():
    rng = np.random.default_rng(3)
    x = np.linspace(0.5, 3.5, 400)
    pts = np.c_[x, -1.0 + 0.008 * rng.standard_normal(x.size)]
    walls = wall_directions(pts, [np.arange(len(pts))])
    assert len(walls) == 1
    assert walls[0, 1] == pytest.approx(3.0, abs=0.05)


def test_a_round_object_is_no_wall():
    a = np.linspace(-1.2, 1.2, 200)
    pts = np.c_[2.0 - 0.5 * np.cos(a), 0.5 * np.sin(a)]  # a 0.5 m arc facing the robot
    assert len(wall_directions(pts, [np.arange(len(pts))])) == 0
