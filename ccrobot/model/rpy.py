"""Task coordinates ``x y z roll pitch yaw`` of a frame: values, Jacobian rows and drift.

``x y z`` are the frame origin in world coordinates; ``roll pitch yaw`` the
URDF rpy of the frame's world rotation, ``R = R_z(yaw) R_y(pitch) R_x(roll)``:

.. math::

    \\text{roll} = \\operatorname{atan2}(R_{21}, R_{22}),\\quad
    \\text{pitch} = \\operatorname{atan2}(-R_{20}, \\sqrt{R_{21}^2 + R_{22}^2}),\\quad
    \\text{yaw} = \\operatorname{atan2}(R_{10}, R_{00}),

with roll and yaw unwrapped within ±π of their home values. The world
angular velocity is ``ω = E(rpy) d(rpy)/dt`` with

.. math::

    E = \\begin{bmatrix} c_y c_p & -s_y & 0 \\\\ s_y c_p & c_y & 0 \\\\ -s_p & 0 & 1 \\end{bmatrix},
    \\qquad \\det E = c_p,

so the task Jacobian on the angular axes is ``E⁻¹ J_ω`` and the drift
``E⁻¹(α − Ė ṙpy)`` (``α`` the angular acceleration at ``q̈ = 0``). A planar
mechanism rotating about ``z`` has ``pitch = roll = 0`` and ``E⁻¹``'s yaw row
``(0, 0, 1)``: its yaw rate is ``ω_z``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: Task coordinate names, in the only order allowed.
TASK_COORDINATES = ("x", "y", "z", "roll", "pitch", "yaw")
#: ``|cos(pitch)|`` below which the rpy rates are singular (``det E = cos(pitch)``).
RPY_SINGULAR_COS = 1e-3


def wrap(a: float) -> float:
    """Angle wrapped to ``[-π, π)``."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def rpy_of(R: FloatArray) -> FloatArray:
    """``(roll, pitch, yaw)`` of a rotation matrix (pitch in ``[-π/2, π/2]``) [rad]."""
    return np.array(
        [
            math.atan2(R[2, 1], R[2, 2]),
            math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2])),
            math.atan2(R[1, 0], R[0, 0]),
        ]
    )


def rate_matrix_inverse(rpy: FloatArray) -> FloatArray:
    """``E(rpy)⁻¹`` (3, 3): ``d(rpy)/dt = E⁻¹ ω`` (ω in world coordinates)."""
    _, p, y = rpy
    cp, sp, cy, sy = math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    tp = sp / cp
    return np.array([[cy / cp, sy / cp, 0.0], [-sy, cy, 0.0], [cy * tp, sy * tp, 1.0]])


def rate_matrix_dot(rpy: FloatArray, rpy_dot: FloatArray) -> FloatArray:
    """``Ė`` (3, 3) along ``d(rpy)/dt``."""
    _, p, y = rpy
    _, dp, dy = rpy_dot
    cp, sp, cy, sy = math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [-cy * sp * dp - sy * cp * dy, -cy * dy, 0.0],
            [-sy * sp * dp + cy * cp * dy, -sy * dy, 0.0],
            [-cp * dp, 0.0, 0.0],
        ]
    )


class TaskCoordinates:
    """Selection of ``x y z roll pitch yaw`` of one frame (see the module docstring).

    Args:
        coordinates: A subset of :data:`TASK_COORDINATES`, in that order.
        home_angles: ``(roll, pitch, yaw)`` at home: roll and yaw are unwrapped
            within ±π of them.
    """

    def __init__(self, coordinates: tuple[str, ...], home_angles: FloatArray):
        self.coordinates = tuple(coordinates)
        self.n = len(self.coordinates)
        idx = [TASK_COORDINATES.index(c) for c in self.coordinates]

        def arr(v: list[int]) -> NDArray[np.intp]:
            return np.array(v, dtype=np.intp)

        self.pos_rows = arr([k for k, i in enumerate(idx) if i < 3])
        self.pos_axes = arr([i for i in idx if i < 3])
        self.ang_rows = arr([k for k, i in enumerate(idx) if i >= 3])
        self.ang_axes = arr([i - 3 for i in idx if i >= 3])
        self.has_angles = bool(self.ang_rows.size)
        # coordinates are ordered: positions first, then angles
        self._pos_first = np.array_equal(self.pos_rows, np.arange(self.pos_rows.size))
        pa = self.pos_axes
        contiguous = pa.size > 0 and np.array_equal(pa, np.arange(pa[0], pa[0] + pa.size))
        self._pos_sel: slice | NDArray[np.intp] = (
            slice(int(pa[0]), int(pa[0]) + pa.size) if contiguous else pa
        )
        self.home_angles = np.asarray(home_angles, dtype=float).copy()

    def pose(self, R: FloatArray, p: FloatArray) -> FloatArray:
        """Task pose (n,) [m, rad] of the frame ``(R, p)``."""
        out = np.empty(self.n)
        out[self.pos_rows] = p[self.pos_axes]
        if self.has_angles:
            out[self.ang_rows] = self.unwrap(rpy_of(R))[self.ang_axes]
        return out

    def unwrap(self, rpy: FloatArray) -> FloatArray:
        """Roll and yaw within ±π of their home values (pitch unchanged)."""
        out = rpy.copy()
        h = self.home_angles
        for i in (0, 2):
            out[i] = h[i] + wrap(rpy[i] - h[i])
        return out

    def jacobian(self, R: FloatArray, J: FloatArray) -> FloatArray:
        """``∂x/∂q`` (n, n_tree) from the frame's LOCAL_WORLD_ALIGNED Jacobian ``J`` (6, n_tree)."""
        if not self.has_angles:
            return J[self._pos_sel]
        ang = rate_matrix_inverse(rpy_of(R))[self.ang_axes] @ J[3:]
        if self._pos_first:  # positions then angles (the order the coordinates must have)
            return np.vstack([J[self._pos_sel], ang])
        out = np.empty((self.n, J.shape[1]))  # pragma: no cover - coordinates are ordered
        out[self.pos_rows] = J[self.pos_axes]
        out[self.ang_rows] = ang
        return out

    def drift(self, R: FloatArray, V: FloatArray, A: FloatArray) -> FloatArray:
        """``J̇_t v`` (n,) from the frame velocity ``V = (v, ω)`` and classical acceleration
        ``A = (a, α)`` at ``q̈ = 0`` (LOCAL_WORLD_ALIGNED)."""
        out = np.empty(self.n)
        out[self.pos_rows] = A[self.pos_axes]
        if self.has_angles:
            rpy = rpy_of(R)
            Einv = rate_matrix_inverse(rpy)
            rd = Einv @ V[3:]
            out[self.ang_rows] = (Einv @ (A[3:] - rate_matrix_dot(rpy, rd) @ rd))[self.ang_axes]
        return out

    def pitch_cos(self, R: FloatArray) -> float:
        """``cos(pitch)`` of ``R`` (``det E``)."""
        return math.cos(float(rpy_of(R)[1]))


__all__ = [
    "RPY_SINGULAR_COS",
    "TASK_COORDINATES",
    "TaskCoordinates",
    "rate_matrix_dot",
    "rate_matrix_inverse",
    "rpy_of",
    "wrap",
]
