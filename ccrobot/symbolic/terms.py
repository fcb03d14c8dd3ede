"""Robot terms from :class:`SymbolicRobot`: the CasADi implementation of :class:`ccrobot.laws.terms.RobotTerms`.

Every method calls the robot's ``casadi.Function`` objects on ``SX``
arguments, so a law traced at any ``q`` (RK4 stages, projection iterates)
gets the expressions of that ``q``. Outputs are sparsified: constant zeros
of ``M`` (block diagonal for a parallel robot) and of the Jacobians become
structural, so products and the namespace's ``LDLᵀ`` skip them. The
loop-joint rate Jacobian ``G`` of a planar mechanism is constant; it is read
from :meth:`RobotModel.loop_joint_rate_jacobian` and checked at random
configurations (a configuration-dependent ``G`` is reported as a model
problem: the compiled engine supports planar mechanisms only).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from ccrobot.errors import ModelProblem
from ccrobot.laws.terms import StageTerms
from ccrobot.model.robot import RobotModel
from ccrobot.symbolic.dynamics import SymbolicRobot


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
        self._G = ca.sparsify(ca.SX(ca.DM(G))) if G.size else None
        q, v = sym.q, sym.v
        self._stage_fn = ca.Function(
            "stage_terms",
            [q, v],
            [sym.M, sym.h, sym.Jc, sym.Jt, sym.Jc_dot_v, sym.Jt_dot_v, sym.t],
        )
        self._kin_fn = ca.Function("kin", [q], [sym.c, sym.t, ca.vertcat(sym.Jc, sym.Jt)])

    def stage_terms(self, q: Any, v: Any) -> StageTerms:
        M, h, Jc, Jt, dc, dt, x = self._stage_fn(q, v)
        sp = ca.sparsify
        return StageTerms(sp(M), h, sp(Jc), sp(Jt), self._G, dc, dt, x)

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
        """Largest 3D loop-closure mismatch ``max ‖p₁ − p₂‖`` [m] (RobotModel.constraint_residual)."""
        norms = []
        qq = None if q is self.sym.q else q
        for f1, f2 in self.robot.loop_frame_ids:
            _, p1 = self.sym.frame_placement(f1, qq)
            _, p2 = self.sym.frame_placement(f2, qq)
            norms.append(ca.norm_2(p1 - p2))
        return ca.mmax(ca.vertcat(*norms)) if norms else ca.SX(0)


__all__ = ["SymbolicTerms", "constant_loop_rate_jacobian"]
