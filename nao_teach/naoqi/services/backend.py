"""The simulated robot behind every service: world, NAO, sensors, clock and ALMemory.

:class:`SimBackend` is the one object the services of this package talk to, and only through
its public interface below (no service reads a private field), in process (``sim://``) and
over libqi (``nao-teach serve``) alike:

* clock: :attr:`SimBackend.time`, :meth:`~SimBackend.advance`, :meth:`~SimBackend.sleep`,
  :meth:`~SimBackend.run_until`, :meth:`~SimBackend.start` / :meth:`~SimBackend.stop`
  (real-time thread), :meth:`~SimBackend.add_monitor` / :meth:`~SimBackend.remove_monitor`;
* memory and events: :attr:`~SimBackend.memory`, :meth:`~SimBackend.subscriber`,
  :meth:`~SimBackend.raise_event`, :meth:`~SimBackend.dispatch`;
* devices: :meth:`~SimBackend.laser_rows`, :meth:`~SimBackend.sonar_values`,
  :meth:`~SimBackend.sonar_reading`, :meth:`~SimBackend.landmark_value`,
  :meth:`~SimBackend.image`, :meth:`~SimBackend.invalidate` (a setting changed: refresh the
  device at the next read);
* state the services set: ``laser_config``, ``laser_on``, ``sonar_subscribers``,
  ``landmark_subscribers``, ``camera``, ``awake``, ``posture``, ``security_distance``,
  ``nav_failed``; and ``world``, ``nao``, ``scenario``, ``base_limits``, ``rates``, ``lock``.

In *stepped* mode (in process) a blocking call such as ``ALMotion.moveTo`` advances simulated
time until it is done and :meth:`SimBackend.sleep` advances time; in *real-time* mode (the
server) a thread steps the world at ``speed`` x wall-clock time and blocking calls wait for it.
Sensors are refreshed lazily on a simulated-time grid: laser rows and sonar at 10 Hz, landmark
detections at 5 Hz (a value read twice within one period is the same cached value, as on the
robot, whose modules publish at their own rate).
"""

from __future__ import annotations

import math
import threading
import time as _time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from nao_teach.checks import finite_real

from .errors import NAOqiError
from .events import Subscriber
from .joints import JOINTS
from .keys import (
    LANDMARK_KEY,
    LASER_KEY,
    MOVE_FAILED_KEY,
    SONAR_EVENTS,
    SONAR_LEFT_KEY,
    SONAR_RIGHT_KEY,
    sonar_keys,
)
from .profiles import RobotProfile, profile

__all__ = ["SensorRates", "SimBackend", "stamp", "SONAR_EVENT_DISTANCE"]

#: the sonar events' threshold [m] (the simulator's choice: the ALSonar page names the events,
#: SonarLeftDetected ... SonarRightNothingDetected, without a distance)
SONAR_EVENT_DISTANCE = 0.5


def stamp(t: float) -> list[int]:
    """``[seconds, microseconds]`` of a time ``t`` [s] >= 0 (NAOqi's time stamps)."""
    s_ = int(math.floor(t))
    us = int(round((t - s_) * 1e6))
    if us >= 1_000_000:
        s_, us = s_ + 1, us - 1_000_000
    return [s_, us]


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
    robot : "nao4" (default), "nao5" or "nao6", or a :class:`~.profiles.RobotProfile`: the
        NAO version and the NAOqi layouts served (:mod:`.profiles`)
    verbose : print what ALTextToSpeech says on stderr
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
        robot: str | RobotProfile | None = None,
        verbose: bool = False,
    ) -> None:
        from nao_teach.sim import sensors as _sensors
        from nao_teach.sim.nao import SimNao
        from nao_teach.sim.world import World, load_scenario

        speed = finite_real(speed, "SimBackend: speed", positive=True)
        self.profile = profile(robot)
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
        self.angles: dict[str, float] = dict.fromkeys(JOINTS, 0.0)  # what setAngles stored
        self.stiffness: dict[str, float] = dict.fromkeys(JOINTS, 1.0)
        self.arms_enabled = {"LArm": True, "RArm": True}
        self.motion_config: dict[str, Any] = {}
        self.said: list[str] = []  # ALTextToSpeech.say, in order
        self.verbose = bool(verbose)  # print what the robot says (nao-teach serve --verbose)

        # ALMemory
        self.memory: dict[str, Any] = {
            LASER_KEY: None,  # listed here; the value is served from the laser table
            **{k: 0.0 for side in ("Left", "Right") for k in sonar_keys(side)},
            LANDMARK_KEY: [],
            MOVE_FAILED_KEY: [],
            "robotIsWakeUp": True,
            "robotPosture": "Stand",
        }
        self._laser = np.zeros((_sensors.N_BEAMS, 4))  # Device/Laser/Value, as a table
        self._laser.flags.writeable = False
        self._laser_rows: list[list] | None = None  # its row list, built when asked
        #: how many rows of the current table passed the filters (they come first)
        self.laser_count = 0
        #: how many scans have been cast: a new number means new rows (the server's cache key)
        self.laser_frame = 0
        self.subscribers: dict[str, Subscriber] = {}
        # ALMemory.subscribeToEvent: event -> {module name: callback method name}
        self.event_subscriptions: dict[str, dict[str, str]] = {}
        #: in-process modules (the client shim's ALModule registers itself here)
        self.modules: dict[str, Any] = {}
        #: how a module name outside :attr:`modules` is found (the server: a qi service)
        self.module_resolver: Callable[[str], Any] | None = None
        self._sonar_near: dict[str, bool] = {}  # side -> last echo within the event distance
        self._want_echoes = False  # someone read Value1..Value9: compute them at each refresh
        self._echo_slot: int | None = None  # the sonar period the further echoes are of
        self.timestamps: dict[str, float] = {}  # key -> simulated time of its last write
        self.history: dict[str, list] = {}  # event -> [[value, ts_s, ts_us], ...] (last 100)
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
        remaining = finite_real(duration, "advance: duration", nonnegative=True, exc=NAOqiError)
        ctl = self.rates.control
        while remaining > 1e-12:
            # Control-step chunks only when something must look in between (a monitor such as
            # ALNavigation's, or a landmark signal); else one SimNao.step (it ticks itself).
            fine = bool(self._monitors) or self._event_sources()
            h = min(ctl if fine else 1.0, remaining)
            with self.lock:
                self.nao.step(h)
                for mon in list(self._monitors):
                    mon()
                if fine:  # else no device has a listener (stepping the walk adds none)
                    self._refresh_event_sources()
                self.changed.notify_all()
            remaining -= h
            self.dispatch()

    def _event_sources(self) -> bool:
        """True when a subscribed device has a listener for its events (it must publish)."""
        # (a loop, not any() over a generator: this runs at every advance)
        if self.landmark_subscribers and self.listened(LANDMARK_KEY):
            return True
        if self.sonar_subscribers:
            for k in SONAR_EVENTS:
                if self.listened(k):
                    return True
        return False

    def _refresh_event_sources(self) -> None:
        # Extractors publish by themselves while subscribed; a listener needs them pushed.
        if self.landmark_subscribers and self.listened(LANDMARK_KEY):
            self.landmark_value()
        if self.sonar_subscribers and any(self.listened(k) for k in SONAR_EVENTS):
            self.sonar_values()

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
        self.dispatch()

    def sleep(self, duration: float) -> None:
        """Let ``duration`` simulated seconds pass (advance in stepped mode, wait in real time)."""
        duration = finite_real(duration, "sleep: duration", nonnegative=True, exc=NAOqiError)
        if self.realtime:
            t_end = self.time + duration
            self.run_until(lambda: self.time >= t_end - 1e-9, duration + 1.0, "sleep")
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

    def add_monitor(self, fn: Callable[[], None]) -> None:
        """Call ``fn()`` after every control step (under the lock) until removed."""
        with self.lock:
            self._monitors.append(fn)

    def remove_monitor(self, fn: Callable[[], None]) -> None:
        with self.lock:
            if fn in self._monitors:
                self._monitors.remove(fn)

    # -- events --------------------------------------------------------------------------------

    def subscriber(self, key: str) -> Subscriber:
        """The one :class:`Subscriber` of ``key`` (made on first use)."""
        with self.lock:
            if key not in self.subscribers:
                self.subscribers[key] = Subscriber(key)
            return self.subscribers[key]

    def listened(self, key: str) -> bool:
        """True when someone waits for the event ``key`` (a signal or a module callback)."""
        return key in self.subscribers or bool(self.event_subscriptions.get(key))

    def write(self, key: str, value: Any) -> None:
        """Store ``value`` under ``key`` now (its time stamp is the simulated clock)."""
        with self.lock:
            self.memory[key] = value
            self.timestamps[key] = self.time

    def raise_event(self, key: str, value: Any) -> None:
        """Store ``value`` under ``key`` and queue the event for its subscribers."""
        with self.lock:
            self.write(key, value)
            hist = self.history.setdefault(key, [])
            hist.append([value, *stamp(self.time)])
            del hist[:-100]
            if self.listened(key):
                self._pending.append((key, value))

    def dispatch(self) -> None:
        """Call the queued events' callbacks outside the lock (a callback may call services).

        Signals first, then the modules of ``subscribeToEvent`` with
        ``(eventName, value, subscriberIdentifier)`` (the module's name). A failing callback is
        reported on stderr; the simulation goes on.
        """
        if not self._pending:
            return
        with self.lock:
            pending, self._pending = self._pending, []
        for key, value in pending:
            sub = self.subscribers.get(key)
            if sub is not None:
                sub.signal(value)
            with self.lock:
                targets = list(self.event_subscriptions.get(key, {}).items())
            for module, method in targets:
                self.call_module(module, method, key, value)

    def call_module(self, module: str, method: str, key: str, value: Any) -> None:
        """Deliver one event to ``module.method(key, value, module)``; a module that cannot be
        found any more loses its subscriptions."""
        import sys  # noqa: PLC0415

        try:
            obj = self.modules.get(module)
            if obj is None and self.module_resolver is not None:
                obj = self.module_resolver(module)
        except Exception:  # noqa: BLE001 - the module is gone (its broker shut down)
            obj = None
        if obj is None:
            # as NAOqi forgets the subscriptions of a module that left
            with self.lock:
                for subs in self.event_subscriptions.values():
                    subs.pop(module, None)
            return
        try:
            getattr(obj, method)(key, value, module)
        except Exception as exc:  # noqa: BLE001 - a client's callback must not stop the robot
            print(f"ALMemory: event {key!r} -> {module}.{method} failed: {exc}", file=sys.stderr)

    # -- sensors (lazy, on a simulated-time grid) -------------------------------------------

    def _due(self, device: str, period: float) -> bool:
        slot = int(math.floor(self.time / period + 1e-9))
        if self._slots.get(device) == slot:
            return False
        self._slots[device] = slot
        return True

    def invalidate(self, device: str) -> None:
        """Refresh ``device`` ("laser", "sonar", "camera") at its next read (a setting changed)."""
        with self.lock:
            self._slots.pop(device, None)

    def laser_table(self) -> np.ndarray:
        """The current scan as a read-only (N_BEAMS, 4) float64 table (refreshed at most once per
        laser period); rows as in ``Device/Laser/Value``, padding zeros
        (:func:`~nao_teach.sim.sensors.laser_table`). Kept in numpy: the row list NAOqi clients
        get is built from it only when one asks (:meth:`laser_rows`)."""
        with self.lock:
            if self.laser_on and self._due("laser", self.rates.laser):
                table, self.laser_count = self.sensors.laser_table_count(
                    self.world, self.laser_config, self.rng_laser
                )
                table.flags.writeable = False
                self._laser = table
                self._laser_rows = None
                self.laser_frame += 1
            return self._laser

    def laser_rows(self) -> list[list]:
        """The current ``Device/Laser/Value`` rows (built from :meth:`laser_table` once a scan):
        683 lists ``[length_mm, angle_rad, x_mm, y_mm]`` of floats, as a robot's ALMemory holds
        them (an ``ALValue`` list of lists of floats; lengths and coordinates whole mm).

        Callers must not edit the lists (ALMemory.getData hands out copies).
        """
        with self.lock:
            table = self.laser_table()
            if self._laser_rows is None:
                self._laser_rows = self.sensors.table_rows(table)
            return self._laser_rows

    def laser_rows_frame(self) -> tuple[int, list[list]]:
        """``(laser_frame, laser_rows())`` read together (the number names these rows)."""
        with self.lock:
            rows = self.laser_rows()
            return self.laser_frame, rows

    def sonar_values(self, *, echoes: bool = False) -> tuple[float, float]:
        """Left and right sonar [m]; refreshed while someone is subscribed to ALSonar.

        A refresh writes the first echo of each side (``.../Sensor/Value``) and raises
        ``SonarLeftDetected`` / ``SonarRightDetected`` (value: the distance) while it is nearer
        than :data:`SONAR_EVENT_DISTANCE`, and ``SonarLeftNothingDetected`` /
        ``SonarRightNothingDetected`` once when it goes beyond. The further echoes
        (``Value1`` ... ``Value9``) are written too once someone has asked for them
        (``echoes=True``; they are noise-free, so computing them or not changes no draw).
        """
        with self.lock:
            self._want_echoes |= echoes
            if self.sonar_subscribers and self._due("sonar", self.rates.sonar):
                if self._want_echoes:
                    sides = self.sensors.sonar_echoes(
                        self.world, self.rng_sonar, profile=self.profile.sonar
                    )
                else:
                    sides = tuple(
                        [d]
                        for d in self.sensors.sonar(
                            self.world, self.rng_sonar, profile=self.profile.sonar
                        )
                    )
                    self._echo_slot = None
                for side, values in zip(("Left", "Right"), sides, strict=True):
                    for key, v in zip(sonar_keys(side), values, strict=False):
                        self.write(key, float(v))
                    self._sonar_event(side, float(values[0]))
                if self._want_echoes:
                    self._echo_slot = self._slots.get("sonar")
            elif echoes and self.sonar_subscribers and self._echo_slot != self._slots.get("sonar"):
                # first request for the further echoes in this period: this instant's
                for side, values in zip(("Left", "Right"), self._further_echoes(), strict=True):
                    for key, v in zip(sonar_keys(side)[1:], values[1:], strict=True):
                        self.write(key, float(v))
                self._echo_slot = self._slots.get("sonar")
            return self.memory[SONAR_LEFT_KEY], self.memory[SONAR_RIGHT_KEY]

    def _further_echoes(self) -> tuple[list[float], list[float]]:
        """The echoes now without drawing noise (their first entries are not used)."""
        return self.sensors.sonar_echoes(self.world, None, profile=self.profile.sonar)

    def _sonar_event(self, side: str, d: float) -> None:
        near = d < SONAR_EVENT_DISTANCE
        if near:
            self.raise_event(f"Sonar{side}Detected", d)
        elif self._sonar_near.get(side, False):
            self.raise_event(f"Sonar{side}NothingDetected", d)
        self._sonar_near[side] = near

    def sonar_reading(self) -> tuple[float, float]:
        """A fresh left and right sonar reading [m] now (ALNavigation's own, not ALMemory's)."""
        with self.lock:
            left, right = self.sensors.sonar(self.world, self.rng_sonar, profile=self.profile.sonar)
        return float(left), float(right)

    def landmark_value(self) -> list:
        """``LandmarkDetected``; refreshed at 5 Hz while ALLandMarkDetection is subscribed.

        In the robot profile's layout (:mod:`.profiles`). The event is raised when marks are
        seen, as the API page says; when none are, the value is ``[]`` and no event is raised.
        """
        with self.lock:
            if self.landmark_subscribers and self._due("camera", self.rates.camera):
                # plain lists, ints, floats and str already (what libqi sends): no to_plain
                value = self.sensors.landmark_detected_value(
                    self.world,
                    self.camera,
                    self.time,
                    self.rng_camera,
                    X_WR=self.nao.odometry(),
                    layout=self.profile.landmark_layout,
                )
                if value:
                    self.raise_event(LANDMARK_KEY, value)
                else:
                    self.write(LANDMARK_KEY, value)
            return self.memory[LANDMARK_KEY]

    def image(self, width: int, height: int, *, camera: int = 0) -> np.ndarray:
        """(height, width, 3) uint8 RGB of camera 0 (top) or 1 (bottom, drawn level from its
        height) now, rendered at <= 320x240 and >= 8x8 then scaled."""
        from dataclasses import replace  # noqa: PLC0415

        cam = self.camera if camera == 0 else replace(self.camera, height=0.46, name="CameraBottom")
        with self.lock:
            w, h = width, height
            k = 1
            while w > 320:
                w, h, k = w // 2, h // 2, k * 2
            small = max(1, -(-8 // min(w, h)))  # tiny resolutions: render at >= 8 px, subsample
            img = self.sensors.render_image(self.world, cam, w * small, h * small)
            img = img[::small, ::small]
        img = np.asarray(img, dtype=np.uint8)
        if k > 1:
            img = np.repeat(np.repeat(img, k, axis=0), k, axis=1)
        return img
