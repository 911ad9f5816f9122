"""ALTracker (NAOqi 2.x): follow a registered target; for the simulator, NAOmarks.

Source: the ALTracker API page (doc.aldebaran.com/2-8/naoqi/trackers/altracker-api.html; 2-5 the
same): ``registerTarget(name, param)`` (``"LandMark"``: ``[size_m, [markIDs]]``; ``"RedBall"``:
diameter; ``"Face"``: width; ``"People"``, ``"Sound"``), ``track``, ``stopTracker``,
``setMode`` ("Head", "WholeBody", "Move"), ``setRelativePosition`` (Move mode: the robot's pose
relative to the target ``[x, y, wz, thresholdX, thresholdY, thresholdWz]``), ``getTargetPosition
(frame)``, ``isTargetLost``, ``isNewTargetDetected``, ``toggleSearch``, ``setEffector``,
``setMaximumDistanceDetection``, ``setTimeOut``, as users' scripts call them
(``registerTarget("LandMark", [0.2, [85]])`` then ``setMode("Move")`` and ``track``).

What the simulator does: a ``LandMark`` target is located from ``LandmarkDetected`` (the
tracker subscribes ALLandMarkDetection while it tracks) with the documented range
``d = size / (2 tan(sizeX / 2))`` from the camera; ``getTargetPosition`` gives the last position
[m] in FRAME_TORSO, FRAME_WORLD (odometry) or FRAME_ROBOT. In "Move" mode the robot walks to
its relative position from the mark (as ``moveTo`` does) whenever a new detection is farther
than the thresholds; in "Head" and "WholeBody" modes nothing moves: the 2-D robot has no neck.
The simulated world has no faces, red balls, people or sounds: those targets can be registered
and tracked but are never found (``isTargetLost()`` stays True). ALTracker came with NAOqi 2.x;
like ALAutonomousLife it is served on every robot profile, so 2.x scripts run against the
default ``nao4`` server too.
"""

from __future__ import annotations

import math
from typing import Any

from nao_teach.geometry import compose, inverse
from nao_teach.perception.vision import landmark_layout

from .backend import SimBackend
from .base import Service
from .errors import NAOqiError, parse_args
from .keys import LANDMARK_KEY

__all__ = ["ALTracker", "TARGETS", "MODES"]

TARGETS = ("RedBall", "Face", "LandMark", "LandMarks", "People", "Sound")
MODES = ("Head", "WholeBody", "Move")
EFFECTORS = ("None", "Arms", "LArm", "RArm")
#: the name the tracker subscribes ALLandMarkDetection with
_SUBSCRIBER = "ALTracker"
#: the torso's height above R [m] (FRAME_TORSO's origin), as ALMotion reports it
_TORSO_Z = 0.333
#: the LandmarkDetected field holding the camera pose in FRAME_ROBOT, per layout
_ROBOT_POSE_FIELD = {"1.14": 2, "2.x": 3}


def _marks(call: str, target: str, param: Any) -> dict[int, float]:
    """``LandMark`` ``[size, [ids]]`` or ``LandMarks`` ``[[size, [ids]], ...]`` -> {id: size}."""
    groups = param if target == "LandMarks" else [param]
    out: dict[int, float] = {}
    for g in groups if isinstance(groups, list | tuple) else []:
        if not (isinstance(g, list | tuple) and len(g) == 2 and isinstance(g[1], list | tuple)):
            break
        try:
            size = float(g[0])
            ids = [int(i) for i in g[1]]
        except (TypeError, ValueError):
            break
        if not (math.isfinite(size) and size > 0):
            break
        out.update(dict.fromkeys(ids, size))
    else:
        if out:
            return out
    raise NAOqiError(
        f"{call}: {target} needs [size_m, [markID, ...]]"
        f"{' per group' if target == 'LandMarks' else ''}, got {param!r}"
    )


def _mark_in_robot(value: list, mark: list, size: float) -> tuple[float, float, float]:
    """One mark of a ``LandmarkDetected`` value: its centre (x, y, z) in FRAME_ROBOT [m].

    The camera's pose in FRAME_ROBOT (the profile's field) moved along the ray (alpha, beta) by
    the documented range ``d = size / (2 tan(sizeX / 2))``.
    """
    cam = value[_ROBOT_POSE_FIELD[landmark_layout(value)]]
    _, alpha, beta, size_x = (float(v) for v in mark[0][:4])
    d = size / (2.0 * math.tan(size_x / 2.0))
    yaw = float(cam[5]) + alpha
    ground = d * math.cos(beta)
    return (
        float(cam[0]) + ground * math.cos(yaw),
        float(cam[1]) + ground * math.sin(yaw),
        float(cam[2]) - d * math.sin(beta),
    )


class ALTracker(Service):
    """ALTracker: NAOmark targets located from LandmarkDetected; Move mode walks to them."""

    NAME = "ALTracker"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._targets: dict[str, Any] = {}
        self._active = ""
        self._mode = "Head"
        self._effector = "None"
        self._relative = [0.0, 0.0, 0.0, 0.1, 0.1, 0.3]
        self._search = False
        self._max_distance = 0.0  # 0: no limit
        self._timeout_ms = 0
        self._last_world: list[float] | None = None  # the target in FRAME_WORLD (x, y, z)
        self._seen_at = -1.0  # time stamp of the LandmarkDetected that showed it
        self._new = False
        self._lost = True
        self._monitor: Any = None

    # -- targets -------------------------------------------------------------------------------

    def registerTarget(self, *args: Any) -> None:  # noqa: N802 (NAOqi's names)
        """``registerTarget(target, param)``; ``LandMark``: ``[size_m, [markIDs]]``."""
        call = self._call("registerTarget")
        target, param = parse_args(call, args, [("target", "str"), ("param", "any")])
        if target not in TARGETS:
            raise NAOqiError(f"{call}: target must be one of {', '.join(TARGETS)}, got {target!r}")
        self._targets[target] = _marks(call, target, param) if target.startswith("Land") else param

    def unregisterTarget(self, *args: Any) -> None:  # noqa: N802
        (target,) = parse_args(self._call("unregisterTarget"), args, [("target", "str")])
        self._targets.pop(target, None)
        if target == self._active:
            self.stopTracker()

    def unregisterTargets(self, *args: Any) -> None:  # noqa: N802
        (targets,) = parse_args(self._call("unregisterTargets"), args, [("targets", "list")])
        for t in targets:
            self.unregisterTarget(t)

    def unregisterAllTargets(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("unregisterAllTargets"), args, [])
        self.stopTracker()
        self._targets.clear()

    def getRegisteredTargets(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("getRegisteredTargets"), args, [])
        return sorted(self._targets)

    def getSupportedTargets(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("getSupportedTargets"), args, [])
        return list(TARGETS)

    # -- tracking ------------------------------------------------------------------------------

    def track(self, *args: Any) -> None:
        """``track(target)``: start tracking a registered target (returns at once)."""
        call = self._call("track")
        (target,) = parse_args(call, args, [("target", "str")])
        if target not in self._targets:
            raise NAOqiError(f"{call}: {target!r} is not registered (registerTarget first)")
        b = self._b
        with b.lock:
            self._active = target
            self._lost, self._new, self._last_world, self._seen_at = True, False, None, -1.0
            if target.startswith("Land"):
                b.landmark_subscribers.add(_SUBSCRIBER)
                b.invalidate("camera")
            if self._monitor is None:
                self._monitor = self._follow
                b.add_monitor(self._monitor)

    def stopTracker(self, *args: Any) -> None:  # noqa: N802
        """Stop tracking (a Move-mode walk stops too)."""
        parse_args(self._call("stopTracker"), args, [])
        b = self._b
        with b.lock:
            if self._active and self._mode == "Move":
                b.nao.stop()
            self._active = ""
            b.landmark_subscribers.discard(_SUBSCRIBER)
            if self._monitor is not None:
                b.remove_monitor(self._monitor)
                self._monitor = None

    def isActive(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("isActive"), args, [])
        return bool(self._active)

    def getActiveTarget(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getActiveTarget"), args, [])
        return self._active

    def _update(self) -> bool:
        """Read the newest LandmarkDetected; True when it showed the active target anew."""
        if not self._active.startswith("Land"):
            return False
        b = self._b
        with b.lock:
            value = b.landmark_value()
            stamp = b.timestamps.get(LANDMARK_KEY, -1.0)
            if stamp == self._seen_at:
                return False
            marks = self._targets[self._active]
            seen = [m for m in (value[1] if value else []) if int(m[1][0]) in marks]
            if not seen:
                self._lost = True
                return False
            mark = min(seen, key=lambda m: -float(m[0][3]))  # the nearest looks the largest
            x, y, z = _mark_in_robot(value, mark, marks[int(mark[1][0])])
            if self._max_distance > 0 and math.hypot(x, y) > self._max_distance:
                self._lost = True
                return False
            wx, wy, _ = compose(b.nao.odometry(), [x, y, 0.0])
            self._last_world = [float(wx), float(wy), z]
            self._new = self._new or self._lost
            self._lost, self._seen_at = False, stamp
            return True

    def _follow(self) -> None:
        """Monitor (each control step, under the lock): Move mode walks to the relative pose."""
        if self._mode != "Move" or not self._update() or self._last_world is None:
            return
        b = self._b
        pose = b.nao.odometry()
        tx, ty, _ = compose(inverse(pose), [self._last_world[0], self._last_world[1], 0.0])
        rx, ry, rwz, thx, thy, thwz = self._relative
        facing = math.atan2(ty, tx)  # the target frame looks back along the robot's ray
        gx, gy, _ = compose([tx, ty, facing], [rx, ry, 0.0])
        gth = math.remainder(facing + rwz, 2 * math.pi)
        if abs(gx) > thx or abs(gy) > thy or abs(gth) > thwz:
            if b.awake:
                b.nao.move_to(float(gx), float(gy), float(gth))

    def getTargetPosition(self, *args: Any) -> list[float]:  # noqa: N802
        """``getTargetPosition(frame)`` (``getTargetPosition()``: FRAME_TORSO): the target's
        last position ``[x, y, z]`` [m]; ``[]`` before it was first seen."""
        call = self._call("getTargetPosition")
        got = parse_args(call, args, [], [("frame", "int")])
        frame = got[0] if got else 0
        if frame not in (0, 1, 2):
            raise NAOqiError(f"{call}: frame must be 0 (TORSO), 1 (WORLD) or 2 (ROBOT)")
        self._update()
        if self._last_world is None:
            return []
        wx, wy, z = self._last_world
        if frame == 1:
            return [wx, wy, z]
        with self._b.lock:
            x, y, _ = compose(inverse(self._b.nao.odometry()), [wx, wy, 0.0])
        return [float(x), float(y), z - (_TORSO_Z if frame == 0 else 0.0)]

    def isTargetLost(self, *args: Any) -> bool:  # noqa: N802
        """True until the target is seen, and when the newest detection does not show it."""
        parse_args(self._call("isTargetLost"), args, [])
        self._update()
        return self._lost

    def isNewTargetDetected(self, *args: Any) -> bool:  # noqa: N802
        """True once after the target was found (again); reading it clears it."""
        parse_args(self._call("isNewTargetDetected"), args, [])
        self._update()
        new, self._new = self._new, False
        return new

    # -- settings ------------------------------------------------------------------------------

    def setMode(self, *args: Any) -> None:  # noqa: N802
        """``setMode(mode)``: Head, WholeBody (nothing moves) or Move (walks to the target)."""
        call = self._call("setMode")
        (mode,) = parse_args(call, args, [("mode", "str")])
        if mode not in MODES:
            raise NAOqiError(f"{call}: mode must be one of {', '.join(MODES)}, got {mode!r}")
        self._mode = mode

    def getMode(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getMode"), args, [])
        return self._mode

    def getAvailableModes(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("getAvailableModes"), args, [])
        return list(MODES)

    def setRelativePosition(self, *args: Any) -> None:  # noqa: N802
        """``setRelativePosition([x, y, wz, thresholdX, thresholdY, thresholdWz])``: the robot's
        pose in the target's frame (x toward the robot's side of the mark is negative: ``-0.3``
        stops 0.3 m in front of it) and the tolerances [m, m, rad]."""
        call = self._call("setRelativePosition")
        (target,) = parse_args(call, args, [("target", "list")])
        from nao_teach.checks import finite_vector  # noqa: PLC0415

        vals = [float(v) for v in finite_vector(target, f"{call}: target", 6, exc=NAOqiError)]
        if min(vals[3:]) < 0:
            raise NAOqiError(f"{call}: the thresholds must be >= 0, got {vals[3:]}")
        self._relative = vals

    def getRelativePosition(self, *args: Any) -> list[float]:  # noqa: N802
        parse_args(self._call("getRelativePosition"), args, [])
        return list(self._relative)

    def setEffector(self, *args: Any) -> None:  # noqa: N802
        call = self._call("setEffector")
        (eff,) = parse_args(call, args, [("effector", "str")])
        if eff not in EFFECTORS:
            raise NAOqiError(f"{call}: effector must be one of {', '.join(EFFECTORS)}, got {eff!r}")
        self._effector = eff

    def getEffector(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getEffector"), args, [])
        return self._effector

    def toggleSearch(self, *args: Any) -> None:  # noqa: N802
        """``toggleSearch(search)``: stored (the 2-D robot cannot turn its head to search)."""
        (on,) = parse_args(self._call("toggleSearch"), args, [("search", "bool")])
        self._search = bool(on)

    def isSearchEnabled(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("isSearchEnabled"), args, [])
        return self._search

    def setMaximumDistanceDetection(self, *args: Any) -> None:  # noqa: N802
        """``setMaximumDistanceDetection(m)``: farther targets count as lost (0: no limit)."""
        call = self._call("setMaximumDistanceDetection")
        (d,) = parse_args(call, args, [("distance", "float")])
        if d < 0:
            raise NAOqiError(f"{call}: distance {d} must be >= 0 m")
        self._max_distance = d

    def getMaximumDistanceDetection(self, *args: Any) -> float:  # noqa: N802
        parse_args(self._call("getMaximumDistanceDetection"), args, [])
        return float(self._max_distance)

    def setTimeOut(self, *args: Any) -> None:  # noqa: N802
        """``setTimeOut(ms)``: stored (a target counts as lost on the first detection without
        it)."""
        call = self._call("setTimeOut")
        (ms,) = parse_args(call, args, [("timeOut", "int")])
        if ms < 0:
            raise NAOqiError(f"{call}: timeOut {ms} must be >= 0 ms")
        self._timeout_ms = ms

    def getTimeOut(self, *args: Any) -> int:  # noqa: N802
        parse_args(self._call("getTimeOut"), args, [])
        return self._timeout_ms
