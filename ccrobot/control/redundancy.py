r"""Redundancy resolution: actuator torques that produce a task wrench.

A redundantly actuated closed chain has more actuators than task
coordinates, so ``Jᵀτ = F`` (``J`` the ``(n_act, n_task)`` actuation
Jacobian, :meth:`RobotModel.jacobian_actuated_from_task`) has many
solutions. Two resolutions:

* minimum weighted norm (the paper's augmented Jacobian), the law
  :func:`ccrobot.laws.distribution.min_norm_torque` (also traced by the
  compiled engine), optionally plus an internal preload along the null
  space of ``Jᵀ``:

  .. math:: \min_\tau \tau^T W \tau \;\text{s.t.}\; J^T \tau = F,
            \quad \tau = W^{-1} J (J^T W^{-1} J)^{-1} F + p\, n;

* minimum weighted norm within the torque limits (load sharing), the bounded
  law :func:`ccrobot.laws.distribution.bounded_torque` (also traced by the
  compiled engine).

Failed actuators (``active`` False) get no torque and the wrench is
redistributed over the others. These are free functions of the nominal
model (Pinocchio style) rather than :class:`RobotModel` methods because the
law lives in :mod:`ccrobot.laws`, which the model layer may not import.

Example::

    robot = ccrobot.load_robot("planar_4rrr")
    tau = resolve_redundancy(robot, robot.q_home, [1.0, 0.0, 0.0])
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import ConfigError, SingularConfiguration
from ccrobot.laws import NUMPY
from ccrobot.laws.distribution import (
    DistributionParams,
    active_mask,
    distribute,
    distribute_bounded,
)
from ccrobot.model.robot import RANK_RTOL, RobotModel
from ccrobot.types import FloatArray


def _task_vector(robot: RobotModel, F: ArrayLike) -> FloatArray:
    a = np.asarray(F, dtype=float)
    if a.shape != (robot.n_task,):
        raise ConfigError(
            f"F_task must have shape ({robot.n_task},) for coordinates {robot.task_coordinates}, got {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"F_task must be finite, got {a.tolist()}")
    return a


def _mask(robot: RobotModel, active: ArrayLike | None) -> NDArray[np.bool_]:
    if active is None:
        return np.ones(robot.n_act, dtype=bool)
    m = np.asarray(active)
    if m.shape != (robot.n_act,) or m.dtype != bool:
        raise ConfigError(f"active must be a boolean mask of shape ({robot.n_act},), got {m!r}")
    return m


def _weights(robot: RobotModel, weights: ArrayLike | None) -> FloatArray:
    if weights is None:
        return np.ones(robot.n_act)
    w = np.asarray(weights, dtype=float)
    if w.shape != (robot.n_act,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ConfigError(f"weights must be {robot.n_act} finite numbers > 0, got {w.tolist()}")
    return w


def distribution_params(
    robot: RobotModel,
    weights: ArrayLike | None = None,
    active: ArrayLike | None = None,
    failed_from: float = -math.inf,
) -> DistributionParams:
    """The law's parameters: weights, the working mask ``active`` from ``failed_from`` on [s]."""
    mask = _mask(robot, active)
    return DistributionParams.build(
        robot.n_act, RANK_RTOL, _weights(robot, weights), mask, failed_from
    )


def min_norm_split(
    robot: RobotModel,
    params: DistributionParams,
    t: float,
    J: FloatArray,
    F: FloatArray,
    preload: float = 0.0,
) -> FloatArray:
    """The law :func:`ccrobot.laws.distribution.distribute` at time ``t`` plus the preload.

    Raises:
        SingularConfiguration: the working actuators cannot produce every task wrench.
        ConfigError: a preload without exactly one redundant actuator.
    """
    if not math.isfinite(preload):
        raise ConfigError(f"preload must be finite, got {preload}")
    tau, ok = distribute(NUMPY, params, t, J, F)
    if not ok:
        mask = np.asarray(active_mask(NUMPY, params, t)) > 0.5
        s = np.linalg.svd(J[mask], compute_uv=False)
        raise SingularConfiguration(
            f"the active actuators {np.flatnonzero(mask).tolist()} cannot produce an arbitrary task wrench here "
            f"(singular actuation, singular values of J {np.round(s, 12).tolist()})"
        )
    if preload != 0.0:
        mask = np.asarray(active_mask(NUMPY, params, t)) > 0.5
        red = int(mask.sum()) - robot.n_task
        if red < 1:
            raise ConfigError(
                f"preload={preload} needs actuation redundancy; the active actuators give none"
            )
        if red != 1:
            raise ConfigError(
                f"preload needs exactly one redundant actuator, the active actuation has {red}"
            )
        tau = tau + preload * robot.null_space_direction(None, mask, J=J)
    return tau


def resolve_redundancy_with(
    robot: RobotModel,
    J: FloatArray,
    F: ArrayLike,
    weights: ArrayLike | None = None,
    preload: float = 0.0,
    active: ArrayLike | None = None,
) -> FloatArray:
    """:func:`resolve_redundancy` with a precomputed ``J`` (hot loops)."""
    params = distribution_params(robot, weights, active)
    return min_norm_split(
        robot, params, 0.0, np.asarray(J, dtype=float), _task_vector(robot, F), preload
    )


def resolve_redundancy(
    robot: RobotModel,
    q: ArrayLike,
    F_task: ArrayLike,
    weights: ArrayLike | None = None,
    preload: float = 0.0,
    active: ArrayLike | None = None,
) -> FloatArray:
    """Minimum-norm actuator torques producing the task wrench ``F_task``.

    .. math:: \\min_\\tau \\tau^T W \\tau \\;\\text{s.t.}\\; J^T \\tau = F,
              \\quad \\tau = W^{-1} J (J^T W^{-1} J)^{-1} F + p\\, n

    Args:
        robot: Nominal model.
        q: Closed configuration, shape (n_tree,).
        F_task: Task wrench, shape (n_task,) [N, N m].
        weights: Positive diagonal of ``W``, shape (n_act,) (default ones).
        preload: Internal preload ``p`` along the unit null-space vector ``n``
            of ``Jᵀ`` (:meth:`RobotModel.null_space_direction`) [N m].
        active: Boolean mask of working actuators; failed ones get 0 torque.

    Returns:
        ``tau_actuated``, shape (n_act,) [N m].

    Raises:
        ConfigError: bad shapes/values, or preload without redundancy.
        SingularConfiguration: the active actuators cannot produce every task wrench.
    """
    F = _task_vector(robot, F_task)
    J = robot.jacobian_actuated_from_task(q)
    return resolve_redundancy_with(robot, J, F, weights, preload, active)


def resolve_redundancy_bounded(
    robot: RobotModel,
    q: ArrayLike | None,
    F_task: ArrayLike,
    limits: ArrayLike | None = None,
    weights: ArrayLike | None = None,
    active: ArrayLike | None = None,
    J: FloatArray | None = None,
) -> tuple[FloatArray, bool]:
    """Torque-limit-aware redundancy resolution (load sharing).

    .. math:: \\min_\\tau \\tfrac12 \\tau^T W \\tau \\;\\text{s.t.}\\;
              J^T \\tau = F,\\; |\\tau_i| \\le \\bar\\tau_i,\\; \\tau_i = 0 \\text{ for failed } i

    The law :func:`ccrobot.laws.distribution.bounded_torque` (exact active-set
    enumeration, also traced by the compiled engine). When no torque within
    the limits produces ``F`` exactly, the closest wrench is produced instead
    (bounded least squares ``min ‖Jᵀτ − F‖``) and ``exact`` is False.

    Args:
        robot: Nominal model.
        q: Closed configuration (ignored when ``J`` is given).
        F_task: Task wrench, (n_task,).
        limits: Torque limits (n_act,) [N m]; default the URDF effort limits.
        weights: Diagonal of ``W`` (n_act,), default ones.
        active: Boolean mask of working actuators.
        J: Precomputed ``jacobian_actuated_from_task(q)``.

    Returns:
        ``(tau_actuated, exact)``.
    """
    F = _task_vector(robot, F_task)
    J = robot.jacobian_actuated_from_task(q) if J is None else np.asarray(J, dtype=float)
    lim = robot.effort_limit if limits is None else np.asarray(limits, dtype=float)
    if lim.shape != (robot.n_act,) or not np.all(lim > 0):
        raise ConfigError(
            f"limits must be {robot.n_act} numbers > 0, got {np.asarray(lim).tolist()}"
        )
    params = bounded_params(robot, lim, lim, weights, active)
    tau, exact = distribute_bounded(NUMPY, params, 0.0, J, F)
    return tau, bool(exact)


def bounded_params(
    robot: RobotModel,
    limits: ArrayLike,
    limits_after: ArrayLike,
    weights: ArrayLike | None = None,
    active: ArrayLike | None = None,
    failed_from: float = -math.inf,
) -> DistributionParams:
    """The bounded law's parameters: :func:`distribution_params` plus the limits before and after ``failed_from``."""
    mask = _mask(robot, active)
    return DistributionParams.build(
        robot.n_act,
        RANK_RTOL,
        _weights(robot, weights),
        mask,
        failed_from,
        "bounded_qp",
        np.asarray(limits, dtype=float),
        np.asarray(limits_after, dtype=float),
    )


__all__ = [
    "bounded_params",
    "distribution_params",
    "min_norm_split",
    "resolve_redundancy",
    "resolve_redundancy_bounded",
    "resolve_redundancy_with",
]
