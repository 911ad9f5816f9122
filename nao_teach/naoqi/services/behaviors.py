"""ALBehaviorManager: the Choregraphe behaviors installed on the robot (none on the simulator).

Source: the ALBehaviorManager API pages (doc.aldebaran.com/2-8/naoqi/core/albehaviormanager-api
.html and 1-14/naoqi/core/albehaviormanager-api.html for the 1.14 names ``isBehaviorPresent``,
``getBehaviorNames``, ``getUserBehaviorNames``, ``getSystemBehaviorNames``) and the 2.5
``albehaviormanager_example.py``, which lists the installed and running behaviors and prints
"Behavior not found." for a name the robot does not have.

The simulator runs no Choregraphe behaviors: none is installed, none runs, and starting one
fails as on a robot without it, naming the behavior.
"""

from __future__ import annotations

from typing import Any

from .base import Service
from .errors import NAOqiError, parse_args

__all__ = ["ALBehaviorManager"]


class ALBehaviorManager(Service):
    """ALBehaviorManager with no behavior installed."""

    NAME = "ALBehaviorManager"

    def _none(self, method: str, args: Any) -> list[str]:
        parse_args(self._call(method), args, [])
        return []

    def _name(self, method: str, args: Any) -> str:
        return parse_args(self._call(method), args, [("behavior", "str")])[0]

    def getInstalledBehaviors(self, *args: Any) -> list[str]:  # noqa: N802 (NAOqi's names)
        return self._none("getInstalledBehaviors", args)

    def getRunningBehaviors(self, *args: Any) -> list[str]:  # noqa: N802
        return self._none("getRunningBehaviors", args)

    def getDefaultBehaviors(self, *args: Any) -> list[str]:  # noqa: N802
        return self._none("getDefaultBehaviors", args)

    def getBehaviorNames(self, *args: Any) -> list[str]:  # noqa: N802
        """1.14: the installed behaviors."""
        return self._none("getBehaviorNames", args)

    def getUserBehaviorNames(self, *args: Any) -> list[str]:  # noqa: N802
        return self._none("getUserBehaviorNames", args)

    def getSystemBehaviorNames(self, *args: Any) -> list[str]:  # noqa: N802
        return self._none("getSystemBehaviorNames", args)

    def isBehaviorInstalled(self, *args: Any) -> bool:  # noqa: N802
        self._name("isBehaviorInstalled", args)
        return False

    def isBehaviorPresent(self, *args: Any) -> bool:  # noqa: N802
        """1.14: ``isBehaviorInstalled``."""
        self._name("isBehaviorPresent", args)
        return False

    def isBehaviorRunning(self, *args: Any) -> bool:  # noqa: N802
        self._name("isBehaviorRunning", args)
        return False

    def _missing(self, method: str, args: Any) -> None:
        name = self._name(method, args)
        raise NAOqiError(
            f"{self._call(method)}: behavior {name!r} is not installed (the simulator has no "
            f"Choregraphe behaviors)"
        )

    def runBehavior(self, *args: Any) -> None:  # noqa: N802
        self._missing("runBehavior", args)

    def startBehavior(self, *args: Any) -> None:  # noqa: N802
        self._missing("startBehavior", args)

    def addDefaultBehavior(self, *args: Any) -> None:  # noqa: N802
        self._missing("addDefaultBehavior", args)

    def removeDefaultBehavior(self, *args: Any) -> None:  # noqa: N802
        self._missing("removeDefaultBehavior", args)

    def stopBehavior(self, *args: Any) -> None:  # noqa: N802
        """``stopBehavior(name)``: nothing runs, nothing to stop."""
        self._name("stopBehavior", args)

    def stopAllBehaviors(self, *args: Any) -> None:  # noqa: N802
        parse_args(self._call("stopAllBehaviors"), args, [])
