"""The closure and task rows of a robot over a Pinocchio ``(model, data)`` pair.

:class:`Closure` holds the loop cuts (:mod:`ccrobot.model.cuts`), the frame ids
of their two sides and of the task frame, the task coordinates
(:mod:`ccrobot.model.rpy`) and the **row reduction** chosen once at build
time: every cut contributes its full rows (revolute 5, spherical 3, fixed 6);
the rows that are redundant at the home configuration (a planar mechanism
in 3D keeps 2 of the 5 rows of each revolute cut) are dropped by a
pivoted QR of ``J_cᵀ`` (:func:`~ccrobot.model.cuts.select_independent_rows`),
so the reduced ``J_c`` has full row rank ``n_constraints`` at home. The same
row indices are used by the Pinocchio and the CasADi implementations.

Its methods are free functions of a ``data`` whose kinematics the caller
has computed (the name says which pass each needs), so
:class:`~ccrobot.model.RobotModel` and :class:`~ccrobot.model.terms.PinocchioTerms`
share the maths with their own ``data``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ccrobot.model.cuts import CUT_ROW_UNITS, CutSet, LoopCut, select_independent_rows
from ccrobot.model.rpy import TaskCoordinates

FloatArray = NDArray[np.float64]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class Closure:
    """Loop-closure rows, their reduction, and the task rows (see the module docstring).

    Args:
        cuts: One :class:`LoopCut` per loop.
        loop_frames: ``(frame 1, frame 2)`` Pinocchio frame ids per loop.
        task_frame: Frame id of the task frame.
        task: The task coordinates.
        loop_names: Loop joint names (row labels).
    """

    def __init__(
        self,
        cuts: list[LoopCut],
        loop_frames: list[tuple[int, int]],
        task_frame: int,
        task: TaskCoordinates,
        loop_names: list[str],
    ):
        self.cuts = cuts
        self.set = CutSet(cuts)  # every row
        self._kept_set = self.set  # the kept rows (reduce())
        self.loop_frames = loop_frames
        self._frames = [f1 for f1, _ in loop_frames] + [f2 for _, f2 in loop_frames]
        self.task_frame = task_frame
        self.task = task
        self.n_loops = len(cuts)
        self.n_full_rows = self.set.n_full_rows
        labels, units = [], []
        for name, c in zip(loop_names, cuts, strict=True):
            for i, u in enumerate(CUT_ROW_UNITS[c.kind]):
                labels.append(f"{name}[{i}]")
                units.append(u)
        self.full_row_labels = tuple(labels)
        self.full_row_units = tuple(units)
        # Until reduce() is called every row is kept.
        self.rows = np.arange(self.n_full_rows, dtype=np.intp)
        self.rank = self.n_full_rows

    def reduce(self, Jc_full: FloatArray, rtol: float) -> None:
        """Keep a maximal independent subset of the rows of ``Jc_full`` (at home)."""
        self.rows, self.rank = select_independent_rows(Jc_full, rtol)
        self._kept_set = CutSet(self.cuts, self.rows)

    @property
    def n_rows(self) -> int:
        """Rows kept (``n_constraints``)."""
        return int(self.rows.size)

    @property
    def row_labels(self) -> tuple[str, ...]:
        """``"loop[i]"`` of every kept row."""
        return tuple(self.full_row_labels[i] for i in self.rows)

    @property
    def row_units(self) -> tuple[str, ...]:
        """``"m"`` or ``"rad"`` of every kept row (multipliers: N or N m)."""
        return tuple(self.full_row_units[i] for i in self.rows)

    # ------------------------------------------------------------------ frames
    def _placements(self, data: pin.Data) -> tuple[FloatArray, ...]:
        """``(R1, p1, R2, p2)`` stacks of the loop frames."""
        L = self.n_loops
        oMf = data.oMf
        H = np.array([oMf[f].homogeneous for f in self._frames])
        return H[:L, :3, :3], H[:L, :3, 3], H[L:, :3, :3], H[L:, :3, 3]

    def _jacobians(self, model: pin.Model, data: pin.Data) -> tuple[FloatArray, FloatArray]:
        """``(J1, J2)`` stacks (L, 6, n) of the loop frames (LOCAL_WORLD_ALIGNED)."""
        J = np.array([pin.getFrameJacobian(model, data, f, _LWA) for f in self._frames])
        return J[: self.n_loops], J[self.n_loops :]

    # ------------------------------------------------------------------ values
    def full_rows(self, data: pin.Data) -> FloatArray:
        """All closure rows (n_full_rows,) [m, rad]; needs ``data.oMf`` of the loop frames."""
        if not self.n_loops:
            return np.zeros(0)
        return self.set.rows(*self._placements(data))

    def constraint(self, data: pin.Data) -> FloatArray:
        """Reduced ``c`` (n_rows,); needs ``data.oMf`` of the loop frames."""
        if not self.n_loops:
            return np.zeros(0)
        return self._kept_set.rows(*self._placements(data))

    def residual(self, data: pin.Data) -> float:
        """Largest closure mismatch: ``‖p₂ − p₁‖`` [m] or an angular row [rad]."""
        return self.set.residual(self.full_rows(data))

    def task_pose(self, data: pin.Data) -> FloatArray:
        """Task pose (n_task,); needs ``data.oMf`` of the task frame."""
        M = data.oMf[self.task_frame]
        return self.task.pose(M.rotation, M.translation)

    # --------------------------------------------------------------- jacobians
    def jacobians(
        self, model: pin.Model, data: pin.Data, *, full: bool = False
    ) -> tuple[FloatArray, FloatArray]:
        """``(J_c, J_t)``; needs ``computeJointJacobians`` and ``data.oMf`` of the frames.

        ``full``: all closure rows instead of the reduced ones.
        """
        c, x, Jc, Jt = self.kinematics(model, data, full=full)
        return Jc, Jt

    def kinematics(
        self, model: pin.Model, data: pin.Data, *, full: bool = False
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(c, x, J_c, J_t)``; needs ``computeJointJacobians`` and ``data.oMf`` of the frames."""
        Mt = data.oMf[self.task_frame]
        Jt = self.task.jacobian(
            Mt.rotation, pin.getFrameJacobian(model, data, self.task_frame, _LWA)
        )
        x = self.task.pose(Mt.rotation, Mt.translation)
        if not self.n_loops:
            return np.zeros(0), x, np.zeros((0, model.nv)), Jt
        P = self._placements(data)
        J1, J2 = self._jacobians(model, data)
        cs = self.set if full else self._kept_set
        return cs.rows(*P), x, cs.jacobian(*P, J1, J2), Jt

    def constraint_jacobian(self, model: pin.Model, data: pin.Data) -> FloatArray:
        """Reduced ``J_c``; needs ``computeJointJacobians`` and ``data.oMf`` of the loop frames."""
        if not self.n_loops:
            return np.zeros((0, model.nv))
        return self._kept_set.jacobian(*self._placements(data), *self._jacobians(model, data))

    def rate_jacobian(self, model: pin.Model, data: pin.Data) -> FloatArray:
        """``G`` (n_loops, n): the rate ``(R₁a)·(ω₂ − ω₁)`` of every revolute cut (0 rows otherwise).

        Needs ``computeJointJacobians`` and ``data.oMf`` of the loop frames.
        """
        if not self.n_loops:
            return np.zeros((0, model.nv))
        J1, J2 = self._jacobians(model, data)
        return self.set.rate_jacobian(self._placements(data)[0], J1, J2)

    def stage(
        self, model: pin.Model, data: pin.Data, v: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(J_c, J_t, G, J̇_c v, J̇_t v, x)`` at ``(q, v)`` in one pass over the frames.

        Needs ``computeAllTerms(q, v)`` (joint Jacobians, velocities and
        accelerations at ``q̈ = 0``) and ``updateFramePlacements``; the frame
        velocities are ``J v``.
        """
        Mt = data.oMf[self.task_frame]
        ft = self.task_frame
        Jtf = pin.getFrameJacobian(model, data, ft, _LWA)
        Jt = self.task.jacobian(Mt.rotation, Jtf)
        dt = self.task.drift(
            Mt.rotation, Jtf @ v, pin.getFrameClassicalAcceleration(model, data, ft, _LWA).vector
        )
        x = self.task.pose(Mt.rotation, Mt.translation)
        if not self.n_loops:
            z = np.zeros((0, model.nv))
            return z, Jt, z, np.zeros(0), dt, x
        L = self.n_loops
        P = self._placements(data)
        J = np.array([pin.getFrameJacobian(model, data, f, _LWA) for f in self._frames])
        V = J @ v
        A = np.array(
            [pin.getFrameClassicalAcceleration(model, data, f, _LWA).vector for f in self._frames]
        )
        J1, J2 = J[:L], J[L:]
        cs = self._kept_set
        Jc = cs.jacobian(*P, J1, J2)
        dc = cs.drift(*P, V[:L], V[L:], A[:L], A[L:])
        G = cs.rate_jacobian(P[0], J1, J2)
        return Jc, Jt, G, dc, dt, x

    def _motions(self, model: pin.Model, data: pin.Data) -> tuple[FloatArray, ...]:
        V = np.array([pin.getFrameVelocity(model, data, f, _LWA).vector for f in self._frames])
        A = np.array(
            [pin.getFrameClassicalAcceleration(model, data, f, _LWA).vector for f in self._frames]
        )
        L = self.n_loops
        return V[:L], V[L:], A[:L], A[L:]

    # ------------------------------------------------------------------ drifts
    def drifts(self, model: pin.Model, data: pin.Data) -> tuple[FloatArray, FloatArray]:
        """``(J̇_c v, J̇_t v)`` (reduced); needs ``forwardKinematics(q, v, 0)`` and ``data.oMf``."""
        if self.n_loops:
            dc = self._kept_set.drift(*self._placements(data), *self._motions(model, data))
        else:
            dc = np.zeros(0)
        ft = self.task_frame
        dt = self.task.drift(
            data.oMf[ft].rotation,
            pin.getFrameVelocity(model, data, ft, _LWA).vector,
            pin.getFrameClassicalAcceleration(model, data, ft, _LWA).vector,
        )
        return dc, dt


__all__ = ["Closure"]
