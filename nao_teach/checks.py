"""Checks of user-given numbers, shared by every layer (no dependency beyond numpy).

A setting, a duration or a pose must be a real number: ``int``, ``float``, a numpy integer or
floating scalar (or a 0-d array of one), never a ``bool`` or a string, which Python and numpy
would otherwise convert silently.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

__all__ = ["real", "is_finite_real"]


def real(v: Any) -> float | None:
    """``v`` as a float if it is a real number, else None; NaN and ±inf pass (checked by callers).

    Real: anything :class:`numbers.Real` -- ``int``, ``float``, numpy integers and floatings,
    ``Fraction`` -- or a 0-d numpy array of an integer/floating dtype. Not real: ``bool`` (a
    Python ``int``; numpy's ``bool_`` is no ``numbers.Real``), strings, sequences. An int too
    large for a float becomes ±inf, so it fails the finiteness checks instead of raising
    ``OverflowError``.
    """
    if isinstance(v, np.ndarray) and v.ndim == 0 and v.dtype.kind in "iuf":
        v = v.item()
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        return None
    try:
        return float(v)
    except OverflowError:
        return math.inf if v > 0 else -math.inf


def is_finite_real(v: Any) -> bool:
    """True for one finite real number (see :func:`real`)."""
    f = real(v)
    return f is not None and math.isfinite(f)
