# WRONG ON PURPOSE (tests/unit/test_grading.py): P only: the sum is ignored.
"""Exercise 06 — the paper's PI closed-loop controller (§2.3, Table 3).

The robot should be at ``x_R`` (the reference path); the EKF says it is at ``x_es``. The error
``e = x_R − x_es`` drives the correction::

    if |e| > ε:   U = kp · (e + (T / Ti) · Σe)
    else:         U = u0                    (a constant command: Table 3's U = 0.1)

kp = 0.8 and Ti = 5.5 s (Table 3); T is the control period [s]; Σe is the running sum of the
errors, this step's included, and it grows on both branches.
"""

from __future__ import annotations


def pi_step(
    e: float,
    integral: float,
    kp: float = 0.8,
    Ti: float = 5.5,
    T: float = 0.1,
    eps: float = 0.05,
    u0: float = 0.1,
) -> tuple[float, float]:
    """One step of the paper's PI law.

    Parameters
    ----------
    e : float, the error this step (e.g. metres to go)
    integral : float, Σe of the previous steps
    kp : proportional gain
    Ti : integral time [s], > 0
    T : control period [s]
    eps : threshold ε ≥ 0: the PI branch runs when ``|e| > eps``
    u0 : the constant output when ``|e| <= eps``

    Returns
    -------
    u : float, the command U
    integral : float, the new Σe = previous Σe + e

    Examples
    --------
    >>> u, s = pi_step(0.5, 0.0)
    >>> round(u, 6), s
    (0.407273, 0.5)
    """
    integral = integral + e
    if abs(e) > eps:
        u = kp * e
    else:
        u = u0
    return float(u), float(integral)
