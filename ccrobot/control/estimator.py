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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from ccrobot.errors import ConfigError

FloatArray = NDArray[np.float64]

#: Environment models: name -> number of parameters (K_e, B_e, M_e)[:p].
ESTIMATOR_MODELS = {"mass_spring_damper": 3, "spring_damper": 2, "spring": 1}

#: Filter settling before the first RLS update, in units of 1/λ.
_WARMUP_TIME_CONSTANTS = 10.0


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


class StiffnessEstimator:
    """RLS estimate of ``θ = (K_e, B_e, M_e)`` on one contact axis.

    See the module docstring for the model, the state-variable filter and the
    update. Call :meth:`update` once per control tick while in contact.

    Args:
        config: Estimator settings.
    """

    def __init__(self, config: StiffnessEstimatorConfig | None = None) -> None:
        self._config = config if config is not None else StiffnessEstimatorConfig()
        p = self._config.n_params
        self._p = p
        self._lam = self._config.filter_bandwidth
        self._mu = self._config.forgetting_factor
        self._cov_max = self._config.covariance_max
        self._warmup = _WARMUP_TIME_CONSTANTS / self._lam
        self._theta = np.zeros(p)
        self._P = np.zeros((p, p))
        self._phi = np.zeros(p)
        self._Pphi = np.zeros(p)
        self._gain = np.zeros(p)
        self._outer = np.zeros((p, p))
        self._dt_cached = -1.0
        self._disc: tuple[float, ...] = ()
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Restore the initial estimate and covariance and restart the filters."""
        cfg = self._config
        self._theta[:] = (cfg.initial_stiffness, cfg.initial_damping, cfg.initial_inertia)[
            : self._p
        ]
        self._P[:] = cfg.initial_covariance * np.eye(self._p)
        self.restart_filters()

    def restart_filters(self) -> None:
        """Restart the state-variable filters (keep θ, P), e.g. at a new contact.

        The next :meth:`update` re-initializes the filters at rest on its
        sample, and RLS updates pause for ``10/λ`` s.
        """
        self._started = False
        self._t_filter = 0.0
        self._d_prev = 0.0
        self._v_prev = 0.0
        self._f_prev = 0.0
        self._xd1 = self._xd2 = 0.0  # δ filter states (δ_f, δ̇_f)
        self._xf1 = self._xf2 = 0.0  # F filter states (F_f, Ḟ_f)
        self._dd_f = 0.0
        self._n_updates = 0

    def _discretize(self, dt: float) -> None:
        lam = self._lam
        M = np.zeros((6, 6))
        M[0, 1] = 1.0
        M[1, 0] = -lam * lam
        M[1, 1] = -2.0 * lam
        M[1, 2] = lam * lam
        M[2, 3] = 1.0
        M[3, 4] = 1.0
        M[4, 5] = 1.0
        E = scipy.linalg.expm(M * dt)
        self._disc = tuple(float(v) for v in E[:2, :].ravel())
        self._dt_cached = dt

    # ------------------------------------------------------------------ properties
    @property
    def config(self) -> StiffnessEstimatorConfig:
        return self._config

    @property
    def estimate(self) -> float:
        """``max(K̂_e, stiffness_lower_bound)`` [N/m], safe to divide by."""
        return max(float(self._theta[0]), self._config.stiffness_lower_bound)

    @property
    def stiffness(self) -> float:
        """Raw (unbounded) ``K̂_e`` [N/m]."""
        return float(self._theta[0])

    @property
    def damping(self) -> float:
        """``B̂_e`` [N s/m] (0 if the model has no damping)."""
        return float(self._theta[1]) if self._p >= 2 else 0.0

    @property
    def inertia(self) -> float:
        """``M̂_e`` [kg] (0 if the model has no inertia)."""
        return float(self._theta[2]) if self._p >= 3 else 0.0

    @property
    def theta(self) -> FloatArray:
        """``(K̂_e, B̂_e, M̂_e)``, shape (3,), zeros for unmodelled terms (copy)."""
        out = np.zeros(3)
        out[: self._p] = self._theta
        return out

    @property
    def covariance(self) -> FloatArray:
        """RLS covariance ``P``, (p, p) (copy)."""
        return self._P.copy()

    @property
    def filtered_signals(self) -> tuple[float, float, float, float]:
        """Last ``(δ_f, δ̇_f, δ̈_f, F_f)`` of the state-variable filter."""
        return self._xd1, self._xd2, self._dd_f, self._xf1

    @property
    def n_updates(self) -> int:
        """RLS updates since the last filter restart."""
        return self._n_updates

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
        d1 = float(delta)
        v1 = float(delta_dot)
        f1 = float(F)
        lam = self._lam
        if not self._started:
            # Start at rest on the first sample (transient removed by the warm-up).
            self._xd1, self._xd2 = d1, 0.0
            self._xf1, self._xf2 = f1, 0.0
            self._d_prev, self._v_prev, self._f_prev = d1, v1, f1
            self._dd_f = 0.0
            self._started = True
            return self.estimate
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ConfigError(f"dt: got {dt!r}; the sample interval must be finite and > 0 [s]")
        if abs(dt - self._dt_cached) > 1e-12 * dt:
            self._discretize(dt)
        p00, p01, g00, g01, g02, g03, p10, p11, g10, g11, g12, g13 = self._disc

        # δ: cubic Hermite between (δ, δ̇) samples; derivatives at the interval start.
        d0, v0 = self._d_prev, self._v_prev
        slope = (d1 - d0) / dt
        u2 = 2.0 * (3.0 * slope - 2.0 * v0 - v1) / dt  # δ''(0)
        u3 = 6.0 * (-2.0 * slope + v0 + v1) / (dt * dt)  # δ'''(0)
        x1, x2 = self._xd1, self._xd2
        self._xd1 = p00 * x1 + p01 * x2 + g00 * d0 + g01 * v0 + g02 * u2 + g03 * u3
        self._xd2 = p10 * x1 + p11 * x2 + g10 * d0 + g11 * v0 + g12 * u2 + g13 * u3
        self._dd_f = lam * lam * (d1 - self._xd1) - 2.0 * lam * self._xd2
        # F: linear between samples.
        f0 = self._f_prev
        fs = (f1 - f0) / dt
        x1, x2 = self._xf1, self._xf2
        self._xf1 = p00 * x1 + p01 * x2 + g00 * f0 + g01 * fs
        self._xf2 = p10 * x1 + p11 * x2 + g10 * f0 + g11 * fs
        self._d_prev, self._v_prev, self._f_prev = d1, v1, f1

        self._t_filter += dt
        if self._t_filter >= self._warmup:
            self._rls(self._xf1)
        return self.estimate

    def _rls(self, y: float) -> None:
        phi, P, Pphi, gain, outer, theta = (
            self._phi,
            self._P,
            self._Pphi,
            self._gain,
            self._outer,
            self._theta,
        )
        p = self._p
        phi[0] = self._xd1
        if p >= 2:
            phi[1] = self._xd2
        if p >= 3:
            phi[2] = self._dd_f
        np.dot(P, phi, out=Pphi)
        denom = self._mu + float(phi @ Pphi)
        np.divide(Pphi, denom, out=gain)
        theta += gain * (y - float(phi @ theta))
        np.outer(gain, Pphi, out=outer)
        P -= outer
        # Keep P symmetric against round-off.
        np.add(P, P.T, out=outer)
        np.multiply(outer, 0.5, out=P)
        if self._mu < 1.0 and float(np.trace(P)) / self._mu <= self._cov_max:
            P /= self._mu
        self._n_updates += 1


__all__ = ["ESTIMATOR_MODELS", "StiffnessEstimator", "StiffnessEstimatorConfig"]
