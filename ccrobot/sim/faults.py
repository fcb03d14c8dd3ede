"""Fault injection in the simulated robot (the controller is never told unless configured).

Actuator faults start at time ``time`` and last to the end of the run; they
act on the torque the plant applies, before saturation, from the first
:meth:`Plant.step` that starts at ``t ≥ time`` (so their time resolution is
one control period):

* ``free``: free-wheeling, the actuator produces no torque (its joint
  friction remains);
* ``stuck``: the actuator produces the constant torque ``value`` [N m];
* ``limit``: the torque limit drops to ``value`` [N m];
* ``locked``: the actuated joint locks at its angle at the onset (a brake):
  an extra holonomic constraint ``q_i = q_i(t_f)`` in the plant's KKT system
  and projection; the joint's velocity is stopped impulsively at the onset
  (the velocity projection removes it, dissipating its kinetic energy).

Sensor faults act on :meth:`Plant.measure`:

* ``dropout``: from ``time`` for ``duration`` seconds every channel repeats
  the last measurement taken before ``time`` (held last value);
* a force-sensor offset is a ``bias`` on the ``force`` channel of
  :class:`~ccrobot.sim.SensorConfig`; noise likewise.

"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.types import FloatArray

ACTUATOR_FAULT_KINDS = ("free", "stuck", "limit", "locked")


@dataclass(frozen=True)
class ActuatorFault:
    """One actuator fault.

    Attributes:
        actuator: Index of the actuator (0-based, transmission order).
        kind: One of :data:`ACTUATOR_FAULT_KINDS`.
        time: Onset [s], >= 0.
        value: Stuck torque (``stuck``) or reduced limit > 0 (``limit``) [N m].
    """

    actuator: int
    kind: str = "free"
    time: float = 0.0
    value: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in ACTUATOR_FAULT_KINDS:
            raise ConfigError(
                f"fault kind {self.kind!r}: valid are {', '.join(ACTUATOR_FAULT_KINDS)}"
            )
        if (
            isinstance(self.actuator, bool)
            or not isinstance(self.actuator, (int, np.integer))
            or self.actuator < 0
        ):
            raise ConfigError(f"fault actuator {self.actuator!r} must be an index >= 0")
        if not (math.isfinite(self.time) and self.time >= 0):
            raise ConfigError(f"fault time {self.time} must be finite and >= 0 [s]")
        if not math.isfinite(self.value) or (self.kind == "limit" and self.value <= 0):
            raise ConfigError(
                f"fault value {self.value}: a reduced limit must be > 0, a stuck torque finite"
            )


@dataclass(frozen=True)
class SensorDropout:
    """Every measurement channel holds its last value from ``time`` for ``duration`` seconds."""

    time: float
    duration: float

    def __post_init__(self) -> None:
        if not (
            math.isfinite(self.time)
            and self.time >= 0
            and math.isfinite(self.duration)
            and self.duration > 0
        ):
            raise ConfigError(
                f"sensor dropout time={self.time}, duration={self.duration}: need time >= 0, duration > 0"
            )

    def active(self, t: float) -> bool:
        return self.time - 1e-12 <= t < self.time + self.duration - 1e-12


@dataclass(frozen=True)
class FaultConfig:
    """All faults of a run."""

    actuators: tuple[ActuatorFault, ...] = ()
    dropout: SensorDropout | None = None

    def check(self, n_act: int) -> None:
        for f in self.actuators:
            if f.actuator >= n_act:
                raise ConfigError(
                    f"fault actuator index {f.actuator} >= number of actuators {n_act}"
                )

    def locked(self, t: float) -> tuple[int, ...]:
        """Actuators locked at time ``t`` (0-based)."""
        return tuple(
            f.actuator for f in self.actuators if f.kind == "locked" and t + 1e-12 >= f.time
        )

    def apply_torque(self, t: float, tau: FloatArray) -> tuple[FloatArray, FloatArray | None]:
        """Faulty torque and the reduced limits (None when no limit fault is active)."""
        if not self.actuators:
            return tau, None
        out = tau.copy()
        lim = None
        for f in self.actuators:
            if t + 1e-12 < f.time:
                continue
            if f.kind in ("free", "locked"):
                out[f.actuator] = 0.0  # a locked joint's motor torque goes into the brake
            elif f.kind == "stuck":
                out[f.actuator] = f.value
            else:
                if lim is None:
                    lim = np.full(tau.shape, np.inf)
                lim[f.actuator] = min(lim[f.actuator], f.value)
        return out, lim
