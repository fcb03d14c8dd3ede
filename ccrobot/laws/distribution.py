r"""Minimum-norm torque distribution (redundancy resolution), written once.

A redundantly actuated robot produces the task wrench ``F`` with many
actuator torques (``Jᵀτ = F``, ``J`` the ``(n_act, n_task)`` actuation
Jacobian ``q̇_a = J ẋ``). The law picks the one of least weighted norm over
the working actuators:

.. math::

    \min_\tau \tau^T W \tau \;\text{s.t.}\; J^T\tau = F,\ \tau_i = 0 \text{ for failed } i
    \quad\Rightarrow\quad
    \tau = W_a^{-1} J\,(J^T W_a^{-1} J)^{-1} F,

with ``W_a⁻¹ = diag(m ⊙ w⁻¹)`` and ``m`` the 0/1 mask of working actuators
(:func:`active_mask`: a controller that knows actuators failed drops them
from ``failed_from`` on). ``G = Jᵀ W_a⁻¹ J`` is symmetric positive definite
exactly when the working actuators can produce every task wrench; the
singularity test is the smallest ``LDLᵀ`` pivot of ``G`` against its largest
diagonal entry, ``min D > rank_rtol · max diag G`` (for an SPD ``G`` the
pivots are the squared diagonal of its Cholesky factor).

The torque-limit-aware variant (a bounded QP, quadprog) is numpy-only:
:func:`ccrobot.control.redundancy.resolve_redundancy_bounded`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.laws.params import runtime, structural

#: Failure onsets are compared as ``t + FAULT_TIME_EPS ≥ failed_from`` [s] (tick times are sums of periods).
FAULT_TIME_EPS = 1e-12


@dataclass(frozen=True)
class DistributionParams:
    """Weights and known failures of the minimum-norm split.

    Attributes:
        weights_inv: ``1 / W`` diagonal, (n_act,) (ones: plain minimum norm).
        active_after: 1 for an actuator that keeps working, 0 for one known
            to fail at ``failed_from``, (n_act,).
        failed_from: Onset of the known failures [s] (``inf``: never;
            ``−inf``: failed from the start).
        rank_rtol: Relative pivot tolerance of the singularity test
            (the model's ``RANK_RTOL``).
    """

    weights_inv: Any = runtime()
    active_after: Any = runtime()
    failed_from: Any = runtime()
    rank_rtol: float = structural()

    @staticmethod
    def build(
        n_act: int,
        rank_rtol: float,
        weights: Any = None,
        active_after: Any = None,
        failed_from: float = -np.inf,
    ) -> DistributionParams:
        """From the positive weight diagonal (default ones) and a boolean working mask (default all)."""
        w = np.ones(n_act) if weights is None else np.asarray(weights, dtype=float)
        mask = np.ones(n_act) if active_after is None else np.asarray(active_after, dtype=float)
        return DistributionParams(1.0 / w, mask, float(failed_from), float(rank_rtol))

    @staticmethod
    def template(n_act: int, rank_rtol: float) -> DistributionParams:
        """Ones and no failure, of the right shapes (slot layout)."""
        return DistributionParams(np.ones(n_act), np.ones(n_act), np.inf, float(rank_rtol))


def active_mask(xp: Any, p: DistributionParams, t: Any) -> Any:
    """The 0/1 mask of working actuators at time ``t`` [s], (n_act,)."""
    failed_now = t + FAULT_TIME_EPS >= p.failed_from
    return xp.where(failed_now, p.active_after, xp.full(xp.size(p.active_after), 1.0))


def min_norm_torque(xp: Any, J: Any, F: Any, winv: Any, rank_rtol: float) -> tuple[Any, Any]:
    """``(τ, ok)``: ``τ = diag(w⁻¹) J (Jᵀ diag(w⁻¹) J)⁻¹ F`` and the singularity test.

    Args:
        J: Actuation Jacobian, (n_act, n_task).
        F: Task wrench, (n_task,) [N, N m].
        winv: Inverse weights, 0 for an actuator not to use, (n_act,).
        rank_rtol: Relative pivot tolerance.

    Returns:
        ``τ`` (n_act,) [N m] and ``ok``: the working actuators can produce
        every task wrench (``τ`` is meaningless otherwise, NaN when ``G`` is
        not positive definite).
    """
    WJ = xp.scale_rows(J, winv)
    G = xp.mm(xp.tr(J), WJ)
    D = xp.ldl_pivots(G)
    ok = xp.vmin(D) > rank_rtol * xp.vmax(xp.diagonal(G))
    factor, _ = xp.factor_spd(G)
    tau = winv * xp.mv(J, xp.solve_factored(factor, F))
    return tau, ok


def distribute(xp: Any, p: DistributionParams, t: Any, J: Any, F: Any) -> tuple[Any, Any]:
    """``(τ, ok)`` of :func:`min_norm_torque` over the actuators working at ``t``."""
    winv = active_mask(xp, p, t) * p.weights_inv
    return min_norm_torque(xp, J, F, winv, p.rank_rtol)


__all__ = [
    "FAULT_TIME_EPS",
    "DistributionParams",
    "active_mask",
    "distribute",
    "min_norm_torque",
]
