"""Robot terms from Pinocchio: the numeric implementation of :class:`ccrobot.laws.terms.RobotTerms`.

One ``computeAllTerms`` pass gives ``M``, ``h`` and every frame Jacobian,
velocity and classical acceleration at ``(q, v)``; the robot's
:class:`~ccrobot.model.closure.Closure` maps the loop-cut frames and the task
frame to the reduced constraint rows, the task rows and the loop-joint
rates (the same object :class:`~ccrobot.model.RobotModel` uses, over this
object's own Pinocchio data):

* constraint ``c``: the cut rows of :mod:`ccrobot.model.cuts`, reduced at home;
* task: a subset of ``x y z roll pitch yaw`` (:mod:`ccrobot.model.rpy`);
* loop-joint rate ``G``: ``(R₁a)·(ω₂ − ω₁)`` per revolute cut.

The maps are checked against :class:`RobotModel`'s public Jacobians and drift
at a closed, non-trivial configuration when the object is built (1e-10). The
symbolic implementation is :class:`ccrobot.symbolic.terms.SymbolicTerms`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ccrobot.errors import CcrobotError, ModelProblem
from ccrobot.model.robot import RobotModel

FloatArray = NDArray[np.float64]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class StageTermsNumpy:
    """:class:`ccrobot.laws.terms.StageTerms` fields as numpy arrays (a light record)."""

    __slots__ = ("M", "h", "Jc", "Jt", "G", "dc", "dt", "x", "gravity_map")

    def __init__(self, M, h, Jc, Jt, G, dc, dt, x, gravity_map=None):  # noqa: ANN001 - plain record
        self.M, self.h, self.Jc, self.Jt, self.G = M, h, Jc, Jt, G
        self.dc, self.dt, self.x, self.gravity_map = dc, dt, x, gravity_map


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
        self._closure = self.robot.closure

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
            ("gravity map", T.gravity_map, r.gravity_map(q)),
        ]
        if self.n_loops:
            checks.append(("loop-joint rate Jacobian", T.G, r.loop_joint_rate_jacobian(q)))
        for what, mine, theirs in checks:
            if mine.shape != theirs.shape or np.max(np.abs(mine - theirs), initial=0.0) > 1e-10:
                raise ModelProblem(f"{r.name}: the robot terms' {what} disagrees with RobotModel")

    # ------------------------------------------------------------------ protocol
    def stage_terms(self, q: FloatArray, v: FloatArray) -> StageTermsNumpy:
        """``M, h, J_c, J_t, G, J̇_c v, J̇_t v, x`` at ``(q, v)`` (one Pinocchio pass)."""
        m, d = self._model, self._data
        pin.computeAllTerms(m, d, q, v)
        pin.updateFramePlacements(m, d)
        Jc, Jt, G, dc, dt, x = self._closure.stage(m, d, v)
        M = np.array(d.M)
        if not self._M_full:
            M[self._il] = M[self._iu]
        Gamma = d.mass[0] * d.Jcom.T  # computeAllTerms fills Jcom
        return StageTermsNumpy(
            M, np.array(d.nle), Jc, Jt, G if self.n_loops else None, dc, dt, x, Gamma
        )

    def constraint(self, q: FloatArray) -> FloatArray:
        """Reduced loop constraint ``c(q)`` [m, rad]."""
        pin.framesForwardKinematics(self._model, self._data, q)
        return self._closure.constraint(self._data)

    def constraint_jacobian(self, q: FloatArray) -> FloatArray:
        """``J_c(q)``."""
        m, d = self._model, self._data
        if not self.n_loops:
            return np.zeros((0, self.n_tree))
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        return self._closure.constraint_jacobian(m, d)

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
        return self._closure.task_pose(self._data)


def pinocchio_terms(robot: RobotModel) -> PinocchioTerms:
    """:class:`PinocchioTerms` of ``robot``."""
    return PinocchioTerms(robot)


__all__ = ["PinocchioTerms", "StageTermsNumpy", "pinocchio_terms"]
