"""ALFaceDetection and ALRedBallDetection: extractors the simulated world gives nothing to.

Sources: the ALFaceDetection and ALRedBallDetection API pages (doc.aldebaran.com/2-8/naoqi/
peopleperception/alfacedetection-api.html, vision/alredballdetection-api.html; 1-14 the same
calls): the ALExtractor calls, the ALMemory outputs ``FaceDetected`` and ``redBallDetected``
(``[]`` while nothing is seen, and the event raised only when something is), and the face
learning calls.

The 2-D world has no faces and no red balls: the modules answer every call, their keys stay
``[]`` and their events are never raised (the nearest honest thing), so that a script that also
looks for faces or a ball runs, and sees nothing, instead of failing at ``session.service``.
"""

from __future__ import annotations

from typing import Any

from .backend import SimBackend
from .base import Extractor
from .errors import NAOqiError, parse_args

__all__ = ["ALFaceDetection", "ALRedBallDetection"]


class _NothingToSee(Extractor):
    """An extractor whose output stays ``[]``."""

    DEVICE = "camera"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._subscribers: set[str] = set()
        with backend.lock:
            for key in self.OUTPUTS:
                backend.memory.setdefault(key, [])

    def _subs(self) -> set[str]:
        return self._subscribers


class ALFaceDetection(_NothingToSee):
    """ALFaceDetection: ``FaceDetected`` stays ``[]``; no face can be learnt."""

    NAME = "ALFaceDetection"
    OUTPUTS = ("FaceDetected",)
    EVENTS = ("FaceDetected",)

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._tracking = True
        self._recognition = True

    def learnFace(self, *args: Any) -> bool:  # noqa: N802 (NAOqi's names)
        """``learnFace(name) -> bool``: False, as when no face is in view."""
        (name,) = parse_args(self._call("learnFace"), args, [("faceName", "str")])
        if not name:
            raise NAOqiError("ALFaceDetection.learnFace: faceName must not be empty")
        return False

    def forgetPerson(self, *args: Any) -> bool:  # noqa: N802
        """``forgetPerson(name) -> bool``: False (no face was learnt)."""
        parse_args(self._call("forgetPerson"), args, [("faceName", "str")])
        return False

    def getLearnedFacesList(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("getLearnedFacesList"), args, [])
        return []

    def clearDatabase(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("clearDatabase"), args, [])
        return True

    def setTrackingEnabled(self, *args: Any) -> None:  # noqa: N802
        (on,) = parse_args(self._call("setTrackingEnabled"), args, [("enabled", "bool")])
        self._tracking = bool(on)

    def isTrackingEnabled(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("isTrackingEnabled"), args, [])
        return self._tracking

    def setRecognitionEnabled(self, *args: Any) -> None:  # noqa: N802
        (on,) = parse_args(self._call("setRecognitionEnabled"), args, [("enabled", "bool")])
        self._recognition = bool(on)

    def isRecognitionEnabled(self, *args: Any) -> bool:  # noqa: N802
        parse_args(self._call("isRecognitionEnabled"), args, [])
        return self._recognition


class ALRedBallDetection(_NothingToSee):
    """ALRedBallDetection: ``redBallDetected`` stays ``[]``."""

    NAME = "ALRedBallDetection"
    OUTPUTS = ("redBallDetected",)
    EVENTS = ("redBallDetected",)
