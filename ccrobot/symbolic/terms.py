"""Robot terms from :class:`SymbolicRobot`: the CasADi implementation of :class:`ccrobot.laws.terms.RobotTerms`.

Every method calls the robot's ``casadi.Function`` objects on ``SX``
arguments, so a law traced at any ``q`` (RK4 stages, projection iterates)
gets the expressions of that ``q``. Outputs are sparsified: constant zeros
of ``M`` (block diagonal for a parallel robot) and of the Jacobians become
structural, so products and the namespace's ``LDLᵀ`` skip them. The
loop-joint rate Jacobian ``G`` of a planar mechanism is constant; it is read
from :meth:`RobotModel.loop_joint_rate_jacobian` and checked at random
configurations; otherwise it is built symbolically,
``(R₁a)ᵀ(ω₂ − ω₁)`` with ``[ω]× = Ṙ Rᵀ`` of each cut frame.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ccrobot.laws.terms import StageTerms
from ccrobot.model.robot import RobotModel
from ccrobot.symbolic.dynamics import SymbolicRobot, cut_rows_sx


def constant_loop_rate_jacobian(robot: RobotModel) -> np.ndarray | None:
    """``G`` (n_loops, n_tree) if it is configuration independent (planar mechanism), else ``None``."""
    if not robot.n_loops:
        return np.zeros((0, robot.n_tree))
    G = robot.loop_joint_rate_jacobian(robot.q_home)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, robot.n_tree)
        if np.max(np.abs(robot.loop_joint_rate_jacobian(q) - G)) > 1e-12:
            return None
    return np.where(np.abs(G) < 1e-15, 0.0, G)


def symbolic_loop_rate_jacobian(sym: SymbolicRobot) -> ca.SX:
    """``G(q)`` (n_loops, n_tree) as SX: ``(R₁a)ᵀ(ω₂ − ω₁)`` per revolute cut, 0 rows otherwise."""
    q, v = sym.q, sym.v
    rows = []
    for cut, (f1, f2) in zip(sym.robot.closure.cuts, sym.robot.loop_frame_ids, strict=True):
        if cut.kind != "revolute":
            rows.append(ca.SX.zeros(1, sym.n_tree))
            continue
        R1, _ = sym.frame_placement(f1)
        R2, _ = sym.frame_placement(f2)
        w = []
        for R in (R1, R2):
            W = ca.mtimes(ca.jtimes(R, q, v), R.T)  # [ω]× = Ṙ Rᵀ
            w.append(ca.vertcat(W[2, 1], W[0, 2], W[1, 0]))
        a = ca.mtimes(R1, ca.SX(ca.DM(cut.axis)))
        rows.append(ca.jacobian(ca.dot(a, w[1] - w[0]), v))
    return ca.vertcat(*rows)


class SymbolicTerms:
    """``SX`` robot terms of one :class:`SymbolicRobot` (see the module docstring)."""

    def __init__(self, sym: SymbolicRobot):
        self.sym = sym
        robot = sym.robot
        self.robot = robot
        self.n_tree, self.n_task, self.n_act, self.n_c = sym.n_tree, sym.n_task, sym.n_act, sym.n_c
        self.n_loops = robot.n_loops
        self.actuated_index = tuple(int(i) for i in robot.actuated_index)
        G = constant_loop_rate_jacobian(robot)
        q, v = sym.q, sym.v
        outs = [sym.M, sym.h, sym.Jc, sym.Jt, sym.Jc_dot_v, sym.Jt_dot_v, sym.t, sym.gravity_map]
        self._G_fn = None
        if G is not None:
            self._G = ca.sparsify(ca.SX(ca.DM(G))) if G.size else None
        else:
            self._G = None
            self._G_fn = ca.Function("loop_rate_jacobian", [q], [symbolic_loop_rate_jacobian(sym)])
        self._stage_fn = ca.Function("stage_terms", [q, v], outs)
        self._kin_fn = ca.Function("kin", [q], [sym.c, sym.t, ca.vertcat(sym.Jc, sym.Jt)])

    def stage_terms(self, q: Any, v: Any) -> StageTerms:
        M, h, Jc, Jt, dc, dt, x, Gamma = self._stage_fn(q, v)
        sp = ca.sparsify
        G = self._G if self._G_fn is None else sp(self._G_fn(q))
        return StageTerms(sp(M), h, sp(Jc), sp(Jt), G, dc, dt, x, sp(Gamma))

    def constraint(self, q: Any) -> Any:
        return self.sym.constraint_fn(q)

    def constraint_jacobian(self, q: Any) -> Any:
        if not self.n_c:
            return None
        return ca.sparsify(self.sym.constraint_jacobian_fn(q))

    def mass_matrix(self, q: Any) -> Any:
        return ca.sparsify(self.sym.mass_matrix_fn(q))

    def kinematics(self, q: Any) -> tuple[Any, Any, Any]:
        c, x, A = self._kin_fn(q)
        return c, x, ca.sparsify(A)

    def bias_forces(self, q: Any, v: Any) -> Any:
        return self.sym.bias_fn(q, v)

    def drift(self, q: Any, v: Any) -> tuple[Any, Any]:
        return self.sym.drift_fn(q, v)

    def task_pose(self, q: Any) -> Any:
        return self.sym.task_pose_fn(q)

    def loop_mismatch(self, q: Any) -> Any:
        """Largest loop-closure mismatch (RobotModel.constraint_residual): ``‖p₂ − p₁‖`` [m]
        and ``|angular row|`` [rad] over all cuts (full rows)."""
        parts = []
        qq = None if q is self.sym.q else q
        for cut, (f1, f2) in zip(self.robot.closure.cuts, self.robot.loop_frame_ids, strict=True):
            R1, p1 = self.sym.frame_placement(f1, qq)
            R2, p2 = self.sym.frame_placement(f2, qq)
            r = cut_rows_sx(cut, R1, p1, R2, p2)
            parts.append(ca.norm_2(r[:3]))
            for i in range(3, cut.n_rows):
                parts.append(ca.fabs(r[i]))
        return ca.mmax(ca.vertcat(*parts)) if parts else ca.SX(0)


__all__ = ["SymbolicTerms", "constant_loop_rate_jacobian", "symbolic_loop_rate_jacobian"]
