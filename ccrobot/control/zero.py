"""The zero controller: no torque (``controller.type = "none"``, the ``passive`` scenario)."""

from __future__ import annotations

import numpy as np

from ccrobot.types import FloatArray, Measurement


class ZeroController:
    """Commands ``tau_actuated = 0`` at every step (a :class:`~ccrobot.control.base.Controller`).

    Args:
        n_act: Number of actuators.
    """

    def __init__(self, n_act: int):
        self._tau = np.zeros(n_act)

    def reset(self, t0: float, measurement: Measurement) -> None:
        pass

    def step(self, t: float, measurement: Measurement) -> FloatArray:
        """Zero torques (n_act,) [N m]."""
        return self._tau.copy()

    def signals(self) -> dict[str, FloatArray | float]:
        return {}


__all__ = ["ZeroController"]
