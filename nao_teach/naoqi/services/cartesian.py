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

from typing import Any

from .errors import NAOqiError, parse_args

__all__ = ["CartesianControl", "EFFECTORS"]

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
