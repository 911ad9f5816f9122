"""The trusted side of the worker: a module object whose functions run in the sandbox.

``RemoteImpl(folder, scratch)`` starts (lazily) one sandboxed worker for a submission folder;
``impl.module("ex06_pi")`` is a :class:`RemoteModule`: ``ex.pi_step(0.5, 0.0)`` sends the call to
the worker and returns its result as plain data (arrays as arrays, tuples as tuples, ...). Objects
that are not plain data cross as handles: a test's spy function or a simulator session given to a
student's function stays here and is called back (public attributes only: no name starting with
``_``, no module, no class); a student's function returned stays there.

When the worker dies (a crash, ``os._exit``, a memory kill) or a call times out, the call raises
:class:`WorkerDied` naming what happened and, from the worker's fault handler, the line of the
student's file it was at; the next call starts a fresh worker.
"""

from __future__ import annotations

import inspect
import os
import re
import signal
import subprocess
import time
import types
from pathlib import Path
from typing import Any

import numpy as np

from nao_teach.course import wire
from nao_teach.course.loader import MODULE_PREFIX, ImplLoadError
from nao_teach.course.sandbox import Sandbox, SandboxLimits

__all__ = ["RemoteImpl", "RemoteModule", "WorkerDied", "LIBRARY_ANSWER"]

LIBRARY_ANSWER = "nao_teach.course.worker.LibraryAnswer"
METHOD_MARK = "__nao_teach_method__"  # a getattr answer: "a method of that object, call by name"


class WorkerDied(Exception):
    """The worker ended during a call (``status`` is ``"error"`` or ``"timeout"``)."""

    def __init__(self, message: str, status: str = "error", where: str = "") -> None:
        super().__init__(message)
        self.status = status
        self.student_where = where


class WorkerProxy:
    """An object that lives in the worker (a student's function, a student's object)."""

    __slots__ = ("_wire_ref", "_impl", "_gen", "_exercise", "__weakref__")

    def __init__(self, impl: RemoteImpl, ref: tuple[str, int], gen: int, exercise: str) -> None:
        object.__setattr__(self, "_wire_ref", ref)
        object.__setattr__(self, "_impl", impl)
        object.__setattr__(self, "_gen", gen)
        # the exercise whose module this object came from: the worker guards its calls with
        # that exercise's reference answers (decided here, never by the student's process)
        object.__setattr__(self, "_exercise", exercise)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return self._impl._request(
            {"op": "getattr", "target": {"$ref": list(self._wire_ref)}, "name": name}, self._gen
        )

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        return self._impl._call(self._wire_ref, self._gen, args, kwargs, self._exercise)

    def __repr__(self) -> str:
        return f"<object {self._wire_ref[1]} of the student's code>"


class RemoteModule(types.ModuleType):
    """A student's exercise module as the graded tests see it: attribute access and calls go
    to the worker. ``isinstance(ex, types.ModuleType)`` holds, so the verdict classifier knows
    that a missing attribute is a missing function."""

    def __init__(self, impl: RemoteImpl, name: str) -> None:
        super().__init__(f"{MODULE_PREFIX}{name}")
        self.__dict__["_nt_impl"] = impl
        self.__dict__["_nt_name"] = name
        self.__file__ = str(impl.folder / f"{name}.py")

    def __getattr__(self, attr: str) -> Any:
        if attr.startswith("__"):
            raise AttributeError(attr)
        impl: RemoteImpl = self.__dict__["_nt_impl"]
        ref, gen = impl._module_ref(self.__dict__["_nt_name"])
        key = (gen, attr)
        cached = impl._functions.get(key)
        if cached is not None:
            return cached
        try:
            impl._exercise = self.__dict__["_nt_name"]  # objects that come back belong to it
            got = impl._request({"op": "getattr", "target": {"$ref": list(ref)}, "name": attr}, gen)
            if isinstance(got, WorkerProxy):  # a function: the same one until the worker ends
                impl._functions[key] = got
            return got
        except AttributeError:
            err = AttributeError(f"module {self.__dict__['_nt_name']!r} has no attribute {attr!r}")
            err.name, err.obj = attr, self
            raise err from None


class RemoteImpl:
    """One submission folder graded through one sandboxed worker at a time.

    Parameters
    ----------
    folder : the implementation's folder (``solutions``, ``exercises`` or a student's copy)
    scratch : the grader's folder for the worker's log (and ``/tmp`` without bwrap)
    limits : :class:`nao_teach.course.sandbox.SandboxLimits`
    """

    def __init__(self, folder: Path, scratch: Path, limits: SandboxLimits | None = None) -> None:
        self.folder = Path(folder).resolve()
        self.scratch = Path(scratch)
        self.scratch.mkdir(parents=True, exist_ok=True)
        self.limits = limits or SandboxLimits()
        self.sandbox = Sandbox(self.folder, self.scratch, self.limits)
        self._proc: subprocess.Popen | None = None
        self._peer: wire.Peer | None = None
        self._gen = 0
        self._modules: dict[str, tuple[str, int]] = {}
        self._functions: dict[tuple[int, str], WorkerProxy] = {}
        self._proxies: dict[tuple[str, int], WorkerProxy] = {}
        self._log = self.scratch / "worker.log"
        self._exercise = ""  # the exercise of the objects being received (see WorkerProxy)
        self.started = 0  # workers started (one more after each death)

    # ----------------------------------------------------------------- the process

    def _start(self) -> None:
        self.close_worker()
        self._gen += 1
        self.started += 1
        self._modules, self._proxies = {}, {}
        if self.sandbox.cgroups == [] and self.started > 1:
            self.sandbox.cgroups = self.sandbox._make_cgroups()
        log = open(self._log, "ab")  # noqa: SIM115 (kept by the child)
        self._log_start = self._log.stat().st_size
        self._proc = subprocess.Popen(  # noqa: S603 (our interpreter, our arguments)
            self.sandbox.command(),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=log,
            cwd=self.sandbox.cwd(),
            env=self.sandbox.env(),
            preexec_fn=self.sandbox.preexec(),  # noqa: PLW1509 (rlimits and cgroup only)
            start_new_session=True,
        )
        log.close()
        codec = wire.Codec("t", self._make_proxy)
        self._peer = wire.Peer(codec, self._proc.stdout.fileno(), self._proc.stdin.fileno(),
                               self._serve)  # fmt: skip
        self._codec = codec

    def _make_proxy(self, owner: str, number: int) -> WorkerProxy:
        key = (owner, number)
        if key not in self._proxies:
            self._proxies[key] = WorkerProxy(self, key, self._gen, self._exercise)
        return self._proxies[key]

    def close_worker(self) -> None:
        """Stop the worker and every process it started."""
        p, self._proc, self._peer = self._proc, None, None
        if p is not None:
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    p.kill()
            p.wait()
            for f in (p.stdin, p.stdout):
                try:
                    f.close()
                except OSError:
                    pass
        self.sandbox.kill_all()

    def close(self) -> None:
        self.close_worker()
        self.sandbox.close()

    # ----------------------------------------------------------------- calls

    def module(self, name: str) -> RemoteModule:
        """The student's module ``name`` (imported in the worker now: errors are raised now)."""
        self._module_ref(name)
        return RemoteModule(self, name)

    def _module_ref(self, name: str) -> tuple[tuple[str, int], int]:
        if self._peer is None:
            self._start()
        if name not in self._modules:
            got = self._request({"op": "import", "name": name}, self._gen)
            if not isinstance(got, dict):
                raise ImplLoadError(f"{name}.py: the worker answered garbage")
            if "module" not in got:
                raise ImplLoadError(
                    str(got.get("load_error", "import failed")),
                    "not_attempted" if got.get("status") == "not_attempted" else "error",
                )
            self._modules[name] = got["module"]._wire_ref
        return self._modules[name], self._gen

    def _call(
        self, ref: tuple[str, int], gen: int, args: tuple, kwargs: dict, exercise: str = ""
    ) -> Any:
        c = self._codec if self._peer is not None else None
        if c is None or gen != self._gen:
            raise WorkerDied("not run: your code had crashed Python in an earlier call")
        msg = {"op": "call", "target": {"$ref": list(ref)}, "args": c.encode(list(args)),
               "kwargs": c.encode(dict(kwargs)), "exercise": exercise}  # fmt: skip
        outer, self._exercise = self._exercise, exercise or self._exercise
        try:
            return self._request(msg, gen)
        finally:
            self._exercise = outer

    def _request(self, msg: dict, gen: int) -> Any:
        if self._peer is None or gen != self._gen:
            raise WorkerDied("not run: your code had crashed Python in an earlier call")
        try:
            return self._peer.request(msg)
        except BaseException as exc:
            if hasattr(exc, "remote_info"):
                raise  # the student's code raised: the verdict classifier reads it
            if isinstance(exc, EOFError | OSError | wire.WireError):
                raise self._died(exc) from None
            # a test's timeout (pytest-timeout) or Ctrl-C: where was the student's code?
            where = self._where_now()
            self.close_worker()
            if not getattr(exc, "student_where", None) and where:
                try:
                    exc.student_where = where  # type: ignore[attr-defined]
                except AttributeError:
                    pass
            raise

    def _where_now(self) -> str:
        """Where the worker is now: its fault handler dumps its stack to the log on SIGUSR1."""
        p = self._proc
        if p is None or p.poll() is not None:
            return ""
        # Not to bwrap itself (SIGUSR1 would end it): to the Python processes below it.
        targets = [p.pid] if self.sandbox.kind != "bwrap" else _descendants(p.pid)
        for pid in targets:
            try:
                if self.sandbox.kind != "bwrap" or _comm(pid) != "bwrap":
                    os.kill(pid, signal.SIGUSR1)
            except (ProcessLookupError, PermissionError):
                pass
        deadline = time.monotonic() + 1.0
        text = ""
        while time.monotonic() < deadline:
            time.sleep(0.05)
            text = self.log_tail()
            if "most recent call first" in text[-20000:]:
                break
        return self.student_line(text)

    def _died(self, exc: BaseException) -> WorkerDied:
        p = self._proc
        rc = None
        if p is not None:
            try:
                rc = p.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                rc = None
        text = self.log_tail()
        where = self.student_line(text)
        self.close_worker()
        at = f", at {where}" if where else ""
        if isinstance(exc, wire.WireError):
            return WorkerDied(f"your code broke the grader's connection ({exc}){at}")
        if rc is not None and rc < 0:
            sig = -rc
            if sig == getattr(signal, "SIGXCPU", -1):
                return WorkerDied("timed out: used more than the CPU-time limit", "timeout", where)
            if sig == getattr(signal, "SIGXFSZ", -1):
                return WorkerDied(
                    f"printed or wrote far too much (more than {self.limits.output_mb} MB){at}"
                )
            names = {signal.SIGABRT: "abort", signal.SIGSEGV: "segmentation fault",
                     signal.SIGKILL: "killed, out of memory?"}  # fmt: skip
            try:
                name = names.get(sig, signal.Signals(sig).name)
            except ValueError:
                name = f"signal {sig}"
            return WorkerDied(f"your code crashed Python ({name}){at}", "error", where)
        if rc is not None and rc > 128 and self.sandbox.kind == "bwrap":
            # bwrap reports its child's death by a signal as 128 + the signal
            sig = rc - 128
            if sig == getattr(signal, "SIGXFSZ", -1):
                return WorkerDied(
                    f"printed or wrote far too much (more than {self.limits.output_mb} MB){at}"
                )
            if sig == getattr(signal, "SIGXCPU", -1):
                return WorkerDied("timed out: used more than the CPU-time limit", "timeout", where)
            try:
                name = {6: "abort", 11: "segmentation fault", 9: "killed, out of memory?"}.get(
                    sig, signal.Signals(sig).name
                )
            except ValueError:
                name = f"signal {sig}"
            return WorkerDied(f"your code crashed Python ({name}){at}", "error", where)
        return WorkerDied(
            f"your code ended the Python process (exit status {rc}, os._exit or similar){at}",
            "error",
            where,
        )

    def log_tail(self, nbytes: int = 65536) -> str:
        try:
            with open(self._log, "rb") as fh:
                fh.seek(0, os.SEEK_END)
                size = fh.tell()
                fh.seek(max(getattr(self, "_log_start", 0), size - nbytes))
                return fh.read().decode("utf-8", "replace")
        except OSError:
            return ""

    def student_line(self, text: str) -> str:
        """``"ex02_kmeans.py line 5"`` from the last fault-handler dump in ``text``."""
        i = max(text.rfind("Fatal Python error"), text.rfind("most recent call first"))
        if i < 0:
            return ""
        for m in re.finditer(r'File "([^"]+)", line (\d+)', text[i:]):
            try:
                if Path(m[1]).resolve().is_relative_to(self.folder):
                    return f"{Path(m[1]).name}, line {m[2]}"
            except (OSError, ValueError):
                continue
        return ""

    # ----------------------------------------------------------------- callbacks

    def _serve(self, op: str, msg: dict) -> Any:
        """A request of the worker on one of our objects: public attributes and calls only."""
        c = self._codec
        target = c.decode(msg.get("target"))
        if isinstance(target, type | types.ModuleType):
            raise PermissionError("the grader's classes and modules are not available")
        if op == "getattr":
            # Methods and plain values only: an attribute holding an object (a simulator's
            # backend, its world) is not the student's to reach through.
            value = getattr(target, _name(msg.get("name")))
            if inspect.ismethod(value) and value.__self__ is target:
                return {METHOD_MARK: msg.get("name")}  # the worker calls it by name from now on
            if not (_plain(value) or inspect.ismethod(value) or inspect.isfunction(value)):
                raise PermissionError(
                    f"{msg.get('name')!r}: only methods and plain values of the grader's objects"
                )
            return value
        args, kwargs = c.decode(msg.get("args", [])), c.decode(msg.get("kwargs", {}))
        if not isinstance(args, list) or not isinstance(kwargs, dict):
            raise TypeError("a call's arguments must be a list and a dict")
        if op == "call":
            if not callable(target):
                raise TypeError("not callable")
            return _public(target(*args, **kwargs))
        if op == "callmethod":
            name = str(msg.get("name"))
            if name not in ("__getitem__", "__len__"):
                name = _name(name)
            return _public(getattr(target, name)(*args, **kwargs))
        raise PermissionError(f"unknown request {op!r}")


def _descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo and len(out) < 256:
        p = todo.pop()
        try:
            kids = Path(f"/proc/{p}/task/{p}/children").read_text().split()
        except OSError:
            kids = []
        for k in kids:
            out.append(int(k))
            todo.append(int(k))
    return out


def _comm(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return ""


def _plain(v: Any, depth: int = 0) -> bool:
    if depth > 8:
        return False
    if v is None or isinstance(v, bool | int | float | str | complex | np.ndarray | np.generic):
        return True
    if isinstance(v, list | tuple | set | frozenset):
        return all(_plain(x, depth + 1) for x in v)
    if isinstance(v, dict):
        return all(_plain(k, depth + 1) and _plain(x, depth + 1) for k, x in v.items())
    return False


def _name(name: Any) -> str:
    if not isinstance(name, str) or not name.isidentifier() or name.startswith("_"):
        raise AttributeError(f"{name!r}: only public attributes of the grader's objects")
    return name


def _public(value: Any) -> Any:
    if isinstance(value, type | types.ModuleType) or type(value).__name__ == "frame":
        raise PermissionError("the grader's classes and modules are not available")
    return value
