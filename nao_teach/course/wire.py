"""The wire between the trusted grader and the sandboxed worker: plain data only.

Every message is one frame: an 8-byte big-endian length, then that many bytes of UTF-8 JSON.
Values cross by value when they are plain data and by *handle* otherwise:

=====================================  ===========================================================
Python value                           on the wire
=====================================  ===========================================================
None, bool, int, float (NaN, inf), str  JSON itself (NaN/inf as Python's ``json`` writes them)
bytes, bytearray, memoryview           ``{"$bytes": base64}`` (a buffer crosses by value: the laser
                                       table's typed buffer, an image)
tuple, list, set, frozenset            ``{"$tuple": [...]}``, a JSON list, ``{"$set": [...]}``, ...
dict (any plain keys)                  ``{"$dict": [[key, value], ...]}``
numpy array, numpy scalar              ``{"$nd": [dtype, shape, base64 bytes]}`` of a plain
                                       dtype (numbers, strings: an object or structured dtype is
                                       refused, so nothing is ever unpickled), ``{"$npscalar"}``
a nao_teach dataclass (MissionSteps)   ``{"$dc": "module:Class", "fields": {...}}``
a nao_teach function                   ``{"$lib": "module:qualname"}`` (the receiver imports its
                                       own copy: identity is kept, ``steps.update == default``)
anything else (a student's function,   ``{"$ref": [owner, number]}``: a handle into the sender's
a simulator session, a Generator)      table; the receiver calls back through it
=====================================  ===========================================================

Nothing here ever unpickles, ``eval``\\ s or imports a name outside ``nao_teach``: a worker that
writes garbage costs the call it answered, never the grader.
"""

from __future__ import annotations

import base64
import dataclasses
import importlib
import json
import math
import os
import struct
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["WireError", "Codec", "Encoded", "read_frame", "write_frame", "MAX_FRAME"]

MAX_FRAME = 256 * 1024 * 1024  # a frame larger than this is garbage, not data [bytes]
MAX_DEPTH = 64  # nesting deeper than this is refused (no recursion bomb)
_HEADER = struct.Struct(">Q")
_PACKAGE = "nao_teach"


class WireError(Exception):
    """A frame or value that is not the plain data of the protocol (the message says why)."""


def write_frame(fd: int, obj: Any) -> None:
    """Write ``obj`` (already encoded: JSON-ready) as one frame to file descriptor ``fd``."""
    data = json.dumps(obj, separators=(",", ":")).encode("utf-8")
    if len(data) > MAX_FRAME:
        raise WireError(f"a value of {len(data) / 1e6:.0f} MB is too large to send")
    buf = memoryview(_HEADER.pack(len(data)) + data)
    while buf:
        n = os.write(fd, buf)
        buf = buf[n:]


def _read_exact(fd: int, n: int) -> bytes:
    chunks, left = [], n
    while left:
        b = os.read(fd, min(left, 1 << 20))
        if not b:
            raise EOFError("the other side closed the connection")
        chunks.append(b)
        left -= len(b)
    return b"".join(chunks)


def read_frame(fd: int) -> Any:
    """Read one frame from ``fd`` and parse its JSON (``EOFError`` when the peer is gone)."""
    (n,) = _HEADER.unpack(_read_exact(fd, _HEADER.size))
    if n > MAX_FRAME:
        raise WireError(f"a frame of {n} bytes announced (more than {MAX_FRAME})")
    try:
        return json.loads(_read_exact(fd, n).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise WireError(f"a frame that is not JSON: {exc}") from None


def _is_package_file(path: str | None) -> bool:
    if not path:
        return False
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # .../nao_teach
    return os.path.abspath(path).startswith(pkg + os.sep)


def library_name(obj: Any) -> str | None:
    """``"module:qualname"`` when ``obj`` is a function of the nao_teach package itself."""
    code = getattr(obj, "__code__", None)
    mod = getattr(obj, "__module__", None) or ""
    qual = getattr(obj, "__qualname__", "") or ""
    if code is None or not (mod == _PACKAGE or mod.startswith(_PACKAGE + ".")):
        return None
    if "<" in qual or not _is_package_file(code.co_filename):
        return None
    try:
        if resolve_library(f"{mod}:{qual}") is not obj:
            return None
    except WireError:
        return None
    return f"{mod}:{qual}"


def resolve_library(name: str, want_class: bool = False) -> Any:
    """The nao_teach function (or dataclass) named ``"module:qualname"``; refuses anything else."""
    mod, _, qual = str(name).partition(":")
    if not (mod == _PACKAGE or mod.startswith(_PACKAGE + ".")) or not qual:
        raise WireError(f"{name!r} is not a name inside {_PACKAGE}")
    parts = qual.split(".")
    if any(not p.isidentifier() or p.startswith("__") for p in parts):
        raise WireError(f"{name!r}: not a plain qualified name")
    try:
        obj: Any = importlib.import_module(mod)
        for p in parts:
            obj = getattr(obj, p)
    except (ImportError, AttributeError) as exc:
        raise WireError(f"{name!r} cannot be resolved: {exc}") from None
    ok = dataclasses.is_dataclass(obj) and isinstance(obj, type) if want_class else callable(obj)
    if not ok or (not want_class and getattr(obj, "__code__", None) is None):
        raise WireError(f"{name!r} is not a {'dataclass' if want_class else 'function'}")
    return obj


_PLAIN_KINDS = frozenset("biufcSUmM")  # numbers, strings, times: memory, never code


def _nd(a: np.ndarray) -> list:
    """``[dtype, shape, base64 of the C-ordered bytes]`` of an array of plain numbers."""
    a = a if a.flags.c_contiguous else a.copy(order="C")  # (ascontiguousarray makes 0-d 1-d)
    return [a.dtype.str, list(a.shape), base64.b64encode(a.tobytes()).decode("ascii")]


def _nd_load(body: Any) -> np.ndarray:
    """The array :func:`_nd` described; refuses object (pickled) and structured dtypes."""
    try:
        dtype, shape, data = body
        dt = np.dtype(str(dtype))
        shape = tuple(int(n) for n in shape)
        if dt.kind not in _PLAIN_KINDS or dt.fields is not None or any(n < 0 for n in shape):
            raise ValueError(f"dtype {dt} is not plain data")
        raw = base64.b64decode(str(data).encode("ascii"), validate=True)
        return np.frombuffer(raw, dtype=dt).reshape(shape).copy()
    except (ValueError, TypeError) as exc:
        raise WireError(f"an array that is not plain data: {exc}") from None


class Encoded:
    """A value already encoded (JSON-ready): :meth:`Codec.encode` sends ``data`` as it is.

    The worker encodes a student's result while its guard still watches (an object whose
    ``tobytes``, ``__iter__`` or ``__float__`` runs code would else run it unwatched).
    """

    __slots__ = ("data",)

    def __init__(self, data: Any) -> None:
        self.data = data


class Codec:
    """Encodes values for one side of the wire and decodes what the other side sent.

    Parameters
    ----------
    side : ``"t"`` (the trusted grader) or ``"w"`` (the worker): the owner tag of its handles
    make_proxy : ``make_proxy(owner, number) -> object`` for a handle the *other* side owns
    """

    def __init__(self, side: str, make_proxy: Callable[[str, int], Any]) -> None:
        self.side = side
        self._make_proxy = make_proxy
        self._objects: dict[int, Any] = {}  # handle number -> object (kept alive)
        self._numbers: dict[int, int] = {}  # id(object) -> handle number
        self._rng_out: dict[str, np.random.Generator] = {}  # token -> a Generator we sent
        self.rng_in: dict[str, np.random.Generator] = {}  # token -> a Generator we were sent

    # ------------------------------------------------------------------ handles

    def handle(self, obj: Any) -> dict:
        """A handle to ``obj`` in this side's table (the same object keeps its number)."""
        n = self._numbers.get(id(obj))
        if n is None or self._objects.get(n) is not obj:
            n = len(self._objects) + 1
            self._objects[n] = obj
            self._numbers[id(obj)] = n
        return {"$ref": [self.side, n]}

    def local(self, number: int) -> Any:
        """The object behind this side's handle ``number``."""
        if not isinstance(number, int) or number not in self._objects:
            raise WireError(f"unknown handle {number!r}")
        return self._objects[number]

    def rng_states(self) -> dict:
        """The states of the Generators received so far (sent back with each answer)."""
        return {t: self.encode(g.bit_generator.state) for t, g in self.rng_in.items()}

    def sync_rngs(self, states: Any) -> None:
        """Advance the Generators we sent to the states the other side reports."""
        if not isinstance(states, dict):
            return
        for token, state in states.items():
            gen = self._rng_out.get(token)
            if gen is not None:
                try:
                    gen.bit_generator.state = self.decode(state)
                except (TypeError, ValueError, KeyError) as exc:
                    raise WireError(f"a random generator state that numpy refuses: {exc}") from None

    # ------------------------------------------------------------------ encode

    def encode(self, v: Any, depth: int = 0) -> Any:
        """``v`` as JSON-ready plain data (see the module's table)."""
        if depth > MAX_DEPTH:
            raise WireError(f"a value nested more than {MAX_DEPTH} levels deep")
        if v is None or isinstance(v, bool | str):
            return v
        if type(v) is Encoded:
            return v.data
        if isinstance(v, np.generic):
            return {"$npscalar": _nd(np.asarray(v))}
        if isinstance(v, int):
            return int(v)
        if isinstance(v, float):
            return float(v)
        if isinstance(v, np.ndarray):
            if v.dtype.hasobject:
                return {"$objarray": self.encode(v.tolist(), depth + 1)}
            return {"$nd": _nd(v)}
        if isinstance(v, list):
            return [self.encode(x, depth + 1) for x in v]
        if isinstance(v, tuple) and not hasattr(v, "_fields"):
            return {"$tuple": [self.encode(x, depth + 1) for x in v]}
        if isinstance(v, set | frozenset):
            tag = "$set" if isinstance(v, set) else "$frozenset"
            return {tag: [self.encode(x, depth + 1) for x in v]}
        if isinstance(v, dict) and type(v) is dict:
            return {
                "$dict": [
                    [self.encode(k, depth + 1), self.encode(x, depth + 1)] for k, x in v.items()
                ]
            }
        if isinstance(v, complex):
            return {"$complex": [v.real, v.imag]}
        if isinstance(v, bytes | bytearray | memoryview):
            # by value: as a handle, reading it would cost one call back per byte
            return {"$bytes": base64.b64encode(bytes(v)).decode("ascii")}
        if isinstance(v, np.random.Generator):
            # By value (its bit generator's state); the receiver sends the state back after
            # the call (:meth:`sync_rngs`), so the caller's Generator advances as if local.
            token = f"{self.side}{id(v)}"
            self._rng_out[token] = v
            return {"$rng": [token, self.encode(v.bit_generator.state, depth + 1)]}
        ref = getattr(v, "_wire_ref", None)  # a proxy of the other side's object goes home
        if isinstance(ref, tuple) and len(ref) == 2:
            return {"$ref": list(ref)}
        lib = library_name(v)
        if lib is not None:
            return {"$lib": lib}
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            cls = type(v)
            name = f"{cls.__module__}:{cls.__qualname__}"
            if name.startswith(_PACKAGE):
                try:
                    resolve_library(name, want_class=True)
                    fields = {
                        f.name: self.encode(getattr(v, f.name), depth + 1)
                        for f in dataclasses.fields(v)
                        if f.init
                    }
                    return {"$dc": name, "fields": fields}
                except WireError:
                    pass
        return self.handle(v)

    # ------------------------------------------------------------------ decode

    def decode(self, v: Any, depth: int = 0) -> Any:
        """The value that :meth:`encode` of the other side sent (refuses anything else)."""
        if depth > MAX_DEPTH:
            raise WireError(f"a value nested more than {MAX_DEPTH} levels deep")
        if v is None or isinstance(v, bool | int | str):
            return v
        if isinstance(v, float):
            return v
        if isinstance(v, list):
            return [self.decode(x, depth + 1) for x in v]
        if not isinstance(v, dict) or len(v) == 0:
            raise WireError(f"not a value of the protocol: {str(v)[:60]!r}")
        ((tag, body), *rest) = v.items()
        if tag == "$objarray" and not rest:
            return np.array(self.decode(body, depth + 1), dtype=object)
        if tag == "$nd" and not rest:
            return _nd_load(body)
        if tag == "$npscalar" and not rest:
            a = _nd_load(body)
            if a.ndim != 0:
                raise WireError("a numpy scalar that is not 0-d")
            return a[()]
        if tag in ("$tuple", "$set", "$frozenset") and isinstance(body, list) and not rest:
            items = [self.decode(x, depth + 1) for x in body]
            return {"$tuple": tuple, "$set": set, "$frozenset": frozenset}[tag](items)
        if tag == "$dict" and isinstance(body, list) and not rest:
            out = {}
            for pair in body:
                if not (isinstance(pair, list) and len(pair) == 2):
                    raise WireError("a dict entry that is not a [key, value] pair")
                out[self.decode(pair[0], depth + 1)] = self.decode(pair[1], depth + 1)
            return out
        if tag == "$bytes" and isinstance(body, str) and not rest:
            try:
                return base64.b64decode(body.encode("ascii"), validate=True)
            except (ValueError, UnicodeEncodeError):
                raise WireError("bytes that are not base64") from None
        if tag == "$complex" and isinstance(body, list) and len(body) == 2 and not rest:
            return complex(float(body[0]), float(body[1]))
        if tag == "$lib" and isinstance(body, str) and not rest:
            return resolve_library(body)
        if tag == "$dc" and isinstance(body, str) and len(rest) == 1 and rest[0][0] == "fields":
            cls = resolve_library(body, want_class=True)
            fields = rest[0][1]
            if not isinstance(fields, dict):
                raise WireError("dataclass fields that are not an object")
            kw = {str(k): self.decode(x, depth + 1) for k, x in fields.items()}
            try:
                return cls(**kw)
            except Exception as exc:  # the dataclass's own validation
                raise WireError(f"{body}: {type(exc).__name__}: {exc}") from None
        if tag == "$rng" and isinstance(body, list) and len(body) == 2 and not rest:
            token, state = str(body[0]), self.decode(body[1], depth + 1)
            gen = self.rng_in.get(token) or _generator(state)
            gen.bit_generator.state = state
            self.rng_in[token] = gen
            return gen
        if tag == "$ref" and isinstance(body, list) and len(body) == 2 and not rest:
            owner, number = body
            if owner == self.side:
                return self.local(number)
            if owner in ("t", "w") and isinstance(number, int):
                return self._make_proxy(owner, number)
        raise WireError(f"not a value of the protocol: {str(v)[:60]!r}")


_BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")


def _generator(state: Any) -> np.random.Generator:
    name = state.get("bit_generator") if isinstance(state, dict) else None
    if name not in _BIT_GENERATORS:
        raise WireError(f"a random generator of unknown kind {name!r}")
    try:
        gen = np.random.Generator(getattr(np.random, name)())
        gen.bit_generator.state = state
    except (TypeError, ValueError, KeyError) as exc:
        raise WireError(f"a random generator state that numpy refuses: {exc}") from None
    return gen


def finite_number(x: Any) -> bool:
    """True for a real, finite number (bools excluded)."""
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


# ---------------------------------------------------------------------------- exceptions

_BUILTIN_ERRORS = {
    n: c
    for n, c in vars(__import__("builtins")).items()
    if isinstance(c, type) and issubclass(c, Exception)
}


def encode_error(exc: BaseException, where: str = "") -> dict:
    """An exception as plain data: its type's name, its message and the student's line."""
    t = type(exc)
    code = getattr(exc, "code", None) if isinstance(exc, SystemExit) else None
    return {
        "type": t.__name__,
        "module": t.__module__,
        "message": str(exc)[:4000],
        "where": where,
        "exit_code": code if isinstance(code, int | str | type(None)) else repr(code),
        "name": getattr(exc, "name", None) if isinstance(exc, AttributeError) else None,
    }


class RemoteError(Exception):
    """An exception of a type that is not a builtin, raised on the other side of the wire.

    ``remote_type`` is ``"module.Type"``; ``student_where`` the student's file and line.
    """

    def __init__(self, info: dict) -> None:
        self.remote_type = f"{info.get('module', '?')}.{info.get('type', '?')}"
        self.info = info
        super().__init__(str(info.get("message", "")))


def decode_error(info: Any) -> BaseException:
    """The exception ``encode_error`` described, as a builtin type where it is one."""
    if not isinstance(info, dict):
        return RemoteError({"type": "WireError", "message": f"garbage error: {str(info)[:80]}"})
    info = {k: info.get(k) for k in ("type", "module", "message", "where", "exit_code", "name")}
    for k in ("type", "module", "message", "where"):
        info[k] = str(info[k] or "")[:4000]
    cls = _BUILTIN_ERRORS.get(info["type"]) if info["module"] == "builtins" else None
    exc: BaseException
    if cls is not None:
        try:
            exc = cls(info["message"])
        except Exception:  # e.g. UnicodeDecodeError needs five arguments
            exc = RemoteError(info)
    else:
        exc = RemoteError(info)
    exc.student_where = info["where"]  # type: ignore[attr-defined]
    exc.remote_info = info  # type: ignore[attr-defined]
    return exc


# ---------------------------------------------------------------------------- the peer


class Peer:
    """One side of the connection: sends requests, answers the other side's meanwhile.

    ``serve(op, msg) -> value`` answers a request of the other side (``getattr``, ``call``,
    ``callmethod``, ...); it raises to answer with an error. Requests nest: while waiting for the
    answer to its call, a side serves the calls back that the other side makes.
    """

    def __init__(
        self, codec: Codec, rfd: int, wfd: int, serve, where=lambda exc: "", catch_base=False
    ) -> None:
        self.codec, self.rfd, self.wfd = codec, rfd, wfd
        self._serve, self._where = serve, where
        self._catch_base = catch_base  # the worker reports a student's BaseException too
        self._next = 0

    def request(self, msg: dict) -> Any:
        """Send ``msg`` (an ``op`` and its encoded fields); return the decoded answer."""
        self._next += 1
        rid = self._next
        write_frame(self.wfd, {**msg, "id": rid})
        while True:
            frame = read_frame(self.rfd)
            if not isinstance(frame, dict):
                raise WireError("a frame that is not an object")
            if "re" in frame:
                if frame["re"] != rid:
                    raise WireError(f"an answer to request {frame['re']!r}, expected {rid}")
                self.codec.sync_rngs(frame.get("rng"))
                if "err" in frame:
                    raise decode_error(frame["err"])
                return self.codec.decode(frame.get("ok"))
            self.answer(frame)

    def answer(self, frame: dict) -> None:
        """Serve one request of the other side and send the result (or the error)."""
        rid = frame.get("id")
        try:
            value = self._serve(str(frame.get("op")), frame)
            out = {"re": rid, "ok": self.codec.encode(value)}
        except WireError:
            raise
        except (Exception, SystemExit) as exc:  # the other side's call failed: tell it
            out = {"re": rid, "err": encode_error(exc, self._where(exc))}
        except BaseException as exc:
            if isinstance(exc, KeyboardInterrupt) or not self._catch_base:
                raise  # on the trusted side: a test's timeout, Ctrl-C
            out = {"re": rid, "err": encode_error(exc, self._where(exc))}
        if self.codec.rng_in:
            out["rng"] = self.codec.rng_states()
            self.codec.rng_in.clear()
        write_frame(self.wfd, out)
