"""The compiled k-means kernels (``nao_teach/perception/_kmeans_kernels.py``) against the numpy
batch code (``_kmeans_batch._kmeans_plus_plus``, ``_lloyd``), with the kernels on and off:
the choice of k and its fits on objects cut from simulated scans, and hand cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nao_teach import kernels
from nao_teach.perception import _kmeans_batch as KB
from nao_teach.perception.kmeans import KMeans, choose_k
from nao_teach.sim import sensors as S
from nao_teach.sim.world import World

pytest.importorskip("numba")


def _objects(scenario: str, seed: int, count: int):
    """``count`` point sets of 1–3 scan segments (breaks > 0.1 m, extent ≤ 0.6 m), from
    random poses in the scenario: what the mission gives the choice of k."""
    world = World(scenario, seed=0)
    rng = np.random.default_rng(seed)
    seg = world.geometry().segments.reshape(-1, 2)
    lo, hi = seg.min(axis=0), seg.max(axis=0)
    out = []
    while len(out) < count:
        world.set_true_pose([*rng.uniform(lo, hi), rng.uniform(-math.pi, math.pi)])
        T, k = S.laser_table_count(world, None, rng)
        P = T[:k, 2:] / 1000.0
        if k < 10:
            continue
        cuts = np.flatnonzero(np.hypot(*np.diff(P, axis=0).T) > 0.1) + 1
        parts = [p for p in np.split(P, cuts) if len(p) >= 3 and np.ptp(p, axis=0).max() <= 0.6]
        if not parts:
            continue
        pick = rng.permutation(len(parts))[: rng.integers(1, 4)]
        out.append(np.concatenate([parts[i] for i in sorted(pick)]))
    return out


def _fits_same(a, b) -> None:
    """Fits alike: labels exact, means and inertia (float64 from the labels) to 1e-12. Not
    n_iter: restarts that end in the same clusters tie in inertia but for float32 rounding,
    and which of them is reported (with its rounds) may differ: see :func:`_rounds_same`."""
    for (m0, l0, i0, _), (m1, l1, i1, _) in zip(a, b, strict=True):
        np.testing.assert_array_equal(l1, l0)  # labels: exact
        np.testing.assert_allclose(m1, m0, rtol=1e-12, atol=1e-12)
        assert i1 == pytest.approx(i0, rel=1e-12, abs=1e-12)


def _rounds_same(X, k: int, n_init: int, seed: int) -> None:
    """The two kernels alone: the same seeds (exact), every restart the same rounds (exact)
    and final means up to float32 rounding of eq. 8's sums (BLAS adds in its own order)."""
    prep = KB._setup(X)
    seeds = _both(lambda: KB.kmeans_plus_plus(X, prep[4], k, n_init, np.random.default_rng(seed)))
    np.testing.assert_array_equal(seeds[1], seeds[0])
    limit = 1e-4 * prep[3]
    ref, got = _both(lambda: KB._lloyd(X, prep[5], prep[4], seeds[0], 300, limit, prep[2]))
    assert got[0].dtype == ref[0].dtype == np.float32
    np.testing.assert_array_equal(got[2], ref[2])  # rounds of each restart
    for a, b in zip(ref[:2], got[:2], strict=True):
        np.testing.assert_allclose(b, a, rtol=1e-5, atol=1e-6 * float(np.abs(a).max()))


@pytest.mark.parametrize("scenario", ["aisl_lab", "office"])
def test_choice_of_k_and_its_fits_on_scan_objects(scenario: str) -> None:
    answers = set()
    for i, pts in enumerate(_objects(scenario, 5, 40)):
        ks = [k for k in range(2, 7) if k < len(np.unique(pts, axis=0))]  # as choose_k tries
        n_init = (3, 10)[i % 2]
        ref = KB.fit_ks(pts, ks, n_init, 300, 1e-4, i)
        with kernels.compiled():
            got = KB.fit_ks(pts, ks, n_init, 300, 1e-4, i)
            k1 = choose_k(pts, ks, object_size=0.0, n_init=n_init, random_state=i)
        _fits_same(ref, got)
        k0 = choose_k(pts, ks, object_size=0.0, n_init=n_init, random_state=i)
        assert k1 == k0
        answers.add(k0)
        for k in ks:
            _rounds_same(pts, k, n_init, i)
    assert len(answers) >= 2  # the sets were not all alike


def _both(fn):
    """``fn()`` with the kernels off, then on."""
    ref = fn()
    with kernels.compiled():
        got = fn()
    return ref, got


@pytest.mark.parametrize(
    "X",
    [
        np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.5, 0.5], [3.0, 3.0]]),
        np.repeat([[0.0, 0.0], [1.0, 1.0]], 5, axis=0),  # 2 distinct points: k > 2 runs out
        np.random.default_rng(0).normal(size=(400, 2)),  # n > 128: numpy's sum splits
        np.vstack([np.random.default_rng(1).normal(size=(30, 2)) * 0.01 + c for c in [0, 1, 3]]),
        np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]) + 100.0,  # ties, far away
    ],
)
def test_hand_cases(X) -> None:
    ks = [k for k in range(2, 7) if k <= len(X)]
    ref, got = _both(lambda: _or_error(KB.fit_ks, X, ks, 4, 300, 1e-4, 3))
    if isinstance(ref, str):  # out of distinct points: the same error
        assert got == ref and "distinct points" in ref
    else:
        _fits_same(ref, got)
    for k in ks:  # KMeans.fit: the seeding's float64 retry when float32 runs out of points
        ref, got = _both(lambda k=k: _fit_or_error(X, k))
        assert type(ref) is type(got)
        if isinstance(ref, str):
            assert got == ref
        else:
            _fits_same([ref], [got])


def _or_error(fn, *args):
    try:
        return fn(*args)
    except ValueError as e:
        return str(e)


def _fit_or_error(X, k):
    try:
        km = KMeans(k, n_init=4, random_state=7).fit(X)
    except ValueError as e:
        return str(e)
    return km.cluster_centers_, km.labels_, km.inertia_, km.n_iter_


def test_an_emptied_cluster_is_reseeded_by_the_numpy_code() -> None:
    X = np.random.default_rng(2).normal(size=(50, 2))
    init = np.array([[[0.0, 0.0], [0.1, 0.0], [50.0, 50.0]]])  # the far mean gets no point
    prep = KB._setup(X)
    ref, got = _both(lambda: KB._fit_from(X, prep, 3, init, 100, 1e-4))
    _fits_same([ref], [got])


def test_max_iter_stops_the_rounds_alike() -> None:
    X = np.vstack([np.random.default_rng(3).normal(size=(200, 2)), [[8.0, 8.0]]])
    for max_iter in (1, 2, 3):
        ref, got = _both(lambda m=max_iter: KB.fit_ks(X, [3, 4], 5, m, 0.0, 1))
        _fits_same(ref, got)


def test_a_wrong_kernel_would_be_caught(monkeypatch) -> None:
    from nao_teach.perception import _kmeans_kernels as K

    real = K.seed_picks

    def off_by_one(*args):
        picks, failed = real(*args)
        return (picks + 1) % args[0].shape[1], failed

    monkeypatch.setattr(K, "seed_picks", off_by_one)
    pts = _objects("aisl_lab", 5, 5)
    with pytest.raises(AssertionError):
        for i, p in enumerate(pts):
            ref, got = _both(lambda p=p, i=i: KB.fit_ks(p, [2, 3, 4], 3, 300, 1e-4, i))
            _fits_same(ref, got)
