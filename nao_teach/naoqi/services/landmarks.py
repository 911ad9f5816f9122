"""ALLandMarkDetection: NAOmark detection (the marks themselves are in ALMemory)."""

from __future__ import annotations

from .base import Extractor
from .keys import LANDMARK_KEY

__all__ = ["ALLandMarkDetection"]


class ALLandMarkDetection(Extractor):
    """ALLandMarkDetection: while subscribed, ``LandmarkDetected`` is refreshed at 5 Hz."""

    NAME = "ALLandMarkDetection"
    DEVICE = "camera"
    OUTPUTS = (LANDMARK_KEY,)
    EVENTS = (LANDMARK_KEY,)

    def _subs(self) -> set[str]:
        return self._b.landmark_subscribers
