"""ALSonar: the chest sonars (the distances themselves are in ALMemory)."""

from __future__ import annotations

from .base import Extractor
from .keys import SONAR_EVENTS, sonar_keys

__all__ = ["ALSonar"]


class ALSonar(Extractor):
    """ALSonar: while subscribed, the sonar keys of ALMemory are refreshed (metres)."""

    NAME = "ALSonar"
    DEVICE = "sonar"
    OUTPUTS = (*sonar_keys("Left"), *sonar_keys("Right"))
    EVENTS = SONAR_EVENTS

    def _subs(self) -> set[str]:
        return self._b.sonar_subscribers
