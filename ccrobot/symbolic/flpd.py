"""The paper's feedback-linearised PD baseline as one CasADi function.

The paper's joint-space law, eqs. (13) and (16),

.. math:: \\tau = N + M J_h^{-1}(v - \\dot J_h \\dot q),

is written here in the reduced task coordinates of the closed chain
(:mod:`ccrobot.symbolic.dynamics`). With :math:`\\dot q = S\\dot x` the rigid
dynamics are :math:`\\bar M\\ddot x + \\bar h = J^T\\tau_a - F`, so the
linearising task wrench and the actuator torques are

.. math::

    v = \\ddot x_d + K_v\\,\\dot e + K_p\\,e,\\qquad e = x_d - x,

    F_{task} = \\bar M v + \\bar h + F_{ff},

    \\tau_a = W^{-1} J\\,(J^T W^{-1} J)^{-1} F_{task},

which gives :math:`\\ddot x = v` (hence :math:`\\ddot e + K_v\\dot e + K_p e = 0`)
when :math:`F_{ff}` equals the contact wrench :math:`F`. Here
:math:`\\bar M v + \\bar h` is the reduced form of :math:`N + M J_h^{-1}(v -
\\dot J_h\\dot q)`: :math:`S` replaces :math:`J_h^{-1}` (the closed chain has
more joints than task coordinates), the drift :math:`\\dot J_h\\dot q` lives
in :math:`\\bar h` through :math:`a_0`, and :math:`\\tau_a` is the
minimum-:math:`W`-norm solution of :math:`J^T\\tau_a = F_{task}` (the same
map as :func:`ccrobot.control.redundancy.resolve_redundancy`), since the robot is redundantly
actuated.

Departure from the paper: eq. (16) as printed is
:math:`v = \\ldots - K_v(\\dot X_d - \\dot X) - K_p(X_d - X)`, i.e.
:math:`\\ddot e - K_v\\dot e - K_p e = \\ldots`, which is unstable for
positive gains. The PD terms here carry the stabilising signs. The paper's
force term :math:`J_h M^{-1} J_h^T (F_d - v_n)` is replaced by the explicit
feed-forward wrench ``F_ff`` (e.g. the measured contact wrench, which
cancels the environment's reaction; zero in free space).

Yaw error: ``x`` and ``xd`` are both unwrapped near the home yaw (the
:class:`RobotModel` convention), so ``e = xd − x`` is used without wrapping.

The PD law is :func:`ccrobot.laws.flpd.flpd_task_wrench` and the split
:func:`ccrobot.laws.distribution.min_norm_torque`, traced here with CasADi
and evaluated with numpy in :func:`flpd_numeric`. Everything physical is a
runtime input, so one compiled function serves every gain set. The function is named ``flpd`` with inputs :data:`FLPD_INPUTS` and
outputs :data:`FLPD_OUTPUTS`.
"""

from __future__ import annotations

import hashlib
import os

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from ccrobot.errors import ConfigError, SingularConfiguration
from ccrobot.laws import NUMPY, casadi_namespace
from ccrobot.laws.distribution import min_norm_torque
from ccrobot.laws.flpd import FLPDParams, flpd_task_wrench
from ccrobot.model.robot import RANK_RTOL, RobotModel
from ccrobot.symbolic.codegen import CompileResult, compile_function_info
from ccrobot.symbolic.dynamics import SymbolicRobot
from ccrobot.types import FloatArray

__all__ = [
    "FLPD_INPUTS",
    "FLPD_OUTPUTS",
    "flpd_compiled",
    "flpd_compiled_info",
    "flpd_function",
    "flpd_key",
    "flpd_numeric",
]

FLPD_INPUTS: tuple[str, ...] = (
    "q",
    "x",
    "xdot",
    "xd",
    "xd_dot",
    "xd_ddot",
    "Kp",
    "Kv",
    "F_ff",
    "weights",
)
"""Inputs of ``flpd``: ``q`` (n_tree), ``weights`` (n_act), all others (n_task)."""

FLPD_OUTPUTS: tuple[str, ...] = ("tau_a", "F_task")
"""Outputs of ``flpd``: actuator torques (n_act) [N m], task wrench (n_task) [N, N m]."""


def _as_symbolic(robot: RobotModel | SymbolicRobot) -> SymbolicRobot:
    if isinstance(robot, SymbolicRobot):
        return robot
    if isinstance(robot, RobotModel):
        return SymbolicRobot(robot)
    raise ConfigError(f"expected a RobotModel or SymbolicRobot, got {type(robot).__name__}")


def flpd_function(robot: RobotModel | SymbolicRobot) -> ca.Function:
    """The FL-PD law as the SX :class:`casadi.Function` ``flpd`` (see the module docstring).

    Args:
        robot: The nominal model (or its :class:`SymbolicRobot`).

    Returns:
        ``flpd(q, x, xdot, xd, xd_dot, xd_ddot, Kp, Kv, F_ff, weights) -> (tau_a, F_task)``;
        ``Kp``, ``Kv`` are the diagonals of the gain matrices [1/s², 1/s],
        ``weights`` the positive diagonal of ``W``.
    """
    sym = _as_symbolic(robot)
    nt, na = sym.n_task, sym.n_act
    q, xdot = sym.q, sym.xdot
    x = ca.SX.sym("x", nt)
    xd = ca.SX.sym("xd", nt)
    xd_dot = ca.SX.sym("xd_dot", nt)
    xd_ddot = ca.SX.sym("xd_ddot", nt)
    Kp = ca.SX.sym("Kp", nt)
    Kv = ca.SX.sym("Kv", nt)
    F_ff = ca.SX.sym("F_ff", nt)
    w = ca.SX.sym("weights", na)
    xp = casadi_namespace()
    # Stable PD (paper eq. (16) with the feedback signs corrected, see module docstring).
    gains = FLPDParams(Kp, Kv, 1.0)
    F_task, _ = flpd_task_wrench(xp, gains, x, xdot, xd, xd_dot, xd_ddot, sym.Mbar, sym.hbar, F_ff)
    # Minimum-norm redundancy resolution τ = W⁻¹ J (Jᵀ W⁻¹ J)⁻¹ F.
    tau, _ = min_norm_torque(xp, sym.J, F_task, 1.0 / w, RANK_RTOL)
    return ca.Function(
        "flpd",
        [q, x, xdot, xd, xd_dot, xd_ddot, Kp, Kv, F_ff, w],
        [ca.densify(tau), ca.densify(F_task)],
        list(FLPD_INPUTS),
        list(FLPD_OUTPUTS),
        {"cse": True},
    )


def flpd_key(robot: RobotModel) -> str:
    """Cache-key text of the robot: a digest of the URDF bytes and the model options."""
    h = hashlib.sha256(robot.description.xml.encode("utf-8"))
    return f"flpd robot={robot.name} urdf={h.hexdigest()} mass_scale={robot.mass_scale!r}"


def flpd_compiled_info(
    robot: RobotModel, *, directory: str | os.PathLike[str] | None = None, fallback: bool = True
) -> CompileResult:
    """:func:`flpd_compiled` with the cache outcome (hit / compiled / vm)."""
    return compile_function_info(
        flpd_function(robot), flpd_key(robot), directory=directory, fallback=fallback
    )


def flpd_compiled(
    robot: RobotModel, *, directory: str | os.PathLike[str] | None = None, fallback: bool = True
) -> ca.Function:
    """The ``flpd`` function as cached, compiled C (:func:`~ccrobot.symbolic.codegen.compile_function`).

    Falls back to the CasADi virtual machine with a warning when no C
    compiler is available (unless ``fallback=False``). Wrap the result in
    :class:`~ccrobot.symbolic.codegen.FastCall` for microsecond calls.
    """
    return flpd_compiled_info(robot, directory=directory, fallback=fallback).function


def flpd_numeric(
    robot: RobotModel,
    q: ArrayLike,
    x: ArrayLike,
    xdot: ArrayLike,
    xd: ArrayLike,
    xd_dot: ArrayLike,
    xd_ddot: ArrayLike,
    Kp: ArrayLike,
    Kv: ArrayLike,
    F_ff: ArrayLike,
    weights: ArrayLike,
) -> tuple[FloatArray, FloatArray]:
    """Numpy/Pinocchio reference of ``flpd`` (same inputs, same outputs).

    Uses :meth:`RobotModel.task_dynamics`, :meth:`RobotModel.jacobian_actuated_from_task`
    and the laws of :func:`flpd_function` evaluated with numpy.

    Returns:
        ``(tau_a, F_task)``, shapes (n_act,) [N m] and (n_task,) [N, N m].

    Raises:
        SingularConfiguration: the actuators cannot produce every task wrench at ``q``.
    """
    vecs = {}
    for name, val in (
        ("x", x),
        ("xdot", xdot),
        ("xd", xd),
        ("xd_dot", xd_dot),
        ("xd_ddot", xd_ddot),
        ("Kp", Kp),
        ("Kv", Kv),
        ("F_ff", F_ff),
    ):
        a = np.asarray(val, dtype=float)
        if a.shape != (robot.n_task,) or not np.all(np.isfinite(a)):
            raise ConfigError(
                f"{name} must be {robot.n_task} finite numbers ({', '.join(robot.task_coordinates)}), "
                f"got {np.asarray(val).tolist()}"
            )
        vecs[name] = a
    w = np.asarray(weights, dtype=float)
    if w.shape != (robot.n_act,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ConfigError(f"weights must be {robot.n_act} finite numbers > 0, got {w.tolist()}")
    Mbar, hbar = robot.task_dynamics(q, vecs["xdot"])
    gains = FLPDParams(vecs["Kp"], vecs["Kv"], 1.0)
    F_task, _ = flpd_task_wrench(
        NUMPY,
        gains,
        vecs["x"],
        vecs["xdot"],
        vecs["xd"],
        vecs["xd_dot"],
        vecs["xd_ddot"],
        Mbar,
        hbar,
        vecs["F_ff"],
    )
    J = robot.jacobian_actuated_from_task(q)
    tau, ok = min_norm_torque(NUMPY, J, F_task, 1.0 / w, RANK_RTOL)
    if not ok:
        raise SingularConfiguration("the actuators cannot produce an arbitrary task wrench at q")
    return tau, F_task
