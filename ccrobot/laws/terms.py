"""The robot terms a law may ask for: one protocol, two implementations.

Laws that need the robot (the plant's KKT acceleration and projection, the
``q(x)`` tracker, the task-space reduction) receive an object with this
protocol and call it at any configuration (RK4 stages, projection
iterates). Two independent implementations exist and are cross-checked in
the tests (that pair is an oracle, not duplication):

* :class:`ccrobot.model.terms.PinocchioTerms` — numpy, from Pinocchio (the
  numpy engine's dynamics);
* :class:`ccrobot.symbolic.terms.SymbolicTerms` — CasADi ``SX``, from
  :class:`ccrobot.symbolic.dynamics.SymbolicRobot` (the compiled engine's).

Shapes follow the law namespace (1-D numpy vectors, ``SX`` columns).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol


@dataclass(frozen=True)
class StageTerms:
    """Everything of one dynamics evaluation at ``(q, v)``.

    Attributes:
        M: Tree mass matrix (n_tree, n_tree) [kg m²].
        h: Bias forces ``h(q, v)`` (Coriolis, centrifugal, gravity) (n_tree,) [N m].
        Jc: Loop-constraint Jacobian (n_c, n_tree).
        Jt: Task Jacobian (n_task, n_tree).
        G: Loop-joint rate Jacobian (n_loops, n_tree) or ``None`` without loops.
        dc: ``J̇_c v`` (n_c,).
        dt: ``J̇_t v`` (n_task,).
        x: Task pose (n_task,).
        gravity_map: ``Γ(q)`` (n_tree, 3): the generalized force of a uniform
            gravity field ``g`` is ``Γ g`` (``Γ = m J_comᵀ``, ``m`` the total mass)
            [kg m]; ``h`` contains ``−Γ g₀`` for the model's gravity ``g₀``.
    """

    M: Any
    h: Any
    Jc: Any
    Jt: Any
    G: Any
    dc: Any
    dt: Any
    x: Any
    gravity_map: Any = None


class RobotTerms(Protocol):
    """Kinematic and dynamic terms of a closed-chain robot at any ``q`` (and ``v``)."""

    n_tree: int
    n_task: int
    n_act: int
    n_c: int
    actuated_index: tuple[int, ...]

    def stage_terms(self, q: Any, v: Any) -> StageTerms:
        """All terms of one dynamics evaluation."""
        ...

    def constraint(self, q: Any) -> Any:
        """Loop-closure residual ``c(q)`` (n_c,) [m]."""
        ...

    def constraint_jacobian(self, q: Any) -> Any:
        """``J_c(q)`` (n_c, n_tree)."""
        ...

    def mass_matrix(self, q: Any) -> Any:
        """``M(q)`` (n_tree, n_tree)."""
        ...

    def kinematics(self, q: Any) -> tuple[Any, Any, Any]:
        """``(c(q), x(q), [J_c; J_t])``: what the ``q(x)`` tracker needs."""
        ...

    def bias_forces(self, q: Any, v: Any) -> Any:
        """``h(q, v)`` (n_tree,)."""
        ...

    def drift(self, q: Any, v: Any) -> tuple[Any, Any]:
        """``(J̇_c v, J̇_t v)``."""
        ...


__all__ = ["RobotTerms", "StageTerms"]
