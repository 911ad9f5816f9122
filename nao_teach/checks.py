"""The one validation module: checks of user-given numbers, vectors, covariances and options.

Every layer calls these instead of a private helper of its own, so one rule decides what a real
number is and one tolerance decides what a covariance is. A check returns the value in its
canonical type (``float``, a fresh float ``ndarray``) or raises with a message that names what
was wrong: ``f"{name}: must be ..., got {value!r}"``, where ``name`` is the caller's label
(``"Robot.move_to: x"``, ``"aisl_lab.json: robot.start"``, ``"R"``). Pass ``exc=`` to raise the
caller's own error class (``ScenarioError``, ``NAOqiError``) instead of :class:`ValueError`.

A real number is ``int``, ``float``, a numpy integer or floating scalar (or a 0-d array of
one), never a ``bool`` or a string, which Python and numpy would otherwise convert silently.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "COV_TOL",
    "real",
    "is_finite_real",
    "finite_real",
    "finite_vector",
    "covariance",
    "one_of",
]

#: Relative tolerance of every covariance check: asymmetry and negative eigenvalues up to
#: ``COV_TOL * max|C|`` are rounding, beyond it an error.
COV_TOL = 1e-9


def real(v: Any) -> float | None:
    """``v`` as a float if it is a real number, else None; NaN and ±inf pass (checked by callers).

    Real: anything :class:`numbers.Real` -- ``int``, ``float``, numpy integers and floatings,
    ``Fraction`` -- or a 0-d numpy array of an integer/floating dtype. Not real: ``bool`` (a
    Python ``int``; numpy's ``bool_`` is no ``numbers.Real``), strings, sequences. An int too
    large for a float becomes ±inf, so it fails the finiteness checks instead of raising
    ``OverflowError``.
    """
    if type(v) is float:  # the common case first: no isinstance walk through the ABCs
        return v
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


def finite_real(
    v: Any,
    name: str,
    *,
    positive: bool = False,
    nonnegative: bool = False,
    lo: float | None = None,
    hi: float | None = None,
    exc: type[Exception] = ValueError,
) -> float:
    """``v`` as a finite float, or ``exc`` naming ``name``.

    Parameters
    ----------
    v : the value to check (see :func:`real` for what counts as a number)
    name : label used in the message, e.g. ``"MissionConfig.dt"``
    positive, nonnegative : require ``v > 0`` / ``v >= 0``
    lo, hi : inclusive bounds
    exc : the exception class raised

    Examples
    --------
    >>> finite_real(2, "dt", positive=True)
    2.0
    >>> finite_real(float("nan"), "dt")
    Traceback (most recent call last):
    ...
    ValueError: dt: must be a finite number, got nan
    """
    f = real(v)
    if f is None or not math.isfinite(f):
        raise exc(f"{name}: must be a finite number, got {v!r}")
    if positive and not f > 0:
        raise exc(f"{name}: must be > 0, got {v!r}")
    if nonnegative and not f >= 0:
        raise exc(f"{name}: must be >= 0, got {v!r}")
    if lo is not None and f < lo:
        raise exc(f"{name}: must be >= {lo}, got {v!r}")
    if hi is not None and f > hi:
        raise exc(f"{name}: must be <= {hi}, got {v!r}")
    return f


def finite_vector(
    v: Any, name: str, n: int | None = None, *, exc: type[Exception] = ValueError
) -> NDArray[np.float64]:
    """``v`` as a new 1-D float array of finite numbers (length ``n`` when given).

    Strings, bools and ragged or nested sequences are refused; a 0-d value is not a vector.

    Examples
    --------
    >>> finite_vector([1, 2, 3], "pose", 3)
    array([1., 2., 3.])
    >>> finite_vector([1, 2], "pose", 3)
    Traceback (most recent call last):
    ...
    ValueError: pose: must be a vector of 3 finite numbers, got shape (2,): [1, 2]
    """
    want = f"a vector of {n} finite numbers" if n is not None else "a vector of finite numbers"
    if isinstance(v, (str, bytes)):
        raise exc(f"{name}: must be {want}, got {v!r}")
    if isinstance(v, (list, tuple)) and not all(real(x) is not None for x in v):
        # numpy would convert "1.5" and True silently; nested sequences are no vector either
        raise exc(f"{name}: must be {want}, got {v!r}")
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError):
        raise exc(f"{name}: must be {want}, got {v!r}") from None
    if isinstance(v, np.ndarray) and v.dtype.kind not in "iuf":
        raise exc(f"{name}: must be {want}, got an array of dtype {v.dtype}")
    if a.ndim != 1 or (n is not None and a.shape != (n,)):
        given = "" if isinstance(v, np.ndarray) else f": {v!r}"  # a file's value, say which
        raise exc(f"{name}: must be {want}, got shape {a.shape}{given}")
    if not np.isfinite(a).all():
        raise exc(f"{name}: must be {want}, got {a.tolist()!r} (NaN or inf)")
    return a


def covariance(
    C: Any,
    name: str,
    n: int | None = None,
    *,
    definite: bool = False,
    exc: type[Exception] = ValueError,
) -> NDArray[np.float64]:
    """``C`` as a new symmetric positive semi-definite float matrix (``n x n`` when given).

    Asymmetry and negative eigenvalues within ``COV_TOL * max|C|`` are rounding; the returned
    matrix is symmetrised. ``definite=True`` also refuses a singular matrix (an R that must be
    inverted).

    Examples
    --------
    >>> covariance([[1.0, 0.0], [0.0, 2.0]], "R", 2)
    array([[1., 0.],
           [0., 2.]])
    >>> covariance([[1.0, 2.0], [2.0, 1.0]], "R", 2)
    Traceback (most recent call last):
    ...
    ValueError: R: must be positive semi-definite, got eigenvalues [-1.0, 3.0]
    """
    try:
        a = np.array(C, dtype=float)
    except (TypeError, ValueError):
        raise exc(f"{name}: must be a square matrix of finite numbers, got {C!r}") from None
    if a.ndim != 2 or a.shape[0] != a.shape[1] or (n is not None and a.shape != (n, n)):
        want = f"{n}x{n}" if n is not None else "square"
        raise exc(f"{name}: must be a {want} covariance matrix, got shape {a.shape}")
    if a.shape[0] <= 3 and _small_symmetric_clearly_ok(a, definite):
        return a  # the Q and R of every filter step: the same rule, in scalars
    if not np.isfinite(a).all():
        raise exc(f"{name}: contains NaN or inf: {a.tolist()!r}")
    scale = float(np.abs(a).max()) if a.size else 0.0
    tol = COV_TOL * max(scale, 1e-300)
    if a.size and float(np.abs(a - a.T).max()) > tol:
        raise exc(f"{name}: must be symmetric, got {a.tolist()!r}")
    a = 0.5 * (a + a.T)
    if a.size and _small_clearly_ok(a, tol, definite):
        return a
    if a.size:
        ev = np.linalg.eigvalsh(a)
        if ev[0] < -tol:
            raise exc(f"{name}: must be positive semi-definite, got eigenvalues {ev.tolist()!r}")
        if definite and ev[0] <= tol:
            raise exc(f"{name}: must be positive definite, got eigenvalues {ev.tolist()!r}")
    return a


def _small_symmetric_clearly_ok(a: NDArray[np.float64], definite: bool) -> bool:
    """Finite, exactly symmetric and clearly (semi-)definite 1x1..3x3, all in Python floats."""
    v = a.tolist()
    flat = [x for row in v for x in row]
    if not flat or not all(map(math.isfinite, flat)):
        return False
    n = len(v)
    if any(v[i][j] != v[j][i] for i in range(n) for j in range(i)):
        return False
    return _minors_clear(v, COV_TOL * max(max(map(abs, flat)), 1e-300))


def _small_clearly_ok(a: NDArray[np.float64], tol: float, definite: bool) -> bool:
    """A sufficient test in scalars for 1x1..3x3 (the Q and R of every filter step).

    Leading minors > 0 make ``a`` positive definite, and then ``λ_min ≥ det / trace^(n−1)``;
    when that bound clears ``tol`` the eigenvalue test would pass too. Anything else (a zero or
    near-singular matrix, n > 3) goes to the eigenvalue test, so the rule stays the same.
    """
    return a.shape[0] <= 3 and _minors_clear(a.tolist(), tol)


def _minors_clear(v: list[list[float]], tol: float) -> bool:
    n = len(v)
    if n == 1:
        return v[0][0] > tol
    if n == 2:
        (p, q), (_, r) = v
        det = p * r - q * q
        return p > 0.0 and det > 0.0 and det / (p + r) > tol
    (p, q, u), (_, r, w), (_, _, t) = v
    m2 = p * r - q * q
    det = p * (r * t - w * w) - q * (q * t - w * u) + u * (q * w - r * u)
    tr = p + r + t
    return p > 0.0 and m2 > 0.0 and det > 0.0 and det / (tr * tr) > tol


def one_of(v: Any, name: str, options: Iterable[Any], *, exc: type[Exception] = ValueError) -> Any:
    """``v`` when it is one of ``options``, else ``exc`` naming ``name`` and the options.

    Examples
    --------
    >>> one_of("slam", "mode", ("slam", "loc", "dr"))
    'slam'
    """
    opts = tuple(options)
    try:
        ok = v in opts
    except TypeError:
        ok = False
    # True == 1 in Python: a bool is one of the options only when the options are bools
    if ok and isinstance(v, bool) and not any(isinstance(o, bool) for o in opts):
        ok = False
    if not ok:
        raise exc(f"{name}: must be one of {', '.join(map(repr, opts))}; got {v!r}")
    return v
