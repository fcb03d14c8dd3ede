"""What the actuators produce for a command: faults, then saturation (reduced limits last), written once.

For each actuator with a fault active at ``t`` (onset ``t + 1e-12 ≥ t_f``):
``free``/``locked`` produce 0 (a locked joint's torque goes into its brake),
``stuck`` produces its stuck value, ``limit`` keeps the command but clips it
to the reduced limit after the effort-limit saturation. Codes in
:data:`FAULT_CODES`. A step counts as saturated when the effort limit
changed any torque (a reduced limit does not count).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ccrobot.laws.params import runtime

#: Fault codes of :class:`ActuationParams` ``fault_kind``.
FAULT_CODES = {"none": 0.0, "free": 1.0, "locked": 1.0, "stuck": 2.0, "limit": 3.0}


@dataclass(frozen=True)
class ActuationParams:
    """Effort limits and one fault slot per actuator.

    Attributes:
        limit: Effort limit per actuator (n_act,) [N m] (``inf``: no saturation).
        fault_kind: :data:`FAULT_CODES` per actuator (n_act,).
        fault_time: Onset per actuator (n_act,) [s] (``inf``: never).
        fault_value: Stuck torque or reduced limit per actuator (n_act,) [N m].
    """

    limit: Any = runtime()
    fault_kind: Any = runtime()
    fault_time: Any = runtime()
    fault_value: Any = runtime()


def applied_torque(xp: Any, p: ActuationParams, t: Any, tau_cmd: Any) -> tuple[Any, Any]:
    """``(τ_applied, saturated)`` for the command ``tau_cmd`` at plant time ``t``."""
    on = t + 1e-12 >= p.fault_time
    kind = p.fault_kind
    tau = xp.where(xp.logical_and(on, kind == 1.0), 0.0, tau_cmd)
    tau = xp.where(xp.logical_and(on, kind == 2.0), p.fault_value, tau)
    sat = xp.clip(tau, -p.limit, p.limit)
    clipped = xp.any_ne(sat, tau)
    red = xp.logical_and(on, kind == 3.0)
    return xp.where(red, xp.clip(sat, -p.fault_value, p.fault_value), sat), clipped


def clip_to_limit(xp: Any, p: ActuationParams, tau: Any) -> Any:
    """``τ`` clipped at the effort limit (what a command would become without faults)."""
    return xp.clip(tau, -p.limit, p.limit)


__all__ = ["FAULT_CODES", "ActuationParams", "applied_torque", "clip_to_limit"]
