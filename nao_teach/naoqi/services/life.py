"""ALAutonomousLife: the robot's autonomous behaviour, as a state the simulator keeps."""

from __future__ import annotations

from typing import Any

from .backend import SimBackend
from .base import Service
from .errors import NAOqiError, parse_args

__all__ = ["ALAutonomousLife", "LIFE_STATES", "ABILITIES", "ability_key"]

#: the states of the 2.x ALAutonomousLife API page
LIFE_STATES = ("solitary", "interactive", "disabled", "safeguard")
#: NAO's autonomous abilities (the 2.5/2.8 "Autonomous Abilities" page), on out of the box
ABILITIES = (
    "AutonomousBlinking",
    "BackgroundMovement",
    "BasicAwareness",
    "ListeningMovement",
    "SpeakingMovement",
)


def ability_key(name: str) -> str:
    """The ALMemory key the simulator keeps an ability's switch under (read by the module
    that does the ability, e.g. ALBasicAwareness)."""
    return f"AutonomousLife/Ability/{name}"


class ALAutonomousLife(Service):
    """ALAutonomousLife (doc.aldebaran.com/2-8/naoqi/core/autonomouslife-api.html).

    The simulated robot has no autonomous behaviour; the module keeps the state, so that the
    README's ``setState("disabled")`` and the examples that query it work. ``"disabled"``
    rests the robot as on a NAO (wake it up with ``ALMotion.wakeUp``); the robot starts
    ``"solitary"`` as a NAO out of the box.
    """

    NAME = "ALAutonomousLife"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._state = "solitary"

    def getState(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getState"), args, [])
        return self._state

    def setState(self, *args: Any) -> None:  # noqa: N802
        """``setState(state)``: solitary, interactive, disabled or safeguard."""
        call = self._call("setState")
        (state,) = parse_args(call, args, [("state", "str")])
        if state not in LIFE_STATES:
            raise NAOqiError(
                f"{call}: state must be one of {', '.join(LIFE_STATES)}, got {state!r}"
            )
        self._state = state
        self._b.raise_event("AutonomousLife/State", state)
        self._b.dispatch()

    def setAutonomousAbilityEnabled(self, *args: Any) -> None:  # noqa: N802
        """``setAutonomousAbilityEnabled(abilityName, enabled)``: AutonomousBlinking,
        BackgroundMovement, BasicAwareness, ListeningMovement or SpeakingMovement ("All": every
        one). Kept; BasicAwareness switches ALBasicAwareness, as on a robot."""
        call = self._call("setAutonomousAbilityEnabled")
        name, on = parse_args(call, args, [("abilityName", "str"), ("enabled", "bool")])
        for ability in self._abilities(call, name):
            self._b.write(ability_key(ability), bool(on))

    def getAutonomousAbilityEnabled(self, *args: Any) -> bool:  # noqa: N802
        call = self._call("getAutonomousAbilityEnabled")
        (name,) = parse_args(call, args, [("abilityName", "str")])
        with self._b.lock:
            return all(
                bool(self._b.memory.get(ability_key(a), True)) for a in self._abilities(call, name)
            )

    def _abilities(self, call: str, name: str) -> tuple[str, ...]:
        if name == "All":
            return ABILITIES
        if name not in ABILITIES:
            raise NAOqiError(
                f"{call}: abilityName must be one of {', '.join(ABILITIES)} or All, got {name!r}"
            )
        return (name,)
