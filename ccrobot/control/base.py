"""The controller protocol and the commanded-trajectory generator shared by controllers.

Controllers are built from a *nominal* :class:`~ccrobot.model.RobotModel`
(rigid bodies only: no friction, no environment) and a config; they only see
:class:`~ccrobot.types.Measurement` objects, never the plant.

Every controller here follows the paper's structure: a desired trajectory
``x_d(t)`` goes through an optional impedance filter (eqs. 23/24) that uses
the measured contact force and gives the commanded trajectory ``x_c``; a
position-tracking law (FL-PD or Lewis NN) makes ``x`` follow ``x_c``; the
task wrench is mapped to the actuators by the redundancy resolution
(the paper's augmented Jacobian, :mod:`ccrobot.control.redundancy`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ccrobot.control.estimator import StiffnessEstimator, StiffnessEstimatorConfig
from ccrobot.control.impedance import ImpedanceConfig, ImpedanceFilter
from ccrobot.control.redundancy import (
    bounded_params,
    distribution_params,
    min_norm_split,
)
from ccrobot.errors import ConfigError
from ccrobot.laws.distribution import FAULT_TIME_EPS, distribute_bounded
from ccrobot.laws.tracker import task_dynamics, track
from ccrobot.laws.xp import NUMPY
from ccrobot.model.robot import RobotModel
from ccrobot.model.terms import PinocchioTerms
from ccrobot.types import FloatArray, Measurement

#: A desired trajectory: t -> (xd, xd_dot, xd_ddot).
Trajectory = Callable[[float], tuple[FloatArray, FloatArray, FloatArray]]


class Controller(Protocol):
    """What the experiment runner needs from a controller."""

    def reset(self, t0: float, measurement: Measurement) -> None:
        """Start a run at time ``t0`` from the first measurement."""

    def step(self, t: float, measurement: Measurement) -> FloatArray:
        """Actuator torques ``tau_actuated`` (n_act,) [N m] for the coming control period."""

    def signals(self) -> dict[str, FloatArray | float]:
        """Internal signals of the last step worth logging (xc, r, weight norms, ...)."""


@dataclass(frozen=True)
class CommandConfig:
    """How the commanded trajectory ``x_c`` is produced.

    Attributes:
        impedance: Target impedance; ``None`` tracks ``x_d`` directly.
        force_axes: Boolean mask of task axes in force mode (eq. 24).
        Fd: Desired contact force per axis (force axes only) [N, N m].
        estimator: Stiffness estimator settings for the force axes.
    """

    impedance: ImpedanceConfig | None = None
    force_axes: tuple[bool, ...] = ()
    Fd: tuple[float, ...] = ()
    estimator: StiffnessEstimatorConfig | None = None

    def __post_init__(self) -> None:
        if any(self.force_axes) and self.impedance is None:
            raise ConfigError(
                "force-controlled axes need the impedance filter (impedance.enabled = true)"
            )


class CommandGenerator:
    """``x_d(t)`` + measured force → ``x_c`` (impedance filter, stiffness estimation).

    On force axes the filter's reference is ``x_env + F_d / K̂_e`` with
    ``K̂_e`` from one :class:`StiffnessEstimator` per force axis, updated
    every control period from ``δ = x − x_env``, ``δ̇ = ẋ`` and the
    measured force on that axis.
    """

    def __init__(self, n_task: int, dt: float, trajectory: Trajectory, config: CommandConfig):
        self.n = n_task
        self.dt = dt
        self.trajectory = trajectory
        self.config = config
        self.filter = (
            ImpedanceFilter(config.impedance, dt, n_task) if config.impedance is not None else None
        )
        mask = np.array(config.force_axes if config.force_axes else [False] * n_task, dtype=bool)
        if mask.shape != (n_task,):
            raise ConfigError(
                f"impedance.mode must have {n_task} entries, got {len(config.force_axes)}"
            )
        self.force_mask = mask
        self.Fd = np.array(config.Fd if config.Fd else [0.0] * n_task, dtype=float)
        if self.Fd.shape != (n_task,):
            raise ConfigError(f"impedance.Fd must have {n_task} entries")
        self.estimators = {
            int(i): StiffnessEstimator(config.estimator) for i in np.flatnonzero(mask)
        }
        self.k_hat = np.full(n_task, np.nan)
        self.xd = np.zeros(n_task)
        self.xc = np.zeros(n_task)
        self.xc_dot = np.zeros(n_task)
        self.xc_ddot = np.zeros(n_task)

    def reset(self, t0: float, m: Measurement) -> None:
        xd, xd_dot, _ = self.trajectory(t0)
        for est in self.estimators.values():
            est.reset()
        if self.filter is not None:
            x0 = xd.copy()
            x0_dot = xd_dot.copy()
            # force axes start at the environment pose (paper: xc(0) = xe(0))
            x0[self.force_mask] = m.x[self.force_mask]
            x0_dot[self.force_mask] = 0.0
            self.filter.reset(x0, x0_dot)

    def step(self, t: float, m: Measurement) -> tuple[FloatArray, FloatArray, FloatArray]:
        xd, xd_dot, xd_ddot = self.trajectory(t)
        self.xd = xd
        if self.filter is None:
            self.xc, self.xc_dot, self.xc_ddot = xd, xd_dot, xd_ddot
            return xd, xd_dot, xd_ddot
        if self.estimators:
            for i, est in self.estimators.items():
                delta = float(m.x[i] - m.x_env[i])
                est.update(delta, float(m.xdot[i]), float(m.force[i]), self.dt)
                self.k_hat[i] = est.estimate
            xc, xc_dot, xc_ddot = self.filter.step(
                xd,
                xd_dot,
                xd_ddot,
                m.force,
                force_axes=self.force_mask,
                Fd=self.Fd,
                x_env=m.x_env,
                stiffness_estimate=np.where(self.force_mask, self.k_hat, 1.0),
            )
        else:
            xc, xc_dot, xc_ddot = self.filter.step(xd, xd_dot, xd_ddot, m.force)
        self.xc, self.xc_dot, self.xc_ddot = xc, xc_dot, xc_ddot
        return xc, xc_dot, xc_ddot


@dataclass(frozen=True)
class RedundancyConfig:
    """How a task wrench becomes actuator torques (paper: augmented Jacobian).

    Attributes:
        method: ``min_norm`` (minimum weighted norm) or ``bounded_qp``
            (minimum weighted norm within the torque limits: load sharing).
        weights: Diagonal of ``W`` (default ones).
        preload: Internal preload along the null space [N m] (min_norm only).
        failed: Actuators (0-based) the controller knows to have failed ...
        failed_from: ... from this time on [s]; they get no torque and the
            wrench is redistributed over the others.
        reduced_limit: With ``bounded_qp``: the known failure is a reduced
            torque limit [N m]; the failed actuators stay in use within it
            (load sharing) instead of being dropped. ``None``: dropped.
    """

    method: str = "min_norm"
    weights: tuple[float, ...] | None = None
    preload: float = 0.0
    failed: tuple[int, ...] = ()
    failed_from: float = 0.0
    reduced_limit: float | None = None

    def __post_init__(self) -> None:
        if self.method not in ("min_norm", "bounded_qp"):
            raise ConfigError(
                f"redundancy.method = {self.method!r}: valid are 'min_norm', 'bounded_qp'"
            )


class TorqueDistributor:
    """Applies a :class:`RedundancyConfig` (``J``-based).

    Both methods evaluate the law :func:`ccrobot.laws.distribution.distribute`
    with :attr:`params` (weights, the known failures from ``failed_from`` on,
    the torque limits): ``min_norm`` the minimum-norm split, ``bounded_qp``
    the minimum-norm split within the limits
    (:func:`~ccrobot.laws.distribution.distribute_bounded`; :attr:`qp_exact`
    is False after a tick whose wrench was out of reach).
    """

    def __init__(self, robot: RobotModel, config: RedundancyConfig | None = None):
        self.robot = robot
        self.config = config or RedundancyConfig()
        self.weights = (
            None if self.config.weights is None else np.asarray(self.config.weights, dtype=float)
        )
        mask = np.ones(robot.n_act, dtype=bool)
        mask[list(self.config.failed)] = False
        self._failed_mask = mask
        failed_from = self.config.failed_from if self.config.failed else math.inf
        self._reduced = robot.effort_limit.astype(float).copy()
        if self.config.reduced_limit is not None:
            self._reduced[list(self.config.failed)] = self.config.reduced_limit
        if self.config.method == "bounded_qp":
            # a reduced-limit failure keeps the actuators in use within the reduced limit
            keep = self.config.reduced_limit is not None
            self.params = bounded_params(
                robot,
                robot.effort_limit.astype(float),
                self._reduced,
                self.weights,
                np.ones(robot.n_act, dtype=bool) if keep else mask,
                failed_from,
            )
        else:
            self.params = distribution_params(robot, self.weights, mask, failed_from)
        self.qp_exact = True

    def _failed_now(self, t: float) -> bool:
        return bool(self.config.failed) and t + FAULT_TIME_EPS >= self.config.failed_from

    def active(self, t: float) -> NDArray[np.bool_] | None:
        """Working-actuator mask at ``t`` (``None``: all; failed ones kept within a reduced limit)."""
        if self._failed_now(t) and not (
            self.config.method == "bounded_qp" and self.config.reduced_limit is not None
        ):
            return self._failed_mask
        return None

    def __call__(self, t: float, J: FloatArray, F: FloatArray) -> FloatArray:
        if self.config.method == "bounded_qp":
            tau, exact = distribute_bounded(NUMPY, self.params, t, J, F)
            self.qp_exact = bool(exact)
            return tau
        return min_norm_split(self.robot, self.params, t, J, F, self.config.preload)


class ConfigurationTracker:
    """Closed tree configuration of the nominal model from the measured task pose.

    The controller measures the task pose ``x``; the full configuration
    ``q(x)`` (needed for ``J``, ``Mbar``, ``hbar``) is implicit for a closed
    chain. :meth:`reset` solves it with the nominal model's IK; :meth:`update`
    runs the tracker law (:func:`ccrobot.laws.tracker.track`: predicted warm
    start, fixed conditional Newton steps) and counts the ticks that did not
    reach the tolerance in :attr:`unconverged`.
    """

    def __init__(self, robot: RobotModel):
        self.robot = robot
        self.terms = PinocchioTerms(robot)
        self.q = robot.q_home.copy()
        self.S = robot.velocity_map_tree_from_task(self.q)
        self.x = robot.task_pose(self.q)
        self.A = self.terms.kinematics(self.q)[2]
        self.unconverged = 0

    def reset(self, x: FloatArray) -> FloatArray:
        self.q, self.S = self.robot.inverse_kinematics_with_map(x)
        self.A = self.terms.kinematics(self.q)[2]
        self.x = np.array(x, dtype=float)
        self.unconverged = 0
        return self.q

    def update(self, x: FloatArray) -> FloatArray:
        """Closed ``q`` for the measured ``x`` (the tracker law)."""
        x = np.array(x, dtype=float)
        self.q, self.S, self.A, ok = track(NUMPY, self.terms, self.q, self.S, self.x, x)
        self.x = x
        if not ok:
            self.unconverged += 1
        return self.q

    def task_dynamics(self, xdot: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(M̄, h̄)`` of the nominal model at the tracked ``q`` (the reduction law)."""
        return task_dynamics(
            NUMPY, self.terms, self.q, self.A, self.S, np.asarray(xdot, dtype=float)
        )

    @property
    def jacobian(self) -> FloatArray:
        """``J = B S`` at the tracked configuration, (n_act, n_task)."""
        return self.S[self.robot.actuated_index]
