"""The plant of :class:`ccrobot.sim.Plant` as CasADi ``SX`` functions.

Same formulation as the numpy/Pinocchio plant (read its module docstring):
the full-tree KKT system with the in-plane loop constraints, the attached
environment mass ``J_tᵀ M_e J_t`` in the inertia, tanh-Coulomb plus viscous
friction at tree and loop joints, the disturbance ``τ_d(t)`` (subtracts),
RK4 with the fixed sub-step and the projection after every sub-step. Every
expression of the robot (kinematics, ``M``, ``h``, ``J_c``, ``J_t``,
``J̇ v``) comes from :class:`ccrobot.symbolic.dynamics.SymbolicRobot`; this
module only assembles them.

KKT solve. The system

.. math::

    \\begin{bmatrix} M' & J_c^T \\\\ J_c & 0 \\end{bmatrix}
    \\begin{bmatrix} \\ddot q \\\\ \\mu \\end{bmatrix}
    = \\begin{bmatrix} r \\\\ -\\dot J_c v \\end{bmatrix},
    \\qquad M' = s M + J_t^T M_e J_t

is solved by block elimination (the Schur complement
``C = J_c M'^{-1} J_c^T``): ``q̈ = Y − Y_J C^{-1}(J_c Y + J̇_c v)`` with
``Y = M'^{-1} r`` and ``Y_J = M'^{-1} J_c^T``. This is the same solution
as the LU of the whole KKT matrix in :class:`~ccrobot.sim.Plant` (exact
arithmetic; they differ by rounding), but ``M'`` is block diagonal (one
block per leg of the tree), so its ``LDLᵀ`` factorization costs the blocks
only (:mod:`ccrobot.laws._sxlinalg`).

The loop-joint rate Jacobian ``G`` (friction at the cut joints) of a
planar mechanism is constant; it is read from
:meth:`RobotModel.loop_joint_rate_jacobian` and checked at random
configurations.

Projection (:data:`PROJECTION_ITERATIONS` conditional Newton steps): the
numpy plant iterates ``q ← q − J_cᵀ(J_c J_cᵀ)⁻¹ c(q)`` with the Jacobian of
the first iterate while ``max|c| > 1e-12`` (at most 10 times). Here the same
steps run a fixed number of times, each one only if the residual is still
above the tolerance (``if_else``), so the iterates are the numpy plant's
ones whenever it converges within that many steps. After an RK4 step of
the shipped scenarios the residual is mostly already ≤ 1e-12 m (no step) and
otherwise one step reaches ~1e-16 m (quadratic convergence from ≤ 1e-9 m);
the engine reports the largest residual after the projection and the tests
assert it stays ≤ 1e-12 m.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ccrobot.engine.layout import Layout
from ccrobot.laws._sxlinalg import ldl_factor, ldl_solve, ldl_solve_factored, sparse
from ccrobot.errors import ModelProblem
from ccrobot.model.robot import RobotModel
from ccrobot.sim.plant import DIVERGENCE_RESIDUAL, MAX_JOINT_SPEED, NEWTON_TOLERANCE
from ccrobot.symbolic.dynamics import SymbolicRobot

SX = ca.SX

#: Conditional Newton steps of the position projection (see the module docstring).
PROJECTION_ITERATIONS = 2

#: Status codes of a failed step (``0`` = fine), in the state's ``fail`` slot.
FAIL_NONFINITE = 1.0
FAIL_RESIDUAL = 2.0
FAIL_SPEED = 3.0
FAIL_KKT = 4.0
FAIL_ACTUATION = 5.0

FAIL_MESSAGES = {
    1: ("SimulationDiverged", "non-finite state"),
    2: ("SimulationDiverged", f"loop residual above {DIVERGENCE_RESIDUAL:g} m after projection"),
    3: ("SimulationDiverged", f"joint speed exceeds {MAX_JOINT_SPEED:g} rad/s"),
    4: ("SimulationDiverged", "singular KKT matrix: the loop constraints lost rank"),
    5: (
        "SingularConfiguration",
        "the active actuators cannot produce an arbitrary task wrench here",
    ),
}


def constant_loop_rate_jacobian(robot: RobotModel) -> np.ndarray:
    """``G`` (n_loops, n_tree), checked to be configuration independent (planar mechanism)."""
    if not robot.n_loops:
        return np.zeros((0, robot.n_tree))
    G = robot.loop_joint_rate_jacobian(robot.q_home)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, robot.n_tree)
        if np.max(np.abs(robot.loop_joint_rate_jacobian(q) - G)) > 1e-12:
            raise ModelProblem(
                f"{robot.name}: the loop-joint rate Jacobian depends on q (non-planar loop joints); "
                "the compiled engine supports planar mechanisms only"
            )
    return np.where(np.abs(G) < 1e-15, 0.0, G)


def plant_parameters(layout: Layout, robot: RobotModel) -> None:
    """Add the plant's runtime parameters to ``layout``."""
    n, na, nt, nl = robot.n_tree, robot.n_act, robot.n_task, robot.n_loops
    layout.add("mass_scale", 1)
    layout.add("limit", na)
    layout.add("fc", n + nl)  # Coulomb level, tree joints then loop joints [N m]
    layout.add("b", n + nl)  # viscous coefficient [N m s/rad]
    layout.add("inv_ws", 1)  # 1 / ω_s [s/rad]
    layout.add("dist_amp", na)
    layout.add("dist_sine", 1)  # 1: a sin(ω t + φ), 0: constant a
    layout.add("dist_omega", 1)
    layout.add("dist_phase", 1)
    layout.add("Me", nt, nt)
    layout.add("Be", nt, nt)
    layout.add("Ke", nt, nt)
    layout.add("rest", nt)
    layout.add("wall_n", nt)
    layout.add("wall_k", 1)
    layout.add("wall_b", 1)
    layout.add("wall_offset", 1)
    layout.add("wall", 1)  # 1: x_env is the wall contact pose
    layout.add("x_env_default", nt)
    layout.add("h", 1)  # RK4 sub-step [s]
    layout.add("period", 1)  # control period [s]
    for ch in ("x", "xdot", "force", "x_env"):
        layout.add(f"bias_{ch}", nt)


def _wrap_python(a: SX) -> SX:
    """``(a + π) % 2π − π`` with Python's ``%`` (result of the divisor's sign)."""
    two_pi = 2.0 * math.pi
    m = ca.fmod(a + math.pi, two_pi)
    m = ca.if_else(m < 0, m + two_pi, m)
    return m - math.pi


def max_abs(e: SX) -> SX:
    return ca.mmax(ca.fabs(e)) if e.numel() else SX(0)


class SymbolicPlant:
    """Builds the plant's SX functions for one robot.

    Attributes:
        sym: The :class:`SymbolicRobot`.
        G: Constant loop-joint rate Jacobian.
        stage_full: ``(q, v, t, p) -> (qdd0, Z, x, xdot, Fr, Jt, dtt, residual3d, ok)``:
            the torque-independent stage (``q̈ = qdd0 + Z τ``).
        accel: ``(q, v, t, tau, p) -> (qdd, ok)``: one dynamics evaluation.
        project: ``(q, v, p) -> (q, v, residual)``: the manifold projection.
    """

    def __init__(self, robot: RobotModel, sym: SymbolicRobot, params: Layout):
        self.robot = robot
        self.sym = sym
        self.params = params
        self.G = constant_loop_rate_jacobian(robot)
        self.n, self.na, self.nt, self.nc = (
            robot.n_tree,
            robot.n_act,
            robot.n_task,
            robot.n_constraint_rows,
        )
        self.act = [int(i) for i in robot.actuated_index]
        coords = robot.task_coordinates
        self.yaw = coords.index("yaw") if "yaw" in coords else -1
        self.p = SX.sym("p", params.size)
        self.P = params.sx(self.p)
        self.t = SX.sym("t")
        self.tau = SX.sym("tau", self.na)
        self._M1 = sparse(sym.M)
        self._Jc = sparse(sym.Jc)
        self._Jt = sparse(sym.Jt)
        self.stage_full = self._stage_function(full=True)
        self.accel = self._stage_function(full=False)
        self.project = self._project_function()

    # ------------------------------------------------------------------ pieces
    def _Bt(self, tau: SX) -> SX:
        """``Bᵀ τ`` with structural zeros on the passive joints."""
        out = [SX(0)] * self.n
        for k, i in enumerate(self.act):
            out[i] = tau[k]
        return ca.vertcat(*out)

    def disturbance(self, t: SX) -> SX:
        P = self.P
        wave = ca.sin(P["dist_omega"] * t + P["dist_phase"])
        return P["dist_amp"] * ca.if_else(P["dist_sine"] > 0.5, wave, 1.0)

    def environment_force(self, x: SX, xdot: SX) -> SX:
        """``F_r(x, ẋ)``: spring-damper part plus wall part (either is zero when not configured)."""
        P = self.P
        delta = x - P["rest"]
        if self.yaw >= 0:
            parts = [delta[i] for i in range(self.nt)]
            parts[self.yaw] = _wrap_python(delta[self.yaw])
            delta = ca.vertcat(*parts)
        F = ca.mtimes(P["Be"], xdot) + ca.mtimes(P["Ke"], delta)
        nt = P["wall_n"]
        d = P["wall_offset"] - ca.dot(nt, x)
        dd = -ca.dot(nt, xdot)
        f = ca.if_else(d > 0, ca.fmax(0, P["wall_k"] * d + P["wall_b"] * dd), 0)
        return F + (-f) * nt

    def env_pose(self, x: SX) -> SX:
        P = self.P
        nt = P["wall_n"]
        pen = P["wall_offset"] - ca.dot(nt, x)
        return ca.if_else(P["wall"] > 0.5, x + pen * nt, P["x_env_default"])

    def residual3d(self) -> SX:
        """Largest 3D loop-closure mismatch ``max ‖p₁ − p₂‖`` [m] (RobotModel.constraint_residual)."""
        sym = self.sym
        norms = []
        for f1, f2 in self.robot.loop_frame_ids:
            _, p1 = sym.frame_placement(f1)
            _, p2 = sym.frame_placement(f2)
            norms.append(ca.norm_2(p1 - p2))
        return ca.mmax(ca.vertcat(*norms)) if norms else SX(0)

    # ------------------------------------------------------------------ stage
    def _stage_function(self, full: bool) -> ca.Function:
        sym, P = self.sym, self.P
        q, v, t = sym.q, sym.v, self.t
        n = self.n
        s = P["mass_scale"]
        Jc, Jt = self._Jc, self._Jt
        dc, dtt = sym.Jc_dot_v, sym.Jt_dot_v
        x = sym.t
        xdot = ca.mtimes(Jt, v)
        taud = self.disturbance(t)
        Q = -self._Bt(taud) - s * sym.h
        # friction at tree joints (ω = v) and loop joints (ω = G v)
        G = SX(ca.DM(self.G))
        w = ca.vertcat(v, ca.mtimes(G, v)) if self.G.size else v
        f = P["fc"] * ca.tanh(w * P["inv_ws"]) + P["b"] * w
        Q = Q - f[:n]
        if self.G.size:
            Q = Q - ca.mtimes(G.T, f[n:])
        Fr = self.environment_force(x, xdot)
        JtMe = ca.mtimes(Jt.T, P["Me"])
        Q = Q - ca.mtimes(Jt.T, Fr) - ca.mtimes(JtMe, dtt)
        Mp = s * self._M1 + ca.mtimes(JtMe, Jt)
        L, D = ldl_factor(Mp)
        ok = ca.mmin(ca.vertcat(*D)) > 0
        if self.nc:
            YJ = ldl_solve_factored(L, D, Jc.T)
            C = ca.mtimes(Jc, YJ)
            Lc, Dc = ldl_factor(C)
            ok = ca.logic_and(ok, ca.mmin(ca.vertcat(*Dc)) > 0)

        def solve_columns(R: SX, drift: SX | None) -> SX:
            Y = ldl_solve_factored(L, D, R)
            if not self.nc:
                return Y
            rhs = ca.mtimes(Jc, Y)
            if drift is not None:
                rhs = rhs + ca.repmat(drift, 1, R.shape[1])
            mu = ldl_solve_factored(Lc, Dc, rhs)
            return Y - ca.mtimes(YJ, mu)

        name_in = ["q", "v", "t"]
        if full:
            u0 = solve_columns(Q, dc)
            Bt = SX(n, self.na)
            for k, i in enumerate(self.act):
                Bt[i, k] = 1.0
            Z = solve_columns(Bt, None)
            outs = [u0, Z, x, xdot, Fr, ca.densify(Jt), dtt, self.residual3d(), ok]
            names = ["qdd0", "Z", "x", "xdot", "Fr", "Jt", "dtt", "residual", "ok"]
            return ca.Function(
                "stage_full",
                [q, v, t, self.p],
                [ca.densify(o) for o in outs],
                [*name_in, "p"],
                names,
                {"cse": True},
            )
        tau = self.tau
        qdd = solve_columns(Q + self._Bt(tau), dc)
        return ca.Function(
            "accel",
            [q, v, t, tau, self.p],
            [ca.densify(qdd), ok],
            [*name_in, "tau", "p"],
            ["qdd", "ok"],
            {"cse": True},
        )

    # ------------------------------------------------------------------ projection
    def _project_function(self) -> ca.Function:
        sym, P = self.sym, self.P
        q0, v = sym.q, sym.v
        if not self.nc:
            f = ca.Function(
                "project",
                [q0, v, self.p],
                [q0, v, SX(0)],
                ["q", "v", "p"],
                ["q_new", "v_new", "residual"],
            )
            return f
        Jc = self._Jc
        c = sym.c
        JJ = ca.mtimes(Jc, Jc.T)
        L, D = ldl_factor(JJ)
        q = q0
        res = max_abs(c)
        for it in range(PROJECTION_ITERATIONS):
            step = ca.mtimes(Jc.T, ldl_solve_factored(L, D, c))
            q = ca.if_else(res > NEWTON_TOLERANCE, q - step, q)
            c = sym.constraint_fn(q)
            res = max_abs(c)
            del it
        M = P["mass_scale"] * sparse(sym.mass_matrix_fn(q))
        X = ldl_solve(M, Jc.T)
        y = ldl_solve(ca.mtimes(Jc, X), ca.mtimes(Jc, v))
        vn = v - ca.mtimes(X, y)
        return ca.Function(
            "project",
            [q0, v, self.p],
            [ca.densify(q), ca.densify(vn), res],
            ["q", "v", "p"],
            ["q_new", "v_new", "residual"],
            {"cse": True},
        )


__all__ = [
    "FAIL_ACTUATION",
    "FAIL_KKT",
    "FAIL_MESSAGES",
    "FAIL_NONFINITE",
    "FAIL_RESIDUAL",
    "FAIL_SPEED",
    "PROJECTION_ITERATIONS",
    "SymbolicPlant",
    "constant_loop_rate_jacobian",
    "max_abs",
    "plant_parameters",
]
