"""ALMotion's footstep calls: ``setFootSteps`` and ``setFootStepsWithSpeed``.

Source: the ALMotion locomotion control API pages (doc.aldebaran.com/2-8/naoqi/motion/
control-walk-api.html; 1-14 the same) and the SDK's ``almotion_setFootSteps.py`` /
``almotion_setFootStepsWithSpeed.py`` examples: ``legName`` a list of "LLeg"/"RLeg",
``footSteps`` a list of ``[x, y, theta]`` each relative to the *other* foot [m, m, rad], then
``timeList`` [s] or ``fractionMaxSpeed`` in [0, 1], and ``clearExisting``; both return at once
(``waitUntilMoveIsFinished`` waits).

The simulated walk has no feet: the steps are placed one after another from the feet beside the
robot (FootSeparation 0.1 m, as ``getFootSteps`` reports them), and the body walks, as
``moveTo`` does, to the pose between the last two feet (the mean of their positions and
headings). That is the robot's displacement over the plan; the steps' timing is not kept.
"""

from __future__ import annotations

import math
from typing import Any

from nao_teach.geometry import compose

from .errors import NAOqiError, parse_args

__all__ = ["FootSteps", "HALF_FEET"]

#: half the 1.14 gait table's FootSeparation (0.1 m): each foot's offset from the robot frame [m]
HALF_FEET = 0.05


class FootSteps:
    """A mixin of :class:`~nao_teach.naoqi.services.motion.ALMotion` (its ``_b``, ``_call``)."""

    def _plan(self, call: str, legs: Any, steps: Any) -> list[float]:
        """The robot's displacement [x, y, theta] in FRAME_ROBOT after the steps."""
        if not isinstance(legs, list | tuple) or not isinstance(steps, list | tuple):
            raise NAOqiError(f"{call}: legName and footSteps must be lists")
        if len(legs) != len(steps) or not legs:
            raise NAOqiError(
                f"{call}: one leg name per foot step, got {len(legs)} and {len(steps)}"
            )
        feet = {"LLeg": [0.0, HALF_FEET, 0.0], "RLeg": [0.0, -HALF_FEET, 0.0]}
        for leg, step in zip(legs, steps, strict=True):
            if leg not in feet:
                raise NAOqiError(f"{call}: legName must be LLeg or RLeg, got {leg!r}")
            x, y, t = parse_args(
                f"{call} (foot step)",
                list(step) if isinstance(step, list | tuple) else [step],
                [("x", "float"), ("y", "float"), ("theta", "float")],
            )
            other = feet["RLeg" if leg == "LLeg" else "LLeg"]
            feet[leg] = [float(v) for v in compose(other, [x, y, t])]
        (lx, ly, lt), (rx, ry, rt) = feet["LLeg"], feet["RLeg"]
        heading = math.atan2(math.sin(lt) + math.sin(rt), math.cos(lt) + math.cos(rt))
        return [(lx + rx) / 2.0, (ly + ry) / 2.0, heading]

    def _step(self, call: str, plan: list[float]) -> None:
        from .motion import start_move_to  # noqa: PLC0415 (motion imports this mixin)

        start_move_to(self._b, call, plan)  # type: ignore[attr-defined]

    def setFootSteps(self, *args: Any) -> None:  # noqa: N802 (NAOqi's names)
        """``setFootSteps(legName, footSteps, timeList, clearExisting)``: returns at once."""
        call = self._call("setFootSteps")  # type: ignore[attr-defined]
        legs, steps, times, _ = parse_args(
            call,
            args,
            [("legName", "list"), ("footSteps", "list"), ("timeList", "list"), ("clear", "bool")],
        )
        if len(times) != len(steps):
            raise NAOqiError(f"{call}: one time per foot step, got {len(times)}")
        self._step(call, self._plan(call, legs, steps))

    def setFootStepsWithSpeed(self, *args: Any) -> None:  # noqa: N802
        """``setFootStepsWithSpeed(legName, footSteps, fractionMaxSpeed, clearExisting)``:
        returns at once."""
        call = self._call("setFootStepsWithSpeed")  # type: ignore[attr-defined]
        legs, steps, speeds, _ = parse_args(
            call,
            args,
            [
                ("legName", "list"),
                ("footSteps", "list"),
                ("fractionMaxSpeed", "list"),
                ("clearExisting", "bool"),
            ],
        )
        if len(speeds) != len(steps):
            raise NAOqiError(f"{call}: one fractionMaxSpeed per foot step, got {len(speeds)}")
        self._step(call, self._plan(call, legs, steps))
