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

import atexit
import itertools
import math
import os
import threading
import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit

import numpy as np

from nao_teach.naoqi.services import LASER_KEY, NAOqiError, SimSession, to_plain
from nao_teach.naoqi.services.errors import NoSuchMethod
from nao_teach.naoqi.services.events import ModuleCaller
from nao_teach.naoqi.services.profiles import profile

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
        (``seed``, ``robot``, ``dt``, ...); for ``tcp://``: :class:`TcpSession` keywords
        (``call_timeout``, ``motion_timeout``, ``robot``). ``robot`` ("nao4", "nao5",
        "nao6") is the robot profile: in process it builds that robot; over tcp it says which
        robot answers (the layouts :class:`~nao_teach.robot.Robot` reads), and on
        ``nao-teach serve`` it must match the server's ``--robot``.

    Returns
    -------
    SimSession or TcpSession
    """
    kind, target, port = parse_url(url)
    if kind == "sim":
        return SimSession(target, **kwargs)
    bad = set(kwargs) - {"call_timeout", "motion_timeout", "fast_laser", "robot"}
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


_POST_IDS = itertools.count(1)


def _forward_method(name: str, caller: ModuleCaller) -> Callable[..., Any]:
    def method(self: Any, *args: Any) -> Any:
        return getattr(caller, name)(*args)

    method.__name__ = name
    return method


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
                raise NoSuchMethod(f"{self._name}.{method}: no such method") from None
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

    # -- NAOqi's asynchronous calls: proxy.post.method(...) -> id -------------------------------

    @property
    def post(self) -> Any:
        """``proxy.post.method(*args) -> id``: start the call and return at once; follow it
        with ``wait(id, timeout_ms)``, ``isRunning(id)`` and ``stop(id)`` (the ALProxy API)."""
        svc = self

        class Post:
            def __getattr__(self, method: str) -> Callable[..., int]:
                fn = getattr(svc, method)

                def start(*args: Any) -> int:
                    fut = fn(*args, _async=True)
                    with svc._session._lock:
                        task = next(_POST_IDS)
                        svc._posted[task] = (method, fut)
                    return task

                return start

        return Post()

    @property
    def _posted(self) -> dict[int, tuple[str, Any]]:
        return self._session._posted

    def wait(self, *args: Any) -> bool:
        """``wait(id, timeout_ms)`` of a ``post`` call: True when it finished, False when
        ``timeout_ms`` > 0 passed first. ``0`` ("no limit" in NAOqi) is bounded here by the
        session's ``motion_timeout`` (:class:`NAOqiTimeout`, the walk stopped), and Ctrl-C
        stops the walk, as every blocking call of this client does."""
        task, timeout = (list(args) + [0])[:2]
        entry = self._posted.get(task)
        if entry is None:
            return True
        method, fut = entry
        sess = self._session
        limit = timeout / 1000.0 if timeout > 0 else sess.motion_timeout
        deadline = time.monotonic() + limit
        moving = self._name in ("ALMotion", "ALNavigation", "ALRobotPosture")
        try:
            while not fut.isFinished() and time.monotonic() < deadline:
                fut.wait(100)
        except KeyboardInterrupt:
            if moving:
                sess._best_effort_stop()
            raise
        if fut.isFinished():
            return True
        if timeout > 0:
            return False
        fut.cancel()
        if moving:
            sess._best_effort_stop()
        raise NAOqiTimeout(
            f"{self._name}.wait({task}): {method} not finished within {limit:.1f} s "
            f"({sess.url}); the walk was stopped"
        )

    def isRunning(self, *args: Any) -> bool:  # noqa: N802
        entry = self._posted.get(args[0]) if args else None
        return entry is not None and not entry[1].isFinished()

    def stop(self, *args: Any) -> None:
        """``stop(id)``: cancel a ``post`` call; a walk is also stopped (``stopMove``)."""
        entry = self._posted.get(args[0]) if args else None
        if entry is None:
            return
        entry[1].cancel()
        if self._name in ("ALMotion", "ALNavigation", "ALRobotPosture"):
            self._session._best_effort_stop()

    def __repr__(self) -> str:
        return f"<{self._name} at {self._session.url}>"


class _SimMemory(TcpService):
    """ALMemory of ``nao-teach serve``: the laser rows travel as one typed buffer.

    ``getData("Device/Laser/Value")`` returns exactly what the plain call returns (the same
    683 lists of four floats), fetched through ``NaoTeachSim.getLaserBuffer``: the buffer costs
    well under 1 ms where the plain call's libqi list costs some 9 ms.
    """

    def getData(self, *args: Any) -> Any:  # noqa: N802 (NAOqi's name)
        if len(args) == 1 and args[0] == LASER_KEY:
            buf = self._session.service("NaoTeachSim").getLaserBuffer()
            return np.frombuffer(bytes(buf), dtype="<f8").reshape(-1, 4).tolist()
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
    robot : "nao4", "nao5" or "nao6" (None: the simulator's, unknown on a real NAO)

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
        robot: str | None = None,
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
        self._posted: dict[int, tuple[str, Any]] = {}  # post ids -> (method, qi.Future)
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
        self.robot = None if robot is None else profile(robot).name
        if self._simulated:
            sim = self.service("NaoTeachSim")
            speed = float(sim.getSpeed())
            self._lockstep = speed <= 0
            self._speed = speed if speed > 0 else 1.0
            self._fast_laser = fast_laser
            served = str(sim.getRobot())
            if self.robot is not None and self.robot != served:
                self.close()
                raise NAOqiError(
                    f"connect({self.url!r}, robot={robot!r}): the simulator serves {served!r} "
                    f"(start it with `nao-teach serve --robot {robot}`)"
                )
            self.robot = served
        self._modules: dict[str, int] = {}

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
            hint = {
                "ALLaser": "; a NAO without the laser head has no ALLaser",
            }.get(name, "")
            raise NAOqiError(f"service({name!r}): not offered by {self.url} ({msg}){hint}")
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

    def register_module(self, name: str, obj: Any) -> None:
        """Offer ``obj`` as the service ``name`` (a client module the robot can call back, e.g.
        for ``ALMemory.subscribeToEvent``); :class:`ALModule` does this."""
        caller = ModuleCaller(obj)
        methods = {
            m: _forward_method(m, caller)
            for m in dir(obj)
            if not m.startswith("_") and callable(getattr(obj, m, None))
        }
        cls = type(f"Module_{name}", (), {"__qi_threading__": "multi", **methods})
        self._modules[name] = self._session.registerService(name, cls())

    def unregister_module(self, name: str) -> None:
        sid = self._modules.pop(name, None)
        if sid is not None:
            try:
                self._session.unregisterService(sid)
            except Exception:  # noqa: BLE001 - closing anyway
                pass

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


def ALProxy(name: str, ip: Any = None, port: int = DEFAULT_PORT) -> Any:  # noqa: N802
    """The old NAOqi ``ALProxy(name, ip, port)``: the service ``name`` of a robot or simulator.

    The paper's code (its Table 2) runs unchanged against ``nao-teach serve`` or a NAO::

        navigationProxy = ALProxy("ALNavigation", robotIP, PORT)
        navigationProxy.moveTo(x, y, theta)

    ``ip`` may also be an open session (``ALProxy("ALMotion", session)``) -- the way to reach an
    in-process ``sim://`` world, which every proxy must share -- or a session URL
    (``"tcp://host:port"``). Each string address opens its own connection. Without ``ip``
    (``ALProxy("ALMemory")``, as inside an :class:`ALModule`) the proxy goes through the
    current :class:`ALBroker`, as in NAOqi, else to ``127.0.0.1:9559``. The proxy has NAOqi's
    ``post`` calls: ``task = proxy.post.moveTo(1, 0, 0)``, ``proxy.wait(task, 0)``.
    """
    if ip is None:
        broker = ALBroker.current()
        if broker is not None:
            return broker.session.service(name)
        ip = "127.0.0.1"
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


class ALBroker:
    """The old NAOqi ``ALBroker(name, ip, port, parentIp, parentPort)`` for Python 3.

    Connects to the robot (``parentIp:parentPort``, or an open session given as
    ``parentIp``) so that :class:`ALModule` objects can be called back by it (events of
    ``ALMemory.subscribeToEvent``) and ``ALProxy(name)`` without an address reaches it. ``ip``
    and ``port`` (where NAOqi's broker listened, often ``"0.0.0.0", 0``) are accepted and not
    needed: libqi calls the modules back over the same connection. ``shutdown()`` unregisters
    the modules and closes the connection; the newest open broker is the current one.
    """

    _stack: list[ALBroker] = []
    _stack_lock = threading.Lock()

    def __init__(
        self,
        name: str,
        ip: str = "0.0.0.0",
        port: int = 0,
        pip: Any = "127.0.0.1",
        pport: int = DEFAULT_PORT,
    ) -> None:
        self.name = str(name)
        if hasattr(pip, "service") and callable(pip.service):
            self.session, self._owned = pip, False
        else:
            url = pip if str(pip).startswith("tcp://") else f"tcp://{pip}:{int(pport)}"
            self.session, self._owned = connect(url), True
        self.modules: dict[str, ALModule] = {}
        with ALBroker._stack_lock:
            ALBroker._stack.append(self)
        # a script that ends without shutdown() must not leave libqi threads calling back
        # into a dying interpreter
        atexit.register(self.shutdown)

    @classmethod
    def current(cls) -> ALBroker | None:
        """The newest broker not shut down (None without one)."""
        with cls._stack_lock:
            return cls._stack[-1] if cls._stack else None

    def register(self, module: ALModule) -> None:
        name = module.getName()
        if name in self.modules:
            raise NAOqiError(f"ALBroker {self.name!r}: a module named {name!r} is registered")
        self.modules[name] = module
        self.session.register_module(name, module)

    def shutdown(self) -> None:
        """Unregister the modules, close the connection (when this broker opened it); twice is
        harmless."""
        for name in list(self.modules):
            self.session.unregister_module(name)
        self.modules.clear()
        with ALBroker._stack_lock:
            if self in ALBroker._stack:
                ALBroker._stack.remove(self)
        if self._owned:
            self.session.close()
            self._owned = False

    def __enter__(self) -> ALBroker:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.shutdown()

    def __repr__(self) -> str:
        return f"<ALBroker {self.name} -> {self.session.url}>"


class ALModule:
    """The old NAOqi ``ALModule(name)`` base class for Python 3.

    A subclass made while an :class:`ALBroker` is open registers itself under ``name``; the
    robot can then call its methods, e.g. the callback of
    ``memory.subscribeToEvent("FaceDetected", "HumanGreeter", "onFaceDetected")``, with
    ``(eventName, value, subscriberIdentifier)`` -- or as many of them as the method takes.
    As in NAOqi, the module object must stay referenced (the examples keep it in a global).
    """

    def __init__(self, name: str) -> None:
        self._al_name = str(name)
        broker = ALBroker.current()
        if broker is None:
            raise NAOqiError(
                f"ALModule({name!r}): no ALBroker: create one first, e.g. "
                f"ALBroker('myBroker', '0.0.0.0', 0, robot_ip, 9559)"
            )
        self._al_broker = broker
        broker.register(self)

    def getName(self) -> str:  # noqa: N802 (NAOqi's name)
        return self._al_name

    def exit(self) -> None:
        """Unregister the module."""
        self._al_broker.session.unregister_module(self._al_name)
        self._al_broker.modules.pop(self._al_name, None)
