"""``RobotModel``: a closed-chain robot as a Pinocchio tree plus loop closures.

Kinematics and dynamics use Pinocchio's algorithms on the open tree; every
loop is cut at one joint, whose closure rows (revolute 5, spherical 3,
fixed 6; :mod:`ccrobot.model.cuts`) must vanish. Redundant rows (a planar
mechanism in 3D) are dropped once, at the home configuration
(:mod:`ccrobot.model.closure`); the reduced constraint used throughout is

.. math:: c(q) \\in \\mathbb{R}^{n_c},\\qquad n_c = \\operatorname{rank} J_c(q_{home}).

Task coordinates are a subset of ``x y z roll pitch yaw`` of the task frame
(:mod:`ccrobot.model.rpy`); planar robots use ``x y yaw``.

Velocity maps (``A = [J_c; J_t]``, square when the mobility equals the number
of task coordinates):

.. math:: \\dot q = S\\,\\dot x,\\quad S = A^{-1}\\begin{bmatrix}0\\\\ I\\end{bmatrix},
          \\qquad \\dot q_a = J\\,\\dot x,\\quad J = B S.

Task-space dynamics of the rigid bodies (multiply the tree dynamics
``M q̈ + h = Bᵀ τ_a + J_cᵀ λ − J_tᵀ F`` by ``Sᵀ``; ``J_c S = 0`` removes the
constraint forces and ``J_t S = I``):

.. math:: \\bar M \\ddot x + \\bar h = J^T \\tau_a - F,\\quad
          \\bar M = S^T M S,\\quad \\bar h = S^T (M a_0 + h(q, S\\dot x)),

where ``a_0`` is the tree acceleration for ``ẍ = 0`` (``J_c a_0 = -\\dot J_c
\\dot q``, ``J_t a_0 = -\\dot J_t \\dot q``). ``F`` is the wrench the
end-effector exerts on the environment (DESIGN.md); ``h`` includes gravity
(−9.81 m/s² along world z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from ccrobot.errors import (
    ConfigError,
    InconsistentActuation,
    ModelProblem,
    UnreachablePose,
    UrdfError,
)
from ccrobot.model.assembly import ASSEMBLY_TOLERANCE, assemble
from ccrobot.model.closure import Closure
from ccrobot.model.cuts import LoopCut
from ccrobot.model.rpy import RPY_SINGULAR_COS, TaskCoordinates, rpy_of
from ccrobot.model.urdf import RobotDescription

FloatArray = NDArray[np.float64]

#: Newton tolerance of the loop-closure / task equations [m, rad].
IK_TOLERANCE = 1e-12
#: Actuator mismatch above which forward kinematics reports inconsistency [rad].
FK_TOLERANCE = 1e-6
#: Relative singular-value tolerance for numerical ranks.
RANK_RTOL = 1e-9

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _wrap(a: FloatArray | float) -> FloatArray | float:
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


@dataclass(frozen=True)
class _Kin:
    """Constraint and task values and Jacobians at one configuration."""

    c: FloatArray  # (n_c,)
    t: FloatArray  # (n_task,)
    Jc: FloatArray  # (n_c, n_tree)
    Jt: FloatArray  # (n_task, n_tree)
    A: FloatArray  # [Jc; Jt], (n_c + n_task, n_tree)


class RobotModel:
    """A closed-chain robot: Pinocchio tree, loop closures, actuation and task.

    Build it with :func:`ccrobot.load_robot`. All methods are pure functions of
    their arguments (the object only holds the model and scratch data).

    Attributes:
        name: Robot name.
        description: Parsed URDF description.
        model: The Pinocchio model of the open tree (with extra frames for the
            loop-joint sides and the task frame).
        constraint_models: One ``pin.RigidConstraintModel`` (CONTACT_3D) per loop.
        joint_names: Tree joint names in ``q`` order.
        actuated_joint_names: Actuated joints, in actuator order.
        task_coordinates: e.g. ``("x", "y", "yaw")``.
        n_tree, n_act, n_task, n_loops: Dimensions.
        plane_normal: Common joint axis in the world frame.
        effort_limit: Actuator torque limits, shape (n_act,) [N m].
        joint_damping, joint_friction: Viscous [N m s/rad] and Coulomb [N m]
            friction of the tree joints, shape (n_tree,).
    """

    def __init__(self, description: RobotDescription, *, mass_scale: float = 1.0):
        if description.task is None:
            raise UrdfError(
                f"{description.path}: the file names no task frame; give one (load_robot(..., task=NAME, "
                'coordinates="x y z"), ccrobot check PATH --task NAME --coordinates "x y z")'
            )
        self.description = description
        self.name = description.name
        self.mass_scale = float(mass_scale)
        try:
            model = pin.buildModelFromXML(description.xml)
        except Exception as exc:  # Pinocchio raises plain RuntimeError/ValueError
            raise UrdfError(
                f"{description.path}: Pinocchio cannot build the tree ({exc})"
            ) from None
        if mass_scale != 1.0:
            if not (math.isfinite(mass_scale) and mass_scale > 0):
                raise ConfigError(f"mass_scale={mass_scale}: must be a finite number > 0")
            for i in range(1, model.njoints):
                I = model.inertias[i]
                model.inertias[i] = pin.Inertia(
                    mass_scale * I.mass, I.lever, mass_scale * I.inertia
                )
        for j in range(1, model.njoints):
            if model.joints[j].nq != 1 or model.joints[j].nv != 1:
                raise UrdfError(
                    f"{description.path}: joint {model.names[j]!r} is not a 1-DOF revolute joint"
                )
        self.joint_names: tuple[str, ...] = tuple(model.names[j] for j in range(1, model.njoints))
        missing = [
            n
            for n, js in description.joints.items()
            if js.type == "revolute" and n not in self.joint_names
        ]
        if missing or len(set(self.joint_names)) != len(self.joint_names):
            raise UrdfError(
                f"{description.path}: Pinocchio's tree does not contain the revolute joints {missing} "
                "(a joint name clashing with a link name or another element?); use unique names"
            )
        self.n_tree = model.nv
        self.task_coordinates = description.task.coordinates
        self.n_task = len(self.task_coordinates)
        self.actuated_joint_names = description.actuated
        self.n_act = len(self.actuated_joint_names)
        self.n_loops = len(description.loops)
        self.actuated_index = np.array(
            [model.idx_vs[model.getJointId(n)] for n in self.actuated_joint_names], dtype=int
        )
        self.B = np.zeros((self.n_act, self.n_tree))
        self.B[np.arange(self.n_act), self.actuated_index] = 1.0
        self.passive_index = np.array(
            [i for i in range(self.n_tree) if i not in set(self.actuated_index)], dtype=int
        )

        specs = description.joints
        self.joint_damping = np.array([specs[n].damping for n in self.joint_names])
        self.joint_friction = np.array([specs[n].friction for n in self.joint_names])
        self.effort_limit = np.array([specs[n].effort for n in self.actuated_joint_names])
        self.loop_damping = np.array([lp.damping for lp in description.loops])
        self.loop_friction = np.array([lp.friction for lp in description.loops])

        # Extra operational frames: the two sides of every loop joint and the task frame.
        self._loop_frames: list[tuple[int, int]] = []
        self.constraint_models = pin.StdVec_RigidConstraintModel()
        placements = []
        for lp in description.loops:
            ids = []
            for side, (link, T) in enumerate(
                ((lp.link1, lp.origin1), (lp.link2, lp.origin2)), start=1
            ):
                body = model.frames[model.getFrameId(link, pin.FrameType.BODY)]
                placement = body.placement * pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
                fid = model.addFrame(
                    pin.Frame(
                        f"{lp.name}__side{side}",
                        body.parentJoint,
                        placement,
                        pin.FrameType.OP_FRAME,
                    )
                )
                ids.append(fid)
                placements.append((body.parentJoint, placement))
            self._loop_frames.append((ids[0], ids[1]))
            (j1, M1), (j2, M2) = placements[-2], placements[-1]
            # Pinocchio's own point (or 6D) contact of the cut: a test oracle and the bench.
            kind = pin.ContactType.CONTACT_6D if lp.type == "fixed" else pin.ContactType.CONTACT_3D
            self.constraint_models.append(
                pin.RigidConstraintModel(kind, model, j1, M1, j2, M2, pin.ReferenceFrame.LOCAL)
            )
        tb = model.frames[model.getFrameId(description.task.link, pin.FrameType.BODY)]
        To = description.task.origin
        self.task_frame_id = model.addFrame(
            pin.Frame(
                "task__frame",
                tb.parentJoint,
                tb.placement * pin.SE3(To[:3, :3].copy(), To[:3, 3].copy()),
                pin.FrameType.OP_FRAME,
            )
        )
        self.model = model
        self.data = model.createData()
        self._setup_closure()
        self._zero_v = np.zeros(self.n_tree)
        self._tril = np.tril_indices(self.n_tree, -1)
        self.home_pose = (
            np.array(description.task.home, dtype=float)
            if description.task.home is not None
            else self.task_pose(self.q_home)
        )
        self._home_det_sign = (
            float(np.sign(np.linalg.det(self._newton_matrix(self.q_home)))) if self._square else 0.0
        )
        self.characteristic_length = self._characteristic_length()

    # ------------------------------------------------------------------ setup
    def _setup_closure(self) -> None:
        """Loop cuts, their row reduction at home, task coordinates; the common axis if planar."""
        model, data = self.model, self.data
        desc = self.description
        cuts = [LoopCut(lp.type, lp.axis) for lp in desc.loops]
        names = [lp.name for lp in desc.loops]

        def closure_at(q: FloatArray) -> Closure:
            pin.framesForwardKinematics(model, data, q)
            task = TaskCoordinates(
                self.task_coordinates, rpy_of(data.oMf[self.task_frame_id].rotation)
            )
            return Closure(cuts, self._loop_frames, self.task_frame_id, task, names)

        self.closure = closure_at(np.zeros(self.n_tree))
        #: How ``q_home`` was found (:mod:`ccrobot.model.assembly`).
        self.assembly = assemble(self._assembly_rows, self.n_tree, rtol=RANK_RTOL)
        q0 = self.q_home = self.assembly.q
        self.closure = closure_at(q0)
        Rt = data.oMf[self.task_frame_id].rotation
        task = self.closure.task
        pin.computeJointJacobians(model, data, q0)
        pin.updateFramePlacements(model, data)
        Jc_full, _ = self.closure.jacobians(model, data, full=True)
        self.closure.reduce(Jc_full, RANK_RTOL)
        #: Independent closure rows at home (the reduced constraint's size).
        self.n_constraint_rows = self.closure.n_rows
        self._square = self.n_constraint_rows + self.n_task == self.n_tree
        #: Idle DOFs at home: directions of null(J_c) that move neither an actuator nor the task frame.
        self.n_idle = self._count_idle(Jc_full)
        # The common joint axis of a planar mechanism (None when the axes are not all parallel).
        axes = []
        for j in range(1, model.njoints):
            Jj = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD)
            axes.append(Jj[3:, model.idx_vs[j]])
        for (f1, _), cut in zip(self._loop_frames, cuts, strict=True):
            if cut.kind != "revolute":
                axes = []
                break
            axes.append(data.oMf[f1].rotation @ cut.axis)
        n = axes[0] / np.linalg.norm(axes[0]) if axes else None
        if n is not None and any(
            np.linalg.norm(np.cross(n, ax / np.linalg.norm(ax))) > 1e-9 for ax in axes
        ):
            n = None
        if n is not None and n[2] < 0:
            n = -n
        #: Common joint axis in the world frame of a planar mechanism, else ``None``.
        self.plane_normal = n
        #: Problems found while building (reported by ``check``).
        self.model_problems: list[str] = []
        a = self.assembly
        if not a.converged:
            if a.residual > ASSEMBLY_TOLERANCE:
                pin.framesForwardKinematics(model, data, q0)
                rows = self.closure.full_rows(data)
                k = int(np.argmax(np.abs(rows)))
                what = (
                    f"no closed configuration found: assembly from q = 0 stops at closure residual "
                    f"{a.residual:.3e} m or rad (tolerance {ASSEMBLY_TOLERANCE:g}), largest in row "
                    f"{self.closure.full_row_labels[k]} ({rows[k]:.3e} {self.closure.full_row_units[k]}); "
                    "check that loop's frames, type and axis and the joint axes"
                )
            else:
                what = (
                    f"assembly closed the loops but did not reach a stationary point (projected gradient "
                    f"{a.projected_gradient:.3e} rad > {ASSEMBLY_TOLERANCE:g} after {a.iterations} steps)"
                )
            self.model_problems.append(what)
        cp = task.pitch_cos(Rt)
        if task.has_angles and abs(cp) < RPY_SINGULAR_COS:
            self.model_problems.append(
                f"the task frame's pitch at home is {math.degrees(math.acos(min(1.0, abs(cp)))):.4g} deg: "
                f"roll/pitch/yaw rates are singular there (|cos(pitch)| < {RPY_SINGULAR_COS:g}); "
                "rotate the task frame (<task rpy>)"
            )

    def _count_idle(self, Jc: FloatArray) -> int:
        """``dim null([B; J_t] N)`` with ``N`` a basis of null(J_c) (ranks at ``RANK_RTOL``)."""

        def null_basis(J: FloatArray) -> FloatArray:
            if J.shape[0] == 0:
                return np.eye(J.shape[1])
            _, sv, Vt = np.linalg.svd(J)
            r = int(np.sum(sv > RANK_RTOL * max(float(sv[0]), 1e-300)))
            return Vt[r:].T

        N = null_basis(Jc)
        if N.shape[1] == 0:
            return 0
        _, Jt = self.closure.jacobians(self.model, self.data)
        moved = np.vstack([self.B, Jt]) @ N
        scale = max(float(np.max(np.abs(moved))), 1e-300)
        return int(null_basis(moved / scale).shape[1])

    def _assembly_rows(self, q: FloatArray) -> tuple[FloatArray, FloatArray, float]:
        """``(c, ∂c/∂q, residual)`` of every closure row (before the reduction) at ``q``."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        c, _, Jc, _ = self.closure.kinematics(model, data, full=True)
        return c, Jc, self.closure.residual(data) if self.n_loops else 0.0

    def _characteristic_length(self) -> float:
        """Mean distance from the task point to the loop-closure points at home [m]."""
        if not self.n_loops:
            return 1.0
        pin.framesForwardKinematics(self.model, self.data, self.q_home)
        pt = self.data.oMf[self.task_frame_id].translation
        d = [np.linalg.norm(self.data.oMf[f2].translation - pt) for _, f2 in self._loop_frames]
        L = float(np.mean(d))
        return L if L > 1e-9 else 1.0

    # ------------------------------------------------------------ basic kinematics
    def _check_q(self, q: ArrayLike, what: str = "q") -> FloatArray:
        a = np.asarray(q, dtype=float)
        if a.shape != (self.n_tree,):
            raise ConfigError(
                f"{what} must have shape ({self.n_tree},) (the tree joints {list(self.joint_names)}), got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ConfigError(f"{what} must be finite, got {a.tolist()}")
        return a

    def _check_task(self, x: ArrayLike, what: str = "x") -> FloatArray:
        a = np.asarray(x, dtype=float)
        if a.shape != (self.n_task,):
            raise ConfigError(
                f"{what} must have shape ({self.n_task},) for coordinates {self.task_coordinates}, got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ConfigError(f"{what} must be finite, got {a.tolist()}")
        return a

    def _raw_task(self, q: FloatArray) -> FloatArray:
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.closure.task_pose(self.data)

    def _kin(self, q: FloatArray) -> _Kin:
        """Constraint, task and their Jacobians at ``q`` (one kinematics pass)."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        c, x, Jc, Jt = self.closure.kinematics(model, data)
        return _Kin(c, x, Jc, Jt, np.vstack([Jc, Jt]))

    def _newton_matrix(self, q: FloatArray) -> FloatArray:
        return self._kin(q).A

    def task_pose(self, q: ArrayLike) -> FloatArray:
        """Task pose ``x`` of configuration ``q``, shape (n_task,) [m, rad]."""
        return self._raw_task(self._check_q(q))

    def actuated_positions(self, q: ArrayLike) -> FloatArray:
        """Actuated joint positions ``q_a`` of ``q``, shape (n_act,) [rad]."""
        return self._check_q(q)[self.actuated_index].copy()

    def loop_closure_error(self, q: ArrayLike) -> FloatArray:
        """3D position mismatch ``p₁ − p₂`` of every cut joint in world coordinates, shape (n_loops, 3) [m]."""
        q = self._check_q(q)
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array(
            [
                self.data.oMf[f1].translation - self.data.oMf[f2].translation
                for f1, f2 in self._loop_frames
            ]
        ).reshape(self.n_loops, 3)

    def loop_closure_rows(self, q: ArrayLike) -> FloatArray:
        """All closure rows of every cut (before the reduction), shape (n_full_rows,) [m, rad].

        Labels and units: ``closure.full_row_labels``, ``closure.full_row_units``.
        """
        pin.framesForwardKinematics(self.model, self.data, self._check_q(q))
        return self.closure.full_rows(self.data)

    def constraint_residual(self, q: ArrayLike) -> float:
        """Largest loop-closure mismatch at ``q``: ``‖p₂ − p₁‖`` [m] or an angular row [rad] (0 without loops)."""
        if not self.n_loops:
            return 0.0
        pin.framesForwardKinematics(self.model, self.data, self._check_q(q))
        return self.closure.residual(self.data)

    def constraint(self, q: ArrayLike) -> FloatArray:
        """Reduced loop-closure constraint ``c(q)``, shape (n_constraint_rows,) [m, rad]."""
        pin.framesForwardKinematics(self.model, self.data, self._check_q(q))
        return self.closure.constraint(self.data)

    def constraint_jacobian(self, q: ArrayLike) -> FloatArray:
        """``J_c = ∂c/∂q``, shape (n_constraint_rows, n_tree)."""
        return self._kin(self._check_q(q)).Jc

    def loop_joint_rate_jacobian(self, q: ArrayLike) -> FloatArray:
        """Rate of every revolute cut joint: ``ω_rel = (R₁a)ᵀ(ω_2 − ω_1) = G q̇``, shape (n_loops, n_tree).

        Used for friction at the loop joints (generalized force ``−Gᵀ f``);
        rows of spherical and fixed cuts are zero (no friction modelled there).
        """
        q = self._check_q(q)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return self.closure.rate_jacobian(self.model, self.data)

    @property
    def loop_frame_ids(self) -> list[tuple[int, int]]:
        """Pinocchio frame ids of the two sides of every loop joint."""
        return list(self._loop_frames)

    def task_jacobian(self, q: ArrayLike) -> FloatArray:
        """``J_t = ∂x/∂q`` of the tree, shape (n_task, n_tree)."""
        return self._kin(self._check_q(q)).Jt

    # -------------------------------------------------------------- inverse kinematics
    def _newton(
        self, x: FloatArray, q0: FloatArray, max_iter: int = 30
    ) -> tuple[FloatArray, float]:
        """Newton iterations; returns (q, residual) and keeps the last Newton matrix in ``self._last_A``."""
        q = q0.copy()
        res = math.inf
        for _ in range(max_iter):
            k = self._kin(q)
            A = k.A
            self._last_A = A
            F = np.concatenate([k.c, k.t - x])
            res = float(np.max(np.abs(F))) if F.size else 0.0
            if res <= IK_TOLERANCE:
                return q, res
            try:
                dq = (
                    np.linalg.solve(A, -F)
                    if self._square
                    else np.linalg.lstsq(A, -F, rcond=None)[0]
                )
            except np.linalg.LinAlgError:
                return q, res
            step = float(np.max(np.abs(dq)))
            if step > 0.3:  # keep Newton inside its basin (and in the working mode)
                dq *= 0.3 / step
            q = q + dq
        return q, res

    def _in_working_mode(self, q: FloatArray, A: FloatArray | None = None) -> bool:
        if not self._square:
            return True
        A = self._newton_matrix(q) if A is None else A
        return float(np.sign(np.linalg.det(A))) == self._home_det_sign

    def inverse_kinematics(
        self, x: ArrayLike, q_guess: ArrayLike | None = None, *, continuation: bool = True
    ) -> FloatArray:
        """Configuration with all loops closed that places the task frame at ``x``.

        Newton's method on ``[c(q); x(q) − x] = 0`` from ``q_guess`` (default
        the home configuration), with continuation from home along the
        straight task-space path when the direct solve fails or lands in
        another working mode (sign of ``det [J_c; J_t]`` differs from home's).

        Args:
            x: Task pose, shape (n_task,) [m, rad].
            q_guess: Warm start, shape (n_tree,); the nearest solution is returned.
            continuation: Fall back on the continuation from home (default);
                ``False``: only the direct solve from ``q_guess`` (a caller
                stepping in small increments, e.g. a workspace flood, whose
                failures would otherwise each cost a path from home).

        Returns:
            q, shape (n_tree,), residual ≤ ``IK_TOLERANCE``.

        Raises:
            UnreachablePose: no solution in the working mode (pose and reason given).
        """
        x = self._check_task(x)
        q0 = self.q_home if q_guess is None else self._check_q(q_guess, "q_guess")
        q, res = self._newton(x, q0)
        if res <= IK_TOLERANCE and self._in_working_mode(q, self._last_A):
            return q
        if not continuation:
            reason = (
                "lands in another working mode"
                if res <= IK_TOLERANCE
                else f"does not converge (residual {res:.2e})"
            )
            raise UnreachablePose(
                f"pose {np.round(x, 6).tolist()}: Newton from the guess {reason} (no continuation)"
            )
        # Continuation from home through the task-space segment.
        x_home = self._raw_task(self.q_home)
        dist = float(np.max(np.abs(x - x_home))) if self.n_task else 0.0
        n_steps = max(2, int(math.ceil(dist / 0.02)))
        qc = self.q_home.copy()
        for s in np.linspace(0.0, 1.0, n_steps + 1)[1:]:
            qc, res = self._newton(x_home + s * (x - x_home), qc)
            if res > 1e-8 or not self._in_working_mode(qc):
                raise UnreachablePose(
                    f"pose {np.round(x, 6).tolist()} is not reachable in the working mode: the path from home "
                    f"meets a singularity or the workspace boundary at {round(100 * s)} % "
                    f"(residual {res:.2e})"
                )
        qc, res = self._newton(x, qc)
        if res > IK_TOLERANCE:
            raise UnreachablePose(
                f"pose {np.round(x, 6).tolist()}: Newton did not converge (residual {res:.2e})"
            )
        return qc

    def inverse_kinematics_with_map(
        self, x: ArrayLike, q_guess: ArrayLike | None = None
    ) -> tuple[FloatArray, FloatArray]:
        """:meth:`inverse_kinematics` plus the velocity map ``S`` at the solution.

        Reuses the Newton matrix of the converged iterate, so ``S`` costs one
        linear solve (hot loops: controllers track ``q(x)`` every tick).
        """
        q = self.inverse_kinematics(x, q_guess)
        return q, self._S_from_A(self._last_A, q)

    def is_reachable(self, x: ArrayLike) -> bool:
        """Whether :meth:`inverse_kinematics` finds a working-mode solution."""
        try:
            self.inverse_kinematics(x)
        except UnreachablePose:
            return False
        return True

    def forward_kinematics(self, q_a: ArrayLike, q_guess: ArrayLike | None = None) -> FloatArray:
        """Closed configuration reproducing the actuator positions ``q_a``.

        Gauss–Newton in task space on ``min_x ‖q_a(x) − q_a‖²`` (the actuators
        over-determine the pose of a redundant robot), each iterate closed by
        :meth:`inverse_kinematics`.

        Raises:
            InconsistentActuation: the remaining mismatch exceeds ``FK_TOLERANCE`` [rad].
        """
        qa = np.asarray(q_a, dtype=float)
        if qa.shape != (self.n_act,) or not np.all(np.isfinite(qa)):
            raise ConfigError(
                f"q_a must be {self.n_act} finite actuator angles {list(self.actuated_joint_names)}, got {qa.tolist()}"
            )
        q = self.q_home if q_guess is None else self._check_q(q_guess, "q_guess")
        x = self._raw_task(q)
        err = math.inf
        for _ in range(40):
            q = self.inverse_kinematics(x, q)
            r = _wrap(qa - q[self.actuated_index])
            err = float(np.max(np.abs(r)))
            J = self.jacobian_actuated_from_task(q)
            dx = np.linalg.lstsq(J, r, rcond=None)[0]
            x = x + dx
            if float(np.max(np.abs(dx))) < 1e-14:
                break
        q = self.inverse_kinematics(x, q)
        err = float(np.max(np.abs(_wrap(qa - q[self.actuated_index]))))
        if err > FK_TOLERANCE:
            raise InconsistentActuation(
                f"actuator positions {np.round(qa, 6).tolist()} are inconsistent with a closed configuration: "
                f"best fit leaves {err:.2e} rad (tolerance {FK_TOLERANCE:g} rad)"
            )
        return q

    # ---------------------------------------------------------------- velocity maps
    def _least_kinetic(self, A: FloatArray, q: FloatArray, B: FloatArray) -> FloatArray:
        """``M⁻¹Aᵀ(AM⁻¹Aᵀ)⁻¹B``: the solution ``y`` of ``A y = B`` with least ``½ yᵀ M(q) y``."""
        M = self._sym(pin.crba(self.model, self.data, q))
        Y = np.linalg.solve(M, A.T)
        return Y @ np.linalg.solve(A @ Y, B)

    def _S_from_A(self, A: FloatArray, q: FloatArray) -> FloatArray:
        """``S`` from ``A = [J_c; J_t]`` at ``q``: ``A⁻¹[0; I]``, or of least kinetic energy with idle DOFs."""
        rhs = np.zeros((A.shape[0], self.n_task))
        rhs[self.n_constraint_rows :] = np.eye(self.n_task)
        if self._square:
            return np.linalg.solve(A, rhs)
        if A.shape[0] < self.n_tree:  # idle DOFs
            return self._least_kinetic(A, q, rhs)
        return np.linalg.lstsq(A, rhs, rcond=None)[0]  # over-determined (an unusable model)

    def velocity_map_tree_from_task(self, q: ArrayLike) -> FloatArray:
        """``S`` with ``q̇ = S ẋ``, shape (n_tree, n_task).

        With idle DOFs (``check``'s ``n_idle``: directions of null(J_c) that move
        neither an actuator nor the task frame) ``S`` is the map of least kinetic
        energy, ``S = N(NᵀMN)⁻¹Tᵀ M̄`` with ``N`` a basis of null(J_c),
        ``T = J_t N`` and ``M̄ = (T(NᵀMN)⁻¹Tᵀ)⁻¹`` (computed as ``M⁻¹Aᵀ(AM⁻¹Aᵀ)⁻¹[0; I]``).
        """
        q = self._check_q(q)
        return self._S_from_A(self._kin(q).A, q)

    def jacobian_actuated_from_task(self, q: ArrayLike) -> FloatArray:
        """The augmented Jacobian ``J`` with ``q̇_a = J ẋ``, shape (n_act, n_task)."""
        return self.velocity_map_tree_from_task(q)[self.actuated_index]

    # ------------------------------------------------------------------- dynamics
    def _sym(self, M: FloatArray) -> FloatArray:
        """Symmetric copy of CRBA's output (Pinocchio fills the upper triangle)."""
        out = M.copy()
        out[self._tril] = M.T[self._tril]
        return out

    def mass_matrix(self, q: ArrayLike) -> FloatArray:
        """Tree joint-space mass matrix ``M(q)``, shape (n_tree, n_tree), symmetric."""
        return self._sym(pin.crba(self.model, self.data, self._check_q(q)))

    def bias_forces(self, q: ArrayLike, v: ArrayLike) -> FloatArray:
        """Tree Coriolis/centrifugal + gravity forces ``h(q, v)`` (no friction)."""
        q = self._check_q(q)
        v = self._check_q(v, "v")
        return pin.rnea(self.model, self.data, q, v, np.zeros(self.n_tree)).copy()

    @property
    def gravity(self) -> FloatArray:
        """The model's gravity ``g₀`` in world coordinates, shape (3,) [m/s²] (in ``h``)."""
        return np.array(self.model.gravity.linear, dtype=float)

    def gravity_map(self, q: ArrayLike) -> FloatArray:
        """``Γ(q) = m J_comᵀ`` (n_tree, 3) [kg m]: a gravity field ``g`` exerts ``Γ g`` on the tree.

        ``h(q, 0) = −Γ(q) g₀``; the potential of ``g`` is ``−m gᵀ com(q)``.
        """
        q = self._check_q(q)
        J = pin.jacobianCenterOfMass(self.model, self.data, q)
        return float(self.data.mass[0]) * np.array(J).T

    def center_of_mass(self, q: ArrayLike) -> FloatArray:
        """Centre of mass of the whole tree in world coordinates, shape (3,) [m]."""
        return np.array(pin.centerOfMass(self.model, self.data, self._check_q(q)), dtype=float)

    @property
    def total_mass(self) -> float:
        """Mass of the whole tree [kg]."""
        return float(sum(self.model.inertias[j].mass for j in range(1, self.model.njoints)))

    def acceleration_drift(self, q: ArrayLike, v: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``(J̇_c v, J̇_t v)``: constraint and task accelerations at zero ``q̈``."""
        q = self._check_q(q)
        v = self._check_q(v, "v")
        return self._drift(q, v)

    def _drift(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, v, self._zero_v)
        pin.updateFramePlacements(model, data)
        return self.closure.drifts(model, data)

    def task_dynamics(self, q: ArrayLike, xdot: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Rigid-body task-space dynamics ``Mbar ẍ + hbar = Jᵀ τ_a − F``.

        Args:
            q: Closed configuration, shape (n_tree,).
            xdot: Task velocity, shape (n_task,).

        Returns:
            ``(Mbar, hbar)``, shapes (n_task, n_task) (symmetric positive
            definite) and (n_task,). No friction, no environment.
        """
        q = self._check_q(q)
        xdot = self._check_task(xdot, "xdot")
        k = self._kin(q)
        nc = self.n_constraint_rows
        if self._square or k.A.shape[0] > self.n_tree:
            Ainv = np.linalg.inv(k.A) if self._square else np.linalg.pinv(k.A)
            S = Ainv[:, nc:]
            v = S @ xdot
            dc, dt = self._drift(q, v)
            a0 = -(Ainv[:, :nc] @ dc + S @ dt)
        else:  # idle DOFs: least-kinetic-energy S and a₀ (h̄ does not depend on a₀'s idle part)
            S = self._S_from_A(k.A, q)
            v = S @ xdot
            dc, dt = self._drift(q, v)
            a0 = -self._least_kinetic(k.A, q, np.concatenate([dc, dt]))
        M = self._sym(pin.crba(self.model, self.data, q))
        h = pin.rnea(self.model, self.data, q, v, self._zero_v)
        Mbar = S.T @ M @ S
        Mbar = 0.5 * (Mbar + Mbar.T)
        hbar = S.T @ (M @ a0 + h)
        return Mbar, hbar

    # ------------------------------------------------------------------ redundancy
    def null_space_direction(
        self, q: ArrayLike | None, active: ArrayLike | None = None, J: FloatArray | None = None
    ) -> FloatArray:
        """Unit vector ``n`` with ``Jᵀ n = 0`` (largest-magnitude entry positive).

        The direction of internal preload: actuator torques along ``n``
        produce no task wrench (redundancy resolution:
        :mod:`ccrobot.control.redundancy`).

        Args:
            q: Closed configuration (ignored when ``J`` is given).
            active: Boolean mask of working actuators (failed ones get 0).
            J: Precomputed ``jacobian_actuated_from_task(q)``.

        Raises:
            ConfigError: the (active) actuation has no one-dimensional null space.
        """
        J = self.jacobian_actuated_from_task(q) if J is None else J
        mask = self._active_mask(active)
        Ja = J[mask]
        _, s, Vt = np.linalg.svd(Ja.T)
        rank = int(np.sum(s > RANK_RTOL * max(s[0], 1e-300)))
        dim = int(mask.sum()) - rank
        if dim != 1:
            raise ConfigError(
                f"preload needs exactly one redundant actuator; the active actuation has a {dim}-dimensional null space"
            )
        nvec = np.zeros(self.n_act)
        nvec[mask] = Vt[-1]
        if nvec[np.argmax(np.abs(nvec))] < 0:
            nvec = -nvec
        return nvec

    def _active_mask(self, active: ArrayLike | None) -> NDArray[np.bool_]:
        if active is None:
            return np.ones(self.n_act, dtype=bool)
        m = np.asarray(active)
        if m.shape != (self.n_act,) or m.dtype != bool:
            raise ConfigError(f"active must be a boolean mask of shape ({self.n_act},), got {m!r}")
        return m

    # ---------------------------------------------------------------- singularity
    def singularity_measure(self, q: ArrayLike) -> float:
        """Condition number of the actuation map with the angle columns scaled.

        The roll/pitch/yaw columns of ``J`` are divided by the characteristic
        length ``L`` (mean distance from the task point to the loop-closure
        points at home, 0.06 m on the 4RRR) so all columns have units rad/m.
        Returns ``inf`` at a singularity; 1 is isotropic.
        """
        J = self.jacobian_actuated_from_task(q).copy()
        for k in self.closure.task.ang_rows:
            J[:, k] /= self.characteristic_length
        s = np.linalg.svd(J, compute_uv=False)
        if s[-1] <= 1e-300:
            return math.inf
        return float(s[0] / s[-1])

    def with_mass_scale(self, mass_scale: float) -> RobotModel:
        """A copy whose link masses and inertias are multiplied by ``mass_scale``."""
        return RobotModel(self.description, mass_scale=mass_scale)

    def require_usable(self) -> None:
        """Raise :class:`ModelProblem` if :func:`ccrobot.model.check` finds a problem."""
        from ccrobot.model.check import check_model

        rep = check_model(self)
        if rep.problems:
            raise ModelProblem(f"{self.description.path}: {rep.problems[0]}")

    def __repr__(self) -> str:
        return (
            f"RobotModel({self.name!r}, n_tree={self.n_tree}, n_loops={self.n_loops}, "
            f"n_act={self.n_act}, task={self.task_coordinates})"
        )
