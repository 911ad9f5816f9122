"""The mission with the compiled kernels (:mod:`nao_teach.kernels`) is the mission.

Each kernel is held to its readable code by its own unit tests; here whole closed-loop runs
of the mission's default settings, where a small difference could grow (a gate, a choice of k
or a wall pick that flips), must stay with the numpy code's: same periods, same end, every
estimated and true pose within 1e-9 m (measured: 1e-14 to 1e-11).

Not everywhere: on the office tour without the wall-heading updates and with FEJ (seed 3) a
last-bit difference grows from 1e-12 m at period 424 to 1 cm by the end (NEES 8.64 against
8.74), as any rounding would in a filter that the walls no longer hold. So the kernels stay
off by default and the README's figures are the numpy code's.
"""

from __future__ import annotations

import numpy as np
import pytest

from nao_teach import kernels
from nao_teach.mission import MissionConfig, run_mission
from nao_teach.naoqi.services import SimSession
from nao_teach.sim.world import load_scenario

pytest.importorskip("numba")
# the first run in a fresh clone compiles every kernel (tens of seconds on a loaded machine)
pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]


def _run(name: str, seed: int, on: bool, **cfg):
    scen = load_scenario(name)
    with kernels.compiled(on):
        session = SimSession(scen, seed=seed)
        try:
            return run_mission(session, scenario=scen, config=MissionConfig(**cfg), seed=seed)
        finally:
            session.close()


@pytest.mark.parametrize(
    ("name", "seed", "cfg"),
    [
        ("aisl_lab", 0, {"avoidance": "reflex"}),
        ("aisl_lab", 1, {"avoidance": "vfh"}),
        ("office", 0, {}),
    ],
)
def test_compiled_run_is_the_numpy_run(name, seed, cfg):
    plain, fast = _run(name, seed, False, **cfg), _run(name, seed, True, **cfg)
    assert (fast.status, len(fast.times)) == (plain.status, len(plain.times))
    for what in ("est_path", "true_path", "odo_path"):
        a, b = getattr(plain, what), getattr(fast, what)
        assert np.abs(a - b).max() < 1e-9, what
    assert np.allclose(fast.est_cov, plain.est_cov, rtol=1e-6, atol=1e-15)
    assert fast.metrics["goal_error_m"] == pytest.approx(plain.metrics["goal_error_m"], abs=1e-9)
    assert sorted(fast.landmarks) == sorted(plain.landmarks)
