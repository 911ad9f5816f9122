"""NAOqi-shaped services on top of the simulator, and the in-process session (DESIGN.md §4).

One module per NAOqi service, each over the public interface of :class:`SimBackend`
(:mod:`.backend`), which owns the world, the simulated NAO, the sensors, the clock and the
ALMemory data. The classes answer the NAOqi calls a real NAO answers -- same method names,
argument orders, units and return layouts -- so that code written against a
:class:`SimSession` runs on the robot. They never import ``qi``: :mod:`nao_teach.naoqi.server`
wraps the very same objects for libqi, and :mod:`nao_teach.naoqi.client` gives a ``tcp://``
session the same interface.

Overloads are written with ``*args`` (libqi does not see default arguments) and every call is
checked: a wrong call raises :class:`NAOqiError` naming it, e.g.
``ALLaser.setOpeningAngle: angle -3.0 outside [-2.356, 2.092]``.

Example
-------
>>> from nao_teach.naoqi.services import SimSession
>>> s = SimSession("aisl_lab", seed=1)                       # doctest: +SKIP
>>> s.service("ALMotion").moveTo(0.5, 0.0, 0.0)              # doctest: +SKIP
>>> s.service("ALMotion").getRobotPosition(True)             # doctest: +SKIP
[0.8, 0.0, 0.0]
"""

from __future__ import annotations

from .awareness import ALBasicAwareness
from .backend import SensorRates, SimBackend
from .base import Extractor, Service
from .behaviors import ALBehaviorManager
from .errors import NAOqiError, NoSuchMethod, copy_value, parse_args, to_plain
from .events import Signal, Subscriber
from .keys import (
    DEVICE_KEYS,
    LANDMARK_KEY,
    LASER_KEY,
    MOVE_FAILED_KEY,
    SONAR_LEFT_KEY,
    SONAR_RIGHT_KEY,
)
from .landmarks import ALLandMarkDetection
from .laser import ALLaser
from .leds import ALLeds
from .life import LIFE_STATES, ALAutonomousLife
from .listening import ALAudioDevice, ALSpeechRecognition
from .memory import ALMemory
from .motion import MOVE_CONFIG_KEYS, ALMotion
from .naoteachsim import NaoTeachSim
from .navigation import ALNavigation
from .posture import POSTURES, ALRobotPosture
from .profiles import DEFAULT_ROBOT, PROFILES, RobotProfile
from .session import SERVICE_CLASSES, SERVICE_NAMES, SimSession, make_services, service_names
from .sonar import ALSonar
from .speech import ALAnimatedSpeech, ALTextToSpeech
from .system import ALBattery, ALSystem
from .tracker import ALTracker
from .video import COLORSPACES, RESOLUTIONS, ALVideoDevice
from .vision_extractors import ALFaceDetection, ALRedBallDetection

__all__ = [
    "NAOqiError",
    "NoSuchMethod",
    "Signal",
    "Subscriber",
    "SensorRates",
    "SimBackend",
    "SimSession",
    "Service",
    "Extractor",
    "ALMemory",
    "ALMotion",
    "ALNavigation",
    "ALLaser",
    "ALSonar",
    "ALLandMarkDetection",
    "ALVideoDevice",
    "ALRobotPosture",
    "NaoTeachSim",
    "ALTextToSpeech",
    "ALAutonomousLife",
    "ALAnimatedSpeech",
    "ALBasicAwareness",
    "ALLeds",
    "ALSystem",
    "ALBattery",
    "ALTracker",
    "ALFaceDetection",
    "ALRedBallDetection",
    "ALBehaviorManager",
    "ALSpeechRecognition",
    "ALAudioDevice",
    "LIFE_STATES",
    "RobotProfile",
    "PROFILES",
    "DEFAULT_ROBOT",
    "service_names",
    "SERVICE_CLASSES",
    "SERVICE_NAMES",
    "make_services",
    "LASER_KEY",
    "SONAR_LEFT_KEY",
    "SONAR_RIGHT_KEY",
    "LANDMARK_KEY",
    "MOVE_FAILED_KEY",
    "DEVICE_KEYS",
    "MOVE_CONFIG_KEYS",
    "POSTURES",
    "RESOLUTIONS",
    "COLORSPACES",
    "parse_args",
    "to_plain",
    "copy_value",
]
