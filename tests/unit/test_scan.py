"""Laser rows → Scan → segments (DESIGN.md §4 row layout)."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.geometry import ray_cast
from nao_teach.perception.scan import (
    URG_STEP,
    SegmentConfig,
    breakpoint_threshold,
    breakpoints,
    filter_angle,
    filter_range,
    rows_to_scan,
    scan_from_ranges,
    segment,
    segment_extent,
    segment_extents,
)

pytestmark = pytest.mark.timeout(30)

ANGLES = (np.arange(44, 726) - 384) * URG_STEP  # the URG-04LX's 682 beams


def naoqi_rows(ranges_m: np.ndarray, angles: np.ndarray) -> list[list]:
    """Rows as ALLaser packs them: passing rows first, then [0, 0, 0, 0] padding."""
    rows = []
    for r, a in zip(ranges_m, angles, strict=True):
        if np.isfinite(r):
            mm = int(round(r * 1000))
            rows.append([mm, float(a), int(round(mm * np.cos(a))), int(round(mm * np.sin(a)))])
    return rows + [[0, 0.0, 0, 0]] * (len(angles) - len(rows))


def room_scan(max_range=1.5):
    circles = np.array([[1.0, 0.4, 0.06], [1.2, -0.5, 0.06], [0.7, 0.0, 0.12]])
    r, _ = ray_cast([0.0, 0.0], ANGLES, max_range, None, circles)
    return naoqi_rows(r, ANGLES), circles


def test_rows_to_points_units_and_padding():
    rows = [[1000, 0.0, 1000, 0], [2000, np.pi / 2, 0, 2000], [0, 0.0, 0, 0], [0, 0.0, 0, 0]]
    s = rows_to_scan(rows)
    assert len(s) == 2 and s.n_dropped == 0
    np.testing.assert_allclose(s.points, [[1.0, 0.0], [0.0, 2.0]], atol=1e-12)
    np.testing.assert_allclose(s.ranges, [1.0, 2.0])
    np.testing.assert_allclose(s.angles, [0.0, np.pi / 2])


def test_points_agree_with_xy_columns():
    rows, _ = room_scan()
    s = rows_to_scan(rows)
    xy = np.array([r[2:] for r in rows if r[0] > 0], float) * 1e-3
    np.testing.assert_allclose(s.points, xy, atol=1e-3)  # x_mm, y_mm are rounded


def test_all_zero_scan_is_empty_not_an_error():
    s = rows_to_scan([[0, 0.0, 0, 0]] * 682)
    assert len(s) == 0 and s.points.shape == (0, 2)
    assert segment(s) == []
    assert rows_to_scan([]).points.shape == (0, 2)


def test_one_point_scan():
    s = rows_to_scan([[800, 0.1, 796, 80]] + [[0, 0.0, 0, 0]] * 681)
    assert len(s) == 1
    assert segment(s) == []  # below min_points: no object
    assert len(segment(s, SegmentConfig(min_points=1))) == 1


def test_nan_rows_are_dropped_and_counted():
    rows = [[1000, 0.0, 1000, 0], [np.nan, 0.1, 0, 0], [900, np.nan, 0, 0], [-5, 0.2, 0, 0]]
    s = rows_to_scan(rows)
    assert len(s) == 1 and s.n_dropped == 3
    assert np.all(np.isfinite(s.points))


@pytest.mark.parametrize("bad", [[[1, 2, 3]], [["a", 0, 0, 0]], np.zeros((2, 2, 4))])
def test_bad_rows_raise(bad):
    with pytest.raises(ValueError, match="laser rows"):
        rows_to_scan(bad)


def test_filters():
    rows, _ = room_scan(max_range=5.0)
    s = rows_to_scan(rows)
    f = filter_range(s, 0.02, 1.0)
    assert np.all(f.ranges <= 1.0) and len(f) < len(s)
    g = filter_angle(s, -0.3, 0.3)
    assert np.all(np.abs(g.angles) <= 0.3) and len(g) < len(s)
    with pytest.raises(ValueError, match="min_m"):
        filter_range(s, 2.0, 1.0)


def test_segmentation_finds_the_three_objects():
    rows, circles = room_scan()
    s = rows_to_scan(rows)
    segs = segment(s)
    assert len(segs) == 3
    centres = sorted(float(np.arctan2(*s.points[i].mean(axis=0)[::-1])) for i in segs)
    expected = sorted(np.arctan2(circles[:, 1], circles[:, 0]))
    np.testing.assert_allclose(centres, expected, atol=0.02)
    assert all(segment_extent(s.points[i]) < 0.25 for i in segs)


def test_segment_extents_of_a_scan_are_each_segments_extent():
    """The one-gather version gives each segment's own extent, float for float."""
    rows, _ = room_scan()
    s = rows_to_scan(rows)
    segs = segment(s, SegmentConfig(min_points=1))
    segs = [*segs, np.arange(len(s))]  # and the whole scan as one long segment
    got = segment_extents(s.points, segs)
    assert got == [segment_extent(s.points[i]) for i in segs]
    assert max(got) > 1.0 > min(got) > 0.0
    assert segment_extents(s.points, []) == []


def test_threshold_grows_with_range():
    cfg = SegmentConfig()
    t = breakpoint_threshold(np.array([0.5, 1.0, 4.0]), np.full(3, URG_STEP), cfg)
    assert np.all(np.diff(t) > 0)
    # Borges & Aldon: r sin(dphi)/sin(lambda - dphi) + 3 sigma, by hand at r = 1 m
    lam = np.deg2rad(10)
    assert t[1] == pytest.approx(np.sin(URG_STEP) / np.sin(lam - URG_STEP) + 0.03)


def test_a_wall_at_grazing_incidence_is_not_split_but_a_gap_is():
    # A straight wall x = 1 seen from -60 to 60 degrees: one segment.
    a = ANGLES[np.abs(ANGLES) < np.deg2rad(60)]
    r = 1.0 / np.cos(a)
    s = scan_from_ranges(r, a)
    assert not breakpoints(s).any()
    # Two objects 0.2 m apart in range at the same bearing neighbourhood: split.
    r2 = np.where(a > 0, r + 0.2, r)
    assert breakpoints(scan_from_ranges(r2, a)).sum() == 1
    # A hole of missing returns breaks the wall too.
    keep = (a < -0.1) | (a > 0.1)
    assert len(segment(scan_from_ranges(r[keep], a[keep]))) == 2


def test_scan_from_ranges_drops_no_returns():
    s = scan_from_ranges(
        np.array([1.0, 81.9, np.nan, 2.0]), np.array([0.0, 0.1, 0.2, 0.3]), max_range=80.0
    )
    assert len(s) == 2 and s.n_dropped == 2
    with pytest.raises(ValueError, match="equal 1-D shapes"):
        scan_from_ranges(np.ones(3), np.ones(2))


def test_median_is_numpys_bit_for_bit():
    """breakpoints' private median equals np.median exactly, odd and even sizes, NaN included."""
    from nao_teach.perception.scan import _median

    rng = np.random.default_rng(3)
    for n in range(1, 40):
        v = rng.normal(size=n)
        assert _median(v) == float(np.median(v))
        v[rng.integers(n)] = np.nan
        assert np.isnan(_median(v)) and np.isnan(np.median(v))


def test_breakpoints_equal_the_threshold_on_every_pair():
    """breakpoints computes D_max only where two points are further apart than 3σ_r (every
    D_max is at least that in a sorted scan): the same breaks as ``gap > D_max`` on every pair,
    on sorted scans with walls, gaps and objects, even beams, and unsorted ones (the full test)."""
    from nao_teach.perception.scan import (
        Scan,
        breakpoint_threshold,
        breakpoints,
        scan_from_ranges,
    )

    rng = np.random.default_rng(7)
    cfg = SegmentConfig()
    n_breaks = 0
    for trial in range(30):
        a = np.sort(rng.uniform(-2.0, 2.0, 400))
        if trial % 3 == 1:  # the URG's even beams (no gap: the median is never needed)
            a = ANGLES[:400]
        r = np.where(rng.random(400) < 0.1, rng.uniform(0.3, 4.0, 400), 2.0 + 0.3 * np.sin(3 * a))
        scan = scan_from_ranges(r, a)
        if trial % 3 == 0:  # unsorted beams: the threshold is worked out on every pair
            o = rng.permutation(len(scan))
            scan = Scan(scan.points[o], scan.ranges[o], scan.angles[o])
        dphi = np.diff(scan.angles)
        gap = np.hypot(*np.diff(scan.points, axis=0).T)
        step = float(np.median(dphi))
        step = step if step > 0 else URG_STEP
        ref = (gap > breakpoint_threshold(scan.ranges[:-1], dphi, cfg)) | (
            dphi > cfg.max_gap_steps * step
        )
        got = breakpoints(scan, cfg)
        assert np.array_equal(got, ref)
        n_breaks += int(ref.sum())
    assert n_breaks > 100


def test_sum_rows_is_sum_over_axis_0():
    """_sum_rows (einsum's loop from 128 rows) gives p.sum(axis=0) bit for bit: both add the
    rows in order; checked on laser-like points and on centred ones, 1 to 700 rows."""
    from nao_teach.perception.scan import _sum_rows

    rng = np.random.default_rng(5)
    for n in [*range(1, 140), *rng.integers(140, 700, 40).tolist()]:
        a = np.sort(rng.uniform(-2.0, 2.0, n))
        p = rng.uniform(0.3, 4.0, n)[:, None] * np.c_[np.cos(a), np.sin(a)]
        for q in (p, p - p.mean(axis=0)):
            assert np.array_equal(_sum_rows(q), q.sum(axis=0))
