"""NAOqi-shaped services on top of the simulator, and the in-process session (DESIGN.md §4).

The classes here answer the NAOqi calls a real NAO answers -- same method names, argument
orders, units and return layouts -- so that code written against a :class:`SimSession` runs on
the robot.  They never import ``qi``: :mod:`nao_teach.naoqi.server` wraps the very same objects
for libqi, and :mod:`nao_teach.naoqi.client` gives a ``tcp://`` session the same interface.

* :class:`SimBackend` owns the :class:`~nao_teach.sim.world.World`, the
  :class:`~nao_teach.sim.nao.SimNao`, the sensors, the clock and the ALMemory data, behind one
  lock.  In *stepped* mode (in process) a blocking call such as ``ALMotion.moveTo`` advances
  simulated time until it is done and :meth:`SimSession.sleep` advances time; in *real-time*
  mode (the server) a thread steps the world at ``speed`` x wall-clock time and blocking calls
  wait for it.
* Sensors are refreshed lazily on a simulated-time grid: laser rows and sonar at 10 Hz, landmark
  detections at 5 Hz (a value read twice within one period is the same cached value, as on the
  robot, whose modules publish at their own rate).
* Overloads are written with ``*args`` (libqi does not see default arguments) and every call is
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

import math
import numbers
import struct
import threading
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

__all__ = [
    "NAOqiError",
    "Signal",
    "Subscriber",
    "SimBackend",
    "SimSession",
    "ALMemory",
    "ALMotion",
    "ALNavigation",
    "ALLaser",
    "ALSonar",
    "ALLandMarkDetection",
    "ALVideoDevice",
    "ALRobotPosture",
    "NaoTeachSim",
    "SERVICE_NAMES",
    "LASER_KEY",
    "SONAR_LEFT_KEY",
    "SONAR_RIGHT_KEY",
    "LANDMARK_KEY",
    "MOVE_FAILED_KEY",
    "RESOLUTIONS",
    "to_plain",
]

LASER_KEY = "Device/Laser/Value"
SONAR_LEFT_KEY = "Device/SubDeviceList/US/Left/Sensor/Value"
SONAR_RIGHT_KEY = "Device/SubDeviceList/US/Right/Sensor/Value"
LANDMARK_KEY = "LandmarkDetected"
MOVE_FAILED_KEY = "ALMotion/MoveFailed"

#: URG-04LX limits of ALLaser (rad, mm).
OPENING_MIN, OPENING_MAX = -2.356, 2.092
LENGTH_MIN, LENGTH_MAX = 20, 5600

#: ALVideoDevice resolution codes -> (width, height): kQQVGA, kQVGA, kVGA, k4VGA.
RESOLUTIONS = {0: (160, 120), 1: (320, 240), 2: (640, 480), 3: (1280, 960)}
#: ALVideoDevice colour spaces served: kYuvColorSpace (Y only), kRGBColorSpace, kBGRColorSpace.
COLORSPACES = {0: 1, 11: 3, 13: 3}
POSTURES = (
    "Stand",
    "StandInit",
    "StandZero",
    "Crouch",
    "Sit",
    "SitRelax",
    "LyingBelly",
    "LyingBack",
)
_STANDING = ("Stand", "StandInit", "StandZero")
#: move-config keys ALMotion understands (values are fractions of the maximum or metres/rad).
_MOVE_CONFIG_KEYS = (
    "MaxStepX",
    "MaxStepY",
    "MaxStepTheta",
    "MaxStepFrequency",
    "StepHeight",
    "TorsoWx",
    "TorsoWy",
)


class NAOqiError(RuntimeError):
    """A wrong NAOqi call (unknown service or method, bad arguments) or a failed one.

    The message names the call, as NAOqi's do, e.g.
    ``ALLaser.setDetectingLength: min 10 outside [20, 5600] mm``.
    """


# ------------------------------------------------------------------------------ argument checks


def _is_real(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _is_int(v: Any) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


_KINDS: dict[str, tuple[Callable[[Any], bool], Callable[[Any], Any], str]] = {
    "float": (_is_real, float, "a number"),
    "int": (_is_int, int, "an integer"),
    "bool": (lambda v: isinstance(v, (bool, np.bool_)) or _is_int(v), bool, "a bool"),
    "str": (lambda v: isinstance(v, str), str, "a string"),
    "list": (lambda v: isinstance(v, (list, tuple)), list, "a list"),
    "any": (lambda v: True, lambda v: v, "anything"),
}


def _args(call: str, args: Sequence[Any], *overloads: Sequence[tuple[str, str]]) -> list[Any]:
    """Check ``args`` against one of the ``overloads`` (each a list of ``(name, kind)``).

    Returns the converted values of the first overload whose length matches; raises
    :class:`NAOqiError` naming ``call`` (``Service.method``) on a wrong count or type.
    """
    for spec in overloads:
        if len(spec) != len(args):
            continue
        out = []
        for (name, kind), v in zip(spec, args, strict=True):
            ok, conv, what = _KINDS[kind]
            if not ok(v):
                raise NAOqiError(
                    f"{call}: argument {name!r} must be {what}, got {type(v).__name__} {v!r}"
                )
            out.append(conv(v))
            if kind == "float" and not math.isfinite(out[-1]):
                raise NAOqiError(f"{call}: argument {name!r} must be finite, got {v!r}")
        return out
    sigs = " or ".join("(" + ", ".join(n for n, _ in spec) + ")" for spec in overloads)
    raise NAOqiError(f"{call}: takes {sigs}; got {len(args)} argument(s) {tuple(args)!r}")


def to_plain(v: Any) -> Any:
    """numpy scalars/arrays -> Python floats/ints/lists (what libqi can send); tuples -> lists.

    Used for the simulator's memory and events, and by the tcp client for call arguments.
    """
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, (list, tuple)):
        return [to_plain(x) for x in v]
    return v


# ------------------------------------------------------------------------------ memory + events


class Signal:
    """A minimal signal: ``connect(cb) -> link id``, ``disconnect(id)``, ``__call__(value)``."""

    def __init__(self) -> None:
        self._callbacks: dict[int, Callable[[Any], Any]] = {}
        self._next = 1
        self._lock = threading.Lock()

    def connect(self, callback: Callable[[Any], Any]) -> int:
        if not callable(callback):
            raise NAOqiError(f"signal.connect: need a callable, got {callback!r}")
        with self._lock:
            link, self._next = self._next, self._next + 1
            self._callbacks[link] = callback
        return link

    def disconnect(self, link: int) -> bool:
        with self._lock:
            return self._callbacks.pop(int(link), None) is not None

    def disconnectAll(self) -> None:  # noqa: N802 (qi's name)
        with self._lock:
            self._callbacks.clear()

    def __call__(self, value: Any) -> None:
        with self._lock:
            cbs = list(self._callbacks.values())
        for cb in cbs:
            cb(value)

    def __len__(self) -> int:
        return len(self._callbacks)


class Subscriber:
    """What ``ALMemory.subscriber(key)`` returns: an object with a ``signal``."""

    def __init__(self, key: str) -> None:
        self.key = key
        self.signal = Signal()


# ------------------------------------------------------------------------------------- backend


@dataclass(frozen=True)
class SensorRates:
    """Refresh periods of the simulated devices, in simulated seconds."""

    laser: float = 0.1
    sonar: float = 0.1
    camera: float = 0.2
    #: the control step of the walk (the world itself substeps at ``World.dt``)
    control: float = 0.02


class SimBackend:
    """World + simulated NAO + sensors + clock + ALMemory, behind one re-entrant lock.

    Parameters
    ----------
    scenario : a shipped scenario name, a path to a JSON file, a dict or a ``Scenario``
    seed : int or None; every random draw (walking errors, sensor noise) derives from it
    dt : physics time step [s]; None keeps the World's default (0.02 s)
    realtime : bool; False (in process): blocking calls advance simulated time themselves;
        True (server): call :meth:`start` to run a thread that steps the world at
        ``speed`` x real time, and blocking calls wait for it
    speed : float > 0, simulated seconds per wall-clock second in real-time mode
    rates : SensorRates
    nao_kwargs : extra keyword arguments for :class:`~nao_teach.sim.nao.SimNao`
        (``limits``, ``errors``)
    """

    def __init__(
        self,
        scenario: Any = "aisl_lab",
        *,
        seed: int | None = None,
        dt: float | None = None,
        realtime: bool = False,
        speed: float = 1.0,
        rates: SensorRates | None = None,
        nao_kwargs: dict | None = None,
    ) -> None:
        from nao_teach.sim import sensors as _sensors
        from nao_teach.sim.nao import SimNao
        from nao_teach.sim.world import World, load_scenario

        if not (_is_real(speed) and speed > 0 and math.isfinite(speed)):
            raise ValueError(f"SimBackend: speed must be a positive number, got {speed!r}")
        self.sensors = _sensors
        self.scenario = load_scenario(scenario)
        ss = np.random.SeedSequence(seed)
        s_world, s_nao, s_laser, s_sonar, s_cam = ss.spawn(5)
        # The world's own default step (0.02 s) unless told otherwise: a finer step costs
        # physics time and changes nothing a walking NAO's sensors can see.
        world_kw = {} if dt is None else {"dt": dt}
        self.world = World(self.scenario, seed=int(s_world.generate_state(1)[0]), **world_kw)
        self.nao = SimNao(self.world, rng=np.random.default_rng(s_nao), **(nao_kwargs or {}))
        self.base_limits = self.nao.limits
        self.rng_laser = np.random.default_rng(s_laser)
        self.rng_sonar = np.random.default_rng(s_sonar)
        self.rng_camera = np.random.default_rng(s_cam)
        self.seed = seed
        self.realtime = bool(realtime)
        self.speed = float(speed)
        self.rates = rates or SensorRates()
        self.lock = threading.RLock()
        self.changed = threading.Condition(self.lock)  # notified after every step chunk

        # device state
        self.laser_config = _sensors.LaserConfig()
        self.laser_on = True
        self.sonar_subscribers: set[str] = set()
        self.landmark_subscribers: set[str] = set()
        self.camera = _sensors.CameraModel()
        self.awake = True
        self.posture = "Stand"
        self.security_distance = 0.3
        self.nav_failed: list | None = None  # set by the ALNavigation monitor

        # ALMemory
        self.memory: dict[str, Any] = {
            LASER_KEY: [[0, 0.0, 0, 0] for _ in range(_sensors.N_BEAMS)],
            SONAR_LEFT_KEY: 0.0,
            SONAR_RIGHT_KEY: 0.0,
            LANDMARK_KEY: [],
            MOVE_FAILED_KEY: [],
            "robotIsWakeUp": True,
            "robotPosture": "Stand",
        }
        self.subscribers: dict[str, Subscriber] = {}
        self._pending: list[tuple[str, Any]] = []
        self._slots: dict[str, int] = {}  # device -> last refreshed slot (simulated time grid)
        self._monitors: list[Callable[[], None]] = []
        self._thread: threading.Thread | None = None
        self._running = threading.Event()

    # -- clock -----------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.world.time)

    def advance(self, duration: float) -> None:
        """Advance simulated time by ``duration`` [s] (walk control, physics, monitors, events)."""
        if not (_is_real(duration) and duration >= 0 and math.isfinite(duration)):
            raise NAOqiError(f"advance: duration must be a finite number >= 0, got {duration!r}")
        remaining = float(duration)
        ctl = self.rates.control
        while remaining > 1e-12:
            # Control-step chunks only when something must look in between (a monitor such as
            # ALNavigation's, or a landmark signal); else one SimNao.step (it ticks itself).
            fine = self._monitors or (
                self.landmark_subscribers and LANDMARK_KEY in self.subscribers
            )
            h = min(ctl if fine else 1.0, remaining)
            with self.lock:
                self.nao.step(h)
                for mon in list(self._monitors):
                    mon()
                self._refresh_event_sources()
                self.changed.notify_all()
            remaining -= h
            self._dispatch()

    def _refresh_event_sources(self) -> None:
        # Landmark detection publishes by itself while subscribed; the signal needs it pushed.
        if self.landmark_subscribers and LANDMARK_KEY in self.subscribers:
            self.landmark_value()

    def run_until(self, done: Callable[[], bool], max_duration: float, call: str) -> None:
        """Block until ``done()`` holds: stepping time here, or waiting for the real-time thread.

        Raises :class:`NAOqiError` after ``max_duration`` simulated seconds.
        """
        if not self.realtime:
            t_end = self.time + max_duration
            while not done():
                if self.time >= t_end:
                    raise NAOqiError(f"{call}: not finished after {max_duration:.1f} s")
                self.advance(self.rates.control)
            return
        wall_end = _time.monotonic() + max_duration / self.speed + 2.0
        with self.changed:
            while not done():
                if _time.monotonic() >= wall_end or not self._running.is_set():
                    raise NAOqiError(f"{call}: not finished after {max_duration:.1f} s")
                self.changed.wait(0.05)
        self._dispatch()

    def sleep(self, duration: float) -> None:
        """Let ``duration`` simulated seconds pass (advance in stepped mode, wait in real time)."""
        if not (_is_real(duration) and duration >= 0 and math.isfinite(duration)):
            raise NAOqiError(f"sleep: duration must be a finite number >= 0, got {duration!r}")
        if self.realtime:
            t_end = self.time + float(duration)
            self.run_until(lambda: self.time >= t_end - 1e-9, float(duration) + 1.0, "sleep")
        else:
            self.advance(duration)

    # -- real-time thread ----------------------------------------------------------------------

    def start(self) -> None:
        """Start the real-time stepping thread (real-time mode only)."""
        if not self.realtime:
            raise RuntimeError("SimBackend.start: only in real-time mode (realtime=True)")
        if self._thread is not None:
            return
        self._running.set()
        self._thread = threading.Thread(target=self._loop, name="nao_teach-sim", daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 1.0) -> None:
        """Stop the real-time thread (waits at most ``timeout`` s)."""
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        with self.changed:
            self.changed.notify_all()

    def _loop(self) -> None:
        ctl = self.rates.control
        wall0, sim0 = _time.monotonic(), self.time
        while self._running.is_set():
            target = sim0 + (_time.monotonic() - wall0) * self.speed
            lag = target - self.time
            if lag >= ctl:
                # never more than 1 s of simulated time per round, so a stall cannot snowball
                self.advance(min(lag, 1.0) // ctl * ctl)
                if target - self.time > 2.0:  # far behind (machine too slow): drop the debt
                    wall0, sim0 = _time.monotonic(), self.time
            else:
                _time.sleep(min(0.01, (ctl - lag) / self.speed))

    # -- events --------------------------------------------------------------------------------

    def subscriber(self, key: str) -> Subscriber:
        with self.lock:
            if key not in self.subscribers:
                self.subscribers[key] = Subscriber(key)
            return self.subscribers[key]

    def raise_event(self, key: str, value: Any) -> None:
        """Store ``value`` under ``key`` and queue the event for its subscribers."""
        with self.lock:
            self.memory[key] = value
            if key in self.subscribers:
                self._pending.append((key, value))

    def _dispatch(self) -> None:
        """Call event callbacks outside the lock (a callback may call services again)."""
        if not self._pending:
            return
        with self.lock:
            pending, self._pending = self._pending, []
        for key, value in pending:
            sub = self.subscribers.get(key)
            if sub is not None:
                sub.signal(value)

    # -- sensors (lazy, on a simulated-time grid) -------------------------------------------

    def _due(self, device: str, period: float) -> bool:
        slot = int(math.floor(self.time / period + 1e-9))
        if self._slots.get(device) == slot:
            return False
        self._slots[device] = slot
        return True

    def laser_rows(self) -> list[list]:
        """The current ``Device/Laser/Value`` (refreshed at most once per laser period)."""
        with self.lock:
            if self.laser_on and self._due("laser", self.rates.laser):
                # sensors.laser_rows gives plain Python ints and floats already (tested)
                self.memory[LASER_KEY] = self.sensors.laser_rows(
                    self.world, self.laser_config, self.rng_laser
                )
            return self.memory[LASER_KEY]

    def sonar_values(self) -> tuple[float, float]:
        """Left and right sonar [m]; refreshed while someone is subscribed to ALSonar."""
        with self.lock:
            if self.sonar_subscribers and self._due("sonar", self.rates.sonar):
                left, right = self.sensors.sonar(self.world, self.rng_sonar)
                self.memory[SONAR_LEFT_KEY] = float(left)
                self.memory[SONAR_RIGHT_KEY] = float(right)
            return self.memory[SONAR_LEFT_KEY], self.memory[SONAR_RIGHT_KEY]

    def landmark_value(self) -> list:
        """``LandmarkDetected``; refreshed at 5 Hz while ALLandMarkDetection is subscribed."""
        with self.lock:
            if self.landmark_subscribers and self._due("camera", self.rates.camera):
                value = to_plain(
                    self.sensors.landmark_detected_value(
                        self.world,
                        self.camera,
                        self.time,
                        self.rng_camera,
                        X_WR=self.nao.odometry(),
                    )
                )
                self.raise_event(LANDMARK_KEY, value)
            return self.memory[LANDMARK_KEY]

    def image(self, width: int, height: int) -> np.ndarray:
        """(height, width, 3) uint8 RGB of the top camera now (rendered at <= 320x240)."""
        with self.lock:
            w, h = width, height
            k = 1
            while w > 320:
                w, h, k = w // 2, h // 2, k * 2
            img = self.sensors.render_image(self.world, self.camera, w, h)
        img = np.asarray(img, dtype=np.uint8)
        if k > 1:
            img = np.repeat(np.repeat(img, k, axis=0), k, axis=1)
        return img

    # -- motion ----------------------------------------------------------------------------

    def add_monitor(self, fn: Callable[[], None]) -> None:
        with self.lock:
            self._monitors.append(fn)

    def remove_monitor(self, fn: Callable[[], None]) -> None:
        with self.lock:
            if fn in self._monitors:
                self._monitors.remove(fn)


# ------------------------------------------------------------------------------------ services


class _Service:
    """Base: the service name and the backend."""

    NAME = "?"

    def __init__(self, backend: SimBackend) -> None:
        self._b = backend

    def _call(self, method: str) -> str:
        return f"{self.NAME}.{method}"

    def __repr__(self) -> str:
        return f"<{self.NAME} (simulated)>"


class ALMemory(_Service):
    """ALMemory: ``getData``, ``insertData``, ``raiseEvent``, ``subscriber``, ``getDataList`` ...

    Keys served (DESIGN §4): ``Device/Laser/Value``, ``Device/SubDeviceList/US/Left/Sensor/Value``,
    ``.../US/Right/Sensor/Value`` (metres), ``LandmarkDetected``, ``ALMotion/MoveFailed``
    (``[cause, status, [x, y]]``, obstacle in FRAME_ROBOT), ``robotIsWakeUp``, ``robotPosture``
    and anything inserted with ``insertData``.
    """

    NAME = "ALMemory"

    def getData(self, *args: Any) -> Any:  # noqa: N802 (NAOqi's names)
        """``getData(key)`` (``getData(key, 0)`` too, the old overload)."""
        key = _args(self._call("getData"), args, [("key", "str")], [("key", "str"), ("_", "int")])[
            0
        ]
        b = self._b
        if key == LASER_KEY:
            return list(map(list.copy, b.laser_rows()))  # a copy: callers may sort or edit rows
        if key in (SONAR_LEFT_KEY, SONAR_RIGHT_KEY):
            left, right = b.sonar_values()
            return left if key == SONAR_LEFT_KEY else right
        if key == LANDMARK_KEY:
            return _copy(b.landmark_value())
        if key == "robotPosture":
            return b.posture
        if key == "robotIsWakeUp":
            return bool(b.awake)
        with b.lock:
            if key not in b.memory:
                raise NAOqiError(
                    f"ALMemory.getData: no data named {key!r} (insertData it first, or see "
                    f"getDataListName())"
                )
            return _copy(b.memory[key])

    def getListData(self, *args: Any) -> list:  # noqa: N802
        """``getListData([key, ...]) -> [value, ...]``."""
        (keys,) = _args(self._call("getListData"), args, [("keys", "list")])
        return [self.getData(k) for k in keys]

    def insertData(self, *args: Any) -> None:  # noqa: N802
        """``insertData(key, value)``."""
        key, value = _args(self._call("insertData"), args, [("key", "str"), ("value", "any")])
        if key in (LASER_KEY, SONAR_LEFT_KEY, SONAR_RIGHT_KEY, LANDMARK_KEY):
            raise NAOqiError(f"ALMemory.insertData: {key!r} is written by a device module")
        with self._b.lock:
            self._b.memory[key] = to_plain(value)

    def insertListData(self, *args: Any) -> None:  # noqa: N802
        """``insertListData([[key, value], ...])``."""
        (pairs,) = _args(self._call("insertListData"), args, [("list", "list")])
        for p in pairs:
            if not (isinstance(p, (list, tuple)) and len(p) == 2):
                raise NAOqiError(f"ALMemory.insertListData: need [key, value] pairs, got {p!r}")
            self.insertData(*p)

    def removeData(self, *args: Any) -> None:  # noqa: N802
        (key,) = _args(self._call("removeData"), args, [("key", "str")])
        with self._b.lock:
            if self._b.memory.pop(key, None) is None:
                raise NAOqiError(f"ALMemory.removeData: no data named {key!r}")

    def raiseEvent(self, *args: Any) -> None:  # noqa: N802
        """``raiseEvent(name, value)``: store the value and call the subscribers' callbacks."""
        key, value = _args(self._call("raiseEvent"), args, [("name", "str"), ("value", "any")])
        self._b.raise_event(key, to_plain(value))
        self._b._dispatch()

    def declareEvent(self, *args: Any) -> None:  # noqa: N802
        (key,) = _args(self._call("declareEvent"), args, [("name", "str")])
        with self._b.lock:
            self._b.memory.setdefault(key, None)

    def subscriber(self, *args: Any) -> Subscriber:
        """``subscriber(name)`` -> an object whose ``signal.connect(callback)`` gets each event."""
        (key,) = _args(self._call("subscriber"), args, [("name", "str")])
        return self._b.subscriber(key)

    def getDataList(self, *args: Any) -> list[str]:  # noqa: N802
        """``getDataList(filter)`` -> the keys containing ``filter``."""
        (flt,) = _args(self._call("getDataList"), args, [("filter", "str")])
        with self._b.lock:
            return sorted(k for k in self._b.memory if flt in k)

    def getDataListName(self, *args: Any) -> list[str]:  # noqa: N802
        _args(self._call("getDataListName"), args, [])
        with self._b.lock:
            return sorted(self._b.memory)

    def getEventList(self, *args: Any) -> list[str]:  # noqa: N802
        _args(self._call("getEventList"), args, [])
        with self._b.lock:
            return sorted(set(self._b.subscribers) | {LANDMARK_KEY, MOVE_FAILED_KEY})

    def subscribeToEvent(self, *args: Any) -> None:  # noqa: N802
        raise NAOqiError(
            "ALMemory.subscribeToEvent: the old module-callback API is not simulated; use "
            "memory.subscriber(name).signal.connect(callback)"
        )


def _copy(v: Any) -> Any:
    return [_copy(x) for x in v] if isinstance(v, list) else v


class ALMotion(_Service):
    """ALMotion: the walk (FRAME_ROBOT targets, m, rad, m/s), odometry, stiffness on/off."""

    NAME = "ALMotion"
    _MOVE = [("x", "float"), ("y", "float"), ("theta", "float")]
    _MOVE_CFG = [*_MOVE, ("moveConfig", "list")]

    def _need_awake(self, call: str) -> None:
        if not self._b.awake:
            raise NAOqiError(f"{call}: the robot is resting (stiffness off); call wakeUp() first")

    def _start_move_to(self, call: str, args: Sequence[Any]) -> None:
        x, y, theta, *cfg = _args(call, args, self._MOVE, self._MOVE_CFG)
        frac = _move_config_fraction(call, cfg[0]) if cfg else 1.0
        b = self._b
        self._need_awake(call)
        with b.lock:
            b.nav_failed = None
            _apply_speed(b, frac)
            b.nao.move_to(x, y, theta)
            b.posture = "Stand"

    def _wait_move(self, call: str) -> None:
        b = self._b
        # generous bound: a real NAO walks ~0.1 m/s; a stuck walk must not block forever
        b.run_until(lambda: not b.nao.is_active(), 600.0, call)

    def moveTo(self, *args: Any) -> None:  # noqa: N802
        """``moveTo(x, y, theta[, moveConfig])``: walk to a pose in FRAME_ROBOT; blocks."""
        self._start_move_to(self._call("moveTo"), args)
        self._wait_move(self._call("moveTo"))

    def move(self, *args: Any) -> None:
        """``move(vx, vy, wz[, moveConfig])`` [m/s, m/s, rad/s] in FRAME_ROBOT; returns at once."""
        call = self._call("move")
        vx, vy, wz, *cfg = _args(call, args, self._MOVE, self._MOVE_CFG)
        frac = _move_config_fraction(call, cfg[0]) if cfg else 1.0
        self._need_awake(call)
        with self._b.lock:
            _apply_speed(self._b, frac)
            self._b.nao.move(vx, vy, wz)
            self._b.posture = "Stand"

    def moveToward(self, *args: Any) -> None:  # noqa: N802
        """``moveToward(x, y, theta[, moveConfig])``, normalised to [-1, 1]; returns at once."""
        call = self._call("moveToward")
        x, y, t, *cfg = _args(call, args, self._MOVE, self._MOVE_CFG)
        for name, v in (("x", x), ("y", y), ("theta", t)):
            if abs(v) > 1.0:
                raise NAOqiError(f"{call}: {name} {v} outside [-1, 1] (normalised velocity)")
        frac = _move_config_fraction(call, cfg[0]) if cfg else 1.0
        self._need_awake(call)
        with self._b.lock:
            _apply_speed(self._b, frac)
            self._b.nao.move_toward(x, y, t)
            self._b.posture = "Stand"

    def stopMove(self, *args: Any) -> None:  # noqa: N802
        _args(self._call("stopMove"), args, [])
        with self._b.lock:
            self._b.nao.stop()

    def killMove(self, *args: Any) -> None:  # noqa: N802
        _args(self._call("killMove"), args, [])
        with self._b.lock:
            self._b.nao.stop()

    def moveIsActive(self, *args: Any) -> bool:  # noqa: N802
        _args(self._call("moveIsActive"), args, [])
        with self._b.lock:
            return bool(self._b.nao.is_active())

    def waitUntilMoveIsFinished(self, *args: Any) -> None:  # noqa: N802
        _args(self._call("waitUntilMoveIsFinished"), args, [])
        self._wait_move(self._call("waitUntilMoveIsFinished"))

    def getRobotPosition(self, *args: Any) -> list[float]:  # noqa: N802
        """``getRobotPosition(useSensors) -> [x, y, theta]``: odometry in FRAME_WORLD.

        Both ``True`` and ``False`` report the walk's odometry, which drifts from the truth.
        """
        _args(self._call("getRobotPosition"), args, [("useSensors", "bool")])
        with self._b.lock:
            return [float(v) for v in self._b.nao.odometry()]

    def getRobotVelocity(self, *args: Any) -> list[float]:  # noqa: N802
        """``getRobotVelocity() -> [vx, vy, wz]`` commanded, FRAME_ROBOT [m/s, m/s, rad/s]."""
        _args(self._call("getRobotVelocity"), args, [])
        with self._b.lock:
            return [float(v) for v in self._b.nao.velocity()]

    def wakeUp(self, *args: Any) -> None:  # noqa: N802
        _args(self._call("wakeUp"), args, [])
        b = self._b
        with b.lock:
            was_awake, b.awake = b.awake, True
            b.memory["robotIsWakeUp"] = True
        if not was_awake:
            b.sleep(1.0)  # stiffening takes about a second

    def rest(self, *args: Any) -> None:
        """Stop walking, crouch and switch the stiffness off."""
        _args(self._call("rest"), args, [])
        b = self._b
        with b.lock:
            b.nao.stop()
            was_awake, b.awake = b.awake, False
            b.posture = "Crouch"
            b.memory.update(robotIsWakeUp=False, robotPosture="Crouch")
        if was_awake:
            b.sleep(1.5)

    def robotIsWakeUp(self, *args: Any) -> bool:  # noqa: N802
        _args(self._call("robotIsWakeUp"), args, [])
        return bool(self._b.awake)

    def moveInit(self, *args: Any) -> None:  # noqa: N802
        """Go to the walk's initial posture (StandInit); blocks about 1 s."""
        _args(self._call("moveInit"), args, [])
        self._need_awake(self._call("moveInit"))
        with self._b.lock:
            self._b.posture = "StandInit"
            self._b.memory["robotPosture"] = "StandInit"
        self._b.sleep(1.0)

    def setStiffnesses(self, *args: Any) -> None:  # noqa: N802
        """``setStiffnesses(names, stiffness)``: 0 everywhere rests, > 0 wakes (simplified)."""
        _, stiff = _args(self._call("setStiffnesses"), args, [("names", "any"), ("s", "any")])
        vals = stiff if isinstance(stiff, (list, tuple)) else [stiff]
        with self._b.lock:
            self._b.awake = any(float(v) > 0 for v in vals)
            self._b.memory["robotIsWakeUp"] = self._b.awake

    def getMoveConfig(self, *args: Any) -> list:  # noqa: N802
        """``getMoveConfig(name)`` -> ``[[key, value], ...]`` of the walk's limits."""
        _args(self._call("getMoveConfig"), args, [("config", "str")])
        lim = self._b.nao.limits
        return [
            ["MaxStepX", float(lim.max_step_x)],
            ["MaxStepY", float(lim.max_step_y)],
            ["MaxStepTheta", float(lim.max_step_theta)],
            ["MaxStepFrequency", 1.0],
        ]


def _move_config_fraction(call: str, cfg: Any) -> float:
    """The speed fraction a moveConfig asks for: min of MaxStepFrequency and step scalings.

    ``[["MaxStepX", 0.04], ...]``: steps are compared with the default walk limits.
    """
    from nao_teach.sim.nao import WalkLimits

    lim = WalkLimits()
    defaults = {
        "MaxStepX": lim.max_step_x,
        "MaxStepY": lim.max_step_y,
        "MaxStepTheta": lim.max_step_theta,
    }
    frac = 1.0
    for item in cfg:
        if not (isinstance(item, (list, tuple)) and len(item) == 2 and isinstance(item[0], str)):
            raise NAOqiError(f"{call}: moveConfig must be [[name, value], ...], got {item!r}")
        name, value = item
        if name not in _MOVE_CONFIG_KEYS:
            raise NAOqiError(
                f"{call}: unknown moveConfig key {name!r} (known: {_MOVE_CONFIG_KEYS})"
            )
        if not _is_real(value) or value < 0:
            raise NAOqiError(f"{call}: moveConfig {name} must be a number >= 0, got {value!r}")
        if name == "MaxStepFrequency":
            frac = min(frac, float(value))
        elif name in defaults:
            frac = min(frac, float(value) / defaults[name])
    return max(0.0, min(1.0, frac))


def _apply_speed(b: SimBackend, frac: float) -> None:
    """Scale the walk's top speeds by ``frac`` (a moveConfig's speed fraction) for this move."""
    lim = b.base_limits
    if frac >= 1.0:
        b.nao.limits = lim
    else:
        f = max(frac, 0.01)
        b.nao.limits = replace(
            lim,
            max_vx=lim.max_vx * f,
            max_vx_back=lim.max_vx_back * f,
            max_vy=lim.max_vy * f,
            max_wz=lim.max_wz * f,
        )


class ALNavigation(_Service):
    """ALNavigation: ``moveTo`` that stops in front of obstacles (the paper's avoidance call).

    While walking, the sonars are read at 10 Hz; when the nearer echo is closer than the
    security distance (default 0.3 m, as in the paper) the walk stops, ``moveTo`` returns
    ``False`` and the event ``ALMotion/MoveFailed`` is raised with
    ``["Safety", 1, [x, y]]`` (obstacle in FRAME_ROBOT, m).
    """

    NAME = "ALNavigation"

    def moveTo(self, *args: Any) -> bool:  # noqa: N802
        """``moveTo(x, y, theta[, moveConfig]) -> bool``; blocks; False when stopped."""
        call = self._call("moveTo")
        b = self._b
        motion = ALMotion(b)
        x, y, theta, *cfg = _args(call, args, ALMotion._MOVE, ALMotion._MOVE_CFG)
        motion._need_awake(call)
        # the obstacle in the way before the first step: NAOqi refuses with status 0
        obstacle = self._obstacle()
        if obstacle is not None and (x > 0 or abs(y) > 0):
            self._fail(obstacle, status=0)
            return False
        motion._start_move_to(call, args)
        last = [-1]

        def monitor() -> None:
            slot = int(math.floor(b.time / b.rates.sonar + 1e-9))
            if slot == last[0] or not b.nao.is_active():
                return
            last[0] = slot
            hit = self._obstacle()
            if hit is not None:
                b.nao.stop()
                self._fail(hit, status=1)

        b.add_monitor(monitor)
        try:
            motion._wait_move(call)
        finally:
            b.remove_monitor(monitor)
        b._dispatch()
        with b.lock:
            return b.nav_failed is None

    def _obstacle(self) -> list[float] | None:
        """``[x, y]`` in R of an echo inside the security distance ahead, else None."""
        b = self._b
        with b.lock:
            left, right = b.sensors.sonar(b.world, b.rng_sonar)
            d = min(float(left), float(right))
            if d >= b.security_distance:
                return None
            side = 0.35 if left <= right else -0.35  # the cones' axes, about +-20 deg
            return [d * math.cos(side), d * math.sin(side)]

    def _fail(self, obstacle: list[float], status: int) -> None:
        b = self._b
        with b.lock:
            b.nav_failed = ["Safety", int(status), [float(v) for v in obstacle]]
            b.raise_event(MOVE_FAILED_KEY, b.nav_failed)
        b._dispatch()

    def navigateTo(self, *args: Any) -> bool:  # noqa: N802
        """``navigateTo(x, y[, theta])``: simulated as a ``moveTo`` that stops at obstacles."""
        x, y, *t = _args(
            self._call("navigateTo"),
            args,
            [("x", "float"), ("y", "float")],
            [("x", "float"), ("y", "float"), ("theta", "float")],
        )
        return self.moveTo(x, y, t[0] if t else 0.0)

    def stopNavigateTo(self, *args: Any) -> None:  # noqa: N802
        _args(self._call("stopNavigateTo"), args, [])
        with self._b.lock:
            self._b.nao.stop()

    def setSecurityDistance(self, *args: Any) -> None:  # noqa: N802
        """``setSecurityDistance(m)``, m >= 0."""
        (d,) = _args(self._call("setSecurityDistance"), args, [("distance", "float")])
        if d < 0:
            raise NAOqiError(f"ALNavigation.setSecurityDistance: distance {d} must be >= 0 m")
        with self._b.lock:
            self._b.security_distance = d

    def getSecurityDistance(self, *args: Any) -> float:  # noqa: N802
        _args(self._call("getSecurityDistance"), args, [])
        return float(self._b.security_distance)


class ALLaser(_Service):
    """ALLaser (URG-04LX head): on/off, opening angle (rad) and detecting length (int mm).

    The scan itself is ``ALMemory.getData("Device/Laser/Value")``.
    """

    NAME = "ALLaser"

    def laserON(self, *args: Any) -> None:  # noqa: N802
        _args(self._call("laserON"), args, [])
        with self._b.lock:
            self._b.laser_on = True
            self._b._slots.pop("laser", None)

    def laserOFF(self, *args: Any) -> None:  # noqa: N802
        """Switch the laser off: ``Device/Laser/Value`` keeps its last rows."""
        _args(self._call("laserOFF"), args, [])
        with self._b.lock:
            self._b.laser_on = False

    def setOpeningAngle(self, *args: Any) -> None:  # noqa: N802
        """``setOpeningAngle(min_rad, max_rad)`` within [-2.356, 2.092], min < max."""
        call = self._call("setOpeningAngle")
        lo, hi = _args(call, args, [("angle_min", "float"), ("angle_max", "float")])
        for v in (lo, hi):
            if not OPENING_MIN <= v <= OPENING_MAX:
                raise NAOqiError(f"{call}: angle {v} outside [{OPENING_MIN}, {OPENING_MAX}]")
        if lo >= hi:
            raise NAOqiError(f"{call}: angle_min {lo} must be < angle_max {hi}")
        self._set(min_angle=lo, max_angle=hi)

    def setDetectingLength(self, *args: Any) -> None:  # noqa: N802
        """``setDetectingLength(min_mm, max_mm)``: integers within [20, 5600], min < max."""
        call = self._call("setDetectingLength")
        lo, hi = _args(call, args, [("length_min", "int"), ("length_max", "int")])
        for name, v in (("min", lo), ("max", hi)):
            if not LENGTH_MIN <= v <= LENGTH_MAX:
                raise NAOqiError(f"{call}: {name} {v} outside [{LENGTH_MIN}, {LENGTH_MAX}] mm")
        if lo >= hi:
            raise NAOqiError(f"{call}: length_min {lo} must be < length_max {hi}")
        self._set(min_length_mm=lo, max_length_mm=hi)

    def _set(self, **fields: Any) -> None:
        with self._b.lock:
            self._b.laser_config = replace(self._b.laser_config, **fields)
            self._b._slots.pop("laser", None)  # the next read sees the new settings


class _Extractor(_Service):
    """A NAOqi extractor module: ``subscribe(name[, period, precision])``, ``unsubscribe(name)``."""

    def _subs(self) -> set[str]:
        raise NotImplementedError

    def subscribe(self, *args: Any) -> None:
        name, *_ = _args(
            self._call("subscribe"),
            args,
            [("name", "str")],
            [("name", "str"), ("period_ms", "int"), ("precision", "float")],
        )
        with self._b.lock:
            self._subs().add(name)
            self._on_subscribe()

    def _on_subscribe(self) -> None:
        pass

    def unsubscribe(self, *args: Any) -> None:
        (name,) = _args(self._call("unsubscribe"), args, [("name", "str")])
        with self._b.lock:
            subs = self._subs()
            if name not in subs:
                raise NAOqiError(f"{self._call('unsubscribe')}: {name!r} is not subscribed")
            subs.discard(name)

    def getSubscribersInfo(self, *args: Any) -> list:  # noqa: N802
        _args(self._call("getSubscribersInfo"), args, [])
        with self._b.lock:
            return [[n, 100, 1.0] for n in sorted(self._subs())]


class ALSonar(_Extractor):
    """ALSonar: while subscribed, the sonar keys of ALMemory are refreshed (metres)."""

    NAME = "ALSonar"

    def _subs(self) -> set[str]:
        return self._b.sonar_subscribers

    def _on_subscribe(self) -> None:
        self._b._slots.pop("sonar", None)


class ALLandMarkDetection(_Extractor):
    """ALLandMarkDetection: while subscribed, ``LandmarkDetected`` is refreshed at 5 Hz."""

    NAME = "ALLandMarkDetection"

    def _subs(self) -> set[str]:
        return self._b.landmark_subscribers

    def _on_subscribe(self) -> None:
        self._b._slots.pop("camera", None)


class ALVideoDevice(_Service):
    """ALVideoDevice: the top camera (index 0), resolutions 0-3, colour spaces 0, 11 (RGB), 13."""

    NAME = "ALVideoDevice"

    def __init__(self, backend: SimBackend) -> None:
        super().__init__(backend)
        self._handles: dict[str, tuple[int, int, int]] = {}
        self._n = 0
        self._lock = threading.Lock()

    def subscribeCamera(self, *args: Any) -> str:  # noqa: N802
        """``subscribeCamera(name, cameraIndex, resolution, colorSpace, fps) -> handle``."""
        call = self._call("subscribeCamera")
        name, cam, res, cs, fps = _args(
            call,
            args,
            [
                ("name", "str"),
                ("cameraIndex", "int"),
                ("resolution", "int"),
                ("colorSpace", "int"),
                ("fps", "int"),
            ],
        )
        return self._subscribe(call, name, cam, res, cs, fps)

    def subscribe(self, *args: Any) -> str:
        """The old ``subscribe(name, resolution, colorSpace, fps) -> handle`` (top camera)."""
        call = self._call("subscribe")
        name, res, cs, fps = _args(
            call,
            args,
            [("name", "str"), ("resolution", "int"), ("colorSpace", "int"), ("fps", "int")],
        )
        return self._subscribe(call, name, 0, res, cs, fps)

    def _subscribe(self, call: str, name: str, cam: int, res: int, cs: int, fps: int) -> str:
        if cam != 0:
            raise NAOqiError(f"{call}: camera {cam}: only the top camera (0) is simulated")
        if res not in RESOLUTIONS:
            raise NAOqiError(f"{call}: resolution {res} not in {sorted(RESOLUTIONS)}")
        if cs not in COLORSPACES:
            raise NAOqiError(f"{call}: colorSpace {cs} not simulated (0 = Y, 11 = RGB, 13 = BGR)")
        if not 1 <= fps <= 30:
            raise NAOqiError(f"{call}: fps {fps} outside [1, 30]")
        with self._lock:
            self._n += 1
            handle = f"{name}_{self._n}"
            self._handles[handle] = (cam, res, cs)
        return handle

    def _get(self, call: str, handle: str) -> tuple[int, int, int]:
        with self._lock:
            if handle not in self._handles:
                raise NAOqiError(f"{call}: unknown handle {handle!r} (subscribeCamera first)")
            return self._handles[handle]

    def getImageRemote(self, *args: Any) -> list:  # noqa: N802
        """``getImageRemote(handle)`` -> NAOqi's 12-element image list (bytes at index 6).

        ``[width, height, layers, colorSpace, ts_s, ts_us, data, cameraId, left, top, right,
        bottom]``; ``left..bottom`` are the field-of-view angles [rad].
        """
        call = self._call("getImageRemote")
        (handle,) = _args(call, args, [("handle", "str")])
        cam, res, cs = self._get(call, handle)
        w, h = RESOLUTIONS[res]
        img = self._b.image(w, h)
        if cs == 13:
            img = img[:, :, ::-1]
        elif cs == 0:
            img = (img @ np.array([0.299, 0.587, 0.114])).astype(np.uint8)[:, :, None]
        t = self._b.time
        hfov = math.radians(60.9) / 2
        vfov = math.radians(47.6) / 2
        return [
            int(w),
            int(h),
            int(img.shape[2]),
            int(cs),
            int(t),
            int(round((t % 1.0) * 1e6)),
            np.ascontiguousarray(img).tobytes(),
            int(cam),
            hfov,
            vfov,
            -hfov,
            -vfov,
        ]

    def getImageLocal(self, *args: Any) -> list:  # noqa: N802
        return self.getImageRemote(*args)

    def releaseImage(self, *args: Any) -> bool:  # noqa: N802
        call = self._call("releaseImage")
        (handle,) = _args(call, args, [("handle", "str")])
        self._get(call, handle)
        return True

    def unsubscribe(self, *args: Any) -> bool:
        call = self._call("unsubscribe")
        (handle,) = _args(call, args, [("handle", "str")])
        self._get(call, handle)
        with self._lock:
            del self._handles[handle]
        return True


class ALRobotPosture(_Service):
    """ALRobotPosture: ``goToPosture(name, speed) -> bool`` (blocks), ``getPosture()``."""

    NAME = "ALRobotPosture"

    def goToPosture(self, *args: Any) -> bool:  # noqa: N802
        call = self._call("goToPosture")
        name, speed = _args(call, args, [("postureName", "str"), ("maxSpeedFraction", "float")])
        if name not in POSTURES:
            raise NAOqiError(f"{call}: unknown posture {name!r} (known: {', '.join(POSTURES)})")
        if not 0 < speed <= 1:
            raise NAOqiError(f"{call}: maxSpeedFraction {speed} outside (0, 1]")
        b = self._b
        with b.lock:
            b.nao.stop()
            b.awake = True
            changed = b.posture != name
            b.posture = name
            b.memory.update(robotIsWakeUp=True, robotPosture=name)
        if changed:
            b.sleep(min(5.0, 1.0 / speed))
        return True

    def applyPosture(self, *args: Any) -> bool:  # noqa: N802
        return self.goToPosture(*args)

    def getPosture(self, *args: Any) -> str:  # noqa: N802
        _args(self._call("getPosture"), args, [])
        return self._b.posture

    def getPostureList(self, *args: Any) -> list[str]:  # noqa: N802
        _args(self._call("getPostureList"), args, [])
        return list(POSTURES)

    def stopMove(self, *args: Any) -> None:  # noqa: N802
        _args(self._call("stopMove"), args, [])
        with self._b.lock:
            self._b.nao.stop()


class NaoTeachSim(_Service):
    """Simulation only (no such module on a robot): ground truth and the clock."""

    NAME = "NaoTeachSim"

    def getTruePose(self, *args: Any) -> list[float]:  # noqa: N802
        """``[x, y, theta]`` of the robot in W (the truth, not the odometry)."""
        _args(self._call("getTruePose"), args, [])
        with self._b.lock:
            return [float(v) for v in self._b.world.true_pose()]

    def getTime(self, *args: Any) -> float:  # noqa: N802
        """Simulated time [s]."""
        _args(self._call("getTime"), args, [])
        return self._b.time

    def getSpeed(self, *args: Any) -> float:  # noqa: N802
        """Simulated seconds per wall second (real-time server), 0.0 when stepped in process."""
        _args(self._call("getSpeed"), args, [])
        return self._b.speed if self._b.realtime else 0.0

    def getCollisions(self, *args: Any) -> int:  # noqa: N802
        _args(self._call("getCollisions"), args, [])
        return int(self._b.world.collisions)

    def getObjectsMoved(self, *args: Any) -> int:  # noqa: N802
        _args(self._call("getObjectsMoved"), args, [])
        with self._b.lock:
            return int(self._b.world.objects_moved())

    def getScenario(self, *args: Any) -> str:  # noqa: N802
        """The scenario's name."""
        _args(self._call("getScenario"), args, [])
        return str(self._b.scenario.name)

    def getMarkSizes(self, *args: Any) -> list:  # noqa: N802
        """``[[markID, size_m], ...]``: the known landmark sizes (for range from ``sizeX``)."""
        _args(self._call("getMarkSizes"), args, [])
        return [[int(lm.id), float(lm.shape.diameter)] for lm in self._b.scenario.landmarks]

    def getLaserBuffer(self, *args: Any) -> bytes:  # noqa: N802
        """The laser rows packed as 682 x 4 little-endian float64 (a fast typed path).

        Same numbers as ``ALMemory.getData("Device/Laser/Value")``; decode with
        ``numpy.frombuffer(buf, "<f8").reshape(-1, 4)``.
        """
        _args(self._call("getLaserBuffer"), args, [])
        rows = self._b.laser_rows()
        flat = [v for r in rows for v in r]
        return struct.pack(f"<{len(flat)}d", *flat)

    def step(self, *args: Any) -> float:
        """``step(dt)``: advance simulated time by ``dt`` s now; returns the new time."""
        (dt,) = _args(self._call("step"), args, [("dt", "float")])
        if dt < 0:
            raise NAOqiError(f"NaoTeachSim.step: dt {dt} must be >= 0")
        self._b.advance(dt)
        return self._b.time


SERVICE_CLASSES: dict[str, type[_Service]] = {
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
        NaoTeachSim,
    )
}
SERVICE_NAMES = tuple(SERVICE_CLASSES)


def make_services(backend: SimBackend) -> dict[str, _Service]:
    """One instance of every service over ``backend``."""
    return {name: cls(backend) for name, cls in SERVICE_CLASSES.items()}


class SimSession:
    """The in-process NAOqi session over a :class:`SimBackend` (stepped simulated time).

    Parameters
    ----------
    scenario : a shipped name, a path to a JSON file, a dict or a ``Scenario``
    seed : int or None
    backend : an existing backend to wrap instead (``scenario``/``seed`` then ignored)
    **kwargs : passed to :class:`SimBackend` (``dt``, ``rates``, ``nao_kwargs``; with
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
