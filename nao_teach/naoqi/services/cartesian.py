"""ALMotion's Cartesian control: effector paths in FRAME_TORSO, FRAME_WORLD or FRAME_ROBOT.

Source: the ALMotion Cartesian control API pages (doc.aldebaran.com/2-8/naoqi/motion/
control-cartesian-api.html; 1-14/naoqi/motion/control-cartesian-api.html for the singular
1.14 forms ``positionInterpolation``/``transformInterpolation``). The documentation's
``almotion_wbKick.py`` and ``almotion_cartesianArm*.py`` examples use them.

The 2-D robot has no limbs to move: each call is checked (effector, frame, a path of 6-D
positions or 12/16-float transforms, an axis mask, times) and blocks for the time the robot
would take; nothing in the simulation moves (the nearest honest thing).
"""

from __future__ import annotations

import math
from typing import Any

from .errors import NAOqiError, parse_args

__all__ = ["CartesianControl", "EFFECTORS", "arm_position6d"]

#: the effectors of the Cartesian control (NAO)
EFFECTORS = ("Head", "LArm", "RArm", "LLeg", "RLeg", "Torso")
_FRAMES = (0, 1, 2)  # FRAME_TORSO, FRAME_WORLD, FRAME_ROBOT


class CartesianControl:
    """A mixin of :class:`~nao_teach.naoqi.services.motion.ALMotion` (its ``_b``, ``_call``)."""

    def _effectors(self, call: str, names: Any) -> list[str]:
        items = [names] if isinstance(names, str) else names
        if not isinstance(items, list | tuple) or not items:
            raise NAOqiError(f"{call}: effector must be a name or a list of names, got {names!r}")
        for n in items:
            if n not in EFFECTORS:
                raise NAOqiError(f"{call}: unknown effector {n!r} (known: {', '.join(EFFECTORS)})")
        return list(items)

    def _frame(self, call: str, frame: int) -> None:
        if frame not in _FRAMES:
            raise NAOqiError(f"{call}: frame {frame} must be 0 (TORSO), 1 (WORLD) or 2 (ROBOT)")

    def _block(self, call: str, times: Any) -> None:
        from .motion import _flat_numbers  # noqa: PLC0415 (motion imports this mixin)

        t = _flat_numbers(call, times)
        if any(v < 0 for v in t):
            raise NAOqiError(f"{call}: times must be >= 0 s, got {times!r}")
        self._b.sleep(max([0.0, *t]))  # type: ignore[attr-defined]

    def _interpolations(self, method: str, args: Any) -> None:
        call = self._call(method)  # type: ignore[attr-defined]
        names, frame, _paths, _masks, times = parse_args(
            call,
            args,
            [
                ("effectorNames", "any"),
                ("frame", "int"),
                ("paths", "list"),
                ("axisMasks", "any"),
                ("relativeTimes", "any"),
            ],
        )
        self._effectors(call, names)
        self._frame(call, frame)
        self._block(call, times)

    def positionInterpolations(self, *args: Any) -> None:  # noqa: N802 (NAOqi's names)
        """``positionInterpolations(effectorNames, frame, paths, axisMasks, relativeTimes)``:
        blocks for the last time [s]."""
        self._interpolations("positionInterpolations", args)

    def transformInterpolations(self, *args: Any) -> None:  # noqa: N802
        """``transformInterpolations(effectorNames, frame, paths, axisMasks, relativeTimes)``:
        blocks for the last time [s] (the wbKick example's kick)."""
        self._interpolations("transformInterpolations", args)

    def _interpolation(self, method: str, args: Any) -> None:
        call = self._call(method)  # type: ignore[attr-defined]
        name, frame, _path, _mask, times, _abs = parse_args(
            call,
            args,
            [
                ("chainName", "str"),
                ("space", "int"),
                ("path", "list"),
                ("axisMask", "int"),
                ("durations", "any"),
                ("isAbsolute", "bool"),
            ],
        )
        self._effectors(call, name)
        self._frame(call, frame)
        self._block(call, times)

    def positionInterpolation(self, *args: Any) -> None:  # noqa: N802
        """1.14: ``positionInterpolation(chainName, space, path, axisMask, durations,
        isAbsolute)``: blocks for the last duration [s]."""
        self._interpolation("positionInterpolation", args)

    def transformInterpolation(self, *args: Any) -> None:  # noqa: N802
        """1.14: ``transformInterpolation(chainName, space, path, axisMask, duration,
        isAbsolute)``: blocks for the last duration [s]."""
        self._interpolation("transformInterpolation", args)

    def _set(self, method: str, args: Any) -> None:
        call = self._call(method)  # type: ignore[attr-defined]
        name, frame, _target, speed, _mask = parse_args(
            call,
            args,
            [
                ("effectorName", "any"),
                ("frame", "int"),
                ("target", "list"),
                ("fractionMaxSpeed", "float"),
                ("axisMask", "int"),
            ],
        )
        self._effectors(call, name)
        self._frame(call, frame)
        if not 0.0 < speed <= 1.0:
            raise NAOqiError(f"{call}: fractionMaxSpeed {speed} outside (0, 1]")

    def setPositions(self, *args: Any) -> None:  # noqa: N802
        """``setPositions(effectorName, frame, position6D, fractionMaxSpeed, axisMask)``:
        checked; returns at once."""
        self._set("setPositions", args)

    def setTransforms(self, *args: Any) -> None:  # noqa: N802
        """``setTransforms(effectorName, frame, transform, fractionMaxSpeed, axisMask)``:
        checked; returns at once."""
        self._set("setTransforms", args)


# -- the arms' forward kinematics -------------------------------------------------------------

#: the arm chain's offsets [m] in FRAME_TORSO (left arm; the right one mirrors y), from the NAO
#: V5 model generated for ROS (ros-naoqi/nao_robot naoV50 urdf: the LShoulderPitch, LElbowYaw,
#: LWristYaw and LHand joint origins, the last the hand effector ALMotion's "LArm" names)
_SHOULDER = (0.0, 0.098, 0.1)
_ELBOW = (0.105, 0.015, 0.0)
_WRIST = (0.05595, 0.0, 0.0)
_HAND = (0.05775, 0.0, -0.01231)


def _rot(axis: str, a: float) -> list[list[float]]:
    c, s = math.cos(a), math.sin(a)
    if axis == "x":
        return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
    if axis == "y":
        return [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def _mul(a: list[list[float]], b: list[list[float]]) -> list[list[float]]:
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _apply(r: list[list[float]], v: tuple[float, ...]) -> list[float]:
    return [sum(r[i][k] * v[k] for k in range(3)) for i in range(3)]


def arm_position6d(side: str, angles: dict[str, float]) -> list[float]:
    """The hand effector of the ``side`` ("L" or "R") arm in FRAME_TORSO as a Position6D
    ``[x, y, z, wx, wy, wz]`` [m, rad] (wx, wy, wz: R = Rz(wz) Ry(wy) Rx(wx)), from the joint
    angles [rad]: shoulder pitch (y), shoulder roll (z), elbow yaw (x), elbow roll (z), wrist
    yaw (x), the NAO chain's axes."""
    sign = 1.0 if side == "L" else -1.0

    def mirrored(v: tuple[float, float, float]) -> tuple[float, float, float]:
        return (v[0], sign * v[1], v[2])

    a = {k[1:]: angles[k] for k in angles if k.startswith(side)}
    r = _mul(_rot("y", a["ShoulderPitch"]), _rot("z", a["ShoulderRoll"]))
    p = list(mirrored(_SHOULDER))
    for offset, joints in (
        (_ELBOW, (("x", "ElbowYaw"), ("z", "ElbowRoll"))),
        (_WRIST, (("x", "WristYaw"),)),
        (_HAND, ()),
    ):
        p = [pi + di for pi, di in zip(p, _apply(r, mirrored(offset)), strict=True)]
        for axis, joint in joints:
            r = _mul(r, _rot(axis, a[joint]))
    wy = -math.asin(max(-1.0, min(1.0, r[2][0])))
    wx = math.atan2(r[2][1], r[2][2])
    wz = math.atan2(r[1][0], r[0][0])
    return [*p, wx, wy, wz]
