"""ALSystem and ALBattery: the robot's name, NAOqi version, time zone and battery charge.

Sources: the ALSystem API page (doc.aldebaran.com/2-8/naoqi/core/alsystem-api.html; 1-14 has
the same name and version calls) and the ALBattery API page (2-8/naoqi/sensors/
albattery-api.html: ``getBatteryCharge()`` in percent) with the battery's ALMemory key
``Device/SubDeviceList/Battery/Charge/Sensor/Value`` (a fraction in [0, 1], the 2.8 ALMemory key
list).

The simulated robot never runs down: the charge stays full. ``shutdown()`` and ``reboot()``
cannot switch the simulation off; they rest the robot (stiffness off, as a NAO does before it
powers down) and return True, and the server goes on.
"""

from __future__ import annotations

from typing import Any

from .backend import SimBackend
from .base import Service
from .errors import NAOqiError, parse_args

__all__ = ["ALSystem", "ALBattery", "BATTERY_KEY"]

BATTERY_KEY = "Device/SubDeviceList/Battery/Charge/Sensor/Value"
#: the simulated robot's name (a NAO out of the box is called "nao")
DEFAULT_NAME = "nao"
#: what totalMemory reports [KiB]: 1 GiB of RAM on NAO V4/V5, 4 GiB on NAO6 (the "Motherboard"
#: robot pages); freeMemory reports half of it (the simulator does not measure a robot's memory)
_TOTAL_KIB = {"nao4": 1024 * 1024, "nao5": 1024 * 1024, "nao6": 4 * 1024 * 1024}


class ALSystem(Service):
    """ALSystem: robot name, NAOqi version, time zone, memory; shutdown/reboot rest the robot."""

    NAME = "ALSystem"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._name = DEFAULT_NAME
        self._timezone = "Europe/Paris"  # the simulator's choice (set it with setTimezone)

    def robotName(self, *args: Any) -> str:  # noqa: N802 (NAOqi's names)
        parse_args(self._call("robotName"), args, [])
        return self._name

    def setRobotName(self, *args: Any) -> bool:  # noqa: N802
        """``setRobotName(name) -> bool``: letters, digits and '-' (a host name)."""
        call = self._call("setRobotName")
        (name,) = parse_args(call, args, [("name", "str")])
        if not name or not all(c.isascii() and (c.isalnum() or c == "-") for c in name):
            raise NAOqiError(f"{call}: name must be letters, digits and '-', got {name!r}")
        self._name = name
        return True

    def systemVersion(self, *args: Any) -> str:  # noqa: N802
        """The NAOqi version of the robot profile (e.g. "2.8.6.23")."""
        parse_args(self._call("systemVersion"), args, [])
        return self._b.profile.naoqi

    def timezone(self, *args: Any) -> str:
        parse_args(self._call("timezone"), args, [])
        return self._timezone

    def setTimezone(self, *args: Any) -> None:  # noqa: N802
        (tz,) = parse_args(self._call("setTimezone"), args, [("timezone", "str")])
        self._timezone = tz

    def freeMemory(self, *args: Any) -> int:  # noqa: N802
        """[KiB]: half of :meth:`totalMemory` (the simulator does not measure it)."""
        parse_args(self._call("freeMemory"), args, [])
        return _TOTAL_KIB[self._b.profile.name] // 2

    def totalMemory(self, *args: Any) -> int:  # noqa: N802
        parse_args(self._call("totalMemory"), args, [])
        return _TOTAL_KIB[self._b.profile.name]

    def _power(self, method: str, args: Any) -> bool:
        parse_args(self._call(method), args, [])
        from .motion import ALMotion  # noqa: PLC0415 (a rest as ALMotion's, one home)

        ALMotion(self._b).rest()
        return True

    def shutdown(self, *args: Any) -> bool:
        """The simulation cannot be switched off: the robot rests; True."""
        return self._power("shutdown", args)

    def reboot(self, *args: Any) -> bool:
        """The simulation cannot be rebooted: the robot rests; True."""
        return self._power("reboot", args)


class ALBattery(Service):
    """ALBattery: ``getBatteryCharge()`` [%] (the simulated battery stays full)."""

    NAME = "ALBattery"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        backend.write(BATTERY_KEY, 1.0)

    def getBatteryCharge(self, *args: Any) -> int:  # noqa: N802
        """The charge in percent, from ALMemory's battery key."""
        parse_args(self._call("getBatteryCharge"), args, [])
        with self._b.lock:
            return int(round(100.0 * float(self._b.memory[BATTERY_KEY])))
