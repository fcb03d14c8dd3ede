r"""Online environment estimator for a force-controlled axis.

The paper divides the desired force by "the online measurement of
environment stiffness" to get the desired position (Sec. 3) but does not say
how ``K_e`` is measured. This module estimates it from the contact data of
one axis, with the environment model of paper eq. (44)

.. math::

    F = M_e \ddot\delta + B_e \dot\delta + K_e \delta, \qquad
    \delta = x - x_{env},

where ``F`` is the force the end-effector exerts on the environment
(DESIGN.md convention, ``F > 0`` when pushing in).

Why the regressor needs damping and inertia
-------------------------------------------
A plain fit ``F ≈ K̂_e δ`` is biased whenever the contact moves. For
``δ = δ_0 + a \sin ωt`` it converges to

.. math::

    \hat K_e = \frac{K_e \delta_0^2 + (K_e - M_e ω^2)\, a^2/2}{\delta_0^2 + a^2/2},

which for the paper's ``M_e = 0.5``, ``K_e = 10`` and 1 Hz motion
(``M_e ω² = 19.7 > K_e``) is *negative* for small preload ``δ_0`` (the
damping term is in quadrature and averages out). So the regressor is
``φ = [δ, δ̇, δ̈]`` and ``θ = (K_e, B_e, M_e)``.

State-variable filter (no numeric differentiation)
--------------------------------------------------
``δ̈`` is not measured. Both ``F`` and ``δ`` pass through the same stable
filter ``H(s) = λ² / (s + λ)²``; since ``H`` is linear and time-invariant,
``F_f = M_e δ̈_f + B_e δ̇_f + K_e δ_f`` holds for the filtered signals (after
the initial transient, which decays like ``t e^{-λt}``). With the filter
states ``ξ = [δ_f, δ̇_f]``,

.. math::

    \dot\xi_1 = \xi_2, \quad \dot\xi_2 = λ^2 (\delta - \xi_1) - 2λ \xi_2,
    \qquad \ddot\delta_f = λ^2 (\delta - \xi_1) - 2λ \xi_2,

so ``δ_f``, ``δ̇_f``, ``δ̈_f`` come exactly from the states and the current
sample. Discretization is exact for the interpolated input between two
samples: ``δ`` as the cubic Hermite polynomial through ``(δ, δ̇)`` at both
ends (this is where the measured ``δ̇`` is used), ``F`` as the straight line
between its samples. With ``u(s) = \sum_j u^{(j)}(0) s^j / j!`` on the
interval, one matrix exponential of the 6×6 chain

.. math::

    \exp\left(\begin{bmatrix} A & b & 0 & 0 & 0 \\ 0 & 0 & 1 & 0 & 0 \\
    0 & 0 & 0 & 1 & 0 \\ 0 & 0 & 0 & 0 & 1 \\ 0 & 0 & 0 & 0 & 0\end{bmatrix} h\right)
    = \begin{bmatrix} \Phi & G_0 & G_1 & G_2 & G_3 \\ 0 & \cdots \end{bmatrix},
    \qquad \xi(h) = \Phi \xi(0) + \sum_j G_j u^{(j)}(0)

gives the update (recomputed only when ``dt`` changes).

Recursive least squares with exponential forgetting
---------------------------------------------------
With ``y = F_f`` and forgetting factor ``μ ∈ (0, 1]``:

.. math::

    K = \frac{P φ}{μ + φ^T P φ}, \quad
    θ \leftarrow θ + K (y - φ^T θ), \quad
    P \leftarrow (P - K φ^T P) / μ.

Anti-windup: if dividing by ``μ`` would push ``trace(P)`` above
``covariance_max`` the step uses ``μ = 1`` (without excitation forgetting
would otherwise blow ``P`` up exponentially). Updates start ``10/λ`` s after
the first sample (filter transient). :attr:`StiffnessEstimator.estimate` is
``max(K̂_e, stiffness_lower_bound)``, so the impedance filter can divide by it.

Identifiability: at rest (``δ̇ = δ̈ = 0``, e.g. steady force control) only
``K_e`` is excited, which is the parameter force control needs. A pure
sinusoid ``δ = a \sin ωt`` (no preload) excites only ``K_e - M_e ω²`` and
``B_e``; separating ``K_e`` from ``M_e`` needs a preload or a second
frequency.

The update is the law :func:`ccrobot.laws.estimator.estimator_step` (the
compiled engine traces :func:`~ccrobot.laws.estimator.estimator_update`, the
same step with the first sample selected by ``where``); its parameters come
from :meth:`StiffnessEstimatorConfig.law_params`. :class:`StiffnessEstimator`
validates inputs and holds the state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.estimator import (
    EstimatorParams,
    EstimatorState,
    estimator_initial_state,
    estimator_restart,
    estimator_start,
    estimator_step,
    stiffness_estimate,
)

FloatArray = NDArray[np.float64]

#: Environment models: name -> number of parameters (K_e, B_e, M_e)[:p].
ESTIMATOR_MODELS = {"mass_spring_damper": 3, "spring_damper": 2, "spring": 1}


def _check_real(
    name: str,
    value: object,
    *,
    lo: float,
    lo_open: bool,
    hi: float | None = None,
    hi_open: bool = False,
    valid: str,
) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ConfigError(f"{name}: got {value!r}; must be a number {valid}")
    v = float(value)
    bad = not math.isfinite(v) or v < lo or (lo_open and v == lo)
    if hi is not None:
        bad = bad or v > hi or (hi_open and v == hi)
    if bad:
        raise ConfigError(f"{name}: got {value!r}; must be {valid}")
    return v


@dataclass(frozen=True)
class StiffnessEstimatorConfig:
    """Settings of :class:`StiffnessEstimator`.

    Attributes:
        initial_stiffness: Initial ``K̂_e > 0`` [N/m].
        stiffness_lower_bound: Floor ``> 0`` of :attr:`StiffnessEstimator.estimate` [N/m].
        forgetting_factor: ``μ ∈ (0, 1]`` (1 = no forgetting; memory ≈
            ``dt / (1 - μ)`` s).
        initial_covariance: ``P(0) = p0 I``, ``p0 > 0``.
        filter_bandwidth: ``λ > 0`` of ``H(s) = λ²/(s+λ)²`` [rad/s]; choose it
            above the contact motion's frequencies.
        model: One of :data:`ESTIMATOR_MODELS` (``"spring"`` is the naive,
            biased ``F ≈ K̂_e δ`` fit, kept for comparison).
        initial_damping: Initial ``B̂_e`` [N s/m] (any finite value).
        initial_inertia: Initial ``M̂_e`` [kg] (any finite value).
        covariance_max: Anti-windup bound on ``trace(P)``, ``>= initial_covariance``.
    """

    initial_stiffness: float = 50.0
    stiffness_lower_bound: float = 1.0
    forgetting_factor: float = 0.999
    initial_covariance: float = 1.0e4
    filter_bandwidth: float = 50.0
    model: str = "mass_spring_damper"
    initial_damping: float = 0.0
    initial_inertia: float = 0.0
    covariance_max: float = 1.0e8

    def __post_init__(self) -> None:
        fields = {
            "initial_stiffness": _check_real(
                "initial_stiffness",
                self.initial_stiffness,
                lo=0.0,
                lo_open=True,
                valid="finite and > 0 [N/m]",
            ),
            "stiffness_lower_bound": _check_real(
                "stiffness_lower_bound",
                self.stiffness_lower_bound,
                lo=0.0,
                lo_open=True,
                valid="finite and > 0 [N/m]",
            ),
            "forgetting_factor": _check_real(
                "forgetting_factor",
                self.forgetting_factor,
                lo=0.0,
                lo_open=True,
                hi=1.0,
                valid="in (0, 1]",
            ),
            "initial_covariance": _check_real(
                "initial_covariance",
                self.initial_covariance,
                lo=0.0,
                lo_open=True,
                valid="finite and > 0",
            ),
            "filter_bandwidth": _check_real(
                "filter_bandwidth",
                self.filter_bandwidth,
                lo=0.0,
                lo_open=True,
                valid="finite and > 0 [rad/s]",
            ),
            "initial_damping": _check_real(
                "initial_damping",
                self.initial_damping,
                lo=-math.inf,
                lo_open=False,
                valid="finite [N s/m]",
            ),
            "initial_inertia": _check_real(
                "initial_inertia",
                self.initial_inertia,
                lo=-math.inf,
                lo_open=False,
                valid="finite [kg]",
            ),
        }
        fields["covariance_max"] = _check_real(
            "covariance_max",
            self.covariance_max,
            lo=fields["initial_covariance"],
            lo_open=False,
            valid=f"finite and >= initial_covariance ({self.initial_covariance})",
        )
        if self.model not in ESTIMATOR_MODELS:
            raise ConfigError(f"model: got {self.model!r}; valid: {', '.join(ESTIMATOR_MODELS)}")
        for name, value in fields.items():
            object.__setattr__(self, name, value)

    @property
    def n_params(self) -> int:
        """Number of estimated parameters (3, 2 or 1)."""
        return ESTIMATOR_MODELS[self.model]

    def law_params(self, dt: float) -> EstimatorParams:
        """The estimator law's parameters for the sample time ``dt`` [s] (discretization included)."""
        return EstimatorParams.build(
            self.filter_bandwidth,
            self.forgetting_factor,
            self.covariance_max,
            self.stiffness_lower_bound,
            dt,
            self.n_params,
        )

    def initial_state(self) -> EstimatorState:
        """The estimator law's state at :meth:`StiffnessEstimator.reset`."""
        theta0 = (self.initial_stiffness, self.initial_damping, self.initial_inertia)
        return estimator_initial_state(theta0[: self.n_params], self.initial_covariance)


class StiffnessEstimator:
    """RLS estimate of ``θ = (K_e, B_e, M_e)`` on one contact axis.

    See the module docstring for the model, the state-variable filter and the
    update. Call :meth:`update` once per control tick while in contact.

    Args:
        config: Estimator settings.
    """

    def __init__(self, config: StiffnessEstimatorConfig | None = None) -> None:
        self._config = config if config is not None else StiffnessEstimatorConfig()
        self._p = self._config.n_params
        self._params: EstimatorParams | None = None  # built for the first sample interval
        self._state = self._config.initial_state()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Restore the initial estimate and covariance and restart the filters."""
        self._state = self._config.initial_state()

    def restart_filters(self) -> None:
        """Restart the state-variable filters (keep θ, P), e.g. at a new contact.

        The next :meth:`update` re-initializes the filters at rest on its
        sample, and RLS updates pause for ``10/λ`` s.
        """
        self._state = estimator_restart(self._state)

    def params_for(self, dt: float) -> EstimatorParams:
        """The law's parameters for the sample interval ``dt`` (rebuilt only when ``dt`` changes)."""
        p = self._params
        if p is None or abs(dt - p.dt) > 1e-12 * dt:
            p = self._params = self._config.law_params(dt)
        return p

    # ------------------------------------------------------------------ properties
    @property
    def config(self) -> StiffnessEstimatorConfig:
        return self._config

    @property
    def state(self) -> EstimatorState:
        """The law's state (:class:`ccrobot.laws.estimator.EstimatorState`; arrays are copies)."""
        st = self._state
        return st._replace(theta=st.theta.copy(), P=st.P.copy())

    @property
    def estimate(self) -> float:
        """``max(K̂_e, stiffness_lower_bound)`` [N/m], safe to divide by."""
        return float(stiffness_estimate(NUMPY, self._state, self._config.stiffness_lower_bound))

    @property
    def stiffness(self) -> float:
        """Raw (unbounded) ``K̂_e`` [N/m]."""
        return float(self._state.theta[0])

    @property
    def damping(self) -> float:
        """``B̂_e`` [N s/m] (0 if the model has no damping)."""
        return float(self._state.theta[1]) if self._p >= 2 else 0.0

    @property
    def inertia(self) -> float:
        """``M̂_e`` [kg] (0 if the model has no inertia)."""
        return float(self._state.theta[2]) if self._p >= 3 else 0.0

    @property
    def theta(self) -> FloatArray:
        """``(K̂_e, B̂_e, M̂_e)``, shape (3,), zeros for unmodelled terms (copy)."""
        out = np.zeros(3)
        out[: self._p] = self._state.theta
        return out

    @property
    def covariance(self) -> FloatArray:
        """RLS covariance ``P``, (p, p) (copy)."""
        return self._state.P.copy()

    @property
    def filtered_signals(self) -> tuple[float, float, float, float]:
        """Last ``(δ_f, δ̇_f, δ̈_f, F_f)`` of the state-variable filter."""
        st = self._state
        return float(st.xd1), float(st.xd2), float(st.ddf), float(st.xf1)

    @property
    def n_updates(self) -> int:
        """RLS updates since the last filter restart."""
        return int(self._state.n_updates)

    # ------------------------------------------------------------------ update
    def update(self, delta: float, delta_dot: float, F: float, dt: float) -> float:
        """Feed one sample and return :attr:`estimate`.

        Args:
            delta: Penetration ``δ = x - x_env`` [m].
            delta_dot: ``δ̇`` [m/s].
            F: Measured force the end-effector exerts on the environment
                along the axis [N].
            dt: Time since the previous sample [s] (> 0).
        """
        d1, v1, f1 = float(delta), float(delta_dot), float(F)
        if not self._state.started:
            self._state = estimator_start(NUMPY, self._state, d1, v1, f1)
            return self.estimate
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ConfigError(f"dt: got {dt!r}; the sample interval must be finite and > 0 [s]")
        self._state = estimator_step(NUMPY, self.params_for(dt), self._state, d1, v1, f1)
        return self.estimate


__all__ = ["ESTIMATOR_MODELS", "StiffnessEstimator", "StiffnessEstimatorConfig"]
