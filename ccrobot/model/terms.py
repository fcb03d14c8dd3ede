"""Robot terms from Pinocchio: the numeric implementation of :class:`ccrobot.laws.terms.RobotTerms`.

One ``computeAllTerms`` pass gives ``M``, ``h`` and every frame Jacobian and
classical acceleration at ``(q, v)``; a fixed selection matrix maps the
stacked 6D frame quantities (LOCAL_WORLD_ALIGNED) of the loop-cut frames and
the task frame to the in-plane constraint rows, the task rows and the
loop-joint rates:

* constraint ``c``: ``E (p₁ − p₂)`` per loop (``E`` the in-plane basis);
* task: ``e₁·p``, ``e₂·p`` and the yaw ``atan2(e₂·R e₁, e₁·R e₁)`` unwrapped
  within ±π of the home yaw (as :class:`~ccrobot.model.RobotModel`);
* loop-joint rate ``G``: ``n·(ω₂ − ω₁)`` per loop.

The maps are checked against :class:`RobotModel`'s public Jacobians and drift
at a closed, non-trivial configuration when the object is built (1e-10). The
symbolic implementation is :class:`ccrobot.symbolic.terms.SymbolicTerms`.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ccrobot.errors import CcrobotError, ModelProblem
from ccrobot.model.robot import RobotModel

FloatArray = NDArray[np.float64]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class StageTermsNumpy:
    """:class:`ccrobot.laws.terms.StageTerms` fields as numpy arrays (a light record)."""

    __slots__ = ("M", "h", "Jc", "Jt", "G", "dc", "dt", "x")

    def __init__(self, M, h, Jc, Jt, G, dc, dt, x):  # noqa: ANN001 - plain record
        self.M, self.h, self.Jc, self.Jt, self.G = M, h, Jc, Jt, G
        self.dc, self.dt, self.x = dc, dt, x


class PinocchioTerms:
    """Numeric robot terms of ``robot`` (own Pinocchio data; see the module docstring).

    Args:
        robot: The model (its mass scale is the one of the terms).
    """

    def __init__(self, robot: RobotModel):
        if robot.model.nq != robot.model.nv:
            raise ModelProblem(f"{robot.name}: the robot terms need nq == nv (revolute trees)")
        self.robot = robot
        self.n_tree, self.n_task, self.n_act = robot.n_tree, robot.n_task, robot.n_act
        self.n_c = robot.n_constraint_rows
        self.n_loops = robot.n_loops
        self.actuated_index = tuple(int(i) for i in robot.actuated_index)
        self._model = robot.model
        self._data = robot.model.createData()
        self._setup_selection()
        self._il = np.tril_indices(self.n_tree, -1)
        self._iu = (self._il[1], self._il[0])
        self._M_full = self._mass_matrix_is_full()
        self._verify()

    # ------------------------------------------------------------------ setup
    def _setup_selection(self) -> None:
        r = self.robot
        n = np.asarray(r.plane_normal, dtype=float)
        ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = ref - n * (ref @ n)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        self._e1, self._e2, self._n = e1, e2, n
        E = np.vstack([e1, e2])
        self._E = E
        loops = r.loop_frame_ids
        self._loop_frames = [f for pair in loops for f in pair]
        self._frames = self._loop_frames + [r.task_frame_id]
        nf = len(self._frames)
        nc, nt, nl = self.n_c, self.n_task, self.n_loops
        sel = np.zeros((nc + nt + nl, 6 * nf))
        for k in range(nl):
            b1, b2 = 6 * (2 * k), 6 * (2 * k + 1)
            sel[2 * k : 2 * k + 2, b1 : b1 + 3] = E
            sel[2 * k : 2 * k + 2, b2 : b2 + 3] = -E
            sel[nc + nt + k, b2 + 3 : b2 + 6] = n
            sel[nc + nt + k, b1 + 3 : b1 + 6] = -n
        bt = 6 * (nf - 1)
        for i, c in enumerate(r.task_coordinates):
            if c == "x":
                sel[nc + i, bt : bt + 3] = e1
            elif c == "y":
                sel[nc + i, bt : bt + 3] = e2
            else:
                sel[nc + i, bt + 3 : bt + 6] = n
        self._sel = sel
        self._sel_drift = sel[: nc + nt]
        self._sel_c = sel[:nc, : 6 * len(self._loop_frames)]
        self._yaw_index = r.task_coordinates.index("yaw") if "yaw" in r.task_coordinates else -1
        self._yaw_ref = (
            float(r.task_pose(r.q_home)[self._yaw_index]) if self._yaw_index >= 0 else 0.0
        )
        self._task_frame = r.task_frame_id
        self._pose_rows = np.zeros((nt, 3))
        for i, c in enumerate(r.task_coordinates):
            if c in ("x", "y"):
                self._pose_rows[i] = e1 if c == "x" else e2

    def _mass_matrix_is_full(self) -> bool:
        """Whether ``computeAllTerms`` fills both triangles of ``M`` (Pinocchio-version dependent)."""
        rng = np.random.default_rng(2)
        for _ in range(2):
            q = rng.standard_normal(self.n_tree)
            pin.computeAllTerms(self._model, self._data, q, rng.standard_normal(self.n_tree))
            M = np.array(self._data.M)
            if not np.array_equal(M, M.T) or np.max(np.abs(M - self.robot.mass_matrix(q))) > 1e-12:
                return False
        return True

    def _verify(self) -> None:
        """The maps against RobotModel's public ones at a closed, non-trivial configuration."""
        r = self.robot
        rng = np.random.default_rng(1)
        try:
            q = r.inverse_kinematics(r.home_pose + 0.005 * rng.standard_normal(r.n_task), r.q_home)
        except CcrobotError:  # any closed configuration will do for the check
            q = r.q_home.copy()
        v = rng.standard_normal(r.n_tree)
        T = self.stage_terms(q, v)
        ref_dc, ref_dt = r.acceleration_drift(q, v)
        checks = [
            ("constraint Jacobian", T.Jc, r.constraint_jacobian(q)),
            ("task Jacobian", T.Jt, r.task_jacobian(q)),
            ("constraint drift", T.dc, ref_dc),
            ("task drift", T.dt, ref_dt),
            ("task pose", T.x, r.task_pose(q)),
            ("mass matrix", T.M, r.mass_matrix(q)),
            ("constraint", self.constraint(q), r.constraint(q)),
        ]
        if self.n_loops:
            checks.append(("loop-joint rate Jacobian", T.G, r.loop_joint_rate_jacobian(q)))
        for what, mine, theirs in checks:
            if mine.shape != theirs.shape or np.max(np.abs(mine - theirs), initial=0.0) > 1e-10:
                raise ModelProblem(f"{r.name}: the robot terms' {what} disagrees with RobotModel")

    # ------------------------------------------------------------------ helpers
    def _task_pose_data(self) -> FloatArray:
        M = self._data.oMf[self._task_frame]
        out = self._pose_rows @ M.translation
        iy = self._yaw_index
        if iy >= 0:
            Re1 = M.rotation @ self._e1
            yaw = math.atan2(float(self._e2 @ Re1), float(self._e1 @ Re1)) - self._yaw_ref
            out[iy] = self._yaw_ref + ((yaw + math.pi) % (2.0 * math.pi) - math.pi)
        return out

    def _loop_residual_data(self) -> FloatArray:
        d = self._data
        P = np.array([d.oMf[f].translation for f in self._loop_frames])
        return ((P[0::2] - P[1::2]) @ self._E.T).ravel()

    # ------------------------------------------------------------------ protocol
    def stage_terms(self, q: FloatArray, v: FloatArray) -> StageTermsNumpy:
        """``M, h, J_c, J_t, G, J̇_c v, J̇_t v, x`` at ``(q, v)`` (one Pinocchio pass)."""
        m, d = self._model, self._data
        pin.computeAllTerms(m, d, q, v)
        pin.updateFramePlacements(m, d)
        frames = self._frames
        JJ = self._sel @ np.concatenate([pin.getFrameJacobian(m, d, f, _LWA) for f in frames])
        drift = self._sel_drift @ np.concatenate(
            [pin.getFrameClassicalAcceleration(m, d, f, _LWA).vector for f in frames]
        )
        nc, nt = self.n_c, self.n_task
        M = np.array(d.M)
        if not self._M_full:
            M[self._il] = M[self._iu]
        G = JJ[nc + nt :] if self.n_loops else None
        return StageTermsNumpy(
            M,
            np.array(d.nle),
            JJ[:nc],
            JJ[nc : nc + nt],
            G,
            drift[:nc],
            drift[nc:],
            self._task_pose_data(),
        )

    def constraint(self, q: FloatArray) -> FloatArray:
        """In-plane loop constraint ``c(q)`` [m]."""
        pin.framesForwardKinematics(self._model, self._data, q)
        return self._loop_residual_data()

    def constraint_jacobian(self, q: FloatArray) -> FloatArray:
        """``J_c(q)``."""
        m, d = self._model, self._data
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        frames = self._loop_frames
        if not frames:
            return np.zeros((0, self.n_tree))
        return self._sel_c @ np.concatenate([pin.getFrameJacobian(m, d, f, _LWA) for f in frames])

    def mass_matrix(self, q: FloatArray) -> FloatArray:
        """``M(q)`` (both triangles)."""
        M = np.array(pin.crba(self._model, self._data, q))
        M[self._il] = M[self._iu]
        return M

    def kinematics(self, q: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(c, x, [J_c; J_t])`` at ``q``."""
        k = self.robot._kin(q)
        return k.c, k.t, k.A

    def bias_forces(self, q: FloatArray, v: FloatArray) -> FloatArray:
        """``h(q, v)``."""
        return self.robot.bias_forces(q, v)

    def drift(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(J̇_c v, J̇_t v)``."""
        return self.robot.acceleration_drift(q, v)

    def task_pose(self, q: FloatArray) -> FloatArray:
        pin.framesForwardKinematics(self._model, self._data, q)
        return self._task_pose_data()


def pinocchio_terms(robot: RobotModel) -> PinocchioTerms:
    """:class:`PinocchioTerms` of ``robot``."""
    return PinocchioTerms(robot)


__all__ = ["PinocchioTerms", "StageTermsNumpy", "pinocchio_terms"]
