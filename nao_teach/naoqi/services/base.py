"""What every simulated NAOqi module shares: its name, its backend, the ALModule base methods
(``ping``, ``version``, ``getMethodList`` ...), the ``post`` asynchronous calls, and the extractor
calls (``subscribe``/``unsubscribe``).

The base methods are those the 1.14 and 2.x documentation list for every module ("ALModule
API": doc.aldebaran.com/2-8/ref/python-api.html, 1-14/naoqi/core/almodule-api.html).
"""

from __future__ import annotations

import inspect
import itertools
import threading
from typing import Any

from .backend import SimBackend
from .errors import NAOqiError, NoSuchMethod, parse_args

__all__ = ["Service", "Extractor"]


class Service:
    """Base of the simulated modules: ``NAME`` and the :class:`SimBackend` they talk to."""

    NAME = "?"

    def __init__(self, backend: SimBackend) -> None:
        self._b = backend
        self._tasks: dict[int, threading.Thread] = {}
        self._task_lock = threading.Lock()

    def _call(self, method: str) -> str:
        return f"{self.NAME}.{method}"

    def __repr__(self) -> str:
        return f"<{self.NAME} (simulated)>"

    # -- the ALModule base methods -----------------------------------------------------------

    def ping(self, *args: Any) -> bool:
        """True: the module answers."""
        parse_args(self._call("ping"), args, [])
        return True

    def version(self, *args: Any) -> str:
        """The NAOqi version of the robot profile."""
        parse_args(self._call("version"), args, [])
        return self._b.profile.naoqi

    def getBrokerName(self, *args: Any) -> str:  # noqa: N802
        parse_args(self._call("getBrokerName"), args, [])
        return "NAOqi"

    def getMethodList(self, *args: Any) -> list[str]:  # noqa: N802
        """The names of the module's methods."""
        parse_args(self._call("getMethodList"), args, [])
        return method_names(self)

    def getMethodHelp(self, *args: Any) -> list:  # noqa: N802
        """``getMethodHelp(name)`` -> ``[name, description]``."""
        call = self._call("getMethodHelp")
        (name,) = parse_args(call, args, [("methodName", "str")])
        if name not in method_names(self):
            raise NAOqiError(f"{call}: {self.NAME} has no method {name!r}")
        return [name, inspect.getdoc(getattr(self, name)) or ""]

    def getUsage(self, *args: Any) -> str:  # noqa: N802
        """``getUsage(name)``: the method's description."""
        return self.getMethodHelp(*args)[1]

    def getModuleHelp(self, *args: Any) -> list:  # noqa: N802
        parse_args(self._call("getModuleHelp"), args, [])
        return [self.NAME, inspect.getdoc(type(self)) or ""]

    def isRunning(self, *args: Any) -> bool:  # noqa: N802
        """``isRunning(id)``: a ``post`` call with this id is still running."""
        (task,) = parse_args(self._call("isRunning"), args, [("id", "int")])
        with self._task_lock:
            t = self._tasks.get(task)
        return t is not None and t.is_alive()

    def wait(self, *args: Any) -> bool:
        """``wait(id, timeout_ms)``: wait for a ``post`` call (0 = no limit); True when done."""
        call = self._call("wait")
        task, timeout = parse_args(call, args, [("id", "int"), ("timeoutPeriod", "int")])
        with self._task_lock:
            t = self._tasks.get(task)
        if t is None:
            return True
        t.join(None if timeout <= 0 else timeout / 1000.0)
        return not t.is_alive()

    def stop(self, *args: Any) -> None:
        """``stop(id)``: ask a ``post`` call to stop (a walk is stopped; others run to the end)."""
        (task,) = parse_args(self._call("stop"), args, [("id", "int")])
        with self._task_lock:
            running = task in self._tasks
        if running:
            with self._b.lock:
                self._b.nao.stop()

    def exit(self, *args: Any) -> None:
        """A simulated module cannot be exited (it is part of the simulated robot)."""
        parse_args(self._call("exit"), args, [])

    @property
    def post(self) -> PostCalls:
        """``proxy.post.method(*args) -> id``: the call runs in a thread of its own (NAOqi's
        asynchronous call); ``wait(id, 0)``, ``isRunning(id)``, ``stop(id)`` follow it."""
        return PostCalls(self)

    def start_task(self, method: str, args: tuple) -> int:
        """Run ``method(*args)`` in a thread; its id (for :meth:`wait` ...)."""
        fn = getattr(self, method)
        task = next(_TASK_IDS)
        t = threading.Thread(target=_quiet(fn, self._call(method)), args=args, daemon=True)
        with self._task_lock:
            self._tasks[task] = t
        t.start()
        return task


_TASK_IDS = itertools.count(1)


def _quiet(fn: Any, call: str) -> Any:
    def run(*args: Any) -> None:
        import sys  # noqa: PLC0415

        try:
            fn(*args)
        except Exception as exc:  # noqa: BLE001 - a posted call reports, as NAOqi logs it
            print(f"{call} (post): {exc}", file=sys.stderr)

    return run


def method_names(svc: Any) -> list[str]:
    """The public callable methods of a service (what NAOqi lists and the server serves)."""
    local = getattr(type(svc), "IN_PROCESS_ONLY", frozenset())
    out = []
    for name in dir(type(svc)):
        if name.startswith("_") or name in local or name.isupper() or name in _NOT_SERVED:
            continue
        if callable(getattr(type(svc), name, None)):
            out.append(name)
    return out


#: helpers of the simulator that are no NAOqi methods
_NOT_SERVED = frozenset({"start_task", "post"})


class PostCalls:
    """``service.post``: ``service.post.method(*args)`` starts the call and returns its id."""

    def __init__(self, svc: Service) -> None:
        self._svc = svc

    def __getattr__(self, method: str) -> Any:
        if method.startswith("_") or method not in method_names(self._svc):
            raise NoSuchMethod(f"{self._svc.NAME}.post.{method}: no such method")
        return lambda *args: self._svc.start_task(method, args)


class Extractor(Service):
    """A NAOqi extractor module: the ALExtractor API (doc.aldebaran.com/2-8/naoqi/core/
    alextractor-api.html; 1-14 the same): ``subscribe(name[, period, precision])``,
    ``unsubscribe(name)``, ``updatePeriod``/``updatePrecision``, ``getCurrentPeriod``/
    ``getCurrentPrecision`` (the fastest period and finest precision asked by any subscriber),
    ``getMyPeriod``/``getMyPrecision``, ``getSubscribersInfo``, ``getOutputNames`` and
    ``getEventList`` (the ALMemory keys and events it writes: ``OUTPUTS``, ``EVENTS``).

    Subclasses say which backend set holds their subscribers (:meth:`_subs`) and which device
    to refresh on a new subscription (``DEVICE``). The simulator refreshes each device at its
    own rate whatever the period: a subscription without a period gets that rate, in ms.
    """

    DEVICE = ""
    OUTPUTS: tuple[str, ...] = ()
    EVENTS: tuple[str, ...] = ()

    def _subs(self) -> set[str]:
        raise NotImplementedError

    def _subscriber_table(self) -> dict[str, list]:
        """subscriber -> [period ms, precision], kept beside the backend's subscriber set."""
        params = getattr(self, "_subscriber_params", None)
        if params is None:
            params = self._subscriber_params = {}
        return {n: params.get(n, [self._device_period(), 1.0]) for n in sorted(self._subs())}

    def _device_period(self) -> int:
        """The device's refresh period [ms]."""
        return int(round(1000.0 * getattr(self._b.rates, self.DEVICE, 0.1)))

    def subscribe(self, *args: Any) -> None:
        """``subscribe(name)`` or ``subscribe(name, period, precision)``: the period in ms
        (> 0) and the precision in [0, 1] (ALExtractor's API); the simulator refreshes at the
        device's own rate whatever the period."""
        call = self._call("subscribe")
        name, *rest = parse_args(
            call,
            args,
            [("name", "str")],
            [("name", "str"), ("period", "int"), ("precision", "float")],
        )
        self._check_period(call, *rest)
        with self._b.lock:
            self._subs().add(name)
            self._b.invalidate(self.DEVICE)
            self._subscriber_table()  # makes the table
            self._subscriber_params[name] = rest or [self._device_period(), 1.0]

    def _check_period(self, call: str, period: int | None = None, precision: float = 1.0) -> None:
        if period is not None and period <= 0:
            raise NAOqiError(f"{call}: argument 'period' must be > 0 ms, got {period}")
        if not 0.0 <= precision <= 1.0:
            raise NAOqiError(f"{call}: argument 'precision' must be in [0, 1], got {precision}")

    def unsubscribe(self, *args: Any) -> None:
        (name,) = parse_args(self._call("unsubscribe"), args, [("name", "str")])
        with self._b.lock:
            self._known(self._call("unsubscribe"), name)
            self._subs().discard(name)

    def _known(self, call: str, name: str) -> list:
        params = self._subscriber_table()
        if name not in params:
            raise NAOqiError(f"{call}: {name!r} is not subscribed")
        return params[name]

    def updatePeriod(self, *args: Any) -> None:  # noqa: N802 (NAOqi's names)
        """``updatePeriod(name, period)`` [ms] of a subscriber."""
        call = self._call("updatePeriod")
        name, period = parse_args(call, args, [("name", "str"), ("period", "int")])
        self._check_period(call, period)
        with self._b.lock:
            self._subscriber_params[name] = [period, self._known(call, name)[1]]

    def updatePrecision(self, *args: Any) -> None:  # noqa: N802
        """``updatePrecision(name, precision)`` in [0, 1] of a subscriber."""
        call = self._call("updatePrecision")
        name, precision = parse_args(call, args, [("name", "str"), ("precision", "float")])
        self._check_period(call, None, precision)
        with self._b.lock:
            self._subscriber_params[name] = [self._known(call, name)[0], precision]

    def getMyPeriod(self, *args: Any) -> int:  # noqa: N802
        call = self._call("getMyPeriod")
        (name,) = parse_args(call, args, [("name", "str")])
        with self._b.lock:
            return int(self._known(call, name)[0])

    def getMyPrecision(self, *args: Any) -> float:  # noqa: N802
        call = self._call("getMyPrecision")
        (name,) = parse_args(call, args, [("name", "str")])
        with self._b.lock:
            return float(self._known(call, name)[1])

    def getCurrentPeriod(self, *args: Any) -> int:  # noqa: N802
        """The fastest period asked [ms] (the device's own while nobody is subscribed)."""
        parse_args(self._call("getCurrentPeriod"), args, [])
        with self._b.lock:
            return min([p for p, _ in self._subscriber_table().values()] or [self._device_period()])

    def getCurrentPrecision(self, *args: Any) -> float:  # noqa: N802
        """The finest precision asked (1.0 while nobody is subscribed)."""
        parse_args(self._call("getCurrentPrecision"), args, [])
        with self._b.lock:
            return float(max([q for _, q in self._subscriber_table().values()] or [1.0]))

    def getSubscribersInfo(self, *args: Any) -> list:  # noqa: N802
        """``[[name, period ms, precision], ...]``."""
        parse_args(self._call("getSubscribersInfo"), args, [])
        with self._b.lock:
            return [[n, int(p), float(q)] for n, (p, q) in self._subscriber_table().items()]

    def getOutputNames(self, *args: Any) -> list[str]:  # noqa: N802
        """The ALMemory keys the extractor writes."""
        parse_args(self._call("getOutputNames"), args, [])
        return list(self.OUTPUTS)

    def getEventList(self, *args: Any) -> list[str]:  # noqa: N802
        """The ALMemory events the extractor raises."""
        parse_args(self._call("getEventList"), args, [])
        return list(self.EVENTS)

    def getMemoryKeyList(self, *args: Any) -> list[str]:  # noqa: N802
        """Outputs and events together."""
        parse_args(self._call("getMemoryKeyList"), args, [])
        return [*self.OUTPUTS, *self.EVENTS]
