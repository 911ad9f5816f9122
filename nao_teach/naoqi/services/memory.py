"""ALMemory: the robot's shared memory and its events."""

from __future__ import annotations

from typing import Any

from .backend import SimBackend, stamp
from .base import Service
from .errors import NAOqiError, copy_value, parse_args, to_plain
from .events import Subscriber
from .joints import JOINTS, clip_angle
from .keys import (
    DEVICE_KEYS,
    LANDMARK_KEY,
    LASER_KEY,
    MOVE_FAILED_KEY,
    SONAR_EVENTS,
    SONAR_LEFT_KEY,
    SONAR_RIGHT_KEY,
    sonar_keys,
)

__all__ = ["ALMemory"]

_SONAR_KEYS = frozenset(sonar_keys("Left") + sonar_keys("Right"))
#: each joint's device keys (2.8 "ALMemory key list" of NAO) -> (joint, what they hold)
_JOINT_KEYS = {
    f"Device/SubDeviceList/{j}/{part}/{kind}/Value": (j, part)
    for j in JOINTS
    for part, kind in (("Position", "Sensor"), ("Position", "Actuator"), ("Stiffness", "Actuator"))
}
#: the touch sensors, bumpers and chest button: their events (the 2.8 "Tactile head", "Bumpers"
#: and "Chest button" robot pages) and device keys, 0.0 while nothing touches them (the 2-D
#: robot is never touched; ``raiseEvent("FrontTactilTouched", 1.0)`` plays a touch)
TOUCH_KEYS = (
    "FrontTactilTouched",
    "MiddleTactilTouched",
    "RearTactilTouched",
    "HandLeftBackTouched",
    "HandLeftLeftTouched",
    "HandLeftRightTouched",
    "HandRightBackTouched",
    "HandRightLeftTouched",
    "HandRightRightTouched",
    "LeftBumperPressed",
    "RightBumperPressed",
    "ChestButtonPressed",
    *(f"Device/SubDeviceList/Head/Touch/{p}/Sensor/Value" for p in ("Front", "Middle", "Rear")),
    *(
        f"Device/SubDeviceList/{f}Foot/Bumper/{s}/Sensor/Value"
        for f in ("L", "R")
        for s in ("Left", "Right")
    ),
    "Device/SubDeviceList/ChestBoard/Button/Sensor/Value",
)


class ALMemory(Service):
    """ALMemory: data, events both ways (signals and module callbacks), time stamps.

    Keys served (DESIGN §4): ``Device/Laser/Value``, ``Device/SubDeviceList/US/Left/Sensor/Value``
    and ``Value1`` ... ``Value9`` (metres; ``Right`` too), ``LandmarkDetected``,
    ``ALMotion/MoveFailed`` (``[cause, status, [x, y]]``, obstacle in FRAME_ROBOT),
    ``robotIsWakeUp``, ``robotPosture``, each joint's ``Device/SubDeviceList/<joint>/Position/
    Sensor/Value`` (and ``Position/Actuator``, ``Stiffness/Actuator``: what ALMotion stored [rad]),
    the touch, bumper and chest button keys (:data:`TOUCH_KEYS`, 0.0), the battery and LED keys
    (ALBattery, ALLeds) and anything inserted with ``insertData``.

    Events: ``subscriber(name).signal.connect(cb)`` (2.x) and
    ``subscribeToEvent(name, module, method)`` (1.14 and 2.x, the API page): each event calls
    ``module.method(eventName, value, subscriberIdentifier)`` of a module registered with the
    broker (:class:`nao_teach.naoqi.client.ALModule`). Sources: the ALMemory API pages
    (doc.aldebaran.com/1-14/naoqi/core/almemory-api.html, 2-8/naoqi/core/almemory-api.html).
    """

    NAME = "ALMemory"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        with backend.lock:
            for key in TOUCH_KEYS:
                backend.memory.setdefault(key, 0.0)
            for key in _JOINT_KEYS:  # listed (getDataList); the values are read live
                backend.memory.setdefault(key, 0.0)

    def _get_data_key(self, *args: Any) -> str:
        """The key of a ``getData`` call, its arguments checked (NAOqiError naming them)."""
        return parse_args(
            self._call("getData"),
            args,
            [("key", "str")],
            [("key", "str"), ("deprecatedParameter", "int")],
        )[0]

    def getData(self, *args: Any) -> Any:  # noqa: N802 (NAOqi's names)
        """``getData(key)`` (``getData(key, deprecatedParameter)`` too, the 1.14 overload).

        ``Device/Laser/Value``: 683 lists ``[length_mm, angle_rad, x_mm, y_mm]`` of floats
        (a robot's ``ALValue`` holds floats; lengths and coordinates are whole millimetres),
        the rows that pass the filters first, then ``[0.0, 0.0, 0.0, 0.0]``."""
        key = self._get_data_key(*args)
        b = self._b
        if key == LASER_KEY:
            return list(map(list.copy, b.laser_rows()))  # a copy: callers may sort or edit rows
        if key in _SONAR_KEYS:
            # refreshes the echo keys while ALSonar is subscribed (the further ones on demand)
            b.sonar_values(echoes=key not in (SONAR_LEFT_KEY, SONAR_RIGHT_KEY))
            with b.lock:
                return b.memory[key]
        if key == LANDMARK_KEY:
            return copy_value(b.landmark_value())
        if key == "robotPosture":
            return b.posture
        if key == "robotIsWakeUp":
            return bool(b.awake)
        if key in _JOINT_KEYS:
            joint, part = _JOINT_KEYS[key]
            with b.lock:
                if part == "Position":
                    return clip_angle(joint, float(b.angles[joint]))
                return float(b.stiffness[joint])
        with b.lock:
            if key not in b.memory:
                raise NAOqiError(
                    f"ALMemory.getData: no data named {key!r} (insertData it first, or see "
                    f"getDataListName())"
                )
            return copy_value(b.memory[key])

    def getListData(self, *args: Any) -> list:  # noqa: N802
        """``getListData([key, ...]) -> [value, ...]``."""
        (keys,) = parse_args(self._call("getListData"), args, [("keys", "list")])
        return [self.getData(k) for k in keys]

    def insertData(self, *args: Any) -> None:  # noqa: N802
        """``insertData(key, value)``."""
        key, value = parse_args(self._call("insertData"), args, [("key", "str"), ("value", "any")])
        if key in DEVICE_KEYS:
            raise NAOqiError(f"ALMemory.insertData: {key!r} is written by a device module")
        self._b.write(key, to_plain(value))

    def insertListData(self, *args: Any) -> None:  # noqa: N802
        """``insertListData([[key, value], ...])``."""
        (pairs,) = parse_args(self._call("insertListData"), args, [("list", "list")])
        for p in pairs:
            if not (isinstance(p, list | tuple) and len(p) == 2):
                raise NAOqiError(f"ALMemory.insertListData: need [key, value] pairs, got {p!r}")
            self.insertData(*p)

    def removeData(self, *args: Any) -> None:  # noqa: N802
        (key,) = parse_args(self._call("removeData"), args, [("key", "str")])
        with self._b.lock:
            if self._b.memory.pop(key, None) is None:
                raise NAOqiError(f"ALMemory.removeData: no data named {key!r}")

    def raiseEvent(self, *args: Any) -> None:  # noqa: N802
        """``raiseEvent(name, value)``: store the value and call the subscribers' callbacks."""
        key, value = parse_args(self._call("raiseEvent"), args, [("name", "str"), ("value", "any")])
        self._b.raise_event(key, to_plain(value))
        self._b.dispatch()

    def declareEvent(self, *args: Any) -> None:  # noqa: N802
        (key,) = parse_args(self._call("declareEvent"), args, [("name", "str")])
        with self._b.lock:
            self._b.memory.setdefault(key, None)

    def subscriber(self, *args: Any) -> Subscriber:
        """``subscriber(name)`` -> an object whose ``signal.connect(callback)`` gets each event."""
        (key,) = parse_args(self._call("subscriber"), args, [("name", "str")])
        return self._b.subscriber(key)

    def getDataList(self, *args: Any) -> list[str]:  # noqa: N802
        """``getDataList(filter)`` -> the keys containing ``filter``."""
        (flt,) = parse_args(self._call("getDataList"), args, [("filter", "str")])
        with self._b.lock:
            return sorted(k for k in self._b.memory if flt in k)

    def getEventList(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("getEventList"), args, [])
        with self._b.lock:
            known = {LANDMARK_KEY, MOVE_FAILED_KEY, *SONAR_EVENTS}
            return sorted(set(self._b.subscribers) | set(self._b.event_subscriptions) | known)

    def subscribeToEvent(self, *args: Any) -> None:  # noqa: N802
        """``subscribeToEvent(name, callbackModule, callbackMethod)``: call the module's method
        at each event (``subscribeToEvent(name, callbackModule, message, callbackMethod)``, the
        1.14 overload with a message, too)."""
        call = self._call("subscribeToEvent")
        name, module, *rest = parse_args(
            call,
            args,
            [("name", "str"), ("callbackModule", "str"), ("callbackMethod", "str")],
            [
                ("name", "str"),
                ("callbackModule", "str"),
                ("message", "any"),
                ("callbackMethod", "str"),
            ],
        )
        method = rest[-1]
        b = self._b
        with b.lock:
            b.event_subscriptions.setdefault(name, {})[module] = method
            b.memory.setdefault(name, None)

    def unsubscribeToEvent(self, *args: Any) -> None:  # noqa: N802
        """``unsubscribeToEvent(name, callbackModule)``."""
        call = self._call("unsubscribeToEvent")
        name, module = parse_args(call, args, [("name", "str"), ("callbackModule", "str")])
        with self._b.lock:
            subs = self._b.event_subscriptions.get(name, {})
            if subs.pop(module, None) is None:
                raise NAOqiError(f"{call}: {module!r} is not subscribed to {name!r}")

    def subscribeToMicroEvent(self, *args: Any) -> None:  # noqa: N802
        """``subscribeToMicroEvent(name, callbackModule, message, callbackMethod)``."""
        self.subscribeToEvent(*args)
        self._micro().add(str(args[0]))

    def _micro(self) -> set[str]:
        """The micro events declared (raised or subscribed to as micro events)."""
        micro = getattr(self, "_micro_events", None)
        if micro is None:
            micro = self._micro_events = set()
        return micro

    def raiseMicroEvent(self, *args: Any) -> None:  # noqa: N802
        """``raiseMicroEvent(name, value)``: as :meth:`raiseEvent` (a micro event is an event
        without the extractor's bookkeeping: the 2.8 ALMemory API page)."""
        key, value = parse_args(
            self._call("raiseMicroEvent"), args, [("name", "str"), ("value", "any")]
        )
        self._micro().add(key)
        self.raiseEvent(key, value)

    def getMicroEventList(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("getMicroEventList"), args, [])
        return sorted(self._micro())

    def getExtractorEvent(self, *args: Any) -> list[str]:  # noqa: N802
        """``getExtractorEvent(extractorName)``: the events an extractor raises."""
        from .session import SERVICE_CLASSES  # noqa: PLC0415 (the session imports this module)

        call = self._call("getExtractorEvent")
        (name,) = parse_args(call, args, [("extractorName", "str")])
        events = getattr(SERVICE_CLASSES.get(name), "EVENTS", None)
        if events is None:
            raise NAOqiError(f"{call}: no extractor named {name!r}")
        return list(events)

    def unsubscribeToMicroEvent(self, *args: Any) -> None:  # noqa: N802
        self.unsubscribeToEvent(*args)

    def getSubscribers(self, *args: Any) -> list[str]:  # noqa: N802
        """``getSubscribers(name)``: the modules subscribed to an event."""
        (name,) = parse_args(self._call("getSubscribers"), args, [("name", "str")])
        with self._b.lock:
            return sorted(self._b.event_subscriptions.get(name, {}))

    def getTimestamp(self, *args: Any) -> list:  # noqa: N802
        """``getTimestamp(key) -> [value, seconds, microseconds]`` of the last write (simulated
        clock)."""
        call = self._call("getTimestamp")
        (key,) = parse_args(call, args, [("key", "str")])
        value = self.getData(key)
        with self._b.lock:
            t = self._b.timestamps.get(key, 0.0)
        return [value, *stamp(t)]

    def getDataOnChange(self, *args: Any) -> Any:  # noqa: N802
        """``getDataOnChange(key, deprecatedParameter)``: blocks until ``key`` is written again,
        then its value (at most 600 simulated s)."""
        call = self._call("getDataOnChange")
        key, _ = parse_args(call, args, [("key", "str"), ("deprecatedParameter", "any")])
        b = self._b
        self.getData(key)  # the key must exist
        with b.lock:
            t0 = b.timestamps.get(key, -1.0)

        def changed() -> bool:
            if key == LASER_KEY:
                b.laser_table()
            elif key in _SONAR_KEYS:
                b.sonar_values()
            elif key == LANDMARK_KEY:
                b.landmark_value()
            return b.timestamps.get(key, -1.0) != t0

        b.run_until(changed, 600.0, call)
        return self.getData(key)

    def getEventHistory(self, *args: Any) -> list:  # noqa: N802
        """``getEventHistory(name)``: the event's last values (up to 100), oldest first, as
        ``[value, seconds, microseconds]``."""
        (name,) = parse_args(self._call("getEventHistory"), args, [("name", "str")])
        with self._b.lock:
            return copy_value(list(self._b.history.get(name, [])))

    def getDataListName(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("getDataListName"), args, [])
        with self._b.lock:
            return sorted(self._b.memory)
