"""ALMemory keys and events the simulated devices write (NAOqi documentation names)."""

from __future__ import annotations

from functools import lru_cache

__all__ = [
    "LASER_KEY",
    "SONAR_LEFT_KEY",
    "SONAR_RIGHT_KEY",
    "LANDMARK_KEY",
    "MOVE_FAILED_KEY",
    "DEVICE_KEYS",
    "SONAR_EVENTS",
    "sonar_keys",
]

#: ALLaser's scan (NAOqi 1.14 ALLaser page)
LASER_KEY = "Device/Laser/Value"
#: first echo of each chest sonar [m] (NAOqi 2.x "Sonars" robot page)
SONAR_LEFT_KEY = "Device/SubDeviceList/US/Left/Sensor/Value"
SONAR_RIGHT_KEY = "Device/SubDeviceList/US/Right/Sensor/Value"
#: ALLandMarkDetection's output and event
LANDMARK_KEY = "LandmarkDetected"
#: raised by ALNavigation when an obstacle stops a move
MOVE_FAILED_KEY = "ALMotion/MoveFailed"
#: ALSonar's events (ALSonar API page)
SONAR_EVENTS = (
    "SonarLeftDetected",
    "SonarRightDetected",
    "SonarLeftNothingDetected",
    "SonarRightNothingDetected",
)


@lru_cache(maxsize=8)
def sonar_keys(side: str) -> tuple[str, ...]:
    """The echo keys of one sonar, nearest first: ``.../US/{side}/Sensor/Value``, then
    ``Value1`` ... ``Value9`` (the "Sonars" robot page, "Access echos value")."""
    base = f"Device/SubDeviceList/US/{side}/Sensor/Value"
    return (base, *(f"{base}{k}" for k in range(1, 10)))


#: written by a device module only (``insertData`` refuses them)
DEVICE_KEYS = (
    LASER_KEY,
    *sonar_keys("Left"),
    *sonar_keys("Right"),
    LANDMARK_KEY,
)
