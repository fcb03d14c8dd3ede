"""Desired task trajectories (paper eqs. 41–43 by default).

.. math:: x_d(t) = c + s(t)\\, a \\odot \\sin(2\\pi f t + \\phi)

with ``s(t)`` an optional C2 quintic ramp from 0 to 1 over ``ramp_s``
seconds (``s ≡ 1`` without ramp). Derivatives are analytic. The law is
:func:`ccrobot.laws.trajectory.desired_trajectory` (shared with the compiled
engine); :class:`SineTrajectory` validates and evaluates it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.trajectory import TrajectoryParams, desired_trajectory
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

    @functools.cached_property
    def params(self) -> TrajectoryParams:
        """The law's parameters (:class:`ccrobot.laws.trajectory.TrajectoryParams`)."""
        return TrajectoryParams.build(
            self.center, self.amplitude, self.frequency_hz, self.phase, self.ramp_s
        )

    def __call__(self, t: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(xd, xd_dot, xd_ddot)`` at time ``t``."""
        return desired_trajectory(NUMPY, self.params, float(t))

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
