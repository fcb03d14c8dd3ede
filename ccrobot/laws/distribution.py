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

The torque-limit-aware variant (``method = "bounded_qp"``, load sharing),
:func:`bounded_torque`, adds the limits ``|τ_i| ≤ l_i``:

.. math::

    \min_\tau \tfrac12 \tau^T W \tau \;\text{s.t.}\; J^T\tau = F,\
    |\tau_i| \le l_i,\ \tau_i = 0 \text{ for failed } i.

It is solved exactly, with a fixed amount of work, by enumerating active
sets (the problems are tiny: ``n_act ≤ 4``, ``n_task ≤ 3``). A candidate
clamps a set ``C`` of actuators at ``±l_i`` and gives the others the
minimum-norm split of the rest of the wrench,
``τ_f = min_norm_torque(J, F − Jᵀτ_C)`` over the free actuators; it is
*valid* when that split exists (pivot test) and stays within the limits.
Every valid candidate is a feasible point, and the optimum is a candidate
(its strictly-inside actuators are free, and they need ``|free| ≥ n_task``
for a non-singular split, so ``|C| ≤ n_act − n_task``), so the valid
candidate of least cost is the optimum. When no candidate is valid no
torque within the limits produces ``F`` and the law returns the closest
wrench instead, the bounded least squares ``min ‖Jᵀτ − F‖`` over the box,
by the same enumeration (the optimum's free columns of ``Jᵀ`` are
independent and fewer than ``n_task``: candidates clamp all but at most
``n_task − 1`` actuators and solve the normal equations for the rest).
The result is clipped to the limits (it moves by at most
``BOUND_RTOL · l``). ``C(4, 1)·2 + 1 = 9`` QP candidates and 72 least-squares
candidates for the 4RRR; the numpy evaluation stops after the first when
the plain minimum-norm split is within the limits (the other candidates
cannot win then) and skips least-squares candidates that leave an unused
actuator free or clamp it at ``−0`` (they cannot win either). Degenerate problems whose only feasible torques have more
than ``n_act − n_task`` actuators at their limits (measure zero) are
reported as infeasible, with a zero-residual least-squares solution.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations, product
from typing import Any

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.laws.params import runtime, structural

#: Failure onsets are compared as ``t + FAULT_TIME_EPS ≥ failed_from`` [s] (tick times are sums of periods).
FAULT_TIME_EPS = 1e-12
#: A free actuator of a bounded candidate is within its limit if ``|τ_i| ≤ l_i (1 + BOUND_RTOL)``.
BOUND_RTOL = 1e-12
#: Redundancy-resolution methods (the structural ``method`` of :class:`DistributionParams`).
METHODS = ("min_norm", "bounded_qp")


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
        limits: Torque limits ``l`` before ``failed_from`` [N m], (n_act,)
            (``bounded_qp`` only).
        limits_after: Torque limits from ``failed_from`` on [N m], (n_act,)
            (a reduced-limit fault; ``bounded_qp`` only).
        method: ``"min_norm"`` (:func:`min_norm_torque`) or ``"bounded_qp"``
            (:func:`bounded_torque`), one of :data:`METHODS`.
    """

    weights_inv: Any = runtime()
    active_after: Any = runtime()
    failed_from: Any = runtime()
    rank_rtol: float = structural()
    limits: Any = runtime(default=None)
    limits_after: Any = runtime(default=None)
    method: str = structural(default="min_norm")

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ConfigError(
                f"distribution method {self.method!r}: valid are {', '.join(METHODS)}"
            )
        n = np.size(self.weights_inv)
        for name in ("limits", "limits_after"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.full(n, np.inf))
        if self.method == "bounded_qp":
            for name in ("limits", "limits_after"):
                lim = np.asarray(getattr(self, name), dtype=float)
                if lim.shape != (n,) or not np.all(np.isfinite(lim)) or np.any(lim <= 0):
                    raise ConfigError(
                        f"bounded_qp needs {n} finite torque limits > 0 ({name}), got {lim.tolist()}"
                    )

    @staticmethod
    def build(
        n_act: int,
        rank_rtol: float,
        weights: Any = None,
        active_after: Any = None,
        failed_from: float = -np.inf,
        method: str = "min_norm",
        limits: Any = None,
        limits_after: Any = None,
    ) -> DistributionParams:
        """From the positive weight diagonal (default ones), a boolean working mask (default all) and the limits.

        ``limits`` default to ``inf`` (no limit); ``limits_after`` to ``limits``.
        """
        w = np.ones(n_act) if weights is None else np.asarray(weights, dtype=float)
        mask = np.ones(n_act) if active_after is None else np.asarray(active_after, dtype=float)
        lim = np.full(n_act, np.inf) if limits is None else np.asarray(limits, dtype=float)
        after = lim if limits_after is None else np.asarray(limits_after, dtype=float)
        return DistributionParams(
            1.0 / w, mask, float(failed_from), float(rank_rtol), lim.copy(), after.copy(), method
        )

    @staticmethod
    def template(n_act: int, rank_rtol: float, method: str = "min_norm") -> DistributionParams:
        """Ones and no failure, of the right shapes (slot layout)."""
        return DistributionParams(
            np.ones(n_act),
            np.ones(n_act),
            np.inf,
            float(rank_rtol),
            np.ones(n_act),
            np.ones(n_act),
            method,
        )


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
    factor, _ = xp.factor_spd(G)
    D = xp.pivots(factor, xp.rows(G))
    ok = xp.vmin(D) > rank_rtol * xp.vmax(xp.diagonal(G))
    tau = winv * xp.mv(J, xp.solve_factored(factor, F))
    return tau, ok


def _clamp_patterns(n_act: int, clamped: range) -> list[tuple[float, ...]]:
    """Signs per actuator (``+1``/``−1`` clamped at ``±l``, ``0`` free) with a clamped count in ``clamped``."""
    out = []
    for k in clamped:
        for idx in combinations(range(n_act), k):
            for signs in product((1.0, -1.0), repeat=k):
                c = [0.0] * n_act
                for i, s in zip(idx, signs, strict=True):
                    c[i] = s
                out.append(tuple(c))
    return out


def _within(xp: Any, tau: Any, lim: Any, idx: list[int]) -> Any:
    """Entries ``idx`` of ``tau`` finite and within their limits."""
    if not idx:
        return True
    t, lo = xp.take(tau, idx), xp.take(lim, idx)
    return xp.logical_and(xp.isfinite(t), xp.vmax(xp.fabs(t) - lo * (1.0 + BOUND_RTOL)) <= 0.0)


def bounded_torque(
    xp: Any, J: Any, F: Any, winv: Any, lim: Any, rank_rtol: float
) -> tuple[Any, Any]:
    """``(τ, exact)``: minimum weighted norm torques within the limits (see the module text).

    Args:
        J: Actuation Jacobian, (n_act, n_task).
        F: Task wrench, (n_task,) [N, N m].
        winv: Inverse weights, 0 for an actuator not to use, (n_act,).
        lim: Torque limits > 0 (0 for an actuator not to use), (n_act,) [N m].
        rank_rtol: Relative pivot tolerance of the splits' singularity test.

    Returns:
        ``τ`` (n_act,) with ``|τ_i| ≤ lim_i`` and ``exact``: ``Jᵀτ = F`` is
        met (otherwise ``τ`` minimizes ``‖Jᵀτ − F‖`` within the limits).
    """
    n_act, n_task = xp.rows(J), xp.size(F)
    Jt = xp.tr(J)
    use = xp.where(winv > 0.0, xp.full(n_act, 1.0), xp.zeros(n_act))
    wdiag = use / xp.where(winv > 0.0, winv, xp.full(n_act, 1.0))  # W on the used actuators
    lim = use * lim
    best, best_cost, exact = xp.zeros(n_act), xp.inf, False
    for k, pattern in enumerate(_clamp_patterns(n_act, range(max(n_act - n_task, 0) + 1))):
        c = xp.stack(list(pattern))
        free_idx = [i for i, s in enumerate(pattern) if s == 0.0]
        free = xp.stack([1.0 if s == 0.0 else 0.0 for s in pattern])
        tau_c = c * lim
        tau_f, ok = min_norm_torque(xp, J, F - xp.mv(Jt, tau_c), winv * free, rank_rtol)
        tau = tau_c + tau_f
        valid = xp.logical_and(ok, _within(xp, tau, lim, free_idx))
        cost = xp.dot(wdiag * tau, tau)
        if k == 0:
            plain = valid  # within the limits: the optimum (no other candidate may win)
        better = xp.logical_and(
            xp.logical_and(valid, cost < best_cost), xp.logical_not(plain) if k else True
        )
        best = xp.where(better, tau, best)
        best_cost = xp.where(better, cost, best_cost)
        exact = xp.logical_or(exact, valid)
        if not xp.branch_taken(xp.logical_not(plain)):
            break
    if xp.branch_taken(xp.logical_not(exact)):
        ls, ls_res = xp.zeros(n_act), xp.inf
        for pattern in _clamp_patterns(n_act, range(n_act, max(n_act - n_task, 0), -1)):
            free_idx = [i for i, s in enumerate(pattern) if s == 0.0]
            # an unused actuator free (singular) or clamped at -0 (a duplicate) cannot win
            moot = [i for i, s in enumerate(pattern) if s <= 0.0]
            if not xp.branch_taken(xp.vsum(xp.take(1.0 - use, moot)) <= 0.0 if moot else True):
                continue
            c = xp.stack(list(pattern))
            tau_c = c * lim
            r = xp.mv(Jt, tau_c) - F
            if free_idx:
                Jf = xp.scale_rows(xp.take(J, free_idx), xp.take(use, free_idx))
                N = xp.mm(Jf, xp.tr(Jf))
                factor, _ = xp.factor_spd(N)
                D = xp.pivots(factor, xp.rows(N))
                ok = xp.vmin(D) > rank_rtol * xp.vmax(xp.diagonal(N))
                zf = -xp.solve_factored(factor, xp.mv(Jf, r))
                tau = tau_c + xp.scatter(n_act, free_idx, zf)
                valid = xp.logical_and(ok, _within(xp, tau, lim, free_idx))
            else:
                tau, valid = tau_c, True
            e = xp.mv(Jt, tau) - F
            res = xp.dot(e, e)
            better = xp.logical_and(valid, res < ls_res)
            ls = xp.where(better, tau, ls)
            ls_res = xp.where(better, res, ls_res)
        best = xp.where(exact, best, ls)
    return xp.clip(best, -lim, lim), exact


def distribute(xp: Any, p: DistributionParams, t: Any, J: Any, F: Any) -> tuple[Any, Any]:
    """``(τ, ok)`` of :func:`min_norm_torque` over the actuators working at ``t``.

    With ``p.method == "bounded_qp"``: :func:`distribute_bounded`'s ``τ`` and
    ``ok`` always true (the bounded law has no singular case: it falls back
    to the closest wrench).
    """
    if p.method == "bounded_qp":
        tau, _ = distribute_bounded(xp, p, t, J, F)
        return tau, xp.logical_or(xp.isfinite(tau), True)
    winv = active_mask(xp, p, t) * p.weights_inv
    return min_norm_torque(xp, J, F, winv, p.rank_rtol)


def limits_at(xp: Any, p: DistributionParams, t: Any) -> Any:
    """The torque limits at ``t``: ``limits``, from ``failed_from`` on ``limits_after``, (n_act,)."""
    failed_now = t + FAULT_TIME_EPS >= p.failed_from
    return xp.where(failed_now, p.limits_after, p.limits)


def distribute_bounded(xp: Any, p: DistributionParams, t: Any, J: Any, F: Any) -> tuple[Any, Any]:
    """``(τ, exact)`` of :func:`bounded_torque` over the actuators working at ``t`` within :func:`limits_at`."""
    m = active_mask(xp, p, t)
    return bounded_torque(xp, J, F, m * p.weights_inv, limits_at(xp, p, t), p.rank_rtol)


__all__ = [
    "BOUND_RTOL",
    "FAULT_TIME_EPS",
    "METHODS",
    "DistributionParams",
    "active_mask",
    "bounded_torque",
    "distribute",
    "distribute_bounded",
    "limits_at",
    "min_norm_torque",
]
