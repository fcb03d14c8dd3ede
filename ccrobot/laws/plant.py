"""The plant's dynamics: full-tree KKT acceleration, projection onto the loop manifold, failure codes.

Written once; :class:`ccrobot.sim.Plant` evaluates it with numpy and
Pinocchio terms, the compiled engine traces it with ``SX`` and
:class:`~ccrobot.symbolic.dynamics.SymbolicRobot` terms.

KKT acceleration. With the loop constraints ``c(q) = 0`` (Jacobian ``J_c``),
the attached environment inertia ``M_e`` and the mass scale ``s``:

.. math::

    \\begin{bmatrix} M' & J_c^T \\\\ J_c & 0 \\end{bmatrix}
    \\begin{bmatrix} \\ddot q \\\\ \\mu \\end{bmatrix}
    = \\begin{bmatrix} Q + B^T\\tau \\\\ -\\dot J_c v \\end{bmatrix},
    \\qquad M' = s M + J_t^T M_e J_t,

    Q = -B^T \\tau_d(t) - s\\,h(q, v) + s\\,\\Gamma(q)(g - g_0) - f_{tree}(v)
        - G^T f_{loop}(G v) - J_t^T F_r(x, \\dot x) - J_t^T M_e \\dot J_t v,

with ``g`` the plant's gravity, ``g₀`` the model's (in ``h``) and ``Γ`` the
gravity map (``Γ g`` is the generalized force of gravity ``g``); solved by block elimination (Schur complement ``C = J_c M'^{-1} J_c^T``):
``q̈ = Y − Y_J C^{-1}(J_c Y + J̇_c v)``, ``Y = M'^{-1} r``,
``Y_J = M'^{-1} J_c^T``; the multipliers ``μ = C^{-1}(J_c Y + J̇_c v)`` are
the loop-closure forces (the tree feels ``−J_cᵀ μ``). ``M'`` is block
diagonal for a parallel robot (one block per leg), which the CasADi
namespace's ``LDLᵀ`` exploits.

Projection (:data:`PROJECTION_ITERATIONS` conditional Newton steps
``q ← q − J_cᵀ(J_c J_cᵀ)⁻¹ c(q)``, each only while ``max|c| >``
:data:`NEWTON_TOLERANCE`, with the Jacobian of the first iterate), then the
kinetic-energy-metric velocity projection ``v ← v − M⁻¹J_cᵀ(J_c M⁻¹
J_cᵀ)⁻¹ J_c v`` (never increases the kinetic energy). Both engines run the
same fixed number of steps and report convergence.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ccrobot.laws.actuation import ActuationParams
from ccrobot.laws.disturbance import DisturbanceParams, disturbance_torque
from ccrobot.laws.environment import EnvironmentLaw
from ccrobot.laws.friction import FrictionParams, friction_generalized_force
from ccrobot.laws.params import nested, runtime, structural
from ccrobot.laws.terms import RobotTerms

#: Newton tolerance of the position projection, max |c(q)| [m].
NEWTON_TOLERANCE = 1e-12
#: Conditional Newton steps of the position projection (both engines).
PROJECTION_ITERATIONS = 2
#: Loop residual after projection that counts as divergence [m].
DIVERGENCE_RESIDUAL = 1e-6
#: Joint speed that counts as divergence [rad/s] (20x the shipped URDF limits).
MAX_JOINT_SPEED = 1e3

#: Smallest ratio of the pivots of ``J_c M'⁻¹ J_cᵀ`` (LDLᵀ / Cholesky², checked every
#: evaluation): below it the reduced closure rows have lost rank (a singular values' ratio ~1e-6).
CONSTRAINT_PIVOT_RATIO = 1e-12

#: Failure codes of one sub-step (``0`` = fine).
FAIL_NONFINITE = 1.0
FAIL_RESIDUAL = 2.0
FAIL_SPEED = 3.0
FAIL_KKT = 4.0
FAIL_ACTUATION = 5.0

FAIL_MESSAGES = {
    1: ("SimulationDiverged", "non-finite state"),
    2: ("SimulationDiverged", f"loop residual above {DIVERGENCE_RESIDUAL:g} m after projection"),
    3: ("SimulationDiverged", f"joint speed exceeds {MAX_JOINT_SPEED:g} rad/s"),
    4: (
        "SimulationDiverged",
        "singular KKT matrix: the loop constraints lost rank (pivots of J_c M⁻¹ J_cᵀ more than "
        f"{1 / CONSTRAINT_PIVOT_RATIO:.0e} apart: a constraint singularity)",
    ),
    5: (
        "SingularConfiguration",
        "the active actuators cannot produce an arbitrary task wrench here",
    ),
}


@dataclass(frozen=True)
class PlantParams:
    """Parameters of the plant law.

    Attributes:
        friction, environment, disturbance, actuation: The sub-laws' parameters.
        mass_scale: ``s``: every link mass and inertia of the plant scaled by it.
        actuated_index: Tree index of each actuator (transmission order).
        gravity: ``g``: the plant's gravity in world coordinates, (3,) [m/s²].
        model_gravity: ``g₀``: the gravity the robot terms' ``h`` contains [m/s²].
    """

    friction: FrictionParams = nested()
    environment: EnvironmentLaw = nested()
    disturbance: DisturbanceParams = nested()
    actuation: ActuationParams = nested()
    mass_scale: Any = runtime()
    actuated_index: tuple[int, ...] = structural()
    gravity: Any = runtime(default=(0.0, 0.0, -9.81))
    model_gravity: tuple[float, float, float] = structural(default=(0.0, 0.0, -9.81))


@dataclass(frozen=True)
class Stage:
    """The torque-independent part of one dynamics evaluation at ``(t, q, v)``.

    Attributes:
        kkt: Factorization of the KKT system (:func:`kkt_factor`).
        Q: Generalized force without the actuator torque (n_tree,).
        dc: ``J̇_c v`` (n_c,).
        Jt, dt: Task Jacobian and ``J̇_t v``.
        x, xdot: Task pose and velocity.
        Fr: Environment wrench without the inertial part (n_task,).
        tau_d: Disturbance torque (n_act,).
        P_friction, P_environment: Dissipated powers [W].
        ok: 1 when ``M'`` and the Schur complement are positive definite.
    """

    kkt: Any
    Q: Any
    dc: Any
    Jt: Any
    dt: Any
    x: Any
    xdot: Any
    Fr: Any
    tau_d: Any
    P_friction: Any
    P_environment: Any
    ok: Any


@dataclass(frozen=True)
class KKT:
    """``M'`` and ``C`` factored, with ``Y_J = M'^{-1} J_c^T`` (see the module docstring)."""

    Mf: Any
    Jc: Any
    YJ: Any
    Cf: Any
    ok: Any


def kkt_factor(xp: Any, Mp: Any, Jc: Any) -> KKT:
    """Factor the KKT system of ``M'`` and ``J_c`` (``J_c`` may have zero rows)."""
    Mf, ok = xp.factor_spd(Mp)
    if Jc is None or xp.rows(Jc) == 0:
        return KKT(Mf, None, None, None, ok)
    YJ = xp.solve_factored(Mf, xp.tr(Jc))
    Cf, okc = xp.factor_spd(xp.mm(Jc, YJ))
    # the reduced closure rows must stay independent: a pivot of C = J_c M'⁻¹ J_cᵀ that falls
    # CONSTRAINT_PIVOT_RATIO below the largest is a rank change (the run stops, FAIL_KKT)
    D = xp.pivots(Cf, xp.rows(Jc))
    well = xp.vmin(D) > CONSTRAINT_PIVOT_RATIO * xp.vmax(D)
    return KKT(Mf, Jc, YJ, Cf, xp.logical_and(xp.logical_and(ok, okc), well))


def kkt_solve(xp: Any, k: KKT, r: Any, drift: Any) -> tuple[Any, Any]:
    """``(q̈, μ)`` for the right-hand side ``r`` (vector, or matrix of columns) and ``J̇_c v``.

    ``drift`` is ``None`` for the homogeneous columns (the actuator map ``Z``).
    """
    Y = xp.solve_factored(k.Mf, r)
    if k.Jc is None:
        return Y, None
    rhs = xp.mm(k.Jc, Y) if xp.ndim(Y) == 2 else xp.mv(k.Jc, Y)
    if drift is not None:
        rhs = rhs + drift
    mu = xp.solve_factored(k.Cf, rhs)
    return Y - (xp.mm(k.YJ, mu) if xp.ndim(Y) == 2 else xp.mv(k.YJ, mu)), mu


def stage(xp: Any, terms: RobotTerms, p: PlantParams, t: Any, q: Any, v: Any) -> Stage:
    """Everything of one dynamics evaluation that does not depend on ``τ`` (see the module docstring)."""
    T = terms.stage_terms(q, v)
    n = terms.n_tree
    s = p.mass_scale
    xdot = xp.mv(T.Jt, v)
    tau_d = disturbance_torque(xp, p.disturbance, t)
    Q = -xp.scatter(n, p.actuated_index, tau_d) - s * T.h
    if T.gravity_map is not None:  # the plant's gravity g instead of the model's g0
        dg = p.gravity - xp.stack([float(g) for g in p.model_gravity])
        Q = Q + s * xp.mv(T.gravity_map, dg)
    Qf, Pf = friction_generalized_force(xp, p.friction, v, T.G)
    Q = Q + Qf
    env = p.environment
    Fr, Pe = env.force(xp, T.x, xdot)
    JtT = xp.tr(T.Jt)
    JtMe = xp.mm(JtT, env.Me)
    Q = Q - xp.mv(JtT, Fr) - xp.mv(JtMe, T.dt)
    Mp = s * T.M + xp.mm(JtMe, T.Jt)
    k = kkt_factor(xp, Mp, T.Jc)
    return Stage(k, Q, T.dc, T.Jt, T.dt, T.x, xdot, Fr, tau_d, Pf, Pe, k.ok)


def acceleration(xp: Any, p: PlantParams, st: Stage, tau: Any, n_tree: int) -> tuple[Any, Any]:
    """``(q̈, μ)`` for the applied actuator torque ``tau`` at the stage ``st``."""
    r = st.Q + xp.scatter(n_tree, p.actuated_index, tau)
    return kkt_solve(xp, st.kkt, r, st.dc)


def free_acceleration(xp: Any, st: Stage) -> Any:
    """``q̈₀``: the tree acceleration with zero actuator torque at the stage ``st``."""
    return kkt_solve(xp, st.kkt, st.Q, st.dc)[0]


def actuator_map(xp: Any, p: PlantParams, st: Stage, n_tree: int) -> Any:
    """``Z`` with ``q̈ = q̈₀ + Z τ`` (n_tree, n_act): the homogeneous KKT solution per actuator."""
    B = xp.zeros2(n_tree, len(p.actuated_index))
    B = xp.set_entries(B, [(i, k, 1.0) for k, i in enumerate(p.actuated_index)])
    return kkt_solve(xp, st.kkt, B, None)[0]


def mapped_acceleration(xp: Any, qdd0: Any, Z: Any, tau: Any) -> Any:
    """``q̈ = q̈₀ + Z τ`` (the stage's affine map in the applied torque)."""
    return qdd0 + xp.mv(Z, tau)


def contact_wrench_of(xp: Any, p: PlantParams, Jt: Any, dt: Any, Fr: Any, qdd: Any) -> Any:
    """``F = F_r + M_e ẍ`` with ``ẍ = J_t q̈ + J̇_t v`` [N, N m]."""
    xdd = xp.mv(Jt, qdd) + dt
    return Fr + xp.mv(p.environment.Me, xdd)


def contact_wrench(xp: Any, p: PlantParams, st: Stage, qdd: Any) -> Any:
    """:func:`contact_wrench_of` at the stage ``st``."""
    return contact_wrench_of(xp, p, st.Jt, st.dt, st.Fr, qdd)


def _residual(xp: Any, c: Any) -> Any:
    """``max |c|``, NaN if any entry is not finite (both namespaces)."""
    return xp.where(xp.isfinite(c), xp.max_abs(c), xp.nan)


def project(
    xp: Any,
    terms: RobotTerms,
    p: PlantParams,
    q: Any,
    v: Any,
    iterations: int = PROJECTION_ITERATIONS,
) -> tuple[Any, Any, Any, Any]:
    """Position and velocity projection onto the loop manifold.

    Returns:
        ``(q, v, residual, ok)``: ``residual = max|c(q)|`` after the Newton
        steps [m]; ``ok`` is 1 when ``J_c M⁻¹ J_cᵀ`` was positive definite.
    """
    Jc = terms.constraint_jacobian(q)
    if Jc is None or xp.rows(Jc) == 0:
        return q, v, 0.0, 1.0
    c = terms.constraint(q)
    res = _residual(xp, c)
    JJf, _ = xp.factor_spd(xp.mm(Jc, xp.tr(Jc)))
    JcT = xp.tr(Jc)
    for _ in range(iterations):
        if xp.branch_taken(res > NEWTON_TOLERANCE):
            q = xp.where(res > NEWTON_TOLERANCE, q - xp.mv(JcT, xp.solve_factored(JJf, c)), q)
            c = terms.constraint(q)
            res = _residual(xp, c)
    M = p.mass_scale * terms.mass_matrix(q)
    X = xp.solve_spd(M, JcT)
    Cf, ok = xp.factor_spd(xp.mm(Jc, X))
    y = xp.solve_factored(Cf, xp.mv(Jc, v))
    return q, v - xp.mv(X, y), res, ok


def failure_code(
    xp: Any, q_rk: Any, v_rk: Any, v_new: Any, residual: Any, ok: Any, fail: Any
) -> Any:
    """Failure code of one sub-step, in the plant's order of checks; ``fail`` (earlier code) sticks."""
    finite = xp.isfinite(xp.concat([q_rk, v_rk]))
    # a NaN speed fails the bound in both namespaces (CasADi's max skips NaN)
    speed = xp.where(xp.isfinite(v_new), xp.max_abs(v_new), xp.nan)
    code = xp.where(
        ok < 0.5,
        FAIL_KKT,
        xp.where(
            xp.logical_not(finite),
            FAIL_NONFINITE,
            xp.where(
                xp.logical_not(residual <= DIVERGENCE_RESIDUAL),
                FAIL_RESIDUAL,
                xp.where(xp.logical_not(speed <= MAX_JOINT_SPEED), FAIL_SPEED, 0.0),
            ),
        ),
    )
    return xp.where(fail > 0, fail, code)


__all__ = [
    "DIVERGENCE_RESIDUAL",
    "CONSTRAINT_PIVOT_RATIO",
    "FAIL_ACTUATION",
    "FAIL_KKT",
    "FAIL_MESSAGES",
    "FAIL_NONFINITE",
    "FAIL_RESIDUAL",
    "FAIL_SPEED",
    "KKT",
    "MAX_JOINT_SPEED",
    "NEWTON_TOLERANCE",
    "PROJECTION_ITERATIONS",
    "ActuationParams",
    "PlantParams",
    "Stage",
    "acceleration",
    "actuator_map",
    "contact_wrench",
    "contact_wrench_of",
    "mapped_acceleration",
    "failure_code",
    "free_acceleration",
    "kkt_factor",
    "kkt_solve",
    "project",
    "stage",
]
