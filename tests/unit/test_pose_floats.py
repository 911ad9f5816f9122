"""compose / inverse / between on Python floats: the numbers of the numpy formula, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach.geometry import between, compose, inverse, wrap_angle

pytestmark = pytest.mark.timeout(60)


def _compose_ref(X_AB, X_BC):
    """compose as first written, on numpy scalars."""
    a, b = np.asarray(X_AB, dtype=float), np.asarray(X_BC, dtype=float)
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array(
        [a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], float(wrap_angle(a[2] + b[2]))]
    )


def _inverse_ref(X_AB):
    a = np.asarray(X_AB, dtype=float)
    c, s = np.cos(a[2]), np.sin(a[2])
    return np.array([-c * a[0] - s * a[1], s * a[0] - c * a[1], float(wrap_angle(-a[2]))])


def test_pose_operations_are_the_numpy_formula_exactly():
    rng = np.random.default_rng(11)
    edges = np.array([np.pi, -np.pi, np.nextafter(np.pi, 0.0), 0.0, -0.0, 2 * np.pi, 1e-300])
    for _ in range(5000):
        a, b = rng.normal(0.0, 3.0, 3), rng.normal(0.0, 3.0, 3)
        a[2], b[2] = rng.choice(edges) if rng.random() < 0.2 else a[2], b[2] * 10
        for x, y in ((a, b), (a.tolist(), b.tolist()), (a, [1, 2, 3])):
            assert compose(x, y).tolist() == _compose_ref(x, y).tolist()
            assert inverse(x).tolist() == _inverse_ref(x).tolist()
            assert between(x, y).tolist() == _compose_ref(_inverse_ref(x), y).tolist()
    out = compose(np.array([1.0, 2.0, 0.5, 9.0]), [0.1, 0.2, 0.3])  # extra entries unused
    assert (
        out.shape == (3,)
        and out.tolist() == _compose_ref([1.0, 2.0, 0.5], [0.1, 0.2, 0.3]).tolist()
    )
    with np.errstate(invalid="ignore"):  # cos(inf), as the formula: NaN
        assert np.isnan(compose([0.0, 0.0, np.inf], [1.0, 0.0, 0.0])).all()


def test_segment_at_is_searchsorted():
    """Polyline.segment_at by bisect: np.searchsorted(side="right")'s index, clamped."""
    from nao_teach.geometry import Polyline

    rng = np.random.default_rng(13)
    line = Polyline(np.cumsum(rng.uniform(0.1, 1.0, (9, 2)), axis=0))
    ss = [*line.s0.tolist(), -0.0, -1.0, line.length, 1e9, np.nan, *rng.uniform(-1, 12, 200)]
    for s in ss:
        k = int(np.searchsorted(line.s0, s, side="right")) - 1
        assert line.segment_at(s) == min(max(k, 0), len(line.seg_len) - 1)
        assert line.segment_at(np.float64(s)) == line.segment_at(s)
