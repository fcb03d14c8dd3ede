"""Joint friction: regularized Coulomb plus viscous (URDF ``<dynamics>``), written once.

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
1 ms step — inside RK4's stability region, where its amplification factor
stays positive (no sign flip, hence no chatter). A real stick phase is not
modelled: a joint below ``ω_s`` creeps under a load below ``F_c`` with the
rate ``ω ≈ ω_s artanh(τ/F_c)``.

Rates: tree joints use ``q̇``; a loop joint's rate is ``ω_loop = G q̇`` with
``G`` the loop-joint rate Jacobian (robot terms), and its friction enters
the tree as ``−Gᵀ f(ω_loop)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.laws.params import runtime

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


@dataclass(frozen=True)
class FrictionParams:
    """Friction of the tree joints followed by the loop joints.

    Attributes:
        coulomb: ``F_c`` per joint, shape (n_tree + n_loops,) [N m].
        viscous: ``b`` per joint, shape (n_tree + n_loops,) [N m s/rad].
        inv_velocity_scale: ``1/ω_s`` [s/rad].
    """

    coulomb: Any = runtime()
    viscous: Any = runtime()
    inv_velocity_scale: Any = runtime()

    @staticmethod
    def build(
        coulomb: Any, viscous: Any, velocity_scale: float, enabled: bool = True
    ) -> FrictionParams:
        """From per-joint levels (tree then loop joints); all zero when not ``enabled``."""
        fc = np.asarray(coulomb, dtype=float).copy()
        b = np.asarray(viscous, dtype=float).copy()
        if fc.shape != b.shape or fc.ndim != 1:
            raise ConfigError(
                f"friction: coulomb {fc.shape} and viscous {b.shape} must be equal vectors"
            )
        if not enabled:
            fc[:] = 0.0
            b[:] = 0.0
        return FrictionParams(fc, b, 1.0 / check_velocity_scale(velocity_scale))


def friction_torque(xp: Any, p: FrictionParams, omega: Any) -> Any:
    """``f(ω) = F_c tanh(ω/ω_s) + b ω`` elementwise [N m] (opposes ``ω``)."""
    return p.coulomb * xp.tanh(omega * p.inv_velocity_scale) + p.viscous * omega


def friction_generalized_force(xp: Any, p: FrictionParams, v: Any, G: Any) -> tuple[Any, Any]:
    """Tree generalized friction force and dissipated power.

    Args:
        v: Tree velocity (n_tree,) [rad/s].
        G: Loop-joint rate Jacobian (n_loops, n_tree) (``None`` without loops).

    Returns:
        ``(Q_f, P_f)``: ``Q_f = −f(v) − Gᵀ f(G v)`` (n_tree,) [N m] and
        ``P_f = Σ f ω ≥ 0`` [W].
    """
    n = xp.size(v)
    if G is None:
        f = friction_torque(xp, p, v)
        return -f, xp.dot(f, v)
    w = xp.concat([v, xp.mv(G, v)])
    f = friction_torque(xp, p, w)
    ft, fl = f[:n], f[n:]
    return -ft - xp.mv(xp.tr(G), fl), xp.dot(f, w)


def friction_slope(coulomb: Any, viscous: Any, velocity_scale: float) -> Any:
    """Largest slope ``∂f/∂ω = F_c/ω_s + b`` (at ``ω = 0``) [N m s/rad]."""
    return coulomb / velocity_scale + viscous


__all__ = [
    "FRICTION_VELOCITY_SCALE",
    "FrictionParams",
    "check_velocity_scale",
    "friction_generalized_force",
    "friction_slope",
    "friction_torque",
]
