r"""Online environment estimation on one contact axis (state-variable filter + RLS), written once.

Model (paper eq. 44): ``F = M_e δ̈ + B_e δ̇ + K_e δ`` with ``δ = x − x_env``;
``θ = (K_e, B_e, M_e)[:p]`` from the regressor ``φ = [δ_f, δ̇_f, δ̈_f][:p]``
of the signals filtered by ``H(s) = λ² / (s + λ)²``:

.. math::

    \dot\xi_1 = \xi_2, \quad \dot\xi_2 = λ^2 (u - \xi_1) - 2λ \xi_2, \qquad
    \xi(h) = \Phi \xi(0) + \sum_{j=0}^{3} G_j u^{(j)}(0),

exact for ``δ`` interpolated by the cubic Hermite polynomial through
``(δ, δ̇)`` at both sample ends and ``F`` by the straight line; ``δ̈_f =
λ²(δ − δ_f) − 2λ δ̇_f``. Recursive least squares with forgetting ``μ``:

.. math::

    K = \frac{P φ}{μ + φ^T P φ}, \quad θ \leftarrow θ + K (F_f - φ^T θ), \quad
    P \leftarrow \operatorname{sym}(P - K φ^T P) / μ,

where the division by ``μ`` is skipped when it would push ``trace(P)`` above
``covariance_max`` (anti-windup); updates start ``10/λ`` s after the first
sample (the filter transient). The estimate handed to the impedance filter
is ``max(K̂_e, lower bound)``. The discussion (bias of the naive fit,
identifiability) is in :mod:`ccrobot.control.estimator`, the validated
stateful wrapper.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg

from ccrobot.laws.params import runtime, structural

#: Filter settling before the first RLS update, in units of 1/λ.
WARMUP_TIME_CONSTANTS = 10.0


@dataclass(frozen=True)
class EstimatorParams:
    """Estimator settings and the exact filter discretization for one sample time.

    Attributes:
        Phi: ``Φ`` (2, 2) of the filter over one sample.
        G: ``[G_0 G_1 G_2 G_3]`` (2, 4): response to the input and its first three derivatives.
        bandwidth: ``λ`` [rad/s].
        forgetting: ``μ ∈ (0, 1]``.
        covariance_max: Anti-windup bound on ``trace(P)``.
        warmup: Filter time before the first RLS update, ``10/λ`` [s].
        lower_bound: Floor of the estimate handed to the impedance filter [N/m].
        dt: Sample time ``h`` the discretization is for [s].
        n_params: Estimated parameters (1: ``K_e``; 2: ``+B_e``; 3: ``+M_e``).
    """

    Phi: Any = runtime()
    G: Any = runtime()
    bandwidth: Any = runtime()
    forgetting: Any = runtime()
    covariance_max: Any = runtime()
    warmup: Any = runtime()
    lower_bound: Any = runtime()
    dt: Any = runtime()
    n_params: int = structural(default=3)

    @staticmethod
    def build(
        bandwidth: float,
        forgetting: float,
        covariance_max: float,
        lower_bound: float,
        dt: float,
        n_params: int = 3,
    ) -> EstimatorParams:
        """The discretization by one matrix exponential of the 6×6 chain (filter + input polynomial).

        .. math::

            \\exp\\left(\\begin{bmatrix} A & b & 0 & 0 & 0 \\\\ 0 & 0 & 1 & 0 & 0 \\\\
            0 & 0 & 0 & 1 & 0 \\\\ 0 & 0 & 0 & 0 & 1 \\\\ 0 & 0 & 0 & 0 & 0\\end{bmatrix} h\\right)
            = \\begin{bmatrix} \\Phi & G_0 & G_1 & G_2 & G_3 \\\\ 0 & \\cdots \\end{bmatrix}
        """
        lam = float(bandwidth)
        M = np.zeros((6, 6))
        M[0, 1] = 1.0
        M[1, 0] = -lam * lam
        M[1, 1] = -2.0 * lam
        M[1, 2] = lam * lam
        M[2, 3] = 1.0
        M[3, 4] = 1.0
        M[4, 5] = 1.0
        E = scipy.linalg.expm(M * float(dt))
        return EstimatorParams(
            np.array(E[:2, :2]),
            np.array(E[:2, 2:]),
            lam,
            float(forgetting),
            float(covariance_max),
            WARMUP_TIME_CONSTANTS / lam,
            float(lower_bound),
            float(dt),
            int(n_params),
        )

    @staticmethod
    def template(n_params: int = 3) -> EstimatorParams:
        """Zeros of the right shapes (slot layout)."""
        return EstimatorParams(
            np.zeros((2, 2)), np.zeros((2, 4)), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, n_params
        )


class EstimatorState(NamedTuple):
    """The estimator between two samples (scalars, ``theta`` (p,), ``P`` (p, p)).

    Attributes:
        started: 1.0 once the filters have their first sample.
        t: Filter time since that sample [s].
        d, v, f: Previous sample of ``δ``, ``δ̇``, ``F``.
        xd1, xd2: ``δ`` filter states (``δ_f``, ``δ̇_f``).
        xf1, xf2: ``F`` filter states (``F_f``, ``Ḟ_f``).
        ddf: ``δ̈_f`` at the previous sample.
        theta: ``θ̂``.
        P: RLS covariance.
        n_updates: RLS updates since the filters started.
    """

    started: Any
    t: Any
    d: Any
    v: Any
    f: Any
    xd1: Any
    xd2: Any
    xf1: Any
    xf2: Any
    ddf: Any
    theta: Any
    P: Any
    n_updates: Any


def estimator_initial_state(theta0: Sequence[float], covariance: float) -> EstimatorState:
    """Filters not started, ``θ̂ = theta0``, ``P = covariance · I`` (numeric)."""
    theta = np.array(theta0, dtype=float)
    P = float(covariance) * np.eye(theta.shape[0])
    return EstimatorState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, theta, P, 0.0)


def estimator_restart(state: EstimatorState) -> EstimatorState:
    """The filters restarted (``θ̂``, ``P`` kept): the next sample starts them at rest."""
    return EstimatorState(
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, state.theta, state.P, 0.0
    )


def estimator_start(
    xp: Any, state: EstimatorState, delta: Any, delta_dot: Any, F: Any
) -> EstimatorState:
    """The first sample: the filters start at rest on it (the transient is removed by the warm-up)."""
    return state._replace(
        started=1.0, d=delta, v=delta_dot, f=F, xd1=delta, xd2=0.0, xf1=F, xf2=0.0, ddf=0.0
    )


def rls_update(
    xp: Any, p: EstimatorParams, theta: Any, P: Any, regressor: Sequence[Any], y: Any
) -> tuple[Any, Any]:
    """One RLS step with forgetting and anti-windup: ``(θ̂, P)`` after the sample ``(φ, y)``."""
    phi = xp.stack(list(regressor)[: p.n_params])
    Pphi = xp.mv(P, phi)
    denom = p.forgetting + xp.dot(phi, Pphi)
    gain = Pphi / denom
    theta = theta + gain * (y - xp.dot(phi, theta))
    Pn = P - xp.outer(gain, Pphi)
    Pn = (Pn + xp.tr(Pn)) * 0.5  # symmetric against round-off
    shrink = xp.logical_and(p.forgetting < 1.0, xp.trace(Pn) / p.forgetting <= p.covariance_max)
    return theta, xp.where(shrink, Pn / p.forgetting, Pn)


def estimator_step(
    xp: Any, p: EstimatorParams, state: EstimatorState, delta: Any, delta_dot: Any, F: Any
) -> EstimatorState:
    """A sample after the first (filters started): filters over ``p.dt``, then RLS once warm."""
    h, lam = p.dt, p.bandwidth
    p00, p01, p10, p11 = p.Phi[0, 0], p.Phi[0, 1], p.Phi[1, 0], p.Phi[1, 1]
    g00, g01, g02, g03 = p.G[0, 0], p.G[0, 1], p.G[0, 2], p.G[0, 3]
    g10, g11, g12, g13 = p.G[1, 0], p.G[1, 1], p.G[1, 2], p.G[1, 3]
    d1, v1, f1 = delta, delta_dot, F
    # δ: cubic Hermite between (δ, δ̇) samples; derivatives at the interval start.
    d0, v0 = state.d, state.v
    slope = (d1 - d0) / h
    u2 = 2.0 * (3.0 * slope - 2.0 * v0 - v1) / h  # δ''(0)
    u3 = 6.0 * (-2.0 * slope + v0 + v1) / (h * h)  # δ'''(0)
    x1, x2 = state.xd1, state.xd2
    xd1 = p00 * x1 + p01 * x2 + g00 * d0 + g01 * v0 + g02 * u2 + g03 * u3
    xd2 = p10 * x1 + p11 * x2 + g10 * d0 + g11 * v0 + g12 * u2 + g13 * u3
    ddf = lam * lam * (d1 - xd1) - 2.0 * lam * xd2
    # F: linear between samples.
    f0 = state.f
    fs = (f1 - f0) / h
    y1, y2 = state.xf1, state.xf2
    xf1 = p00 * y1 + p01 * y2 + g00 * f0 + g01 * fs
    xf2 = p10 * y1 + p11 * y2 + g10 * f0 + g11 * fs
    t = state.t + h
    theta, P = rls_update(xp, p, state.theta, state.P, (xd1, xd2, ddf), xf1)
    warm = t >= p.warmup
    return EstimatorState(
        1.0,
        t,
        d1,
        v1,
        f1,
        xd1,
        xd2,
        xf1,
        xf2,
        ddf,
        xp.where(warm, theta, state.theta),
        xp.where(warm, P, state.P),
        state.n_updates + xp.where(warm, 1.0, 0.0),
    )


def estimator_update(
    xp: Any, p: EstimatorParams, state: EstimatorState, delta: Any, delta_dot: Any, F: Any
) -> EstimatorState:
    """One sample ``(δ, δ̇, F)``: :func:`estimator_start` before the first, else :func:`estimator_step`."""
    started = state.started > 0.5
    run = estimator_step(xp, p, state, delta, delta_dot, F)
    first = estimator_start(xp, state, delta, delta_dot, F)
    return EstimatorState(*(xp.where(started, a, b) for a, b in zip(run, first, strict=True)))


def stiffness_estimate(xp: Any, state: EstimatorState, lower_bound: Any) -> Any:
    """``max(K̂_e, lower_bound)`` [N/m], safe to divide by (``EstimatorParams.lower_bound``)."""
    return xp.maximum(state.theta[0], lower_bound)


__all__ = [
    "WARMUP_TIME_CONSTANTS",
    "EstimatorParams",
    "EstimatorState",
    "estimator_initial_state",
    "estimator_restart",
    "estimator_start",
    "estimator_step",
    "estimator_update",
    "rls_update",
    "stiffness_estimate",
]
