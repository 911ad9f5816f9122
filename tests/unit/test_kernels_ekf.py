"""The compiled EKF-SLAM kernels (``nao_teach/estimation/_ekf_kernels.py``) against the
readable code, with the kernels on and off: the landmark update (``EKFSLAM.update_landmark``:
``sparse_innovation``, ``chol2``, the gates, ``_correct``), the prediction (``predict_inplace``
and the extra states' transform of ``EKFSLAM._predict``) and the gate of an unlabelled
measurement against the map (``update_unknown``'s ``_d2_all``) and the heading update
(``update_heading``). Every step of a simulated walk
through the worlds' landmarks is compared from the same state; and hand cases."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from nao_teach import kernels
from nao_teach.estimation.ekf_slam import EKFSLAM, RobotExtraStates, SLAMSettings
from nao_teach.mission.models import WALK_BIAS_NAMES, walk_bias_jacobian
from nao_teach.sim.world import load_scenario

pytest.importorskip("numba")

SETTINGS = {
    "default": SLAMSettings(),
    "mission": SLAMSettings(gate_prob=0.99, confirm_sightings=2, delayed_init=True, fej=True),
    "no_fej": SLAMSettings(fej=False),
    "tentative": SLAMSettings(confirm_sightings=3, delayed_init=False, fej=False),
    "joseph": SLAMSettings(joseph=True),  # the kernel stays off: the readable update runs
}


@pytest.fixture
def kernel_statuses(monkeypatch) -> list[int]:
    """The statuses the kernel returned (0: it updated itself), to show it was used."""
    from nao_teach.estimation import _ekf_kernels as K

    real, seen = K.landmark_update, []

    def spy(*args):
        out = real(*args)
        seen.append(int(out[0]))
        return out

    monkeypatch.setattr(K, "landmark_update", spy)
    return seen


def _clone(f: EKFSLAM) -> EKFSLAM:
    """An independent copy of what an update or prediction changes (a deep copy costs ~10×)."""
    g = copy.copy(f)
    g._rows = None  # the prediction's views of P: rebuilt for the copy's P
    g._x, g._P, g._m_first, g._rot = f._x.copy(), f._P.copy(), f._m_first.copy(), f._rot.copy()
    g.id_to_index, g._index_to_id, g.nis = dict(f.id_to_index), list(f._index_to_id), list(f.nis)
    g._tentative, g._delayed = copy.deepcopy(f._tentative), copy.deepcopy(f._delayed)
    g._pose_lin = copy.copy(f._pose_lin)
    return g


def _same_filter(a: EKFSLAM, b: EKFSLAM) -> None:
    np.testing.assert_allclose(a._x, b._x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(a._P, b._P, rtol=1e-12, atol=1e-12)
    assert np.array_equal(a._P, a._P.T)  # exactly symmetric
    np.testing.assert_allclose(a.nis, b.nis, rtol=1e-12, atol=1e-12)
    assert (a.updates, a.rejected, a.initialised, a.bearing_only) == (
        b.updates,
        b.rejected,
        b.initialised,
        b.bearing_only,
    )
    assert a.id_to_index == b.id_to_index and sorted(a._tentative) == sorted(b._tentative)


WALK_BIAS = RobotExtraStates(
    WALK_BIAS_NAMES, np.zeros(4), np.diag([0.05, 0.02, 0.02, 0.05]) ** 2, walk_bias_jacobian
)


def _walk(
    scenario: str, settings: SLAMSettings, seed: int, steps: int = 300, extra=None, on_predict=None
):
    """Yield (filter, lid, z, R) of a noisy walk seeing the scenario's landmarks (3 m range),
    with 5 % range and 5 % bearing outliers; the caller updates the filter."""
    sc = load_scenario(scenario)
    L = {lm.id: np.array(lm.shape.center) for lm in sc.landmarks}
    centre = np.mean(list(L.values()), axis=0)
    rng = np.random.default_rng(seed)
    X = np.array(sc.start, dtype=float)
    f = EKFSLAM(X, np.diag([1e-4, 1e-4, 1e-5]), settings, extra=extra)
    R = np.diag([0.03**2, 0.02**2])
    Q = np.diag([0.02**2, 0.01**2, 0.01**2])
    for _ in range(steps):
        # wander about the landmarks' centroid (steer back towards it)
        to_c = math.atan2(centre[1] - X[1], centre[0] - X[0]) - X[2]
        turn = 0.2 * math.remainder(to_c, 2 * math.pi) + rng.normal(0.0, 0.15)
        d = np.array([0.1, 0.0, turn])
        c, s = math.cos(X[2]), math.sin(X[2])
        X = X + [c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]]
        odo = d + rng.normal(0.0, [0.02, 0.01, 0.01])
        if on_predict is None:
            f.predict_odometry(odo, Q)
        else:
            on_predict(f, odo, Q)
        for lid, m in L.items():
            dx, dy = m - X[:2]
            r = math.hypot(dx, dy)
            if r > 3.0:
                continue
            z = np.array([r, math.atan2(dy, dx) - X[2]]) + rng.normal(0.0, [0.03, 0.02])
            u = rng.random()
            if u < 0.05:
                z[0] += 1.0  # a range outlier (the bearing-only fallback)
            elif u < 0.1:
                z[1] += 1.0  # outside every gate
            yield f, lid, z, R


@pytest.mark.parametrize("name", list(SETTINGS))
@pytest.mark.parametrize("scenario", ["aisl_lab", "office"])
def test_every_update_of_a_walk_from_the_same_state(
    scenario: str, name: str, kernel_statuses: list[int]
) -> None:
    statuses: dict[str, int] = {}
    for f, lid, z, R in _walk(scenario, SETTINGS[name], seed=1):
        ref = _clone(f)
        with kernels.compiled():
            got = f.update_landmark(lid, z, R)
        want = ref.update_landmark(lid, z, R)
        assert got == want
        _same_filter(f, ref)
        statuses[got] = statuses.get(got, 0) + 1
    assert statuses.get("updated", 0) > 100 and statuses.get("rejected", 0) > 3, statuses
    if name == "joseph":
        assert not kernel_statuses
    else:  # the kernel did most updates itself
        assert kernel_statuses.count(0) > 0.8 * statuses["updated"]


@pytest.mark.parametrize("extra", [None, WALK_BIAS])
@pytest.mark.parametrize("name", ["default", "no_fej"])
def test_every_prediction_and_gate_of_a_walk_from_the_same_state(name: str, extra) -> None:
    checked = {"predict": 0, "gate": 0}

    def predict_both(f: EKFSLAM, odo, Q) -> None:
        ref = _clone(f)
        with kernels.compiled():
            f.predict_odometry(odo, Q)
        ref.predict_odometry(odo, Q)
        _same_filter(f, ref)
        assert f._pose_lin == ref._pose_lin
        checked["predict"] += 1

    for f, lid, z, R in _walk("office", SETTINGS[name], 2, 150, extra, predict_both):
        ref = _clone(f)
        with kernels.compiled():
            got = f.update_unknown(z, R, new_landmarks=False)
            d2 = f._d2_all(z, R)
        want = ref.update_unknown(z, R, new_landmarks=False)
        assert got == want
        _same_filter(f, ref)
        d2_ref = ref._d2_all(z, R)
        assert type(d2) is list and len(d2) == len(d2_ref)
        np.testing.assert_allclose(d2, d2_ref, rtol=1e-12, atol=1e-12)
        checked["gate"] += len(d2)
        f.update_landmark(lid, z, R)  # the map grows (readable)
    assert checked["predict"] == 150 and checked["gate"] > 1000, checked


@pytest.mark.parametrize("extra", [None, WALK_BIAS])
def test_every_heading_update_of_a_walk_from_the_same_state(extra) -> None:
    rng = np.random.default_rng(4)
    statuses = []
    for f, lid, z, R in _walk("aisl_lab", SETTINGS["mission"], 3, 150, extra):
        nu, var = rng.normal(0.0, 0.02), rng.uniform(1e-5, 1e-3)
        if rng.random() < 0.1:
            nu += 1.0  # outside the gate
        ref = _clone(f)
        with kernels.compiled():
            got = f.update_heading(nu, var)
        assert got == ref.update_heading(nu, var)
        _same_filter(f, ref)
        statuses.append(got)
        f.update_landmark(lid, z, R)
    assert statuses.count("updated") > 100 and "rejected" in statuses


def test_a_landmark_whose_S_is_not_positive_definite_is_at_infinity() -> None:
    f = _two_landmarks()
    f._P[3:5, 3:5] = -np.eye(2)  # (not a covariance: S of landmark 1 is not definite)
    R = np.diag([0.03**2, 0.02**2])
    with kernels.compiled():
        got = f._d2_all(np.array([1.0, 0.5]), R)
    want = f._d2_all(np.array([1.0, 0.5]), R)
    assert got[0] == want[0] == math.inf and got[1] == pytest.approx(want[1], rel=1e-12)


def _two_landmarks() -> EKFSLAM:
    f = EKFSLAM([0.0, 0.0, 0.0], np.diag([1e-4, 1e-4, 1e-5]), SLAMSettings(confirm_sightings=1))
    R = np.diag([0.03**2, 0.02**2])
    f.update_landmark(1, [1.0, 0.5], R)
    f.update_landmark(2, [2.0, -3.1], R)  # behind: bearings near ±π
    return f


@pytest.mark.parametrize(
    ("lid", "z", "kernel"),
    [
        (1, [1.0, 0.5], [0]),  # the same reading again
        (1, [1.02, 0.5 + 2 * math.pi], [0]),  # bearing off by a turn: wrapped
        (2, [2.0, 3.1], [0]),  # across ±π
        (1, [5.0, 0.5], [1]),  # a range outlier: the bearing-only fallback (readable)
        (1, [1.0, -2.0], [1]),  # outside every gate
        (1, [np.nan, 0.5], []),  # an invalid reading: rejected before the kernel
        (3, [1.0, 0.0], []),  # a new landmark: the readable augmentation
    ],
)
def test_hand_cases(lid: int, z, kernel: list[int], kernel_statuses: list[int]) -> None:
    _hand_case(lid, z)
    assert kernel_statuses == kernel


def _hand_case(lid: int, z) -> None:
    f = _two_landmarks()
    ref = _clone(f)
    R = np.diag([0.03**2, 0.02**2])
    with kernels.compiled():
        got = f.update_landmark(lid, z, R)
    assert got == ref.update_landmark(lid, z, R)
    _same_filter(f, ref)


def test_a_landmark_on_the_robot_raises_the_readable_error() -> None:
    f = _two_landmarks()
    f._x[3:5] = f._x[:2]
    R = np.eye(2) * 1e-3
    with pytest.raises(ValueError, match="coincides with the robot") as ref:
        _clone(f).update_landmark(1, [1.0, 0.0], R)
    with kernels.compiled(), pytest.raises(ValueError) as got:
        f.update_landmark(1, [1.0, 0.0], R)
    assert str(got.value) == str(ref.value)


def test_a_wrong_kernel_would_be_caught(monkeypatch) -> None:
    from nao_teach.estimation import _ekf_kernels as K

    real = K.landmark_update

    def half_gain(x, P, *args):
        x0 = x.copy()
        out = real(x, P, *args)
        x[:] = 0.5 * (x + x0)
        return out

    monkeypatch.setattr(K, "landmark_update", half_gain)
    with pytest.raises(AssertionError):
        _hand_case(1, [1.05, 0.52])
