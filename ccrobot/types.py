"""Shared frozen dataclasses exchanged between the plant and controllers.

Controllers import this module, never :mod:`ccrobot.sim`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class TaskState:
    """Task-space state of the end-effector.

    Attributes:
        x: Task pose, shape (n_task,) [m, rad].
        xdot: Task velocity, shape (n_task,) [m/s, rad/s].
    """

    x: FloatArray
    xdot: FloatArray


@dataclass(frozen=True)
class Measurement:
    """What the sensors report at time ``t``.

    Attributes:
        t: Time [s].
        x: Measured task pose, shape (n_task,) [m, rad].
        xdot: Measured task velocity, shape (n_task,).
        q_a: Actuated joint positions, shape (n_act,) [rad].
        qdot_a: Actuated joint velocities, shape (n_act,) [rad/s].
        force: Measured wrench the end-effector exerts on the environment,
            shape (n_task,) [N, N m] (zeros in free space).
        x_env: Measured environment rest/contact pose, shape (n_task,).
    """

    t: float
    x: FloatArray
    xdot: FloatArray
    q_a: FloatArray
    qdot_a: FloatArray
    force: FloatArray
    x_env: FloatArray


__all__ = ["FloatArray", "Measurement", "TaskState"]
