"""The environment's wrench on the task frame: spring-damper (paper eq. 1) and wall, written once.

Sign convention (used everywhere in ccrobot): ``F`` is the wrench the
**end-effector exerts on the environment**, in task coordinates; the robot
feels ``−F`` (its tree carries ``−J_tᵀ F``). The environment's full wrench is
``F = M_e ẍ + F_r(x, ẋ)``: the attached mass ``M_e`` enters the plant's
inertia exactly (``J_tᵀ M_e J_t``), this module gives the rest,

.. math::

    F_r = s\\,(B_e \\dot x + K_e\\,\\delta) - f\\,n, \\qquad
    \\delta = x - x_{rest}\\ (\\text{angles wrapped to } [-\\pi, \\pi)),

    f = \\max(0,\\ k d + b \\dot d)\\ \\text{if}\\ d = o - n\\cdot x > 0\\ \\text{else}\\ 0,

with ``s = 1`` for an attached spring-damper (0 otherwise) and the wall's
outward normal ``n`` embedded in task coordinates (its entries on the
position axes present, zero on the angle axes; zero without a wall, so
``d = o = 0`` and ``f = 0``). Validated configurations live in
:mod:`ccrobot.sim.environment`.

Other environment models plug in through :class:`EnvironmentLaw`: a frozen
parameter structure (fields :func:`~ccrobot.laws.params.runtime` or
:func:`~ccrobot.laws.params.structural`) with a runtime field ``Me`` and the
methods ``force``, ``potential`` and ``pose``, written against the array
namespace so that both engines evaluate the same definition.
:class:`EnvironmentParams` is the built-in one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from ccrobot.laws.params import runtime, structural
from ccrobot.laws.xp import wrap_angle


@runtime_checkable
class EnvironmentLaw(Protocol):
    """An environment model as a traceable law (its parameters are the structure itself).

    Attributes:
        Me: Attached task-space inertia (n_task, n_task) (zeros: none); a
            runtime field. The plant law adds ``J_tᵀ M_e J_t`` to the inertia.
    """

    Me: Any

    def force(self, xp: Any, x: Any, xdot: Any) -> tuple[Any, Any]:
        """``(F_r, P_e)``: wrench on the environment without ``M_e ẍ`` [N, N m], dissipated power ``≥ 0`` [W]."""
        ...

    def potential(self, xp: Any, x: Any) -> Any:
        """Stored energy [J] (its gradient is the conservative part of ``F_r``)."""
        ...

    def pose(self, xp: Any, x: Any) -> Any:
        """The environment pose a force-controlled controller is given (``Measurement.x_env``)."""
        ...


@dataclass(frozen=True)
class EnvironmentParams:
    """Spring-damper and wall parameters (unused parts zero).

    Attributes:
        Me: Attached environment inertia (n_task, n_task) [kg, kg m²].
        Be: Damping (n_task, n_task) (zero unless attached).
        Ke: Stiffness (n_task, n_task) (zero unless attached).
        rest: Rest pose ``x_rest`` (n_task,).
        wall_normal: Wall normal in task coordinates (n_task,) (zero: no wall).
        wall_stiffness: ``k`` [N/m].
        wall_damping: ``b`` [N s/m].
        wall_offset: ``o`` [m].
        wall: 1.0 with a wall (the reported environment pose is the contact pose).
        pose_default: Environment pose reported without a wall (rest pose or home).
        angle_indices: Task indices of the angles (``roll pitch yaw``), wrapped in ``δ``.
    """

    Me: Any = runtime()
    Be: Any = runtime()
    Ke: Any = runtime()
    rest: Any = runtime()
    wall_normal: Any = runtime()
    wall_stiffness: Any = runtime()
    wall_damping: Any = runtime()
    wall_offset: Any = runtime()
    wall: Any = runtime()
    pose_default: Any = runtime()
    angle_indices: tuple[int, ...] = structural(default=())

    def force(self, xp: Any, x: Any, xdot: Any) -> tuple[Any, Any]:
        """:func:`environment_force` (the :class:`EnvironmentLaw` method)."""
        return environment_force(xp, self, x, xdot)

    def potential(self, xp: Any, x: Any) -> Any:
        """:func:`environment_potential`."""
        return environment_potential(xp, self, x)

    def pose(self, xp: Any, x: Any) -> Any:
        """:func:`environment_pose`."""
        return environment_pose(xp, self, x)


def deflection(xp: Any, p: EnvironmentParams, x: Any) -> Any:
    """``δ = x − x_rest`` with the angle entries wrapped to ``[−π, π)``."""
    d = x - p.rest
    if not p.angle_indices:
        return d
    parts = xp.elements(d)
    for i in p.angle_indices:
        parts[i] = wrap_angle(xp, parts[i])
    return xp.stack(parts)


def environment_force(xp: Any, p: EnvironmentParams, x: Any, xdot: Any) -> tuple[Any, Any]:
    """``(F_r, P_e)``: the environment wrench without the inertial part, and its dissipated power [W]."""
    bx = xp.mv(p.Be, xdot)
    F = bx + xp.mv(p.Ke, deflection(xp, p, x))
    n = p.wall_normal
    d = p.wall_offset - xp.dot(n, x)
    dd = -xp.dot(n, xdot)
    inside = d > 0
    f = xp.where(inside, xp.maximum(0.0, p.wall_stiffness * d + p.wall_damping * dd), 0.0)
    power = xp.dot(xdot, bx) + xp.where(inside, (f - p.wall_stiffness * d) * dd, 0.0)
    return F + (-f) * n, power


def environment_potential(xp: Any, p: EnvironmentParams, x: Any) -> Any:
    """Stored energy ``½ δᵀ K_e δ + ½ k d²`` (``d > 0``) [J]."""
    dlt = deflection(xp, p, x)
    d = p.wall_offset - xp.dot(p.wall_normal, x)
    return 0.5 * xp.dot(dlt, xp.mv(p.Ke, dlt)) + xp.where(
        d > 0, 0.5 * p.wall_stiffness * d * d, 0.0
    )


def environment_pose(xp: Any, p: EnvironmentParams, x: Any) -> Any:
    """The environment pose a force sensor's controller is given: wall contact pose or ``pose_default``."""
    n = p.wall_normal
    pen = p.wall_offset - xp.dot(n, x)
    return xp.where(p.wall > 0.5, x + pen * n, p.pose_default)


__all__ = [
    "EnvironmentLaw",
    "EnvironmentParams",
    "deflection",
    "environment_force",
    "environment_pose",
    "environment_potential",
]
