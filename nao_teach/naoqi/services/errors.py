"""The NAOqi error, argument checking of every service call, and values libqi can send.

A NAOqi module checks the arguments of each call against its signature(s) and answers a wrong
one with an error naming the call; :func:`parse_args` does that for every simulated service.
The numbers themselves are checked by :mod:`nao_teach.checks`, the one validation module.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from nao_teach.checks import real

__all__ = ["NAOqiError", "NoSuchMethod", "parse_args", "to_plain", "copy_value"]


class NAOqiError(RuntimeError):
    """A wrong NAOqi call (unknown service or method, bad arguments) or a failed one.

    The message names the call, as NAOqi's do, e.g.
    ``ALLaser.setDetectingLength: min 10 outside [20, 5600] mm``.
    """


class NoSuchMethod(NAOqiError, AttributeError):
    """A method the module does not have.

    An :class:`AttributeError` as well, as ``qi.Object`` and the old ``ALProxy`` raise: a
    script probing a robot's version with ``hasattr(proxy, "setEnabled")`` gets False
    instead of an error.
    """


def _is_int(v: Any) -> bool:
    f = real(v)
    return f is not None and math.isfinite(f)


def _is_bool(v: Any) -> bool:
    return isinstance(v, bool | np.bool_) or real(v) is not None


#: kind -> (accepts, converts, what the message says). Numbers convert between int and float
#: as libqi's typed calls convert them (a float given for an int is truncated toward zero:
#: ``ALSonar.subscribe("p", 100.0, 1.0)`` and ``setDetectingLength(500.0, 3000.0)`` work as on
#: a robot); a bool is no number here (the simulator's stricter rule: True is rarely meant).
_KINDS: dict[str, tuple[Callable[[Any], bool], Callable[[Any], Any], str]] = {
    "float": (lambda v: real(v) is not None, lambda v: real(v), "a number"),
    "int": (_is_int, lambda v: int(real(v)), "an integer"),  # type: ignore[arg-type]
    "bool": (_is_bool, bool, "a bool"),
    "str": (lambda v: isinstance(v, str), str, "a string"),
    "list": (lambda v: isinstance(v, list | tuple), list, "a list"),
    "any": (lambda v: True, lambda v: v, "anything"),
}


def parse_args(call: str, args: Sequence[Any], *overloads: Sequence[tuple[str, str]]) -> list[Any]:
    """Check ``args`` against one of the ``overloads`` (each a list of ``(name, kind)``).

    Parameters
    ----------
    call : ``"Service.method"``, the name the error messages give
    args : the call's positional arguments
    *overloads : the signatures, each a sequence of ``(argument name, kind)`` with kind one of
        ``float``, ``int``, ``bool``, ``str``, ``list``, ``any``

    Returns
    -------
    list : the converted values of the first overload whose length matches

    Raises
    ------
    NAOqiError
        naming ``call`` on a wrong count or type, or a non-finite number.
    """
    n = len(args)
    for spec in overloads:
        if len(spec) != n:
            continue
        out = []
        for (name, kind), v in zip(spec, args, strict=True):
            # Every service call passes here: the common exact types take a shortcut to the
            # value the general rule gives them (a finite float itself, a str itself).
            t = type(v)
            if t is float and kind == "float" and v - v == 0.0:  # v - v is nan for nan, ±inf
                out.append(v)
                continue
            if t is str and kind == "str":
                out.append(v)
                continue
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
    if isinstance(v, list | tuple):
        return [to_plain(x) for x in v]
    return v


def copy_value(v: Any) -> Any:
    """A copy of a memory value's nested lists (callers may edit what they get)."""
    return [copy_value(x) for x in v] if isinstance(v, list) else v
