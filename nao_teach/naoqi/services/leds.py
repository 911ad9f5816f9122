"""ALLeds: NAO's LEDs, their groups, colours and fades (scripts use them for feedback).

Sources: the ALLeds API page (doc.aldebaran.com/2-8/naoqi/sensors/alleds-api.html, the same
calls in 1-14/naoqi/sensors/alleds-api.html) and the NAO LED list ("LEDs" robot page,
2-8/family/robots/leds_robot.html): the eyes have 8 RGB LEDs each (0Deg ... 315Deg), the ears
10 blue LEDs each (0Deg ... 324Deg), the chest and each foot one RGB LED, the head (brain) 12
white LEDs. ``fadeRGB`` takes a colour as ``0x00RRGGBB``, as a name ("white", "red", "green",
"blue", "yellow", "magenta", "cyan") or as ``r, g, b`` in [0, 1].

The simulator has no LEDs to light: each LED's intensity is kept in ALMemory under its device
key, ``Device/SubDeviceList/<led>/Actuator/Value``, as on a robot, so scripts can read back
what they set. Fades block for their duration (simulated time) and end at the target.
"""

from __future__ import annotations

import random
from typing import Any

from nao_teach.checks import real

from .backend import SimBackend
from .base import Service
from .errors import NAOqiError, parse_args

__all__ = ["ALLeds", "LEDS", "GROUPS", "COLORS"]

_SIDES = ("Left", "Right")
_RGB = ("Red", "Green", "Blue")
_FACE_ANGLES = tuple(f"{a}Deg" for a in range(0, 360, 45))
_EAR_ANGLES = tuple(f"{a}Deg" for a in range(0, 360, 36))


def _face(side: str, colour: str, angles: tuple[str, ...] = _FACE_ANGLES) -> list[str]:
    return [f"Face/Led/{colour}/{side}/{a}/Actuator/Value" for a in angles]


def _ears(side: str) -> list[str]:
    return [f"Ears/Led/{side}/{a}/Actuator/Value" for a in _EAR_ANGLES]


def _foot(side: str) -> list[str]:
    return [f"{side[0]}Foot/Led/{c}/Actuator/Value" for c in _RGB]


_CHEST = [f"ChestBoard/Led/{c}/Actuator/Value" for c in _RGB]
_BRAIN = [
    f"Head/Led/{part}/{side}/{i}/Actuator/Value"
    for side in _SIDES
    for part, n in (("Front", 2), ("Middle", 1), ("Rear", 3))
    for i in range(n)
]

#: every LED, by its device name (its ALMemory key is ``Device/SubDeviceList/`` + name)
LEDS: tuple[str, ...] = tuple(
    [led for side in _SIDES for c in _RGB for led in _face(side, c)]
    + [led for side in _SIDES for led in _ears(side)]
    + _CHEST
    + [led for side in _SIDES for led in _foot(side)]
    + _BRAIN
)


def _groups() -> dict[str, list[str]]:
    g: dict[str, list[str]] = {}
    for side in _SIDES:
        g[f"{side}FaceLeds"] = [led for c in _RGB for led in _face(side, c)]
        for c in _RGB:
            g[f"{side}FaceLeds{c}"] = _face(side, c)
        g[f"{side}EarLeds"] = _ears(side)
        g[f"{side}FootLeds"] = _foot(side)
    for i, a in enumerate(_FACE_ANGLES):
        g[f"FaceLed{i}"] = [led for side in _SIDES for c in _RGB for led in _face(side, c, (a,))]
    g["FaceLeds"] = g["LeftFaceLeds"] + g["RightFaceLeds"]
    g["EarLeds"] = g["LeftEarLeds"] + g["RightEarLeds"]
    g["FeetLeds"] = g["LeftFootLeds"] + g["RightFootLeds"]
    g["ChestLeds"] = list(_CHEST)
    g["BrainLeds"] = list(_BRAIN)
    g["AllLeds"] = list(LEDS)
    for c in _RGB:
        g[f"AllLeds{c}"] = [led for led in LEDS if f"/{c}/" in led]
    return g


#: the predefined groups (listGroups)
GROUPS: dict[str, list[str]] = _groups()
#: fadeRGB's colour names, as 0x00RRGGBB
COLORS = {
    "white": 0xFFFFFF,
    "red": 0xFF0000,
    "green": 0x00FF00,
    "blue": 0x0000FF,
    "yellow": 0xFFFF00,
    "magenta": 0xFF00FF,
    "cyan": 0x00FFFF,
}
_PREFIX = "Device/SubDeviceList/"


def _channel(led: str) -> str | None:
    """The colour of an RGB LED ("Red", "Green", "Blue"); None for one-colour LEDs."""
    return next((c for c in _RGB if f"/{c}/" in led), None)


def _rgb(value: int) -> dict[str, float]:
    """0x00RRGGBB as intensities in [0, 1] per channel."""
    return {
        "Red": ((value >> 16) & 0xFF) / 255.0,
        "Green": ((value >> 8) & 0xFF) / 255.0,
        "Blue": (value & 0xFF) / 255.0,
    }


class ALLeds(Service):
    """ALLeds: on/off, intensities, RGB fades of NAO's LEDs and groups (kept in ALMemory)."""

    NAME = "ALLeds"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._groups = {k: list(v) for k, v in GROUPS.items()}
        self._rng = random.Random(0)  # randomEyes' colours (no simulation randomness used)
        self._set(self._default())

    # -- helpers -------------------------------------------------------------------------------

    @staticmethod
    def _default() -> dict[str, float]:
        """A NAO's LEDs when it is up: eyes white, ears and chest on, feet and head off."""
        on = set(GROUPS["FaceLeds"] + GROUPS["EarLeds"] + GROUPS["ChestLeds"])
        return {led: 1.0 if led in on else 0.0 for led in LEDS}

    def _members(self, call: str, name: str) -> list[str]:
        """The LEDs a group, LED or short LED name stands for."""
        if name in self._groups:
            return self._groups[name]
        for led in (name, f"{name}/Actuator/Value"):
            full = led[len(_PREFIX) :] if led.startswith(_PREFIX) else led
            if full in LEDS:
                return [full]
        raise NAOqiError(
            f"{call}: unknown LED or group {name!r} (groups: see listGroups(), e.g. FaceLeds, "
            f"ChestLeds, EarLeds, FeetLeds, AllLeds)"
        )

    def _set(self, values: dict[str, float]) -> None:
        b = self._b
        with b.lock:
            for led, v in values.items():
                b.write(_PREFIX + led, float(v))

    def _get(self, led: str) -> float:
        with self._b.lock:
            return float(self._b.memory[_PREFIX + led])

    def _intensity(self, call: str, v: float) -> float:
        if not 0.0 <= v <= 1.0:
            raise NAOqiError(f"{call}: intensity {v} outside [0, 1]")
        return v

    def _duration(self, call: str, t: float) -> float:
        if t < 0:
            raise NAOqiError(f"{call}: duration {t} must be >= 0 s")
        return t

    def _fade_to(self, values: dict[str, float], duration: float) -> None:
        self._b.sleep(duration)  # the fade takes its time; the LEDs end at the target
        self._set(values)

    # -- on, off, intensity --------------------------------------------------------------------

    def on(self, *args: Any) -> None:
        """``on(name)``: full intensity (a group, an LED, or a device key)."""
        call = self._call("on")
        (name,) = parse_args(call, args, [("name", "str")])
        self._set(dict.fromkeys(self._members(call, name), 1.0))

    def off(self, *args: Any) -> None:
        """``off(name)``: intensity 0."""
        call = self._call("off")
        (name,) = parse_args(call, args, [("name", "str")])
        self._set(dict.fromkeys(self._members(call, name), 0.0))

    def setIntensity(self, *args: Any) -> None:  # noqa: N802 (NAOqi's names)
        """``setIntensity(name, intensity)``, intensity in [0, 1]; returns at once."""
        call = self._call("setIntensity")
        name, v = parse_args(call, args, [("name", "str"), ("intensity", "float")])
        self._set(dict.fromkeys(self._members(call, name), self._intensity(call, v)))

    def getIntensity(self, *args: Any) -> Any:  # noqa: N802
        """``getIntensity(name)``: an LED's intensity, or a group's list of them."""
        call = self._call("getIntensity")
        (name,) = parse_args(call, args, [("name", "str")])
        leds = self._members(call, name)
        if name in self._groups:
            return [self._get(led) for led in leds]
        return self._get(leds[0])

    def fade(self, *args: Any) -> None:
        """``fade(name, intensity, duration)``: blocks for ``duration`` [s]."""
        call = self._call("fade")
        name, v, t = parse_args(
            call, args, [("name", "str"), ("intensity", "float"), ("duration", "float")]
        )
        leds = self._members(call, name)
        self._fade_to(dict.fromkeys(leds, self._intensity(call, v)), self._duration(call, t))

    def fadeRGB(self, *args: Any) -> None:  # noqa: N802
        """``fadeRGB(name, rgb, duration)`` with ``rgb`` 0x00RRGGBB or a colour name, or
        ``fadeRGB(name, red, green, blue, duration)`` in [0, 1]; blocks for ``duration`` [s].

        An RGB LED takes its channel's part; a one-colour LED (ears, head) the brightest one.
        """
        call = self._call("fadeRGB")
        if len(args) == 5:
            name, r, g, bl, t = parse_args(
                call,
                args,
                [
                    ("name", "str"),
                    ("red", "float"),
                    ("green", "float"),
                    ("blue", "float"),
                    ("duration", "float"),
                ],
            )
            parts = {"Red": r, "Green": g, "Blue": bl}
            for c, v in parts.items():
                if not 0.0 <= v <= 1.0:
                    raise NAOqiError(f"{call}: {c.lower()} {v} outside [0, 1]")
        else:
            name, colour, t = parse_args(
                call, args, [("name", "str"), ("rgb", "any"), ("duration", "float")]
            )
            parts = _rgb(self._colour(call, colour))
        leds = self._members(call, name)
        target = {led: parts.get(_channel(led) or "", max(parts.values())) for led in leds}
        self._fade_to(target, self._duration(call, t))

    def _colour(self, call: str, colour: Any) -> int:
        if isinstance(colour, str):
            if colour not in COLORS:
                raise NAOqiError(
                    f"{call}: unknown colour {colour!r} (known: {', '.join(COLORS)}, or 0x00RRGGBB)"
                )
            return COLORS[colour]
        v = real(colour)
        if v is None or v != int(v) or not 0 <= v <= 0xFFFFFF:
            raise NAOqiError(f"{call}: rgb must be 0x00RRGGBB or a colour name, got {colour!r}")
        return int(v)

    def fadeListRGB(self, *args: Any) -> None:  # noqa: N802
        """``fadeListRGB(name, rgbList, timeList)``: colours 0x00RRGGBB reached at the times
        [s] (increasing); blocks until the last; the LEDs end at the last colour."""
        call = self._call("fadeListRGB")
        name, colours, times = parse_args(
            call, args, [("name", "str"), ("rgbList", "list"), ("timeList", "list")]
        )
        ts = [real(t) for t in times]
        if not colours or len(colours) != len(ts) or any(t is None or t < 0 for t in ts):
            raise NAOqiError(f"{call}: rgbList and timeList must be as long, times >= 0 s")
        if any(b < a for a, b in zip(ts, ts[1:], strict=False)):
            raise NAOqiError(f"{call}: timeList must increase, got {times!r}")
        leds = self._members(call, name)
        now = 0.0
        for colour, t in zip(colours, ts, strict=True):
            parts = _rgb(self._colour(call, colour))
            target = {led: parts.get(_channel(led) or "", max(parts.values())) for led in leds}
            self._fade_to(target, t - now)  # type: ignore[operator]
            now = t  # type: ignore[assignment]

    def reset(self, *args: Any) -> None:
        """``reset(name)``: the LEDs back to their default state (eyes white, ears on)."""
        call = self._call("reset")
        (name,) = parse_args(call, args, [("name", "str")])
        default = self._default()
        self._set({led: default[led] for led in self._members(call, name)})

    # -- animations (block for their duration) -------------------------------------------------

    def randomEyes(self, *args: Any) -> None:  # noqa: N802
        """``randomEyes(duration)``: random eye colours for ``duration`` [s]; blocks."""
        call = self._call("randomEyes")
        (t,) = parse_args(call, args, [("duration", "float")])
        colour = self._rng.randrange(0x1000000)
        self.fadeRGB("FaceLeds", colour, self._duration(call, t))

    def rasta(self, *args: Any) -> None:
        """``rasta(duration)``: green, yellow and red eyes for ``duration`` [s]; blocks."""
        call = self._call("rasta")
        (t,) = parse_args(call, args, [("duration", "float")])
        self._duration(call, t)
        for colour in ("green", "yellow", "red"):
            self.fadeRGB("FaceLeds", colour, t / 3.0)

    def rotateEyes(self, *args: Any) -> None:  # noqa: N802
        """``rotateEyes(rgb, timeForRotation, totalDuration)``: blocks ``totalDuration`` [s];
        the eyes end in ``rgb``."""
        call = self._call("rotateEyes")
        colour, period, total = parse_args(
            call, args, [("rgb", "any"), ("timeForRotation", "float"), ("totalDuration", "float")]
        )
        if period <= 0:
            raise NAOqiError(f"{call}: timeForRotation {period} must be > 0 s")
        self.fadeRGB("FaceLeds", self._colour(call, colour), self._duration(call, total))

    def earLedsSetAngle(self, *args: Any) -> None:  # noqa: N802
        """``earLedsSetAngle(degrees, duration, leaveOnAtEnd)``: the ear LEDs up to ``degrees``
        (0-360) light; blocks ``duration`` [s]; all off at the end unless ``leaveOnAtEnd``."""
        call = self._call("earLedsSetAngle")
        deg, t, keep = parse_args(
            call, args, [("degrees", "int"), ("duration", "float"), ("leaveOnAtEnd", "bool")]
        )
        if not 0 <= deg <= 360:
            raise NAOqiError(f"{call}: degrees {deg} outside [0, 360]")
        lit = {led: 1.0 if int(led.split("/")[3][:-3]) <= deg else 0.0 for led in GROUPS["EarLeds"]}
        self._fade_to(lit, self._duration(call, t))
        if not keep:
            self._set(dict.fromkeys(GROUPS["EarLeds"], 0.0))

    # -- groups --------------------------------------------------------------------------------

    def listGroups(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("listGroups"), args, [])
        return sorted(self._groups)

    def listGroup(self, *args: Any) -> list[str]:  # noqa: N802
        """``listGroup(groupName)``: the device names of its LEDs."""
        call = self._call("listGroup")
        (name,) = parse_args(call, args, [("groupName", "str")])
        if name not in self._groups:
            raise NAOqiError(f"{call}: unknown group {name!r} (see listGroups())")
        return list(self._groups[name])

    def listLEDs(self, *args: Any) -> list[str]:  # noqa: N802
        parse_args(self._call("listLEDs"), args, [])
        return list(LEDS)

    def createGroup(self, *args: Any) -> None:  # noqa: N802
        """``createGroup(groupName, ledNames)``: a group of LEDs (device names or groups)."""
        call = self._call("createGroup")
        name, leds = parse_args(call, args, [("groupName", "str"), ("ledNames", "list")])
        members: list[str] = []
        for led in leds:
            if not isinstance(led, str):
                raise NAOqiError(f"{call}: ledNames must be names, got {led!r}")
            members.extend(m for m in self._members(call, led) if m not in members)
        self._groups[name] = members
