"""ALBasicAwareness (NAOqi 2.x): the robot's head following people, as settings it keeps.

Source: the ALBasicAwareness API page (doc.aldebaran.com/2-8/naoqi/interaction/autonomousabilities/
albasicawareness-api.html; 2-5 the same): ``setEnabled``/``isEnabled``, ``pauseAwareness``/
``resumeAwareness``/``isAwarenessPaused``, the engagement modes (Unengaged, FullyEngaged,
SemiEngaged), the tracking modes (Head, BodyRotation, WholeBody, MoveContextually), the stimuli
(People, Touch, TabletTouch, Sound, Movement, NavigationMotion), and ``startAwareness``/
``stopAwareness``/``isAwarenessRunning``, deprecated since 2.4 but still served.

Lab scripts switch it off so that the head stays still while the laser or camera looks
(``setEnabled(False)`` or ``pauseAwareness()``). The simulated robot sees no people: the module
keeps its settings and moves nothing. A NAO runs it while ALAutonomousLife is ``solitary`` or
``interactive``; ``ALAutonomousLife.setState("disabled")`` stops it, as on a robot. NAOqi 1.14
had neither module; like ALAutonomousLife, it is served on every robot profile, so that the 2.x
documentation's scripts also run against the default ``nao4`` server (a module more, never a
layout of another version).
"""

from __future__ import annotations

from typing import Any

from .backend import SimBackend
from .base import Service
from .errors import NAOqiError, parse_args
from .life import ability_key

__all__ = ["ALBasicAwareness", "ENGAGEMENT_MODES", "TRACKING_MODES", "STIMULI"]

ENGAGEMENT_MODES = ("Unengaged", "FullyEngaged", "SemiEngaged")
TRACKING_MODES = ("Head", "BodyRotation", "WholeBody", "MoveContextually")
STIMULI = ("People", "Touch", "TabletTouch", "Sound", "Movement", "NavigationMotion")
#: the ALMemory key ALAutonomousLife writes its state to
LIFE_STATE_KEY = "AutonomousLife/State"


class ALBasicAwareness(Service):
    """ALBasicAwareness: enabled/paused, engagement and tracking modes, stimuli (kept)."""

    NAME = "ALBasicAwareness"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._enabled = True
        self._paused = False
        self._engagement = "Unengaged"
        self._tracking = "Head"
        self._stimuli = dict.fromkeys(STIMULI, True)

    def _life_allows(self) -> bool:
        """ALAutonomousLife runs the awareness: not while ``disabled``, nor with its
        BasicAwareness ability switched off."""
        with self._b.lock:
            mem = self._b.memory
            return mem.get(LIFE_STATE_KEY, "solitary") != "disabled" and bool(
                mem.get(ability_key("BasicAwareness"), True)
            )

    def _choice(self, call: str, what: str, v: str, known: tuple[str, ...]) -> str:
        if v not in known:
            raise NAOqiError(f"{call}: {what} must be one of {', '.join(known)}, got {v!r}")
        return v

    def setEnabled(self, *args: Any) -> None:  # noqa: N802 (NAOqi's names)
        """``setEnabled(enabled)``: start or stop the awareness."""
        (on,) = parse_args(self._call("setEnabled"), args, [("enabled", "bool")])
        self._enabled = bool(on)

    def isEnabled(self, *args: Any) -> bool:  # noqa: N802
        """True when enabled and ALAutonomousLife allows it (not ``disabled``, the
        BasicAwareness ability on)."""
        parse_args(self._call("isEnabled"), args, [])
        return self._enabled and self._life_allows()

    def isRunning(self, *args: Any) -> bool:  # noqa: N802
        """``isRunning()``: enabled and not paused; ``isRunning(id)``: a ``post`` call runs."""
        if args:
            return super().isRunning(*args)
        return self.isEnabled() and not self._paused

    def startAwareness(self, *args: Any) -> None:  # noqa: N802
        """Deprecated since 2.4: ``setEnabled(True)``."""
        parse_args(self._call("startAwareness"), args, [])
        self._enabled = True

    def stopAwareness(self, *args: Any) -> None:  # noqa: N802
        """Deprecated since 2.4: ``setEnabled(False)``."""
        parse_args(self._call("stopAwareness"), args, [])
        self._enabled = False

    def isAwarenessRunning(self, *args: Any) -> bool:  # noqa: N802
        """Deprecated since 2.4: ``isRunning()``."""
        parse_args(self._call("isAwarenessRunning"), args, [])
        return self.isRunning()

    def pauseAwareness(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("pauseAwareness"), args, [])
        self._paused = True

    def resumeAwareness(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("resumeAwareness"), args, [])
        self._paused = False

    def isAwarenessPaused(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("isAwarenessPaused"), args, [])
        return self._paused

    def setEngagementMode(self, *args: Any) -> None:  # noqa: N802
        """``setEngagementMode(mode)``: Unengaged, FullyEngaged or SemiEngaged."""
        call = self._call("setEngagementMode")
        (mode,) = parse_args(call, args, [("modeName", "str")])
        self._engagement = self._choice(call, "modeName", mode, ENGAGEMENT_MODES)

    def getEngagementMode(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getEngagementMode"), args, [])
        return self._engagement

    def setTrackingMode(self, *args: Any) -> None:  # noqa: N802
        """``setTrackingMode(mode)``: Head, BodyRotation, WholeBody or MoveContextually."""
        call = self._call("setTrackingMode")
        (mode,) = parse_args(call, args, [("modeName", "str")])
        self._tracking = self._choice(call, "modeName", mode, TRACKING_MODES)

    def getTrackingMode(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getTrackingMode"), args, [])
        return self._tracking

    def setStimulusDetectionEnabled(self, *args: Any) -> None:  # noqa: N802
        """``setStimulusDetectionEnabled(stimulusName, enable)``."""
        call = self._call("setStimulusDetectionEnabled")
        name, on = parse_args(call, args, [("stimulusName", "str"), ("enable", "bool")])
        self._stimuli[self._choice(call, "stimulusName", name, STIMULI)] = bool(on)

    def isStimulusDetectionEnabled(self, *args: Any) -> bool:  # noqa: N802
        call = self._call("isStimulusDetectionEnabled")
        (name,) = parse_args(call, args, [("stimulusName", "str")])
        return self._stimuli[self._choice(call, "stimulusName", name, STIMULI)]
