"""A controller made of a task law (:class:`ccrobot.control.registry.TaskLaw`): the numpy side.

The pipeline every task-space controller shares — command generator
(trajectory, impedance filter, stiffness estimators), ``q(x)`` tracker,
torque distribution — with the controller-specific part supplied as one
law ``wrench(xp, params, state, ctx) -> (F_task, state, signals)``. The
compiled engine traces the same law (:mod:`ccrobot.engine.controller`), so a
registered controller with a task law runs on both engines.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ccrobot.control.base import (
    CommandGenerator,
    ConfigurationTracker,
    RedundancyConfig,
    TorqueDistributor,
)
from ccrobot.control.registry import TaskContext, TaskLaw
from ccrobot.laws.xp import NUMPY
from ccrobot.model.robot import RobotModel
from ccrobot.types import FloatArray, Measurement


class LawController:
    """Task law + command generator + tracker + torque distribution (numpy).

    Args:
        robot: Nominal model.
        law: The task law.
        params: Its frozen parameter structure.
        state: Its initial state (dict of arrays; copied at every reset).
        command: The command generator (``x_c``).
        dt: Control period [s].
        redundancy: The torque distribution.
    """

    def __init__(
        self,
        robot: RobotModel,
        law: TaskLaw,
        params: Any,
        state: dict[str, Any],
        command: CommandGenerator,
        dt: float,
        redundancy: RedundancyConfig | None = None,
    ):
        self.robot, self.law, self.command, self.dt = robot, law, command, float(dt)
        self.law_params = params
        self._state0 = {k: np.array(v, dtype=float) for k, v in state.items()}
        self.state = {k: v.copy() for k, v in self._state0.items()}
        self.tracker = ConfigurationTracker(robot)
        self.distribute = TorqueDistributor(robot, redundancy)
        self._sig: dict[str, FloatArray | float] = {}

    def law_state(self) -> dict[str, np.ndarray]:
        """The law's state now (the compiled engine's initial state after a reset)."""
        return {k: v.copy() for k, v in self.state.items()}

    def reset(self, t0: float, measurement: Measurement) -> None:
        self.tracker.reset(measurement.x)
        self.command.reset(t0, measurement)
        self.state = {k: v.copy() for k, v in self._state0.items()}

    def step(self, t: float, m: Measurement) -> FloatArray:
        xc, xc_dot, xc_ddot = self.command.step(t, m)
        tr = self.tracker
        tr.update(m.x)
        ctx = TaskContext(
            t, self.dt, m.x, m.xdot, m.force, xc, xc_dot, xc_ddot, tr.q, tr.S, tr.A, tr.terms
        )
        F, self.state, sig = self.law.wrench(NUMPY, self.law_params, self.state, ctx)
        F = np.asarray(F, dtype=float)
        tau = self.distribute(t, tr.jacobian, F)
        self._sig = {"xc": xc, **sig, "F_task": F}
        return tau

    def signals(self) -> dict[str, FloatArray | float]:
        return dict(self._sig)


__all__ = ["LawController"]
