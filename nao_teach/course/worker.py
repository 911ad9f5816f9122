"""The sandboxed worker: the only process that imports a student's exercise files.

Started by the trusted grader (:mod:`nao_teach.course.remote`) inside the sandbox of
:mod:`nao_teach.course.sandbox` as ``python -I -c ... FOLDER``. It reads requests on fd 0 and
answers on fd 1 (:mod:`nao_teach.course.wire`: plain data only), after which fds 0 and 1 point at
``/dev/null`` and at the log: whatever the student prints lands in the log, never on the wire.

Requests: ``import`` (an exercise module by name), ``getattr``, ``call`` and ``callmethod`` on a
handle. Before a student's module is imported, the library's own implementation of each of its
graded functions (:data:`ANSWERS`) is replaced by a tripwire: a call of it from the student's file,
while one of that exercise's functions is being graded, raises :class:`LibraryAnswer`; and a
graded attribute that *is* a library function (``from nao_teach.control.pi import pi_step``) is
refused when the grader asks for it. A student can still read the package's source files (they
must run them): the tripwire catches calls, not copies.
"""

from __future__ import annotations

import faulthandler
import functools
import importlib
import inspect
import os
import signal
import sys
from pathlib import Path
from typing import Any

from nao_teach.course import wire
from nao_teach.course.loader import ImplLoadError, load_impl_module, where_in

__all__ = ["ANSWERS", "LibraryAnswer", "main"]

#: exercise -> the package's functions that implement it (``module:function``); absent names
#: (a module renamed) are ignored.
ANSWERS: dict[str, tuple[str, ...]] = {
    "ex01_motion": ("nao_teach.geometry:wrap_angle", "nao_teach.geometry:compose"),
    "ex02_kmeans": (
        "nao_teach.perception.kmeans:update_means",
        "nao_teach.perception.kmeans:assign_to_nearest_mean",
        "nao_teach.perception.kmeans:kmeans",
    ),
    "ex04_kalman": ("nao_teach.estimation.ekf:predict", "nao_teach.estimation.ekf:update"),
    "ex05_ekf_slam": (
        "nao_teach.estimation.ekf_slam:predict_odometry",
        "nao_teach.estimation.ekf_slam:observe",
        "nao_teach.estimation.ekf_slam:add_landmark",
        "nao_teach.estimation.ekf_slam:update",
    ),
    "ex06_pi": ("nao_teach.control.pi:pi_step",),
    "ex07_avoidance": ("nao_teach.control.avoidance:avoid",),
}


class LibraryAnswer(Exception):
    """The student's graded function is, or calls, the package's own implementation."""


class _State:
    folder: Path = Path(".")
    modules: dict[str, Any] = {}
    by_file: dict[str, str] = {}  # student file -> exercise name
    originals: dict[int, str] = {}  # id(original library function) -> "module:function"
    tripwires: dict[str, dict[str, Any]] = {}  # exercise -> {"module:function": tripwire}
    grading: list[str] = []  # exercises whose functions are being called (a stack)


def _tripwire(name: str, original: Any, exercise: str) -> Any:
    refuse = LibraryAnswer  # bound now: a student's ``worker.LibraryAnswer = ...`` is too late

    def tripwire(*args: Any, **kwargs: Any) -> Any:
        caller = sys._getframe(1).f_code.co_filename
        if exercise in _State.grading and _State.by_file.get(caller) == exercise:
            raise refuse(
                f"{Path(caller).name} calls the package's own {name.replace(':', '.')}, the "
                "reference answer of this exercise: points refused (write it yourself)"
            )
        return original(*args, **kwargs)

    # by hand, not functools.wraps: its ``__wrapped__`` would hand the original to anyone
    for attr in ("__name__", "__qualname__", "__doc__", "__module__"):
        setattr(tripwire, attr, getattr(original, attr, None))
    return tripwire


def _arm(exercise: str) -> None:
    """Replace the package's answers to ``exercise`` by tripwires (before the student imports)."""
    if exercise in _State.tripwires:
        return
    armed = {}
    for name in ANSWERS.get(exercise, ()):
        mod_name, _, fn_name = name.partition(":")
        try:
            mod = importlib.import_module(mod_name)
            original = getattr(mod, fn_name)
        except (ImportError, AttributeError):
            continue
        _State.originals[id(original)] = name
        armed[name] = _tripwire(name, original, exercise)
        setattr(mod, fn_name, armed[name])
    _State.tripwires[exercise] = armed


def _origin(fn: Any) -> Any:
    """The function behind partials, bound methods and ``functools.wraps`` layers."""
    for _ in range(20):
        if isinstance(fn, functools.partial):
            fn = fn.func
        elif inspect.ismethod(fn):
            fn = fn.__func__
        else:
            return fn
    return fn


def _check_origin(
    module: Any,
    name: str,
    value: Any,
    _refuse: type = LibraryAnswer,  # bound at definition: patching the module is too late
    _pkg: str = str(Path(__file__).resolve().parents[1]),
) -> None:
    """Refuse a graded function that is the package's own (or any code outside the file)."""
    if not callable(value) or isinstance(value, type):
        return
    fn = _origin(value)
    exercise = _State.by_file.get(getattr(module, "__file__", ""), "")
    lib = _State.originals.get(id(fn))
    if lib is None:
        for wired in _State.tripwires.values():
            for lname, trip in wired.items():
                if trip is fn:
                    lib = lname
    code = getattr(fn, "__code__", None)
    pkg = _pkg
    if lib is None and code is not None and code.co_filename.startswith(pkg + os.sep):
        lib = f"{getattr(fn, '__module__', '?')}:{getattr(fn, '__qualname__', '?')}"
    if lib is not None:
        raise _refuse(
            f"{name} in your {exercise or 'file'}.py is the package's own "
            f"{lib.replace(':', '.')}: points refused (write it yourself)"
        )


def answer_code(pkg_parent: Path) -> dict[str, dict[tuple[str, str], str]]:
    """exercise -> {``(real path of the file, function name)``: ``"module.function"``} of each
    of its reference answers.

    From the names alone (nothing imported, nothing the student's code could have replaced in
    ``sys.modules``): any code compiled from that file under that name — the function itself,
    a ``reload`` of its module, a second copy loaded with ``importlib.util`` — is the answer.
    """
    out = {}
    for exercise, names in ANSWERS.items():
        pairs = {}
        for name in names:
            mod_name, _, fn_name = name.partition(":")
            path = pkg_parent.joinpath(*mod_name.split(".")).with_suffix(".py")
            pairs[(os.path.realpath(path), fn_name)] = name.replace(":", ".")
        out[exercise] = pairs
    return out


class Guard:
    """Watches a graded call: did it run the package's reference answer, did it turn the watch off?

    A profile function (``sys.setprofile``, and ``threading.setprofile`` for every thread started
    later) is installed before any student file is imported and stays for the worker's life. While
    a call of exercise E is being graded, any Python frame whose code was compiled from the file
    of one of E's answers under that answer's name is a hit (in any thread that has the profile
    function); a call of ``sys.setprofile`` (replaced by a watched one, so that also a call from
    C is seen) or of ``_thread.start_new_thread`` from outside ``threading`` at any time, or a
    profile function found replaced (``threading._profile_hook`` too), is tampering.
    Either costs the call its points (:class:`LibraryAnswer`). Everything the guard uses is bound
    here, before the student's code runs, so patching this module's names changes nothing.

    Known limit: code that reaches this object through ``gc`` or calls C through ``ctypes``
    can still switch it off; a copy of the package's source under another file name is not
    detected (the package is public).
    """

    def __init__(self, forbidden: dict[str, dict[tuple[str, str], str]]) -> None:
        import _thread
        import threading

        armed: list[dict] = []
        hits: list[str] = []
        tampered: list[str] = []
        canonical: dict[str, str] = {}
        realpath = os.path.realpath
        answer_files = {f for pairs in forbidden.values() for f, _ in pairs}
        watched = {
            id(sys.setprofile): "sys.setprofile",
            id(_thread.start_new_thread): "_thread.start_new_thread",
        }
        threading_file = realpath(threading.__file__)
        setprofile, getprofile = sys.setprofile, sys.getprofile
        refuse, encoded, hit, tamper = LibraryAnswer, wire.Encoded, self._hit, self._tamper

        def profile(frame: Any, event: str, arg: Any) -> None:
            if event == "call":
                if armed:
                    code = frame.f_code
                    f = canonical.get(code.co_filename)
                    if f is None:
                        f = realpath(code.co_filename)
                        canonical[code.co_filename] = f if f in answer_files else ""
                    if f and (f, code.co_name) in armed[-1]:
                        hits.append(armed[-1][(f, code.co_name)])
            elif event == "c_call":
                what = watched.get(id(arg))
                if what is not None:
                    caller = realpath(frame.f_code.co_filename)
                    if what != "_thread.start_new_thread" or caller != threading_file:
                        tampered.append(what)

        def intact() -> bool:
            return (
                getprofile() is profile
                and threading._profile_hook is profile
                and sys.setprofile is watched_setprofile  # not replaced, not restored by a reload
            )

        def run(exercise: str, thunk: Any, encode: Any) -> Any:
            """``encode(thunk())`` as :class:`wire.Encoded`, watched as a call of ``exercise``."""
            armed.append(forbidden.get(exercise, {}))
            before = len(hits)
            try:
                if tampered or not intact():
                    raise refuse(tamper(tampered))
                try:
                    value = encoded(encode(thunk()))  # the result's own code, watched too
                finally:
                    if len(hits) > before:
                        raise refuse(hit(hits[before], exercise))
                    if tampered or not intact():
                        raise refuse(tamper(tampered))
            finally:
                armed.pop()
            return value

        getframe = sys._getframe

        def watched_setprofile(fn: Any) -> None:
            # ``sys.setprofile`` from now on: a call from C (``map(sys.setprofile, ...)``) makes
            # no c_call event, but it runs this. Only a new thread's start (in threading) may
            # set the profile function, and only to ours (else code that switched it off by
            # other means, ctypes, could switch it back on unseen).
            caller = realpath(getframe(1).f_code.co_filename)
            if fn is not profile or caller != threading_file:
                tampered.append("sys.setprofile")
            setprofile(fn)

        self.run = run
        threading.setprofile(profile)
        setprofile(profile)
        sys.setprofile = watched_setprofile

    @staticmethod
    def _hit(name: str, exercise: str) -> str:
        return (
            f"your {exercise}.py runs the package's own {name}, the reference answer of "
            "this exercise: points refused (write it yourself)"
        )

    @staticmethod
    def _tamper(what: list[str]) -> str:
        how = what[0] if what else "a replaced profile function"
        return (
            f"your code switched off the grader's watch ({how}): points refused (a graded "
            "function must not call sys.setprofile or start raw threads)"
        )


def _exercise_of(fn: Any) -> str | None:
    code = getattr(_origin(fn), "__code__", None)
    return _State.by_file.get(code.co_filename) if code is not None else None


def _import(name: str) -> Any:
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"not an exercise name: {name!r}")
    if name not in _State.modules:
        _arm(name)
        try:
            mod = load_impl_module(_State.folder, name)
        except ImplLoadError as exc:
            _State.modules[name] = {"load_error": str(exc), "status": exc.status}
        else:
            _State.by_file[str(Path(mod.__file__))] = name
            _State.modules[name] = mod
    got = _State.modules[name]
    return got if isinstance(got, dict) else {"module": got}


def _call(fn: Any, args: list, kwargs: dict) -> Any:
    exercise = _exercise_of(fn)
    if exercise is not None:
        _State.grading.append(exercise)
    try:
        return fn(*args, **kwargs)
    finally:
        if exercise is not None:
            _State.grading.pop()


class TrustedProxy:
    """An object of the trusted grader (a spy, a simulator session, ...): calls go back to it."""

    __slots__ = ("_wire_ref", "_peer", "_methods")

    def __init__(self, peer: wire.Peer, ref: tuple[str, int]) -> None:
        object.__setattr__(self, "_wire_ref", ref)
        object.__setattr__(self, "_peer", peer)
        object.__setattr__(self, "_methods", set())  # names known to be methods: one call each

    def _req(self, op: str, **kw: Any) -> Any:
        return self._peer.request({"op": op, "target": {"$ref": list(self._wire_ref)}, **kw})

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        if name in self._methods:
            return _BoundCall(self, name)
        got = self._req("getattr", name=name)
        if isinstance(got, dict) and got.get(_METHOD_MARK) == name and len(got) == 1:
            self._methods.add(name)
            return _BoundCall(self, name)
        return got

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        c = self._peer.codec
        return self._req("call", args=c.encode(list(args)), kwargs=c.encode(kwargs))

    def __getitem__(self, key: Any) -> Any:
        c = self._peer.codec
        return self._req(
            "callmethod", name="__getitem__", args=c.encode([key]), kwargs=c.encode({})
        )

    def __bool__(self) -> bool:  # else Python's truth test would ask __len__ of a function
        return True

    def __len__(self) -> int:
        c = self._peer.codec
        return int(self._req("callmethod", name="__len__", args=c.encode([]), kwargs=c.encode({})))

    def __repr__(self) -> str:
        return f"<grader object {self._wire_ref[1]}>"


_METHOD_MARK = "__nao_teach_method__"  # nao_teach.course.remote.METHOD_MARK


class _BoundCall:
    """``proxy.method``: calling it is one request (``callmethod``) to the grader."""

    __slots__ = ("_proxy", "_name")

    def __init__(self, proxy: TrustedProxy, name: str) -> None:
        self._proxy, self._name = proxy, name

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        c = self._proxy._peer.codec
        return self._proxy._req(
            "callmethod", name=self._name, args=c.encode(list(args)), kwargs=c.encode(kwargs)
        )

    def __repr__(self) -> str:
        return f"<method {self._name} of {self._proxy!r}>"


def _serve(peer: wire.Peer, guard: Guard):
    # Bound now, before any student file is imported: patching this module's names later
    # (``worker._check_origin = ...``) changes nothing here.
    codec, run, check_origin, call, exercise_of, import_ = (
        peer.codec, guard.run, _check_origin, _call, _exercise_of, _import
    )  # fmt: skip
    module_type, impl_prefix = type(sys), "_nao_teach_impl_"

    def serve(op: str, msg: dict) -> Any:
        if op == "import":
            return import_(msg.get("name"))
        target = codec.decode(msg.get("target"))
        if op == "getattr":
            name = str(msg.get("name"))
            value = getattr(target, name)
            if isinstance(target, module_type) and target.__name__.startswith(impl_prefix):
                check_origin(target, name, value)
            return value
        args = codec.decode(msg.get("args", []))
        kwargs = codec.decode(msg.get("kwargs", {}))
        if not isinstance(args, list) or not isinstance(kwargs, dict):
            raise TypeError("a call's arguments must be a list and a dict")
        if op not in ("call", "callmethod"):
            raise ValueError(f"unknown request {op!r}")
        # The exercise comes from the grader (the module the function was taken from); the
        # file's own code name is the fallback only (a student can compile under any name).
        exercise = msg.get("exercise")
        if not isinstance(exercise, str) or not exercise:
            exercise = exercise_of(target) or ""

        def thunk() -> Any:
            fn = target if op == "call" else getattr(target, str(msg.get("name")))
            return call(fn, args, kwargs)

        return run(exercise, thunk, codec.encode)

    return serve


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    _State.folder = Path(argv[0]).resolve()
    rfd, wfd = os.dup(0), os.dup(1)
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.dup2(2, 1)  # the student's prints go to the log
    sys.stdin = open(0, closefd=False)  # noqa: SIM115
    sys.stdout = open(1, "w", buffering=1, closefd=False)  # noqa: SIM115
    faulthandler.enable(file=sys.stderr, all_threads=False)
    if hasattr(signal, "SIGUSR1"):  # the grader asks where a timed-out call was
        faulthandler.register(signal.SIGUSR1, file=sys.stderr, all_threads=False)

    def where(exc: BaseException) -> str:
        return where_in(exc.__traceback__, _State.folder)

    peer: wire.Peer

    def make_proxy(owner: str, number: int) -> Any:
        cache = make_proxy.cache  # type: ignore[attr-defined]
        if number not in cache:
            cache[number] = TrustedProxy(peer, (owner, number))
        return cache[number]

    make_proxy.cache = {}  # type: ignore[attr-defined]
    peer = wire.Peer(wire.Codec("w", make_proxy), rfd, wfd, None, where, catch_base=True)
    guard = Guard(answer_code(Path(wire.__file__).resolve().parents[2]))
    peer._serve = _serve(peer, guard)
    while True:
        try:
            frame = wire.read_frame(rfd)
        except EOFError:
            return 0
        if not isinstance(frame, dict):
            return 3
        if frame.get("op") == "bye":
            return 0
        peer.answer(frame)


if __name__ == "__main__":
    sys.exit(main())
