"""Open a NAOqi session: ``sim://`` in process, ``tcp://`` over libqi; and the ``ALProxy`` shim.

>>> import nao_teach
>>> s = nao_teach.connect("sim://aisl_lab", seed=1)            # in process, simulated time
>>> s = nao_teach.connect("tcp://127.0.0.1:9559")               # doctest: +SKIP  (nao-teach serve)
>>> s = nao_teach.connect("tcp://nao.local:9559")               # doctest: +SKIP  (a real NAO)

Both kinds of session offer ``service(name)``, ``services()``, ``sleep(dt)``, ``time()`` and
``close()``.  On a ``tcp://`` session every call has a bounded wait: a robot that stops
answering gives a :class:`NAOqiTimeout` naming the call instead of a hang, and a dropped
connection a :class:`NAOqiConnectionError` saying what to check.

``qi`` (PyPI ``qi``, libqi-python) is imported only when a ``tcp://`` URL is opened.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit

import numpy as np

from nao_teach.naoqi.services import LASER_KEY, NAOqiError, SimSession, to_plain

__all__ = [
    "connect",
    "parse_url",
    "ALProxy",
    "TcpSession",
    "NAOqiConnectionError",
    "NAOqiTimeout",
    "DEFAULT_PORT",
    "BLOCKING_CALLS",
]

DEFAULT_PORT = 9559

#: calls that block until the robot has done something physical; they get ``motion_timeout``
BLOCKING_CALLS = frozenset(
    {
        "moveTo",
        "navigateTo",
        "waitUntilMoveIsFinished",
        "goToPosture",
        "applyPosture",
        "wakeUp",
        "rest",
        "moveInit",
        "step",
    }
)

_CHECKLIST = (
    "check: the robot is on and has finished booting (press the chest button: it says its IP); "
    "your computer is on the same network; the host name or IP and the port (NAOqi: 9559); "
    "for the simulator, that `nao-teach serve --port PORT` is running"
)


class NAOqiConnectionError(ConnectionError):
    """Could not connect to, or lost, a NAOqi endpoint; the message says what to check."""


class NAOqiTimeout(NAOqiError, TimeoutError):
    """A NAOqi call did not answer within its timeout."""


def _import_qi() -> Any:
    try:
        import qi  # noqa: PLC0415 (lazy on purpose: qi is an optional extra)
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "tcp:// sessions need libqi-python: `pip install qi` (or `pip install "
            "'nao_teach[qi]'`); sim:// sessions work without it"
        ) from exc
    return qi


def parse_url(url: str) -> tuple[str, str, int | None]:
    """Split a session URL into ``(kind, target, port)``.

    ``sim://aisl_lab`` -> ``("sim", "aisl_lab", None)``; ``sim://path/to/f.json`` and
    ``sim:///abs/f.json`` -> ``("sim", path, None)``; ``tcp://host:port`` -> ``("tcp", host, port)``
    (port 9559 when omitted).
    """
    if not isinstance(url, str) or "://" not in url:
        raise ValueError(
            f"connect: {url!r} is not a session URL; use sim://SCENARIO (a name or a .json file) "
            f"or tcp://HOST:PORT (a real NAO: tcp://nao.local:9559)"
        )
    scheme, rest = url.split("://", 1)
    scheme = scheme.lower()
    if scheme == "sim":
        if not rest:
            raise ValueError(f"connect: {url!r}: give a scenario, e.g. sim://aisl_lab")
        return "sim", rest, None
    if scheme == "tcp":
        parts = urlsplit(url)
        host = parts.hostname
        try:
            port = parts.port
        except ValueError as exc:
            raise ValueError(f"connect: {url!r}: bad port ({exc})") from None
        if not host:
            raise ValueError(f"connect: {url!r}: no host; e.g. tcp://127.0.0.1:9559")
        if parts.path not in ("", "/"):
            raise ValueError(f"connect: {url!r}: unexpected path {parts.path!r}")
        return "tcp", host, DEFAULT_PORT if port is None else port
    raise ValueError(
        f"connect: {url!r}: unknown scheme {scheme!r}; use sim://SCENARIO or tcp://HOST:PORT"
    )


def connect(url: str = "sim://aisl_lab", timeout: float = 5.0, **kwargs: Any) -> Any:
    """Open a session.

    Parameters
    ----------
    url : ``sim://NAME_OR_FILE`` (in-process simulation, stepped time) or ``tcp://HOST:PORT``
    timeout : float, seconds to wait for a tcp connection before a clear error
    **kwargs : for ``sim://``: :class:`~nao_teach.naoqi.services.SimSession` keywords
        (``seed``, ``dt``, ...); for ``tcp://``: :class:`TcpSession` keywords
        (``call_timeout``, ``motion_timeout``)

    Returns
    -------
    SimSession or TcpSession
    """
    kind, target, port = parse_url(url)
    if kind == "sim":
        return SimSession(target, **kwargs)
    bad = set(kwargs) - {"call_timeout", "motion_timeout", "fast_laser"}
    if bad:
        raise TypeError(
            f"connect({url!r}): {sorted(bad)} only apply to sim:// sessions (for the simulator "
            f"served over tcp, give them to `nao-teach serve`, e.g. --seed N)"
        )
    return TcpSession(target, port, timeout=timeout, **kwargs)


# ---------------------------------------------------------------------------------- tcp session


def _clean_error(msg: str) -> str:
    """libqi's remote error text without its Python traceback tail."""
    msg = str(msg)
    if "\n\nAt:" in msg:
        msg = msg.split("\n\nAt:", 1)[0]
    for prefix in ("RuntimeError: ", "NAOqiError: "):
        if msg.startswith(prefix):
            msg = msg[len(prefix) :]
    return msg.strip()


_DISCONNECTED = ("Session closed", "Socket is not connected", "disconnected", "Broken pipe")


class TcpService:
    """A remote service with NAOqi's methods; every call has a bounded wait.

    Arguments are turned into plain Python first (numpy floats and arrays are fine).
    """

    def __init__(self, session: TcpSession, name: str, obj: Any) -> None:
        self._session = session
        self._name = name
        self._obj = obj
        self._methods: dict[str, Callable[..., Any]] = {}

    def __getattr__(self, method: str) -> Callable[..., Any]:
        if method.startswith("_"):
            raise AttributeError(method)
        fn = self._methods.get(method)
        if fn is None:
            try:
                remote = getattr(self._obj, method)
            except AttributeError:
                raise NAOqiError(f"{self._name}.{method}: no such method") from None
            fn = self._wrap(method, remote)
            self._methods[method] = fn
        return fn

    def _wrap(self, method: str, remote: Any) -> Callable[..., Any]:
        call = f"{self._name}.{method}"
        sess = self._session
        blocking = method in BLOCKING_CALLS

        def invoke(*args: Any, _timeout: float | None = None, _async: bool = False) -> Any:
            limit = _timeout or (sess.motion_timeout if blocking else sess.call_timeout)
            args = tuple(to_plain(a) for a in args)
            if _async:  # qi's own idiom: the caller gets the qi.Future and owns the wait
                return remote(*args, _async=True)
            try:
                fut = remote(*args, _async=True)
            except RuntimeError as exc:
                raise sess._error(call, exc) from None
            moving = blocking and self._name in ("ALMotion", "ALNavigation", "ALRobotPosture")
            deadline = time.monotonic() + limit
            try:
                # wait in short slices: Python only sees Ctrl-C between them
                while not fut.isFinished() and time.monotonic() < deadline:
                    fut.wait(100)
            except KeyboardInterrupt:
                fut.cancel()
                if moving:
                    sess._best_effort_stop()  # Ctrl-C during a walk stops the robot now
                raise
            if not fut.isFinished():
                fut.cancel()
                if moving:
                    sess._best_effort_stop()
                raise NAOqiTimeout(
                    f"{call}: no answer within {limit:.1f} s ({sess.url}); the robot or the "
                    f"network may be down -- {_CHECKLIST}"
                )
            if fut.hasError():
                raise sess._error(call, fut.error())
            return fut.value()

        invoke.__name__ = method
        invoke.__qualname__ = call
        invoke.__doc__ = f"Remote {call} (bounded wait)."
        return invoke

    def subscriber(self, *args: Any) -> Any:
        """ALMemory.subscriber: the remote subscriber object (``.signal.connect(cb)``)."""
        return self.__getattr__("subscriber")(*args)

    def __repr__(self) -> str:
        return f"<{self._name} at {self._session.url}>"


class _SimMemory(TcpService):
    """ALMemory of ``nao-teach serve``: the laser rows travel as one typed buffer.

    ``getData("Device/Laser/Value")`` returns exactly what the plain call returns (the same
    ``[int, float, int, int]`` rows), fetched through ``NaoTeachSim.getLaserBuffer`` -- a
    nested list through libqi's dynamic values costs ~20 ms, the buffer well under 1 ms.
    """

    def getData(self, *args: Any) -> Any:  # noqa: N802 (NAOqi's name)
        if len(args) == 1 and args[0] == LASER_KEY:
            buf = self._session.service("NaoTeachSim").getLaserBuffer()
            a = np.frombuffer(bytes(buf), dtype="<f8").reshape(-1, 4)
            ints = a[:, [0, 2, 3]].astype(np.int64).tolist()
            return [[r[0], ang, r[1], r[2]] for r, ang in zip(ints, a[:, 1].tolist(), strict=True)]
        return self.__getattr__("getData")(*args)


class TcpSession:
    """A thin wrapper over ``qi.Session`` with the :class:`SimSession` interface.

    Parameters
    ----------
    host, port : the NAOqi endpoint (a real NAO: ``nao.local``, 9559)
    timeout : connection timeout [s]
    call_timeout : timeout of an ordinary call [s]
    motion_timeout : timeout of a blocking motion call (``moveTo``, ``goToPosture`` ...) [s];
        on timeout the walk is stopped (best effort) and :class:`NAOqiTimeout` raised
    fast_laser : on ``nao-teach serve``, read ``Device/Laser/Value`` through the typed buffer
        (same rows, ~30x faster); a real NAO always gets the plain ``getData``

    ``sleep`` waits in wall time (divided by the server's speed-up when it is ``nao-teach
    serve --speed X``, so ``sleep(1)`` is one second of robot time either way); ``time()`` is
    the simulated clock on the simulator and wall time since connecting on a robot.
    """

    def __init__(
        self,
        host: str,
        port: int = DEFAULT_PORT,
        *,
        timeout: float = 5.0,
        call_timeout: float = 10.0,
        motion_timeout: float = 180.0,
        fast_laser: bool = True,
    ) -> None:
        for name, v in (
            ("timeout", timeout),
            ("call_timeout", call_timeout),
            ("motion_timeout", motion_timeout),
        ):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"TcpSession: {name} must be a positive number of s, got {v!r}")
        qi = _import_qi()
        os.environ.setdefault("QI_LOG_LEVEL", "error")
        self.host, self.port = host, int(port)
        self.url = f"tcp://{host}:{self.port}"
        self.call_timeout = float(call_timeout)
        self.motion_timeout = float(motion_timeout)
        self._qi = qi
        self._session = qi.Session()
        self._services: dict[str, TcpService] = {}
        self._lock = threading.Lock()
        self._closed = False
        fut = self._session.connect(self.url, _async=True)
        fut.wait(int(timeout * 1000))
        if not fut.isFinished():
            fut.cancel()
            self._session.close()
            raise NAOqiConnectionError(
                f"cannot connect to NAOqi at {self.url}: no answer within {timeout:.1f} s; "
                f"{_CHECKLIST}"
            )
        if fut.hasError():
            err = _clean_error(fut.error())
            self._session.close()
            raise NAOqiConnectionError(
                f"cannot connect to NAOqi at {self.url}: {err}; {_CHECKLIST}"
            )
        self._t0 = time.monotonic()
        self._fast_laser = False
        names = self.services()
        self._simulated = "NaoTeachSim" in names
        self._speed = 1.0
        self._lockstep = False  # `nao-teach serve --lockstep`: time moves when we sleep
        if self._simulated:
            speed = float(self.service("NaoTeachSim").getSpeed())
            self._lockstep = speed <= 0
            self._speed = speed if speed > 0 else 1.0
            self._fast_laser = fast_laser

    # -- errors ----------------------------------------------------------------------------

    def _error(self, call: str, exc: Any) -> Exception:
        msg = _clean_error(exc)
        if any(s in msg for s in _DISCONNECTED) or not self._session.isConnected():
            return NAOqiConnectionError(
                f"{call}: lost the connection to {self.url} ({msg}); {_CHECKLIST}"
            )
        if msg.startswith(call) or msg.split(":", 1)[0].count(".") == 1:
            return NAOqiError(msg)
        return NAOqiError(f"{call}: {msg}")

    def _best_effort_stop(self) -> None:
        try:
            motion = self._session.service("ALMotion", _async=True)
            if motion.wait(1000) and motion.isFinished() and not motion.hasError():
                motion.value().stopMove(_async=True).wait(1000)
        except Exception:  # noqa: BLE001 - we are already reporting a failure
            pass

    # -- the session interface ---------------------------------------------------------------

    def service(self, name: str) -> TcpService:
        """The remote service ``name`` (:class:`NAOqiError` when the endpoint has none)."""
        if self._closed:
            raise NAOqiError(f"service({name!r}): the session to {self.url} is closed")
        with self._lock:
            if name in self._services:
                return self._services[name]
        fut = self._session.service(name, _async=True)
        fut.wait(int(self.call_timeout * 1000))
        if not fut.isFinished():
            fut.cancel()
            raise NAOqiTimeout(
                f"service({name!r}): no answer within {self.call_timeout} s from {self.url}"
            )
        if fut.hasError():
            msg = _clean_error(fut.error())
            if not self._session.isConnected():
                raise NAOqiConnectionError(f"service({name!r}): lost {self.url}; {_CHECKLIST}")
            raise NAOqiError(
                f"service({name!r}): not offered by {self.url} ({msg}); a NAO without the laser "
                f"head has no ALLaser"
            )
        cls = _SimMemory if (name == "ALMemory" and self._fast_laser) else TcpService
        svc = cls(self, name, fut.value())
        with self._lock:
            self._services[name] = svc
        return svc

    def services(self) -> list[str]:
        """Names of the services the endpoint offers."""
        fut = self._session.services(_async=True)
        fut.wait(int(self.call_timeout * 1000))
        if not fut.isFinished() or fut.hasError():
            raise NAOqiConnectionError(f"services(): no answer from {self.url}; {_CHECKLIST}")
        out = []
        for info in fut.value():
            name = info.get("name") if isinstance(info, dict) else info[1]
            out.append(str(name))
        return out

    def is_simulated(self) -> bool:
        """True when the endpoint is ``nao-teach serve`` (it offers NaoTeachSim)."""
        return self._simulated

    def sleep(self, dt: float) -> None:
        """Wait ``dt`` seconds of robot time.

        Wall time on a NAO; ``dt / speed`` on ``nao-teach serve --speed X``; on ``nao-teach
        serve --lockstep`` it advances the simulated clock by ``dt`` (``NaoTeachSim.step``).
        """
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt >= 0):
            raise NAOqiError(f"sleep: duration must be a finite number >= 0, got {dt!r}")
        if self._lockstep:
            self.service("NaoTeachSim").step(float(dt))
        else:
            time.sleep(dt / self._speed)

    def time(self) -> float:
        """Seconds: the simulated clock on the simulator, wall time since connect on a NAO."""
        if self._simulated:
            return float(self.service("NaoTeachSim").getTime())
        return time.monotonic() - self._t0

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            self._session.close()
        except Exception:  # noqa: BLE001
            pass

    def __enter__(self) -> TcpSession:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<TcpSession {self.url}{' (simulator)' if self._simulated else ''}>"


# ------------------------------------------------------------------------------------ ALProxy


def ALProxy(name: str, ip: Any = "127.0.0.1", port: int = DEFAULT_PORT) -> Any:  # noqa: N802
    """The old NAOqi ``ALProxy(name, ip, port)``: the service ``name`` of a robot or simulator.

    The paper's code (its Table 2) runs unchanged against ``nao-teach serve`` or a NAO::

        navigationProxy = ALProxy("ALNavigation", robotIP, PORT)
        navigationProxy.moveTo(x, y, theta)

    ``ip`` may also be an open session (``ALProxy("ALMotion", session)``) -- the way to reach an
    in-process ``sim://`` world, which every proxy must share -- or a session URL
    (``"tcp://host:port"``).  Each string address opens its own connection.
    """
    if hasattr(ip, "service") and callable(ip.service):
        return ip.service(name)
    if not isinstance(ip, str):
        raise TypeError(
            f"ALProxy({name!r}, ip, port): ip must be a host, URL or session, got {ip!r}"
        )
    if ip.startswith("sim://") or ip == "sim":
        raise ValueError(
            f"ALProxy({name!r}, {ip!r}): every proxy must share one simulated world; open it once "
            f"(session = nao_teach.connect('sim://aisl_lab')) and pass it: "
            f"ALProxy({name!r}, session), or run `nao-teach serve` and use ALProxy(name, "
            f"'127.0.0.1', 9559)"
        )
    url = ip if ip.startswith("tcp://") else f"tcp://{ip}:{int(port)}"
    return connect(url).service(name)
