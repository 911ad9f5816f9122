"""Compiled kernels (numba): an option, off by default.

The readable numpy code is what runs by default and what students read. Where numpy's
per-call overhead on a few dozen points is the whole cost of a step (the mission loop's wall
fits, known-radius fits, choice of k, ray cast and sparse EKF update), a kernel of its own
does the same arithmetic in one compiled call, the way scikit-learn keeps its readable
``_kmeans_single_lloyd`` beside the Cython ``lloyd_iter_chunked_dense``. Each kernel is held
to its readable code by a test (``tests/unit/test_kernels_*.py``).

The kernels add in another order than numpy's pairwise sums and BLAS, so their numbers differ
in the last bits. Through the mission's closed loop with its default settings whole runs stay
within 1e-9 m of the numpy code's (``tests/integration/test_mission_compiled.py``), but on the
office tour without wall-heading updates, which nothing holds, such a difference grows to a
centimetre. A first compile takes 8-45 s (then it is cached on disk). So they are off by
default, and every figure of the README is for the default. Turn them on for a process with
:func:`use_compiled` or, for a block, ``with compiled():``; the command line and the
benchmarks read ``NAO_TEACH_COMPILED`` (:mod:`nao_teach.environment`).

numba is an extra (``pip install 'nao_teach[fast]'``) and is imported only when the kernels
are turned on, so the default import pays nothing for it. A kernel module imports numba at
its top and is itself imported only inside the branch that uses it.

Examples
--------
>>> from nao_teach import kernels
>>> kernels.enabled()
False
"""

from __future__ import annotations

import contextlib
import importlib.util
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

__all__ = ["available", "enabled", "use_compiled", "compiled", "njit"]

F = TypeVar("F", bound=Callable[..., Any])

_ENABLED = False


def available() -> bool:
    """True when numba can be imported (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def enabled() -> bool:
    """True when the compiled kernels are on (:func:`use_compiled`)."""
    return _ENABLED


def use_compiled(on: bool = True) -> None:
    """Turn the compiled kernels on (or off) for this process.

    Raises
    ------
    ImportError
        ``on`` without numba installed; the message says how to install it.
    """
    global _ENABLED
    if on and not available():
        raise ImportError(
            "nao_teach.kernels: the compiled kernels need numba, which is not installed: "
            "pip install 'nao_teach[fast]' (or leave them off: the numpy code computes the same)"
        )
    _ENABLED = bool(on)


@contextlib.contextmanager
def compiled(on: bool = True) -> Iterator[None]:
    """``with compiled():`` turns the kernels on for the block, then back to what they were."""
    before = _ENABLED
    use_compiled(on)
    try:
        yield
    finally:
        use_compiled(before)


def njit(fn: F) -> F:
    """numba's ``njit`` with an on-disk cache (compiled once per machine, not per process).

    Where no cache folder can be written (a read-only install with no writable home, as in a
    sandbox), numba refuses ``cache=True`` at decoration; the kernel is then compiled in
    memory in each process instead.
    """
    import numba  # noqa: PLC0415 - only a kernel module, imported when the kernels are on

    try:
        return numba.njit(cache=True)(fn)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return numba.njit(fn)
