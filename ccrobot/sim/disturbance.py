"""Actuator-torque disturbance ``τ_d(t)`` of paper eq. (5).

.. math:: M(q)\\ddot q + N(q, \\dot q) + \\tau_d = \\tau + \\tau_f,

so ``τ_d`` **subtracts** from the actuator torque: the actuated joints
receive ``τ_sat − τ_d(t)``. It is external to the actuator and therefore not
clipped by saturation. The paper's cases (Section 4) are
``τ_d = 0.2 N m`` (``kind="constant"``) and ``τ_d = 0.2 sin(20πt) N m``
(``kind="sine"``, ``frequency_hz=10``), applied here to every actuator by
default.

Null space. A redundantly actuated robot has actuator-torque patterns that
produce no task wrench: ``Jᵀ τ_d = 0`` for ``τ_d`` along the null vector of
``Jᵀ`` (``RobotModel.null_space_direction``; ``(½, −½, ½, −½)`` on the 4RRR
at home). Such a disturbance only changes the internal (constraint) forces
and does nothing to the motion. The uniform default ``0.2 (1, 1, 1, 1)`` is
not in it: on the 4RRR at home it maps to a pure platform moment
``Jᵀ τ_d ≈ (0, 0, −0.13) N m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import ConfigError

FloatArray = NDArray[np.float64]

DISTURBANCE_KINDS = ("none", "constant", "sine")


@dataclass(frozen=True)
class DisturbanceConfig:
    """``τ_d(t)``: none, constant ``a`` or ``a sin(2π f t + φ)``.

    Attributes:
        kind: One of ``"none"``, ``"constant"``, ``"sine"``.
        amplitude: ``a`` [N m], a scalar (every actuator) or one value per
            actuator (length checked when the plant is built).
        frequency_hz: ``f`` of the sine [Hz], > 0 (paper: 10 Hz).
        phase: ``φ`` of the sine [rad].
    """

    kind: str = "constant"
    amplitude: float | tuple[float, ...] = 0.2
    frequency_hz: float = 10.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in DISTURBANCE_KINDS:
            raise ConfigError(
                f"kind={self.kind!r} is not a disturbance kind; valid: {', '.join(DISTURBANCE_KINDS)}"
            )
        try:
            a = np.array(self.amplitude, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(
                f"amplitude must be a number or a vector, got {self.amplitude!r}"
            ) from None
        if a.ndim > 1 or not np.all(np.isfinite(a)):
            raise ConfigError(
                f"amplitude must be a finite number or vector [N m], got {self.amplitude!r}"
            )
        object.__setattr__(
            self, "amplitude", float(a) if a.ndim == 0 else tuple(float(x) for x in a)
        )
        for name in ("frequency_hz", "phase"):
            try:
                f = float(getattr(self, name))
            except (TypeError, ValueError):
                raise ConfigError(f"{name} must be a number, got {getattr(self, name)!r}") from None
            if not math.isfinite(f):
                raise ConfigError(f"{name} must be finite, got {f}")
            object.__setattr__(self, name, f)
        if self.frequency_hz <= 0:
            raise ConfigError(f"frequency_hz={self.frequency_hz} must be > 0 [Hz]")

    def amplitude_vector(self, n_act: int) -> FloatArray:
        """Amplitude per actuator, shape (n_act,) [N m]."""
        a = np.array(self.amplitude, dtype=float)
        if a.ndim == 0:
            return np.full(n_act, float(a))
        if a.shape != (n_act,):
            raise ConfigError(
                f"amplitude has {a.shape[0]} entries; the robot has {n_act} actuators"
            )
        return a

    def torque(self, t: float, amplitude: ArrayLike) -> FloatArray:
        """``τ_d(t)`` for the per-actuator ``amplitude`` vector, shape (n_act,) [N m]."""
        a = np.asarray(amplitude, dtype=float)
        if self.kind == "none":
            return np.zeros_like(a)
        if self.kind == "constant":
            return a.copy()
        return a * math.sin(2.0 * math.pi * self.frequency_hz * t + self.phase)


__all__ = ["DISTURBANCE_KINDS", "DisturbanceConfig"]
