"""Feedback-linearized PD baseline (paper eqs. 13 and 16, corrected).

In reduced task coordinates (``J_h = I``, ``M = Mbar``, ``N = hbar`` of the
nominal rigid-body model) the paper's linearizing law (13) is the task wrench

.. math:: F_{task} = \\bar M v + \\bar h \\;(+\\, F_{meas}),

mapped to the actuators by the minimum-norm redundancy resolution. The law
is :func:`ccrobot.laws.flpd.flpd_task_wrench` (the compiled engine traces
the same function). With
``e = x_c − x`` the printed PD law (16), ``v = … − K_v ė − K_p e``, gives
``ë = K_v ė + K_p e``: unstable for positive gains (``ccrobot derive`` checks
this). We use the stable form

.. math:: v = \\ddot x_c + K_v \\dot e + K_p e,

so that ``ë + K_v ė + K_p e = 0`` for a perfect model. The optional force
term adds the measured contact wrench (``force_feedforward``), which cancels
the environment reaction in ``Mbar ẍ + hbar = Jᵀτ − F``. Friction is not in
the nominal model, so it is not compensated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ccrobot.control.base import (
    CommandGenerator,
    ConfigurationTracker,
    RedundancyConfig,
    TorqueDistributor,
)
from ccrobot.errors import ConfigError
from ccrobot.laws import NUMPY
from ccrobot.laws.flpd import FLPDParams, flpd_task_wrench
from ccrobot.model.robot import RobotModel
from ccrobot.types import FloatArray, Measurement


@dataclass(frozen=True)
class FLPDConfig:
    """Gains of the FL-PD law (paper: Kp = 200, Kv = 10 on every axis)."""

    kp: tuple[float, ...] | float = 200.0
    kv: tuple[float, ...] | float = 10.0
    force_feedforward: bool = False

    def __post_init__(self) -> None:
        for name in ("kp", "kv"):
            v = np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
            if not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise ConfigError(f"controller.{name} = {v.tolist()}: gains must be finite and > 0")

    def vec(self, name: str, n: int) -> FloatArray:
        v = np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
        return np.full(n, v[0]) if v.size == 1 else v


class FLPDController:
    """Feedback-linearized PD tracking ``x_c`` (see module docstring)."""

    def __init__(
        self,
        robot: RobotModel,
        config: FLPDConfig,
        command: CommandGenerator,
        redundancy: RedundancyConfig | None = None,
    ):
        self.robot = robot
        self.config = config
        self.command = command
        n = robot.n_task
        self.kp = config.vec("kp", n)
        self.kv = config.vec("kv", n)
        if self.kp.shape != (n,) or self.kv.shape != (n,):
            raise ConfigError(f"controller.kp / controller.kv need 1 or {n} entries")
        self.params = FLPDParams(self.kp, self.kv, float(config.force_feedforward))
        self.distribute = TorqueDistributor(robot, redundancy)
        self.tracker = ConfigurationTracker(robot)
        self._sig: dict[str, FloatArray | float] = {}

    def reset(self, t0: float, measurement: Measurement) -> None:
        self.tracker.reset(measurement.x)
        self.command.reset(t0, measurement)

    def task_wrench(self, t: float, m: Measurement) -> FloatArray:
        xc, xc_dot, xc_ddot = self.command.step(t, m)
        self.tracker.update(m.x)
        Mbar, hbar = self.tracker.task_dynamics(m.xdot)
        F, e = flpd_task_wrench(
            NUMPY, self.params, m.x, m.xdot, xc, xc_dot, xc_ddot, Mbar, hbar, m.force
        )
        self._sig = {"xc": xc, "e": e}
        return F

    def step(self, t: float, measurement: Measurement) -> FloatArray:
        F = self.task_wrench(t, measurement)
        J = self.tracker.jacobian
        tau = self.distribute(t, J, F)
        self._sig["F_task"] = F
        return tau

    def signals(self) -> dict[str, FloatArray | float]:
        return dict(self._sig)
