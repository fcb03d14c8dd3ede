"""Classical fourth-order Runge–Kutta on ``(q, v)``, written once (numpy, SX and MX).

One step of ``q̇ = v, v̇ = a(q, v, t)`` with the torque held (zero-order
hold). ``accel(q, v, t)`` returns ``(a, ok, w)``: the acceleration, a
validity flag (1 when the KKT system was regular) and a vector of powers to
integrate alongside (the numpy plant's work ledger; ``None`` when not
needed). Only ``+ - *`` are used, so the same function runs on numpy
arrays, ``SX`` and ``MX`` (the compiled tick composes compiled stage
functions with it).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

Accel = Callable[[Any, Any, Any], tuple[Any, Any, Any]]


def rk4_step(
    accel: Accel, q: Any, v: Any, t: Any, h: Any, first: tuple[Any, Any, Any] | None = None
) -> tuple[Any, Any, Any, Any]:
    """One RK4 step.

    Args:
        accel: ``(q, v, t) -> (a, ok, w)``.
        first: The first stage ``accel(q, v, t)`` when already evaluated.

    Returns:
        ``(q_new, v_new, ok, Δw)``: ``ok`` is the product of the stages' flags;
        ``Δw`` the RK4 quadrature of ``w`` over the step (``None`` if ``w`` is).
    """
    hh, h6 = 0.5 * h, h / 6.0
    a1, ok1, w1 = first if first is not None else accel(q, v, t)
    q2, v2 = q + hh * v, v + hh * a1
    a2, ok2, w2 = accel(q2, v2, t + hh)
    q3, v3 = q + hh * v2, v + hh * a2
    a3, ok3, w3 = accel(q3, v3, t + hh)
    q4, v4 = q + h * v3, v + h * a3
    a4, ok4, w4 = accel(q4, v4, t + h)
    q_new = q + h6 * (v + 2.0 * (v2 + v3) + v4)
    v_new = v + h6 * (a1 + 2.0 * (a2 + a3) + a4)
    dw = None if w1 is None else h6 * (w1 + 2.0 * (w2 + w3) + w4)
    return q_new, v_new, ok1 * ok2 * ok3 * ok4, dw


__all__ = ["rk4_step"]
