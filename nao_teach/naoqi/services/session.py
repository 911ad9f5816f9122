"""The in-process NAOqi session (``sim://``) and the table of simulated services."""

from __future__ import annotations

from typing import Any

from .awareness import ALBasicAwareness
from .backend import SimBackend
from .base import Service
from .behaviors import ALBehaviorManager
from .errors import NAOqiError
from .events import ModuleCaller
from .landmarks import ALLandMarkDetection
from .laser import ALLaser
from .leds import ALLeds
from .life import ALAutonomousLife
from .listening import ALAudioDevice, ALSpeechRecognition
from .memory import ALMemory
from .motion import ALMotion
from .naoteachsim import NaoTeachSim
from .navigation import ALNavigation
from .posture import ALRobotPosture
from .sonar import ALSonar
from .speech import ALAnimatedSpeech, ALTextToSpeech
from .system import ALBattery, ALSystem
from .tracker import ALTracker
from .video import ALVideoDevice
from .vision_extractors import ALFaceDetection, ALRedBallDetection

__all__ = ["SERVICE_CLASSES", "SERVICE_NAMES", "make_services", "service_names", "SimSession"]

#: every simulated module, by NAOqi name (what ``nao-teach serve`` registers)
SERVICE_CLASSES: dict[str, type[Service]] = {
    c.NAME: c
    for c in (
        ALMemory,
        ALMotion,
        ALNavigation,
        ALLaser,
        ALSonar,
        ALLandMarkDetection,
        ALVideoDevice,
        ALRobotPosture,
        ALTextToSpeech,
        ALAnimatedSpeech,
        ALAutonomousLife,
        ALBasicAwareness,
        ALLeds,
        ALSystem,
        ALBattery,
        ALTracker,
        ALFaceDetection,
        ALRedBallDetection,
        ALBehaviorManager,
        ALSpeechRecognition,
        ALAudioDevice,
        NaoTeachSim,
    )
}
SERVICE_NAMES = tuple(SERVICE_CLASSES)


def service_names(backend: SimBackend) -> list[str]:
    """The services the backend's robot offers (ALLaser only with a laser head)."""
    return [n for n in SERVICE_CLASSES if n != "ALLaser" or backend.profile.laser_head]


def make_services(backend: SimBackend) -> dict[str, Service]:
    """One instance of every service the robot offers over ``backend``."""
    return {name: SERVICE_CLASSES[name](backend) for name in service_names(backend)}


class SimSession:
    """The in-process NAOqi session over a :class:`SimBackend` (stepped simulated time).

    Parameters
    ----------
    scenario : a shipped name, a path to a JSON file, a dict or a ``Scenario``
    seed : int or None
    backend : an existing backend to wrap instead (``scenario``/``seed`` then ignored)
    **kwargs : passed to :class:`SimBackend` (``robot``, ``dt``, ``rates``, ``nao_kwargs``; with
        ``realtime=True, speed=X`` the world runs by itself at X times real time and blocking
        calls and :meth:`sleep` wait for it)
    """

    url: str

    def __init__(
        self,
        scenario: Any = "aisl_lab",
        *,
        seed: int | None = None,
        backend: SimBackend | None = None,
        **kwargs: Any,
    ) -> None:
        self.backend = backend or SimBackend(scenario, seed=seed, **kwargs)
        self._services = make_services(self.backend)
        if self.backend.realtime:
            self.backend.start()  # a live world: the clock runs by itself (close() stops it)
        self.url = f"sim://{self.backend.scenario.name}"
        self._closed = False

    def service(self, name: str) -> Any:
        """The service called ``name`` (NAOqiError naming the known ones otherwise)."""
        if self._closed:
            raise NAOqiError(f"service({name!r}): the session is closed")
        if not isinstance(name, str) or name not in self._services:
            raise NAOqiError(
                f"service({name!r}): no such service (simulated: {', '.join(self._services)})"
            )
        return self._services[name]

    def services(self) -> list[str]:
        """Names of the services offered."""
        return list(self._services)

    @property
    def robot(self) -> str:
        """The robot profile's name ("nao4", "nao5", "nao6")."""
        return self.backend.profile.name

    def register_module(self, name: str, obj: Any) -> None:
        """Offer ``obj`` as the module ``name`` (event callbacks of ``subscribeToEvent``)."""
        with self.backend.lock:
            self.backend.modules[name] = ModuleCaller(obj)

    def unregister_module(self, name: str) -> None:
        with self.backend.lock:
            self.backend.modules.pop(name, None)

    def sleep(self, dt: float) -> None:
        """Let ``dt`` s of *simulated* time pass (a real robot's session sleeps in wall time)."""
        self.backend.sleep(dt)

    def time(self) -> float:
        """Simulated time [s]."""
        return self.backend.time

    def is_simulated(self) -> bool:
        return True

    def close(self) -> None:
        self._closed = True
        if self.backend.realtime:
            self.backend.stop()

    def __enter__(self) -> SimSession:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<SimSession {self.url} t={self.time():.2f} s>"
