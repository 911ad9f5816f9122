"""The pluggable steps of the loop (:class:`MissionSteps`), with the exercises' signatures."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from nao_teach.control.avoidance import avoid
from nao_teach.estimation import ekf_slam
from nao_teach.perception.fusion import ScanPerception, perceive_points
from nao_teach.perception.vision import Detection

__all__ = ["MissionSteps", "detections", "perceive"]


def detections(marks) -> list[Detection]:
    """Camera marks (:meth:`nao_teach.robot.Robot.landmarks`) → perception ``Detection``s."""
    out = []
    for m in marks:
        rng = getattr(m, "range", None)
        rng = float(rng) if rng is not None and math.isfinite(rng) and rng > 0 else None
        out.append(Detection(int(m.id), float(m.bearing), float(getattr(m, "size_x", 0.0)), rng))
    return out


def perceive(points_R, marks, mark_size: Callable[[int], float], config=None) -> ScanPerception:
    """The default ``MissionSteps.perceive``: the robot's marks and laser points handed to
    :func:`nao_teach.perception.fusion.perceive_points` (the one perception adapter).

    Parameters
    ----------
    points_R : (N, 2) laser points in R [m]; marks : :meth:`nao_teach.robot.Robot.landmarks`
    mark_size : ``mark_size(id) -> diameter`` [m]
    config : :class:`~nao_teach.mission.MissionConfig` (its ``laser`` group) or None
    """
    laser = getattr(config, "laser", None)
    return perceive_points(points_R, detections(marks), lambda i: 0.5 * float(mark_size(i)), laser)


def _default_predict(x, P, delta_R, Q):
    return ekf_slam.predict_odometry(x, P, delta_R, Q)


def _default_update(x, P, z, j, R):
    return ekf_slam.update(x, P, z, j, R)


def _default_add_landmark(x, P, z, R):
    return ekf_slam.add_landmark(x, P, z, R)


@dataclass(frozen=True)
class MissionSteps:
    """The pluggable steps of the loop, with the exercises' signatures.

    ``perceive(points_R (N,2), marks, mark_size[, config]) -> ScanPerception`` (see
    :func:`perceive`); ``predict(x, P, delta_R, Q) -> (x, P)`` (ex05);
    ``update(x, P, z, j, R) -> (x, P)`` or ``(x, P, nis)`` (ex05);
    ``add_landmark(x, P, z, R) -> (x, P)`` (ex05);
    ``pi_step(e, integral, kp, Ti, T, eps, u0) -> (u, integral)`` (ex06) or None for the
    package's law with anti-windup; ``avoid(left, right, security) -> (vx, vtheta)`` (ex07).
    """

    perceive: Callable = field(default=None)  # type: ignore[assignment]
    predict: Callable = _default_predict
    update: Callable = _default_update
    add_landmark: Callable = _default_add_landmark
    pi_step: Callable | None = None
    avoid: Callable = avoid

    @property
    def package_filter(self) -> bool:
        """True when ``predict``, ``update`` and ``add_landmark`` are the package's own."""
        return (
            self.predict is _default_predict
            and self.update is _default_update
            and self.add_landmark is _default_add_landmark
        )

    def __post_init__(self) -> None:
        if self.perceive is None:
            object.__setattr__(self, "perceive", perceive)
        for name in ("perceive", "predict", "update", "add_landmark", "avoid"):
            if not callable(getattr(self, name)):
                raise TypeError(
                    f"MissionSteps.{name}: must be callable, got {getattr(self, name)!r}"
                )
