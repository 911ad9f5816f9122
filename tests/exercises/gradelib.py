"""Small helpers of the graded tests: checks whose failure message a student can act on."""

from __future__ import annotations

import numpy as np


def fmt(a) -> str:
    """Short, readable text of a number or an array (4 significant digits)."""
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        return repr(a)
    return np.array2string(arr, precision=4, suppress_small=True, max_line_width=200)


def as_array(value, shape: tuple[int, ...], what: str) -> np.ndarray:
    """``value`` as a float array of ``shape``, or an AssertionError saying what came back."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        got = repr(value)[:80]
        raise AssertionError(
            f"{what} should be a numeric array of shape {shape}, got {got}"
        ) from None
    assert arr.shape == shape, f"{what} should have shape {shape}, got shape {arr.shape}"
    assert np.all(np.isfinite(arr)), f"{what} contains NaN or inf: {fmt(arr)}"
    return arr


def two_floats(value, what: str) -> tuple[float, float]:
    """``value`` (a returned pair) as two floats, or an AssertionError ``"{what}, got {value!r}"``.

    E.g. ``two_floats(ex.avoid(0.2, 1.0), "avoid should return (vx, vtheta)")``.
    """
    try:
        a, b = value
        return float(a), float(b)
    except (TypeError, ValueError):
        raise AssertionError(f"{what}, got {value!r}") from None


def check_close(actual, expected, what: str, atol: float = 1e-6, rtol: float = 1e-6) -> None:
    """Assert ``actual`` ≈ ``expected`` with a message naming ``what`` and both values."""
    exp = np.asarray(expected, dtype=float)
    act = as_array(actual, exp.shape, what)
    if not np.allclose(act, exp, atol=atol, rtol=rtol):
        raise AssertionError(f"{what}: got {fmt(act)}, expected {fmt(exp)}")


def num_jacobian(f, x, eps: float = 1e-6, angles: tuple[int, ...] = ()) -> np.ndarray:
    """Central finite-difference Jacobian of ``f`` at ``x`` (the grader's own reference).

    ``angles`` lists output rows that are angles: their differences are wrapped.
    """
    x = np.asarray(x, dtype=float)
    f0 = np.asarray(f(x), dtype=float)
    J = np.zeros((f0.size, x.size))
    for i in range(x.size):
        d = np.zeros_like(x)
        d[i] = eps
        diff = np.asarray(f(x + d), dtype=float) - np.asarray(f(x - d), dtype=float)
        for r in angles:
            diff[r] = wrap(diff[r])
        J[:, i] = diff / (2 * eps)
    return J


def wrap(a):
    """Reference angle wrap to [-π, π)."""
    return (np.asarray(a, dtype=float) + np.pi) % (2 * np.pi) - np.pi
