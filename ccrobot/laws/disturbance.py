"""Actuator-torque disturbance ``τ_d(t)`` of paper eq. (5), written once.

.. math:: M(q)\\ddot q + N(q, \\dot q) + \\tau_d = \\tau + \\tau_f,

so ``τ_d`` **subtracts** from the actuator torque: the actuated joints
receive ``τ_applied − τ_d(t)``. It is external to the actuator and therefore
not clipped by saturation. ``τ_d = a`` (constant) or ``a sin(ω t + φ)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.laws.params import runtime


@dataclass(frozen=True)
class DisturbanceParams:
    """``τ_d(t)`` per actuator.

    Attributes:
        amplitude: ``a`` per actuator, shape (n_act,) [N m] (zeros: none).
        sine: 1.0 for ``a sin(ω t + φ)``, 0.0 for the constant ``a``.
        omega: ``ω = 2π f`` [rad/s].
        phase: ``φ`` [rad].
    """

    amplitude: Any = runtime()
    sine: Any = runtime()
    omega: Any = runtime()
    phase: Any = runtime()

    @staticmethod
    def build(kind: str, amplitude: Any, frequency_hz: float, phase: float) -> DisturbanceParams:
        a = np.asarray(amplitude, dtype=float).copy()
        if kind == "none":
            a[:] = 0.0
        return DisturbanceParams(
            a, 1.0 if kind == "sine" else 0.0, 2.0 * math.pi * float(frequency_hz), float(phase)
        )


def disturbance_torque(xp: Any, p: DisturbanceParams, t: Any) -> Any:
    """``τ_d(t)``, shape (n_act,) [N m]."""
    wave = xp.sin(p.omega * t + p.phase)
    return p.amplitude * xp.where(p.sine > 0.5, wave, 1.0)


__all__ = ["DisturbanceParams", "disturbance_torque"]
