"""Desired task trajectories (paper eqs. 41–43 by default).

.. math:: x_d(t) = c + s(t)\\, a \\odot \\sin(2\\pi f t + \\phi)

with ``s(t)`` an optional C2 quintic ramp from 0 to 1 over ``ramp_s``
seconds (``s ≡ 1`` without ramp). Derivatives are analytic. The centre
defaults to the robot's home pose and the amplitude to the paper's per axis
kind (eqs. 41–43: 0.1 m on ``x y z``, π/20 rad on ``roll pitch yaw``), so the
defaults fit any task (:func:`default_center`, :func:`default_amplitude`). The law is
:func:`ccrobot.laws.trajectory.desired_trajectory` (shared with the compiled
engine); :class:`SineTrajectory` validates and evaluates it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.metrics import POSITION_COORDINATES
from ccrobot.laws.trajectory import TrajectoryParams, desired_trajectory
from ccrobot.types import FloatArray

#: The paper's amplitude on a position axis (eqs. 41, 42) [m].
PAPER_POSITION_AMPLITUDE_M = 0.1
#: The paper's amplitude on an angle axis (eq. 43) [rad].
PAPER_ANGLE_AMPLITUDE_RAD = math.pi / 20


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


def default_center(robot: Any) -> FloatArray:
    """The default ``trajectory.center``: the robot's home pose, (n_task,) [m, rad]."""
    return np.array(robot.home_pose, dtype=float)


def default_amplitude(robot: Any) -> FloatArray:
    """The default ``trajectory.amplitude``: the paper's, per axis kind, (n_task,) [m, rad].

    :data:`PAPER_POSITION_AMPLITUDE_M` on ``x y z``, :data:`PAPER_ANGLE_AMPLITUDE_RAD`
    on ``roll pitch yaw`` (the planar robots: ``(0.1, 0.1, π/20)``, eqs. 41–43).
    """
    return np.array(
        [
            PAPER_POSITION_AMPLITUDE_M if c in POSITION_COORDINATES else PAPER_ANGLE_AMPLITUDE_RAD
            for c in robot.task_coordinates
        ]
    )


def _task_vector(cfg, key: str, robot: Any, default) -> FloatArray:
    from ccrobot.experiments.config import vector

    value = cfg[key]
    if isinstance(robot, (int, np.integer)):
        if value == []:
            raise ConfigError(f"{key} = [] (the robot's default) needs the robot, not only n_task")
        return vector(value, int(robot), key)
    return default(robot) if value == [] else vector(value, robot.n_task, key)


def trajectory_from_config(cfg, robot: Any) -> SineTrajectory:
    """Build the trajectory of a :class:`~ccrobot.experiments.config.ScenarioConfig`.

    Args:
        cfg: The scenario.
        robot: The scenario's :class:`~ccrobot.model.RobotModel` (its task and home
            give the defaults of ``trajectory.center`` and ``trajectory.amplitude``);
            an ``int`` task dimension works when neither is left at its default.
    """
    from ccrobot.experiments.config import vector

    n_task = int(robot) if isinstance(robot, (int, np.integer)) else robot.n_task
    center = _task_vector(cfg, "trajectory.center", robot, default_center)
    if cfg["trajectory.kind"] == "constant":
        z = np.zeros(n_task)
        return SineTrajectory(center, z, z.copy(), z.copy())
    return SineTrajectory(
        center,
        _task_vector(cfg, "trajectory.amplitude", robot, default_amplitude),
        vector(cfg["trajectory.frequency_hz"], n_task, "trajectory.frequency_hz"),
        vector(cfg["trajectory.phase"], n_task, "trajectory.phase"),
        float(cfg["trajectory.ramp_s"]),
    )
