"""Closed-chain dynamics as CasADi ``SX`` expressions, generated from the Pinocchio tree.

:class:`SymbolicRobot` rebuilds the kinematics and dynamics of a
:class:`~ccrobot.model.robot.RobotModel` symbolically, with the formulation of
that module (see its docstring):

.. math::

    M(q)\\ddot q + h(q, \\dot q) = B^T\\tau_a + J_c^T\\lambda - J_t^T F,
    \\qquad c(q) = r(q)_{\\text{rows}},\\qquad x = t(q),

    A = \\begin{bmatrix}J_c\\\\ J_t\\end{bmatrix},\\quad
    S = A^{-1}\\begin{bmatrix}0\\\\ I\\end{bmatrix},\\quad
    a_0 = -A^{-1}\\begin{bmatrix}\\dot J_c \\dot q\\\\ \\dot J_t \\dot q\\end{bmatrix},

    \\bar M = S^T M S,\\qquad \\bar h = S^T\\,(M a_0 + h(q, S\\dot x)),\\qquad J = B S,

with ``r`` the loop cuts' rows (:mod:`ccrobot.model.cuts`: revolute 5,
spherical 3, fixed 6, the fixed cut's ``log₃`` written with its series near
the identity so it is differentiable there) and ``rows`` the reduction the
model chose at home (:mod:`ccrobot.model.closure`); ``t`` is a subset of
``x y z roll pitch yaw`` (:mod:`ccrobot.model.rpy`). So
:math:`\\bar M\\ddot x + \\bar h = J^T\\tau_a - F` with
:math:`\\dot q_a = J\\dot x`. These are the closed-chain counterparts of the
paper's task-space quantities, eqs. (25)-(28): :math:`S` plays the role of
:math:`J^\\#` (exact here, since the loop constraints make
:math:`\\dot q = S\\dot x` unique) and :math:`\\bar M = S^T M S` that of
:math:`J^{\\dagger} M J^\\#`.

Because ``q(x)`` is only implicit (the loops are closed numerically by
:meth:`RobotModel.inverse_kinematics`), every reduced quantity is a function of
the closed configuration ``q`` *and* ``ẋ``; ``q`` must satisfy ``c(q) = 0``.

Why our own tree walk rather than ``pinocchio.casadi`` or adam-robotics: the
``pin`` wheel ships no CasADi bindings, and adam rebuilds its own tree from the
URDF. Walking ``robot.model`` directly uses *the same tree Pinocchio uses*:
its joint order and ``idx_v``, its joint placements, its inertias with fixed
links already merged into their parent bodies (and any ``mass_scale``
applied), and the extra operational frames :class:`RobotModel` adds for the
loop-joint sides and the task frame, which exist in no URDF parser. It needs
no extra dependency, and the numeric and symbolic paths cannot drift apart.

Algorithms: forward kinematics by composing joint placements; the mass matrix
by the composite-rigid-body algorithm and the bias ``h(q, v)`` (Coriolis,
centrifugal and gravity) by the recursive Newton-Euler algorithm, both in
local body frames with Pinocchio's spatial conventions (linear part first);
``J_c``, ``J_t`` by algorithmic differentiation of ``c`` and ``t`` and
``J̇ v = ∂(J v)/∂q · v`` by a forward-mode product (``casadi.jtimes``).
Joint axes are read from each joint's motion subspace at ``q = 0``, so
``RX/RY/RZ``, ``RevoluteUnaligned`` and prismatic 1-DOF joints all work.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pinocchio as pin

from ccrobot.errors import ModelProblem
from ccrobot.model.robot import RobotModel

SX = ca.SX

__all__ = ["SymbolicRobot", "cut_rows_sx"]


def _skew_coeffs(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _cross(a: SX, b: SX) -> SX:
    return ca.vertcat(
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def _const(a: np.ndarray) -> SX:
    """A numeric array as an SX constant (exact zeros drop out of products)."""
    return SX(ca.DM(np.asarray(a, dtype=float)))


class _Placement:
    """A rigid transform ``(R, p)`` mapping child coordinates to parent coordinates."""

    __slots__ = ("R", "p")

    def __init__(self, R: SX, p: SX):
        self.R = R
        self.p = p

    def __mul__(self, other: _Placement) -> _Placement:
        return _Placement(ca.mtimes(self.R, other.R), self.p + ca.mtimes(self.R, other.p))

    @staticmethod
    def from_se3(M: pin.SE3) -> _Placement:
        return _Placement(_const(M.rotation), _const(M.translation))

    # Spatial vectors are [linear; angular] (Pinocchio's order).
    def act_inv_motion(self, lin: SX, ang: SX) -> tuple[SX, SX]:
        """Motion expressed in the parent frame -> child frame."""
        Rt = self.R.T
        return ca.mtimes(Rt, lin - _cross(self.p, ang)), ca.mtimes(Rt, ang)

    def act_force(self, f: SX, n: SX) -> tuple[SX, SX]:
        """Force expressed in the child frame -> parent frame."""
        Rf = ca.mtimes(self.R, f)
        return Rf, ca.mtimes(self.R, n) + _cross(self.p, Rf)

    def act_matrix(self) -> SX:
        """6x6 motion transform child -> parent (``[v; ω]`` ordering)."""
        R, p = self.R, self.p
        px = ca.vertcat(
            ca.horzcat(0, -p[2], p[1]),
            ca.horzcat(p[2], 0, -p[0]),
            ca.horzcat(-p[1], p[0], 0),
        )
        return ca.vertcat(ca.horzcat(R, ca.mtimes(px, R)), ca.horzcat(SX.zeros(3, 3), R))


class _Joint:
    """One 1-DOF joint: its kind, its unit axis (in the joint frame) and index in ``v``."""

    __slots__ = ("axis", "idx", "revolute")

    def __init__(self, revolute: bool, axis: np.ndarray, idx: int):
        self.revolute = revolute
        self.axis = axis
        self.idx = idx

    def motion(self, qj: SX) -> _Placement:
        a = self.axis
        if not self.revolute:
            return _Placement(SX.eye(3), _const(a) * qj)
        # Rodrigues with numeric coefficients, R = a aᵀ + (I - a aᵀ) cos q + [a]x sin q,
        # so entries with zero coefficients vanish structurally (R_zz = 1 for RZ).
        aa = np.outer(a, a)
        K = _skew_coeffs(a)
        cq, sq = ca.cos(qj), ca.sin(qj)
        rows = []
        for i in range(3):
            row = []
            for j in range(3):
                e = SX(0)
                if aa[i, j] != 0.0:
                    e = e + aa[i, j]
                cc = (1.0 if i == j else 0.0) - aa[i, j]
                if cc != 0.0:
                    e = e + cc * cq
                if K[i, j] != 0.0:
                    e = e + K[i, j] * sq
                row.append(e)
            rows.append(ca.horzcat(*row))
        return _Placement(ca.vertcat(*rows), SX.zeros(3, 1))

    def subspace(self) -> tuple[np.ndarray, np.ndarray]:
        """Motion subspace ``S`` as (linear, angular) columns in the joint frame."""
        if self.revolute:
            return np.zeros(3), self.axis
        return self.axis, np.zeros(3)


_IDENTITY = _Placement(SX.eye(3), SX.zeros(3, 1))


class SymbolicRobot:
    """CasADi ``SX`` kinematics, dynamics and closed-chain reduction of a robot.

    Attributes:
        robot: The numeric model the expressions are generated from.
        n_tree, n_task, n_act, n_c: Dimensions (``n_c`` the reduced closure rows).
        q: Tree configuration symbol, shape (n_tree, 1) [rad].
        v: Tree velocity symbol, shape (n_tree, 1) [rad/s].
        a: Tree acceleration symbol, shape (n_tree, 1) [rad/s²].
        xdot: Task velocity symbol, shape (n_task, 1) [m/s, rad/s].
        M: Mass matrix ``M(q)``, (n_tree, n_tree) [kg m²] (revolute joints).
        h: Bias ``h(q, v)`` = Coriolis/centrifugal + gravity, (n_tree, 1) [N m].
        gravity_map: ``Γ(q)`` (n_tree, 3) [kg m]: gravity ``g`` exerts ``Γ g`` (``h(q, 0) = −Γ g₀``).
        c: Reduced loop constraint ``c(q)``, (n_c, 1) [m, rad].
        t: Task pose ``x = t(q)``, (n_task, 1) [m, rad]; roll and yaw
            unwrapped within ±π of their home values, as in :class:`RobotModel`
            (for planar mechanisms ``∂yaw/∂q = nᵀ J_ω``).
        Jc, Jt: ``∂c/∂q`` (n_c, n_tree) and ``∂t/∂q`` (n_task, n_tree).
        Jc_dot_v, Jt_dot_v: ``J̇_c v``, ``J̇_t v`` as functions of (q, v).
        A: ``[J_c; J_t]``, (n_tree, n_tree) for the shipped robots.
        S: ``q̇ = S ẋ``, (n_tree, n_task), function of q.
        J: ``q̇_a = J ẋ``, (n_act, n_task), function of q.
        a0: Tree acceleration at ``ẍ = 0``, (n_tree, 1), function of (q, xdot).
        Mbar: ``Sᵀ M S``, (n_task, n_task) [kg, kg m, kg m²], function of q.
        hbar: ``Sᵀ (M a0 + h(q, S ẋ))``, (n_task, 1) [N, N m], function of (q, xdot).

    Functions (:class:`casadi.Function`, inputs and outputs named):
        ``mass_matrix_fn(q) -> M``, ``bias_fn(q, v) -> h``,
        ``inverse_dynamics_fn(q, v, a) -> tau``, ``constraint_fn(q) -> c``,
        ``constraint_jacobian_fn(q) -> Jc``, ``task_pose_fn(q) -> x``,
        ``task_jacobian_fn(q) -> Jt``, ``drift_fn(q, v) -> (Jc_dot_v, Jt_dot_v)``,
        ``velocity_map_fn(q) -> S``, ``jacobian_fn(q) -> J``,
        ``task_dynamics_fn(q, xdot) -> (Mbar, hbar)`` and
        ``reduction_fn(q, xdot) -> (Mbar, hbar, J)`` (one shared graph).

    ``q`` must be a closed configuration (e.g. from
    :meth:`RobotModel.inverse_kinematics`) for the reduced quantities to mean
    anything; the tree quantities accept any ``q``.
    """

    def __init__(self, robot: RobotModel):
        self.robot = robot
        model = robot.model
        self.model = model
        self.n_tree = int(robot.n_tree)
        self.n_task = int(robot.n_task)
        self.n_act = int(robot.n_act)
        self.n_c = int(robot.n_constraint_rows)
        self._joints = self._read_joints(model)

        self.q = SX.sym("q", self.n_tree)
        self.v = SX.sym("v", self.n_tree)
        self.a = SX.sym("a", self.n_tree)
        self.xdot = SX.sym("xdot", self.n_task)

        q, v = self.q, self.v
        self._oMi = self.joint_placements(q)
        self.M = self.mass_matrix(q)
        self.h = self.inverse_dynamics(q, v, SX.zeros(self.n_tree))
        self.c = self._constraint_expr()
        self.t = self._task_expr()
        self.Jc = ca.jacobian(self.c, q)
        self.Jt = ca.jacobian(self.t, q)
        self.Jc_dot_v = ca.jtimes(ca.mtimes(self.Jc, v), q, v)
        self.gravity_map = self._gravity_map_expr()
        self.Jt_dot_v = ca.jtimes(ca.mtimes(self.Jt, v), q, v)

        # Closed-chain reduction (RobotModel.task_dynamics, symbolically).
        A = ca.vertcat(self.Jc, self.Jt)
        self.A = A
        # One factorisation: A⁻¹ = [P | S] gives both S and a0 = -(P J̇c q̇ + S J̇t q̇).
        Ainv = self._solve(A, SX.eye(self.n_c + self.n_task))
        P, self.S = Ainv[:, : self.n_c], Ainv[:, self.n_c :]
        self.J = self.S[robot.actuated_index.tolist(), :]
        vx = ca.mtimes(self.S, self.xdot)
        dc = ca.substitute(self.Jc_dot_v, v, vx)
        dt = ca.substitute(self.Jt_dot_v, v, vx)
        self.a0 = -(ca.mtimes(P, dc) + ca.mtimes(self.S, dt))
        h_x = ca.substitute(self.h, v, vx)
        Mbar = ca.mtimes([self.S.T, self.M, self.S])
        self.Mbar = 0.5 * (Mbar + Mbar.T)
        self.hbar = ca.mtimes(self.S.T, ca.mtimes(self.M, self.a0) + h_x)

        qn, vn, xn = ["q"], ["q", "v"], ["q", "xdot"]
        self.mass_matrix_fn = ca.Function("mass_matrix", [q], [self.M], qn, ["M"])
        self.bias_fn = ca.Function("bias", [q, v], [self.h], vn, ["h"])
        self.inverse_dynamics_fn = ca.Function(
            "inverse_dynamics",
            [q, v, self.a],
            [self.inverse_dynamics(q, v, self.a)],
            ["q", "v", "a"],
            ["tau"],
        )
        self.constraint_fn = ca.Function("constraint", [q], [self.c], qn, ["c"])
        self.constraint_jacobian_fn = ca.Function("constraint_jacobian", [q], [self.Jc], qn, ["Jc"])
        self.task_pose_fn = ca.Function("task_pose", [q], [self.t], qn, ["x"])
        self.task_jacobian_fn = ca.Function("task_jacobian", [q], [self.Jt], qn, ["Jt"])
        self.drift_fn = ca.Function(
            "acceleration_drift",
            [q, v],
            [self.Jc_dot_v, self.Jt_dot_v],
            vn,
            ["Jc_dot_v", "Jt_dot_v"],
        )
        self.velocity_map_fn = ca.Function("velocity_map_tree_from_task", [q], [self.S], qn, ["S"])
        self.jacobian_fn = ca.Function("jacobian_actuated_from_task", [q], [self.J], qn, ["J"])
        self.task_dynamics_fn = ca.Function(
            "task_dynamics", [q, self.xdot], [self.Mbar, self.hbar], xn, ["Mbar", "hbar"]
        )
        self.reduction_fn = ca.Function(
            "closed_chain_reduction",
            [q, self.xdot],
            [self.Mbar, self.hbar, self.J],
            xn,
            ["Mbar", "hbar", "J"],
        )

    # ------------------------------------------------------------------ tree
    @staticmethod
    def _read_joints(model: pin.Model) -> list[_Joint]:
        """Kind and axis of every joint from its motion subspace at ``q = 0`` (index 0: the universe)."""
        data = model.createData()
        pin.computeJointJacobians(model, data, pin.neutral(model))
        joints: list[_Joint] = [_Joint(True, np.zeros(3), -1)]  # universe placeholder
        for j in range(1, model.njoints):
            jm = model.joints[j]
            if jm.nq != 1 or jm.nv != 1:
                raise ModelProblem(
                    f"joint {model.names[j]!r} ({jm.shortname()}) has nq={jm.nq}, nv={jm.nv}: "
                    "only 1-DOF revolute or prismatic joints are supported"
                )
            col = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)[:, jm.idx_v]
            lin, ang = col[:3], col[3:]
            if np.linalg.norm(ang) > 1e-12 and np.linalg.norm(lin) < 1e-12:
                joints.append(_Joint(True, ang / np.linalg.norm(ang), jm.idx_v))
            elif np.linalg.norm(lin) > 1e-12 and np.linalg.norm(ang) < 1e-12:
                joints.append(_Joint(False, lin / np.linalg.norm(lin), jm.idx_v))
            else:
                raise ModelProblem(
                    f"joint {model.names[j]!r} ({jm.shortname()}) is neither revolute nor prismatic "
                    f"(motion subspace {np.round(col, 6).tolist()})"
                )
        return joints

    def _local_placement(self, j: int, qj: SX) -> _Placement:
        """``liMi`` of joint ``j``: joint placement times joint motion."""
        joint = self._joints[j]
        return _Placement.from_se3(self.model.jointPlacements[j]) * joint.motion(qj)

    def joint_placements(self, q: SX) -> list[_Placement]:
        """World placements ``oMi`` of every joint (index 0 is the universe)."""
        model = self.model
        oMi: list[_Placement] = [_Placement(SX.eye(3), SX.zeros(3, 1))]
        for j in range(1, model.njoints):
            jt = self._joints[j]
            oMi.append(oMi[model.parents[j]] * self._local_placement(j, q[jt.idx]))
        return oMi

    def frame_placement(self, frame_id: int, q: SX | None = None) -> tuple[SX, SX]:
        """World rotation (3, 3) and position (3, 1) of a Pinocchio frame, in ``q`` (default :attr:`q`)."""
        frame = self.model.frames[frame_id]
        oMi = self._oMi if q is None else self.joint_placements(q)
        oMf = oMi[frame.parentJoint] * _Placement.from_se3(frame.placement)
        return oMf.R, oMf.p

    def inverse_dynamics(self, q: SX, v: SX, a: SX, gravity: bool = True) -> SX:
        """RNEA: ``τ = M(q) a + h(q, v)`` as an SX column (n_tree, 1) [N m].

        .. math:: v_i = {}^iX_{\\lambda(i)} v_{\\lambda(i)} + S_i \\dot q_i,\\quad
                  a_i = {}^iX_{\\lambda(i)} a_{\\lambda(i)} + S_i \\ddot q_i + v_i \\times S_i \\dot q_i,

                  f_i = I_i a_i + v_i \\times^* I_i v_i,\\quad
                  \\tau_i = S_i^T f_i,\\quad f_{\\lambda(i)} \\mathrel{+}= {}^{\\lambda(i)}X^*_i f_i,

        with the base acceleration ``-g`` so gravity enters as a fictitious
        upward acceleration.
        """
        model = self.model
        nj = model.njoints
        g = np.asarray(model.gravity.linear, dtype=float) if gravity else np.zeros(3)
        vel: list[tuple[SX, SX]] = [(SX.zeros(3, 1), SX.zeros(3, 1))]
        acc: list[tuple[SX, SX]] = [(_const(-g), SX.zeros(3, 1))]
        frc: list[list[SX]] = [[SX.zeros(3, 1), SX.zeros(3, 1)] for _ in range(nj)]
        lis: list[_Placement] = [_IDENTITY]
        for j in range(1, nj):
            jt = self._joints[j]
            k = jt.idx
            X = self._local_placement(j, q[k])
            lis.append(X)
            Sl, Sa = (_const(s) for s in jt.subspace())
            p = model.parents[j]
            vl, va = X.act_inv_motion(*vel[p])
            vl, va = vl + Sl * v[k], va + Sa * v[k]
            al, aa = X.act_inv_motion(*acc[p])
            # v × (S q̇) (motion cross product)
            wl, wa = Sl * v[k], Sa * v[k]
            al = al + Sl * a[k] + _cross(va, wl) + _cross(vl, wa)
            aa = aa + Sa * a[k] + _cross(va, wa)
            vel.append((vl, va))
            acc.append((al, aa))
            In = model.inertias[j]
            m, cvec, Ic = float(In.mass), _const(In.lever), _const(In.inertia)
            # I·[l; w] = [m (l - c×w); Ic w + c × m (l - c×w)]
            fl_v = m * (vl - _cross(cvec, va))
            fa_v = ca.mtimes(Ic, va) + _cross(cvec, fl_v)
            fl_a = m * (al - _cross(cvec, aa))
            fa_a = ca.mtimes(Ic, aa) + _cross(cvec, fl_a)
            # + v ×* (I v)
            frc[j][0] = frc[j][0] + fl_a + _cross(va, fl_v)
            frc[j][1] = frc[j][1] + fa_a + _cross(va, fa_v) + _cross(vl, fl_v)
        tau = [SX(0)] * self.n_tree
        for j in range(nj - 1, 0, -1):
            jt = self._joints[j]
            Sl, Sa = jt.subspace()
            fl, fa = frc[j]
            tau[jt.idx] = ca.dot(_const(Sl), fl) + ca.dot(_const(Sa), fa)
            p = model.parents[j]
            if p > 0:
                X = lis[j]
                pl, pa = X.act_force(fl, fa)
                frc[p][0] = frc[p][0] + pl
                frc[p][1] = frc[p][1] + pa
        return ca.vertcat(*tau)

    def mass_matrix(self, q: SX) -> SX:
        """CRBA: symmetric joint-space mass matrix ``M(q)``, (n_tree, n_tree)."""
        model = self.model
        nj = model.njoints
        Ic: list[SX] = [SX.zeros(6, 6)]
        lis: list[_Placement] = [_IDENTITY]
        for j in range(1, nj):
            jt = self._joints[j]
            lis.append(self._local_placement(j, q[jt.idx]))
            In = model.inertias[j]
            Ic.append(_const(In.matrix()))
        # Composite inertias, leaves to root: Ic_λ += X⁻ᵀ Ic_i X⁻¹ with X the
        # child -> parent motion transform (X⁻ᵀ is the child -> parent force transform).
        for j in range(nj - 1, 0, -1):
            p = model.parents[j]
            if p > 0:
                X = lis[j]
                Xinv = _inverse_motion_matrix(X)
                Ic[p] = Ic[p] + ca.mtimes([Xinv.T, Ic[j], Xinv])
        M = SX.zeros(self.n_tree, self.n_tree)
        for j in range(1, nj):
            jt = self._joints[j]
            Sj = _const(np.concatenate(jt.subspace()))
            F = ca.mtimes(Ic[j], Sj)  # force in frame j
            M[jt.idx, jt.idx] = ca.dot(Sj, F)
            i = j
            while model.parents[i] > 0:
                X = lis[i]
                F = _act_force_vec(X, F)
                i = model.parents[i]
                ji = self._joints[i]
                Si = _const(np.concatenate(ji.subspace()))
                val = ca.dot(Si, F)
                M[ji.idx, jt.idx] = val
                M[jt.idx, ji.idx] = val
        return M

    # ------------------------------------------------------------ loops, task
    def _constraint_expr(self) -> SX:
        """The reduced closure rows (the model's row selection of every cut's rows)."""
        rows = []
        for cut, (f1, f2) in zip(self.robot.closure.cuts, self.robot.loop_frame_ids, strict=True):
            R1, p1 = self.frame_placement(f1)
            R2, p2 = self.frame_placement(f2)
            rows.append(cut_rows_sx(cut, R1, p1, R2, p2))
        if not rows:
            return SX.zeros(0, 1)
        full = ca.vertcat(*rows)
        return full[self.robot.closure.rows.tolist()]

    def _task_expr(self) -> SX:
        R, p = self.frame_placement(self.robot.task_frame_id)
        task = self.robot.closure.task
        home = task.home_angles
        out = []
        for name in self.robot.task_coordinates:
            if name in ("x", "y", "z"):
                out.append(p[("x", "y", "z").index(name)])
            elif name == "pitch":
                out.append(ca.atan2(-R[2, 0], ca.sqrt(R[2, 1] ** 2 + R[2, 2] ** 2)))
            else:
                # roll = atan2(R21, R22), yaw = atan2(R10, R00), unwrapped within ±π of
                # home: ref + atan2 of the angle rotated back by ref.
                k = 0 if name == "roll" else 2
                s_, c_ = (R[2, 1], R[2, 2]) if name == "roll" else (R[1, 0], R[0, 0])
                ref = float(home[k])
                cr, sr = math.cos(ref), math.sin(ref)
                out.append(ref + ca.atan2(s_ * cr - c_ * sr, c_ * cr + s_ * sr))
        return ca.vertcat(*out)

    def _gravity_map_expr(self) -> SX:
        """``Γ(q) = ∂(Σ m_i c_i(q))/∂qᵀ`` (n_tree, 3): the generalized force of gravity ``g`` is ``Γ g``."""
        model = self.model
        msum = SX.zeros(3, 1)
        for j in range(1, model.njoints):
            In = model.inertias[j]
            oMi = self._oMi[j]
            msum = msum + float(In.mass) * (oMi.p + ca.mtimes(oMi.R, _const(In.lever)))
        return ca.jacobian(msum, self.q).T

    def _solve(self, A: SX, b: SX) -> SX:
        """``A⁻¹ b`` (square), else the least-squares / minimum-norm solution (numpy's ``lstsq``
        for full-rank ``A``)."""
        r, n = A.shape
        if r == n:
            return ca.solve(A, b)
        if r > n:
            return ca.solve(ca.mtimes(A.T, A), ca.mtimes(A.T, b))
        return ca.mtimes(A.T, ca.solve(ca.mtimes(A, A.T), b))

    def __repr__(self) -> str:
        return f"SymbolicRobot({self.robot.name!r}, n_tree={self.n_tree}, n_task={self.n_task}, n_act={self.n_act})"


def _vee_skew(A: SX) -> SX:
    """``vee(A − Aᵀ)/2`` of a 3x3 expression."""
    return 0.5 * ca.vertcat(A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1])


#: Taylor coefficients of asin(s)/s in u = s²: (2n)! / (4ⁿ (n!)² (2n + 1)).
_ASIN_OVER_S = [
    math.factorial(2 * n) / (4**n * math.factorial(n) ** 2 * (2 * n + 1)) for n in range(9)
]


def _log3(R: SX) -> SX:
    """``log₃(R) = t/sin t · w`` with ``w = vee(R − Rᵀ)/2 = sin t · axis``, ``cos t = (tr R − 1)/2``.

    ``t/sin t`` is ``atan2(s, cos t)/s`` with ``s = ‖w‖``; for ``u = s² < 1e-2`` and
    ``cos t > 0`` (a cut near closure) it is the series of ``asin(s)/s`` in ``u``
    (9 terms, truncation below 1e-18), so the expression and its derivatives are
    smooth at the identity, where the closed form has a removable 0/0.
    """
    w = _vee_skew(R)
    u = ca.sumsqr(w)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    series = _ASIN_OVER_S[-1]
    for a in reversed(_ASIN_OVER_S[:-1]):
        series = a + u * series
    s = ca.sqrt(ca.fmax(u, 1e-2))
    exact = ca.atan2(s, c) / s
    return ca.if_else(ca.logic_and(u < 1e-2, c > 0), series, exact) * w


def cut_rows_sx(cut, R1: SX, p1: SX, R2: SX, p2: SX) -> SX:  # noqa: ANN001 - a LoopCut
    """The rows of one loop cut (:class:`ccrobot.model.cuts.LoopCut`) as SX."""
    pos = p2 - p1  # world axes (ccrobot.model.cuts: same manifold, cheaper derivatives)
    if cut.kind == "spherical":
        return pos
    if cut.kind == "revolute":
        s = ca.mtimes(R1.T, ca.mtimes(R2, _const(cut.axis)))
        return ca.vertcat(pos, ca.mtimes(_const(cut.bc), s))
    return ca.vertcat(pos, _log3(ca.mtimes(R1.T, R2)))


def _inverse_motion_matrix(X: _Placement) -> SX:
    """6x6 motion transform parent -> child of ``X`` (child -> parent)."""
    return _Placement(X.R.T, -ca.mtimes(X.R.T, X.p)).act_matrix()


def _act_force_vec(X: _Placement, F: SX) -> SX:
    """Apply the child -> parent force transform to the columns of a (6, k) matrix."""
    cols = []
    for k in range(F.shape[1]):
        fl, fa = X.act_force(F[:3, k], F[3:, k])
        cols.append(ca.vertcat(fl, fa))
    return ca.horzcat(*cols)
