"""Joint friction: regularized Coulomb plus viscous, from the URDF ``<dynamics>``.

Every tree joint and every loop (cut) joint carries a Coulomb level ``F_c``
[N m] and a viscous coefficient ``b`` [N m s/rad]. The friction torque
opposing the joint rate ``ω`` is

.. math:: f(\\omega) = F_c \\tanh(\\omega / \\omega_s) + b\\,\\omega,
          \\qquad f(\\omega)\\,\\omega \\ge 0,

so it always dissipates. The signum of a true Coulomb law is replaced by
``tanh`` with the velocity scale ``ω_s`` (default
:data:`FRICTION_VELOCITY_SCALE` = 0.01 rad/s: 76 % of ``F_c`` at 0.01 rad/s,
99.5 % at 0.03 rad/s) so an explicit integrator neither chatters nor injects
energy. The price is stiffness: the slope at ``ω = 0`` is ``F_c/ω_s + b``;
with the 4RRR's friction the fastest friction mode of the closed chain is
about 600 1/s at ``ω_s = 0.01`` (the platform rotation, ``M̄_ψψ ≈ 0.0054 kg
m²``, is the light direction), i.e. ``dt λ ≈ 0.6`` at the plant's default
1 ms step — well inside RK4's stability region, and in the range where RK4's
amplification factor stays positive (no sign flip, hence no chatter). The
plant reduces its sub-step automatically when ``ω_s`` is made smaller (see
:class:`ccrobot.sim.Plant`). A real stick phase is not modelled: a joint
below ``ω_s`` creeps under a load below ``F_c`` with the rate
``ω ≈ ω_s artanh(τ/F_c)``.

Rates: tree joints use ``q̇``; a loop joint's rate is ``ω_loop = G q̇`` with
``G = RobotModel.loop_joint_rate_jacobian(q)``, and its friction enters the
tree as ``−Gᵀ f(ω_loop)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ccrobot.errors import ConfigError

FloatArray = NDArray[np.float64]

#: Velocity scale ``ω_s`` of the tanh-regularized Coulomb friction [rad/s].
FRICTION_VELOCITY_SCALE = 0.01


def check_velocity_scale(velocity_scale: float) -> float:
    """Validate ``ω_s`` (finite, > 0) and return it as a float."""
    try:
        w = float(velocity_scale)
    except (TypeError, ValueError):
        raise ConfigError(
            f"friction_velocity_scale must be a number, got {velocity_scale!r}"
        ) from None
    if not (math.isfinite(w) and w > 0):
        raise ConfigError(f"friction_velocity_scale={w} must be a finite number > 0 [rad/s]")
    return w


def friction_torque(
    omega: FloatArray, coulomb: FloatArray, viscous: FloatArray, velocity_scale: float
) -> FloatArray:
    """``f(ω) = F_c tanh(ω/ω_s) + b ω`` elementwise [N m] (opposes ``ω``)."""
    return coulomb * np.tanh(omega / velocity_scale) + viscous * omega


def friction_slope(coulomb: FloatArray, viscous: FloatArray, velocity_scale: float) -> FloatArray:
    """Largest slope ``∂f/∂ω = F_c/ω_s + b`` (at ``ω = 0``) [N m s/rad]."""
    return coulomb / velocity_scale + viscous


__all__ = [
    "FRICTION_VELOCITY_SCALE",
    "check_velocity_scale",
    "friction_slope",
    "friction_torque",
]
