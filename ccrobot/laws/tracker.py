"""The controller's closed configuration ``q(x)`` and the task-space reduction, written once.

Tracker. A closed chain's configuration is implicit in the measured task
pose: ``q(x)`` solves ``[c(q); x(q) − x] = 0``. Every tick starts from the
predicted warm start ``q + S (x − x_prev)`` and takes
:data:`TRACKER_ITERATIONS` conditional Newton steps (each only while the
residual exceeds :data:`IK_TOLERANCE`, steps clamped to
:data:`NEWTON_STEP_LIMIT` rad like :meth:`RobotModel.inverse_kinematics`),
then evaluates ``S = A⁻¹ [0; I]`` (``A = [J_c; J_t]``) at the result. Both
engines run the same steps and report convergence. A robot with idle DOFs
(directions of null(J_c) that move neither an actuator nor the task frame)
has fewer rows in ``A`` than joints: the Newton steps are then minimum-norm
and ``S`` is the map of least kinetic energy (:func:`velocity_map`).

Reduction. With ``S`` and ``A`` at the tracked ``q``:

.. math::

    \\bar M = S^T M S, \\qquad \\bar h = S^T (M a_0 + h(q, S\\dot x)),
    \\qquad a_0 = -A^{-1} [\\dot J_c v; \\dot J_t v],\\ v = S \\dot x,

(the rigid-body task dynamics ``M̄ ẍ + h̄ = Jᵀτ − F``; the same formulas as
:meth:`RobotModel.task_dynamics`, which is the independent oracle).
"""

from __future__ import annotations

from typing import Any

from ccrobot.laws.terms import RobotTerms

#: Newton tolerance of the tracker (= RobotModel's IK tolerance) [m, rad].
IK_TOLERANCE = 1e-12
#: Conditional Newton steps of the tracker per tick (both engines).
TRACKER_ITERATIONS = 2
#: Newton step clamp [rad].
NEWTON_STEP_LIMIT = 0.3


def _task_selector(xp: Any, n_rows: int, n_c: int, n_task: int) -> Any:
    E = xp.zeros2(n_rows, n_task)
    return xp.set_entries(E, [(n_c + j, j, 1.0) for j in range(n_task)])


def has_idle(n_tree: int, n_c: int, n_task: int) -> bool:
    """Whether ``A = [J_c; J_t]`` has fewer rows than columns (idle DOFs; structural)."""
    return n_c + n_task < n_tree


def _weighted_inverse(xp: Any, A: Any, M: Any, B: Any) -> Any:
    """``M⁻¹Aᵀ (A M⁻¹ Aᵀ)⁻¹ B``: the solution of ``A y = B`` of least kinetic energy ``½ yᵀ M y``."""
    Y = xp.solve_spd(M, xp.tr(A))
    return xp.mm(Y, xp.solve(xp.mm(A, Y), B))


def velocity_map(xp: Any, A: Any, n_tree: int, n_c: int, n_task: int, M: Any = None) -> Any:
    """``S`` with ``q̇ = S ẋ`` (n_tree, n_task).

    ``S = A⁻¹ [0; I]`` when ``A`` is square. With idle DOFs (``A`` has
    ``n_tree − n_idle`` rows) the tree velocity of least kinetic energy,
    ``S = M⁻¹Aᵀ(AM⁻¹Aᵀ)⁻¹[0; I]`` — the same map as ``N (NᵀMN)⁻¹ Tᵀ M̄``
    with ``N`` a basis of null(J_c), ``T = J_t N``, ``M̄ = (T (NᵀMN)⁻¹ Tᵀ)⁻¹``
    (both minimize ``½ q̇ᵀMq̇`` subject to ``J_c q̇ = 0``, ``J_t q̇ = ẋ``).
    """
    if not has_idle(n_tree, n_c, n_task):
        return xp.solve(A, _task_selector(xp, n_tree, n_c, n_task))
    if M is None:
        raise ValueError("velocity_map: a model with idle DOFs needs the mass matrix M")
    return _weighted_inverse(xp, A, M, _task_selector(xp, n_c + n_task, n_c, n_task))


def track(
    xp: Any,
    terms: RobotTerms,
    q_prev: Any,
    S_prev: Any,
    x_prev: Any,
    x: Any,
    iterations: int = TRACKER_ITERATIONS,
) -> tuple[Any, Any, Any, Any]:
    """``(q, S, A, converged)`` for the measured pose ``x`` (see the module docstring)."""
    q = q_prev + xp.mv(S_prev, x - x_prev)
    idle = has_idle(terms.n_tree, terms.n_c, terms.n_task)
    for _ in range(iterations):
        c, xt, A = terms.kinematics(q)
        F = xp.concat([c, xt - x])
        res = xp.max_abs(F)
        if xp.branch_taken(res > IK_TOLERANCE):
            # minimum-norm Newton step when idle DOFs leave A with fewer rows than columns
            dq = xp.mv(xp.tr(A), xp.solve(xp.mm(A, xp.tr(A)), -F)) if idle else xp.solve(A, -F)
            step = xp.max_abs(dq)
            dq = xp.where(step > NEWTON_STEP_LIMIT, dq * (NEWTON_STEP_LIMIT / step), dq)
            q = xp.where(res > IK_TOLERANCE, q + dq, q)
    c, xt, A = terms.kinematics(q)
    res = xp.max_abs(xp.concat([c, xt - x]))
    M = terms.mass_matrix(q) if idle else None
    S = velocity_map(xp, A, terms.n_tree, terms.n_c, terms.n_task, M)
    return q, S, A, res <= IK_TOLERANCE


def task_dynamics(xp: Any, terms: RobotTerms, q: Any, A: Any, S: Any, xdot: Any) -> tuple[Any, Any]:
    """``(M̄, h̄)`` at the tracked ``q`` with its ``A`` and ``S`` (see the module docstring)."""
    v = xp.mv(S, xdot)
    dc, dt = terms.drift(q, v)
    M = terms.mass_matrix(q)
    if has_idle(terms.n_tree, terms.n_c, terms.n_task):
        # any a₀ with A a₀ = −[J̇_c v; J̇_t v] gives the same h̄ (Sᵀ M vanishes on idle directions)
        a0 = -_weighted_inverse(xp, A, M, xp.concat([dc, dt]))
    else:
        a0 = -xp.solve(A, xp.concat([dc, dt]))
    h = terms.bias_forces(q, v)
    Mbar = xp.sym(xp.mm(xp.tr(S), xp.mm(M, S)))
    hbar = xp.mv(xp.tr(S), xp.mv(M, a0) + h)
    return Mbar, hbar


__all__ = [
    "IK_TOLERANCE",
    "NEWTON_STEP_LIMIT",
    "TRACKER_ITERATIONS",
    "has_idle",
    "task_dynamics",
    "track",
    "velocity_map",
]
