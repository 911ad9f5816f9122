"""geometry.Polyline: the one path geometry (hand-worked cases on an L and a U path)."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.geometry import Polyline

pytestmark = pytest.mark.timeout(30)

L_PATH = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]]  # 2 m east, then 1 m north


def test_arc_length_and_points_along_an_l():
    line = Polyline(L_PATH)
    assert line.length == pytest.approx(3.0)
    assert line.s0.tolist() == [0.0, 2.0]
    assert line.point_at(0.5) == pytest.approx([0.5, 0.0])
    assert line.point_at(2.5) == pytest.approx([2.0, 0.5])
    # clamped to the path at both ends
    assert line.point_at(-1.0) == pytest.approx([0.0, 0.0])
    assert line.point_at(9.0) == pytest.approx([2.0, 1.0])
    assert line.direction_at(1.0) == pytest.approx(0.0)
    assert line.direction_at(2.5) == pytest.approx(np.pi / 2)
    assert line.direction_at(99.0) == pytest.approx(np.pi / 2)


def test_projection_hand_worked():
    line = Polyline(L_PATH)
    s, seg, t, foot, dist = line.project([0.5, 0.2])
    assert (s, seg, t, dist) == pytest.approx((0.5, 0, 0.25, 0.2))
    assert foot == pytest.approx([0.5, 0.0])
    # inside the corner, nearer the second leg: 0.1 m from it, at 0.4 m up it
    s, seg, t, foot, dist = line.project([1.9, 0.4])
    assert (s, seg, dist) == pytest.approx((2.4, 1, 0.1))
    # past the end: the end point, t = 1
    s, seg, t, foot, dist = line.project([2.0, 1.5])
    assert (s, seg, t, dist) == pytest.approx((3.0, 1, 1.0, 0.5))


def test_projection_respects_monotone_progress_on_a_u():
    u = Polyline([[0.0, 0.0], [2.0, 0.0], [2.0, 0.4], [0.0, 0.4]])
    p = [0.5, 0.15]  # nearer the first leg (0.15) than the return leg (0.25)
    assert u.project(p)[0] == pytest.approx(0.5)
    # once past the turn, the first leg is no longer a candidate: the return leg at 4.0 - 0.5
    s, seg, t, foot, dist = u.project(p, s_min=2.4)
    assert (s, seg, dist) == pytest.approx((3.9, 2, 0.25))


def test_distance_vectorised_matches_projection():
    line = Polyline(L_PATH)
    pts = np.array([[0.5, 0.2], [1.9, 0.4], [2.0, 1.5], [3.0, -1.0]])
    d = line.distance(pts)
    assert d == pytest.approx([0.2, 0.1, 0.5, np.hypot(1.0, 1.0)])
    assert d == pytest.approx([line.project(p)[4] for p in pts])


def test_zero_length_segments_are_dropped():
    line = Polyline([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert len(line.seg_len) == 2 and line.length == pytest.approx(2.0)
    assert line.point_at(1.5) == pytest.approx([1.0, 0.5])


@pytest.mark.parametrize(
    ("points", "message"),
    [
        ([[0.0, 0.0]], r"\(K>=2, 2\)"),
        ([0.0, 1.0, 2.0], r"\(K>=2, 2\)"),
        ([[0.0, 0.0], [np.nan, 1.0]], "non-finite"),
        ([[1.0, 1.0], [1.0, 1.0]], "zero length"),
    ],
)
def test_bad_paths_are_refused_with_a_clear_error(points, message):
    with pytest.raises(ValueError, match=message):
        Polyline(points)


def test_project_in_floats_is_the_vectorised_formula():
    """project works segment by segment in floats: the numbers of the vectorised formula
    (einsum of (q − a)·d, clip, the s_min rule, numpy's hypot, argmin), bit for bit, on
    random paths, queries and s_min, path corners (equal distances) included."""
    rng = np.random.default_rng(9)
    for _ in range(300):
        P = np.cumsum(rng.normal(0, 1, (int(rng.integers(2, 9)), 2)), axis=0)
        line = Polyline(P)
        queries = [*rng.normal(0, 2, (8, 2)), *line.points]
        for q in queries:
            s_min = float(rng.uniform(-0.5, line.length + 0.5))
            t = np.clip(np.einsum("ij,ij->i", q - line.a, line.d) / line._len2, 0.0, 1.0)
            s_ref = np.maximum(
                line.s0 + t * line.seg_len, np.minimum(s_min, line.s0 + line.seg_len)
            )
            t = (s_ref - line.s0) / line.seg_len
            foot = line.a + t[:, None] * line.d
            dist = np.hypot(*(q - foot).T)
            j = int(np.argmin(dist))
            s, k, tk, f, d = line.project(q, s_min)
            assert (s, k, tk, d) == (s_ref[j], j, t[j], dist[j])
            assert np.array_equal(f, foot[j])
