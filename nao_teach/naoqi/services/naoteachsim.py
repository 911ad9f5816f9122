"""NaoTeachSim: simulation only (no such module on a robot): ground truth and the clock."""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import Service
from .errors import NAOqiError, parse_args

__all__ = ["NaoTeachSim"]


class NaoTeachSim(Service):
    """Simulation only (no such module on a robot): ground truth and the clock."""

    NAME = "NaoTeachSim"
    #: methods that return what libqi cannot send, or skip the NAOqi layouts for a caller in
    #: the same process (:class:`nao_teach.robot.Robot`); ``nao-teach serve`` does not register
    #: them. Each gives the numbers of its NAOqi call, without the argument parsing or copies.
    IN_PROCESS_ONLY = frozenset(
        {
            "getLaserArray",
            "getLaserScan",
            "getOdometry",
            "getSonarPair",
            "getLandmarkValue",
            "getTruePoseArray",
        }
    )

    def getTruePose(self, *args: Any) -> list[float]:  # noqa: N802
        """``[x, y, theta]`` of the robot in W (the truth, not the odometry)."""
        parse_args(self._call("getTruePose"), args, [])
        with self._b.lock:
            return [float(v) for v in self._b.world.true_pose()]

    def getTime(self, *args: Any) -> float:  # noqa: N802
        """Simulated time [s]."""
        parse_args(self._call("getTime"), args, [])
        return self._b.time

    def getSpeed(self, *args: Any) -> float:  # noqa: N802
        """Simulated seconds per wall second (real-time server), 0.0 when stepped in process."""
        parse_args(self._call("getSpeed"), args, [])
        return self._b.speed if self._b.realtime else 0.0

    def getCollisions(self, *args: Any) -> int:  # noqa: N802
        parse_args(self._call("getCollisions"), args, [])
        return int(self._b.world.collisions)

    def getObjectsMoved(self, *args: Any) -> int:  # noqa: N802
        parse_args(self._call("getObjectsMoved"), args, [])
        with self._b.lock:
            return int(self._b.world.objects_moved())

    def getScenario(self, *args: Any) -> str:  # noqa: N802
        """The scenario's name."""
        parse_args(self._call("getScenario"), args, [])
        return str(self._b.scenario.name)

    def getRobot(self, *args: Any) -> str:  # noqa: N802
        """The robot profile served: "nao4", "nao5" or "nao6" (``nao-teach serve --robot``)."""
        parse_args(self._call("getRobot"), args, [])
        return self._b.profile.name

    def getMarkSizes(self, *args: Any) -> list:  # noqa: N802
        """``[[markID, size_m], ...]``: the known landmark sizes (for range from ``sizeX``)."""
        parse_args(self._call("getMarkSizes"), args, [])
        return [[int(lm.id), float(lm.shape.diameter)] for lm in self._b.scenario.landmarks]

    def getLaserBuffer(self, *args: Any) -> bytes:  # noqa: N802
        """The laser rows packed as N x 4 little-endian float64 (a fast typed path).

        Same numbers as ``ALMemory.getData("Device/Laser/Value")``; decode with
        ``numpy.frombuffer(buf, "<f8").reshape(-1, 4)``.
        """
        parse_args(self._call("getLaserBuffer"), args, [])
        return self._b.laser_table().astype("<f8", copy=False).tobytes()

    def getLaserArray(self, *args: Any) -> np.ndarray:  # noqa: N802
        """In process only (not served over libqi): the laser table itself, read-only.

        A (N, 4) float64 array of the same numbers as ``Device/Laser/Value`` (padding rows
        zero), so that :meth:`nao_teach.robot.Robot.laser_scan` stays in numpy end to end.
        """
        parse_args(self._call("getLaserArray"), args, [])
        return self._b.laser_table()

    # -- in process only (IN_PROCESS_ONLY): the same numbers as the NAOqi calls named -------

    def getLaserScan(self) -> tuple[np.ndarray, int]:  # noqa: N802
        """In process only: ``(table, k)``, :meth:`getLaserArray`'s read-only (N, 4) table and
        the number of its rows that passed the filters (the first ``k``; the rest are zero)."""
        b = self._b
        with b.lock:
            return b.laser_table(), b.laser_count

    def getOdometry(self) -> np.ndarray:  # noqa: N802
        """In process only: ``ALMotion.getRobotPosition(True)`` as a new (3,) array."""
        with self._b.lock:
            return self._b.nao.odometry()

    def getTruePoseArray(self) -> np.ndarray:  # noqa: N802
        """In process only: :meth:`getTruePose` as a new (3,) array."""
        with self._b.lock:
            return self._b.world.true_pose()

    def getSonarPair(self) -> tuple[float, float]:  # noqa: N802
        """In process only: ``ALMemory.getData`` of the left and right sonar ``Sensor/Value``
        keys [m] (refreshed as those calls refresh them while ALSonar is subscribed)."""
        left, right = self._b.sonar_values()
        return float(left), float(right)

    def getLandmarkValue(self) -> list:  # noqa: N802
        """In process only: ``ALMemory.getData("LandmarkDetected")`` itself, not a copy (the
        caller must not edit it)."""
        return self._b.landmark_value()

    def step(self, *args: Any) -> float:
        """``step(dt)``: advance simulated time by ``dt`` s now; returns the new time."""
        (dt,) = parse_args(self._call("step"), args, [("dt", "float")])
        if dt < 0:
            raise NAOqiError(f"NaoTeachSim.step: dt {dt} must be >= 0")
        self._b.advance(dt)
        return self._b.time
