"""Desired task trajectories (paper eqs. 41–43 by default).

.. math:: x_d(t) = c + s(t)\\, a \\odot \\sin(2\\pi f t + \\phi)

with ``s(t)`` an optional C2 quintic ramp from 0 to 1 over ``ramp_s``
seconds (``s ≡ 1`` without ramp). Derivatives are analytic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.types import FloatArray


@dataclass(frozen=True)
class SineTrajectory:
    """``center + amplitude sin(2π f t + phase)`` per task coordinate."""

    center: FloatArray
    amplitude: FloatArray
    frequency_hz: FloatArray
    phase: FloatArray
    ramp_s: float = 0.0

    def __post_init__(self) -> None:
        n = self.center.shape[0]
        for name in ("amplitude", "frequency_hz", "phase"):
            if getattr(self, name).shape != (n,):
                raise ConfigError(f"trajectory.{name} must have {n} entries")
        if self.ramp_s < 0:
            raise ConfigError("trajectory.ramp_s must be >= 0")

    def _ramp(self, t: float) -> tuple[float, float, float]:
        T = self.ramp_s
        if T <= 0 or t >= T:
            return 1.0, 0.0, 0.0
        if t <= 0:
            return 0.0, 0.0, 0.0
        u = t / T
        s = 10 * u**3 - 15 * u**4 + 6 * u**5
        ds = (30 * u**2 - 60 * u**3 + 30 * u**4) / T
        dds = (60 * u - 180 * u**2 + 120 * u**3) / T**2
        return s, ds, dds

    def __call__(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(xd, xd_dot, xd_ddot)`` at time ``t``."""
        w = 2 * np.pi * self.frequency_hz
        arg = w * t + self.phase
        sn, cs = np.sin(arg), np.cos(arg)
        g = self.amplitude * sn
        dg = self.amplitude * w * cs
        ddg = -self.amplitude * w * w * sn
        s, ds, dds = self._ramp(t)
        return self.center + s * g, ds * g + s * dg, dds * g + 2 * ds * dg + s * ddg

    def sample(self, times: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        out = [self(float(t)) for t in times]
        return tuple(np.array([o[i] for o in out]) for i in range(3))  # type: ignore[return-value]


def trajectory_from_config(cfg, n_task: int) -> SineTrajectory:
    """Build the trajectory of a :class:`~ccrobot.experiments.config.ScenarioConfig`."""
    from ccrobot.experiments.config import vector

    center = vector(cfg["trajectory.center"], n_task, "trajectory.center")
    if cfg["trajectory.kind"] == "constant":
        z = np.zeros(n_task)
        return SineTrajectory(center, z, z.copy(), z.copy())
    return SineTrajectory(
        center,
        vector(cfg["trajectory.amplitude"], n_task, "trajectory.amplitude"),
        vector(cfg["trajectory.frequency_hz"], n_task, "trajectory.frequency_hz"),
        vector(cfg["trajectory.phase"], n_task, "trajectory.phase"),
        float(cfg["trajectory.ramp_s"]),
    )
