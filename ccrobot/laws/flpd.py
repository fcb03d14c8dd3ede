r"""The feedback-linearized PD task wrench (paper eqs. 13 and 16, corrected), written once.

In reduced task coordinates (``M̄ ẍ + h̄ = Jᵀτ_a − F``, the nominal rigid
bodies) the linearizing law is

.. math::

    v = \ddot x_c + K_v \dot e + K_p e,\quad e = x_c - x,\qquad
    F_{task} = \bar M v + \bar h \;(+\, F_{meas}),

so that ``ë + K_v ė + K_p e = 0`` for a perfect model. The paper prints
``v = … − K_v ė − K_p e``, which is unstable for positive gains (``ccrobot
derive`` checks it). The optional feed-forward adds the measured contact
wrench, which cancels the environment's reaction. ``M̄`` and ``h̄`` are
inputs: the robot terms (Pinocchio or :class:`~ccrobot.symbolic.dynamics.SymbolicRobot`)
are not part of the law.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.laws.params import runtime


@dataclass(frozen=True)
class FLPDParams:
    """Gains of the FL-PD law.

    Attributes:
        kp: ``K_p`` per axis, (n_task,) [1/s²].
        kv: ``K_v`` per axis, (n_task,) [1/s].
        force_ff: 1 adds the measured wrench ``F_meas`` to the task wrench, 0 does not.
    """

    kp: Any = runtime()
    kv: Any = runtime()
    force_ff: Any = runtime()

    @staticmethod
    def template(n: int) -> FLPDParams:
        """Zeros of the right shapes for a task of dimension ``n`` (slot layout)."""
        return FLPDParams(np.zeros(n), np.zeros(n), 0.0)


def pd_acceleration(
    xp: Any, p: FLPDParams, x: Any, xdot: Any, xc: Any, xc_dot: Any, xc_ddot: Any
) -> tuple[Any, Any]:
    """``(v, e)``: the commanded task acceleration ``v = ẍ_c + K_v ė + K_p e`` and ``e = x_c − x``."""
    e = xc - x
    e_dot = xc_dot - xdot
    return xc_ddot + p.kv * e_dot + p.kp * e, e


def flpd_task_wrench(
    xp: Any,
    p: FLPDParams,
    x: Any,
    xdot: Any,
    xc: Any,
    xc_dot: Any,
    xc_ddot: Any,
    Mbar: Any,
    hbar: Any,
    F_meas: Any,
) -> tuple[Any, Any]:
    """``(F_task, e)`` with ``F_task = M̄ v + h̄ (+ F_meas)`` [N, N m].

    Args:
        x, xdot: Measured task pose and rate, (n,).
        xc, xc_dot, xc_ddot: Commanded trajectory, (n,).
        Mbar, hbar: Nominal task inertia (n, n) and bias wrench (n,) at the measured state.
        F_meas: Measured contact wrench (n,) (used when ``force_ff`` is 1).
    """
    v, e = pd_acceleration(xp, p, x, xdot, xc, xc_dot, xc_ddot)
    F = xp.mv(Mbar, v) + hbar
    return xp.where(p.force_ff > 0.5, F + F_meas, F), e


__all__ = ["FLPDParams", "flpd_task_wrench", "pd_acceleration"]
