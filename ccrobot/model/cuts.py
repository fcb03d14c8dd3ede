"""Loop cuts: the closure rows of one ``<loop_joint>`` and their first and second derivatives.

A cut joint has two frames, 1 on ``link1`` and 2 on ``link2`` (each given by
``xyz rpy`` in its link). With ``R₁, R₂`` their world rotations, ``p₁, p₂``
their origins, ``d = p₂ − p₁``, ``a`` the cut axis in frame 1 and ``b, c`` a
fixed orthonormal completion of ``a`` (:func:`axis_complement`):

.. math::

    \\text{revolute (5 rows)}:\\; r = \\begin{bmatrix} d \\\\
        b\\cdot R_1^T R_2 a \\\\ c\\cdot R_1^T R_2 a \\end{bmatrix},\\qquad
    \\text{spherical (3)}:\\; r = d,\\qquad
    \\text{fixed (6)}:\\; r = \\begin{bmatrix} d \\\\ \\log_3(R_1^T R_2) \\end{bmatrix}

[m for the position rows, rad for the angular rows]. The position rows are in
world axes, not frame 1's (``R₁ᵀd``): the same manifold and the same norm
(``R₁`` is orthogonal), multipliers that are world forces, and cheaper
derivatives (``J = J_{v2} − J_{v1}``, ``J̇v = a₂ − a₁``). Measured on the
planar 4RRR's compiled engine: frame-1 rows made ``J_c`` 1.6× and ``J̇_c v``
2× as many instructions, for no gain; for a planar robot the world rows
reduce to the constant in-plane selection. The derivatives use the
frames' LOCAL_WORLD_ALIGNED quantities: Jacobians ``J = [J_v; J_ω]`` (6, n),
velocities ``(v, ω)`` and classical accelerations ``(a, α)`` at ``q̈ = 0``.
With ``Ω = ω₂ − ω₁`` (world) and ``u = R₂ a``:

.. math::

    \\dot r_p = \\dot d,\\qquad
    \\dot r_{bc} = -[b; c]\\, R_1^T [u]_\\times \\Omega,\\qquad
    \\dot r_{\\log} = J_{\\log}(R_1^T R_2)\\, R_2^T \\Omega,

and the drifts ``J̇ v`` follow by differentiating once more (the formulas are
in the functions; each is checked against finite differences and against
the CasADi implementation in the tests). ``J_log`` is the inverse right
Jacobian of SO(3), ``I + ½[θ]× + β(t)[θ]×²`` with ``t = ‖θ‖`` and
``β = 1/t² − (1 + cos t)/(2 t sin t)`` (Pinocchio's ``Jlog3``, evaluated here
with a series below 1e-2 rad).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: Rows of each cut type.
CUT_ROWS = {"revolute": 5, "spherical": 3, "fixed": 6}
#: Units of each cut type's rows ("m" position, "rad" angular), in order.
CUT_ROW_UNITS = {
    "revolute": ("m", "m", "m", "rad", "rad"),
    "spherical": ("m", "m", "m"),
    "fixed": ("m", "m", "m", "rad", "rad", "rad"),
}
#: Below this rotation angle [rad] the log map's coefficients use their series
#: (truncation below 1e-16; the closed forms cancel: ~1e-16/t³ in γ).
_SERIES_ANGLE = 0.1


def axis_complement(a: FloatArray) -> FloatArray:
    """``[b; c]`` (2, 3): a right-handed orthonormal completion ``(a, b, c)`` of the unit axis ``a``.

    ``b`` is the world axis least aligned with ``a`` made orthogonal to it,
    ``c = a × b`` (a fixed rule, so both implementations use the same rows).
    """
    a = np.asarray(a, dtype=float)
    ref = np.eye(3)[int(np.argmin(np.abs(a)))]
    b = ref - a * (a @ ref)
    b /= np.linalg.norm(b)
    return np.vstack([b, np.cross(a, b)])


# [w]× = Σ_i w_i E_i: the skew matrices of a stack of vectors in one product.
_EPS9 = np.array(
    [
        [0, 0, 0, 0, 0, -1, 0, 1, 0],
        [0, 0, 1, 0, 0, 0, -1, 0, 0],
        [0, -1, 0, 1, 0, 0, 0, 0, 0],
    ],
    dtype=float,
)


def _skew(w: FloatArray) -> FloatArray:
    """``[w]×`` of a (L, 3) stack, shape (L, 3, 3)."""
    return (w @ _EPS9).reshape(-1, 3, 3)


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise ``a × b`` of (L, 3) stacks (``np.cross`` costs several times more: a hot path)."""
    return (_skew(a) @ b[:, :, None])[:, :, 0]


def _log_beta_gamma(t: float) -> tuple[float, float]:
    """``β(t)`` of ``J_log`` and ``γ(t) = β'(t)/t`` (series below :data:`_SERIES_ANGLE`)."""
    if t < _SERIES_ANGLE:
        # β = 1/t² − cot(t/2)/(2t) from the Laurent series of cot
        t2 = t * t
        beta = 1 / 12 + t2 * (1 / 720 + t2 * (1 / 30240 + t2 * (1 / 1209600 + t2 / 47900160)))
        gamma = 1 / 360 + t2 * (1 / 7560 + t2 * (1 / 201600 + t2 / 5987520))
        return beta, gamma
    cot = 1.0 / math.tan(0.5 * t)
    csc2 = 1.0 / math.sin(0.5 * t) ** 2
    beta = 1.0 / t**2 - cot / (2.0 * t)
    dbeta = -2.0 / t**3 + cot / (2.0 * t**2) + csc2 / (4.0 * t)
    return beta, dbeta / t


def _jlog3(th: FloatArray) -> tuple[FloatArray, float, float]:
    """``(J_log(θ), β, γ)``: the inverse right Jacobian of SO(3) at ``θ = log₃(R)``.

    Written here rather than ``pin.Jlog3``, whose closed form loses ~1e-10 to
    cancellation at rotation angles of 1e-4 to 1e-3 rad (a cut near closure).
    """
    beta, gamma = _log_beta_gamma(float(np.linalg.norm(th)))
    K = _skew(th[None])[0]
    return np.eye(3) + 0.5 * K + beta * (K @ K), beta, gamma


class LoopCut:
    """One cut joint's description: its type, axis ``a`` and completion ``[b; c]``.

    Args:
        kind: ``"revolute"``, ``"spherical"`` or ``"fixed"``.
        axis: Unit cut axis in frame 1, shape (3,) (used by revolute cuts).
    """

    __slots__ = ("kind", "n_rows", "axis", "bc")

    def __init__(self, kind: str, axis: FloatArray):
        self.kind = kind
        self.n_rows = CUT_ROWS[kind]
        self.axis = np.asarray(axis, dtype=float)
        self.bc = axis_complement(self.axis)


class CutSet:
    """The rows of all cuts of a robot, stacked over the loops (numpy, vectorized).

    Inputs are stacks over the ``L`` loops of the two frames' world rotations
    ``R1, R2`` (L, 3, 3), origins ``p1, p2`` (L, 3), LOCAL_WORLD_ALIGNED
    Jacobians ``J1, J2`` (L, 6, n), velocities ``V1, V2`` and classical
    accelerations ``A1, A2`` at ``q̈ = 0`` (L, 6), linear part first.

    Every loop's rows are computed into a padded block of 6 (position rows
    0-2, then the revolute or fixed cut's angular rows); ``select`` (indices
    into the flattened (6 L) block) picks the rows wanted, in the order of
    :attr:`full_index` (all rows, loop after loop) or any subset of it.
    """

    def __init__(self, cuts: list[LoopCut], keep: NDArray[np.intp] | None = None):
        self.cuts = cuts
        L = self.n_loops = len(cuts)
        self.n_full_rows = int(sum(c.n_rows for c in cuts))
        #: Padded index (into the (6 L) block) of every full row, loop after loop.
        self.full_index = np.array(
            [6 * k + i for k, c in enumerate(cuts) for i in range(c.n_rows)], dtype=np.intp
        )
        #: Padded index of the rows this set computes (all, or the kept ones).
        self.select = self.full_index if keep is None else self.full_index[keep]
        wanted = set(int(i) for i in self.select)
        # Angular rows are computed only for the cuts that have one among the
        # selected rows (a planar mechanism keeps none: its in-plane rows only).
        rev = [
            k
            for k, c in enumerate(cuts)
            if c.kind == "revolute" and {6 * k + 3, 6 * k + 4} & wanted
        ]
        # slices when every loop is concerned: views instead of copies (hot path)
        self.rev: slice | NDArray[np.intp] = (
            slice(None) if len(rev) == L else np.array(rev, dtype=np.intp)
        )
        self.n_rev = len(rev)
        self.fix = [
            k
            for k, c in enumerate(cuts)
            if c.kind == "fixed" and {6 * k + 3, 6 * k + 4, 6 * k + 5} & wanted
        ]
        self.axes = np.array([c.axis for c in cuts]).reshape(L, 3)
        self.bc_rev = np.array([cuts[k].bc for k in rev]).reshape(len(rev), 2, 3)
        self.axes_rev = self.axes[rev][:, :, None]  # (Lr, 3, 1)
        all_rev = [k for k, c in enumerate(cuts) if c.kind == "revolute"]
        self._g_rev: slice | NDArray[np.intp] = (
            slice(None) if len(all_rev) == L else np.array(all_rev, dtype=np.intp)
        )
        self._g_axes = self.axes[all_rev][:, :, None]
        self._n_g = len(all_rev)
        self._pos_mask = np.zeros(self.n_full_rows, dtype=bool)
        self._pos_mask[[i for i, j in enumerate(self.full_index) if j % 6 < 3]] = True

    def rows(self, R1: FloatArray, p1: FloatArray, R2: FloatArray, p2: FloatArray) -> FloatArray:
        """The selected rows of ``r`` [m, rad]."""
        B = np.zeros((self.n_loops, 6))
        B[:, :3] = p2 - p1
        if self.n_rev:
            r = self.rev
            R1T = R1[r].transpose(0, 2, 1)
            B[r, 3:5] = (self.bc_rev @ (R1T @ (R2[r] @ self.axes_rev)))[:, :, 0]
        for k in self.fix:
            B[k, 3:] = pin.log3(R1[k].T @ R2[k])
        return B.reshape(-1)[self.select]

    def jacobian(
        self,
        R1: FloatArray,
        p1: FloatArray,
        R2: FloatArray,
        p2: FloatArray,
        J1: FloatArray,
        J2: FloatArray,
    ) -> FloatArray:
        """The selected rows of ``∂r/∂q``, shape (rows, n)."""
        n = J1.shape[2]
        B = np.zeros((self.n_loops, 6, n))
        R1T = R1.transpose(0, 2, 1)
        B[:, :3] = J2[:, :3] - J1[:, :3]
        if self.n_rev:
            r = self.rev
            u = (R2[r] @ self.axes_rev)[:, :, 0]
            B[r, 3:5] = ((self.bc_rev @ R1T[r]) @ _skew(u)) @ (J1[r, 3:] - J2[r, 3:])
        for k in self.fix:
            Jl = _jlog3(pin.log3(R1[k].T @ R2[k]))[0]
            B[k, 3:] = Jl @ (R2[k].T @ (J2[k, 3:] - J1[k, 3:]))
        return B.reshape(-1, n)[self.select]

    def drift(
        self,
        R1: FloatArray,
        p1: FloatArray,
        R2: FloatArray,
        p2: FloatArray,
        V1: FloatArray,
        V2: FloatArray,
        A1: FloatArray,
        A2: FloatArray,
    ) -> FloatArray:
        """The selected rows of ``J̇ v``.

        .. math:: \\ddot r_p = \\ddot d = a_2 - a_1\\ (\\text{classical accelerations});

        revolute: ``s = R₁ᵀu``, ``ṡ = R₁ᵀz`` with ``z = Ω × u``,
        ``s̈ = R₁ᵀ(ż − ω₁ × z)``, ``ż = Ω̇ × u + Ω × (ω₂ × u)``; fixed:
        ``θ̈ = J_log ω̇_b + J̇_log ω_b`` with ``ω_b = R₂ᵀΩ``,
        ``ω̇_b = R₂ᵀ(Ω̇ − ω₂ × Ω)`` and
        ``J̇_log = ½[θ̇]× + γ (θ·θ̇)[θ]×² + β([θ̇]×[θ]× + [θ]×[θ̇]×)``.
        """
        B = np.zeros((self.n_loops, 6))
        R1T = R1.transpose(0, 2, 1)
        w1, w2 = V1[:, 3:], V2[:, 3:]
        al1 = A1[:, 3:]
        B[:, :3] = A2[:, :3] - A1[:, :3]
        if self.n_rev:
            r = self.rev
            u = (R2[r] @ self.axes_rev)[:, :, 0]
            Om = w2[r] - w1[r]
            z = _cross(Om, u)
            zd = _cross(A2[r, 3:] - al1[r], u) + _cross(Om, _cross(w2[r], u))
            s2 = R1T[r] @ (zd - _cross(w1[r], z))[:, :, None]
            B[r, 3:5] = (self.bc_rev @ s2)[:, :, 0]
        for k in self.fix:
            Rrel = R1[k].T @ R2[k]
            th = pin.log3(Rrel)
            Jl, beta, gamma = _jlog3(th)
            Om = w2[k] - w1[k]
            wb = R2[k].T @ Om
            dwb = R2[k].T @ (A2[k, 3:] - al1[k] - np.cross(w2[k], Om))
            thd = Jl @ wb
            K, Kd = _skew(th[None])[0], _skew(thd[None])[0]
            dJl = 0.5 * Kd + gamma * float(th @ thd) * (K @ K) + beta * (Kd @ K + K @ Kd)
            B[k, 3:] = Jl @ dwb + dJl @ wb
        return B.reshape(-1)[self.select]

    def rate_jacobian(self, R1: FloatArray, J1: FloatArray, J2: FloatArray) -> FloatArray:
        """``G`` (L, n): ``(R₁a)·(ω₂ − ω₁)`` per revolute cut, zero rows for the others."""
        G = np.zeros((self.n_loops, J1.shape[2]))
        if self._n_g:
            r = self._g_rev
            a = R1[r] @ self._g_axes  # (Lr, 3, 1)
            G[r] = (a.transpose(0, 2, 1) @ (J2[r, 3:] - J1[r, 3:]))[:, 0, :]
        return G

    def residual(self, r: FloatArray) -> float:
        """Largest ``‖p₂ − p₁‖`` [m] or angular row ``|r_i|`` [rad] of the full rows ``r``
        (a set built without ``keep``)."""
        if not self.n_loops:
            return 0.0
        pos = float(np.max(np.linalg.norm(r[self._pos_mask].reshape(-1, 3), axis=1)))
        ang = r[~self._pos_mask]
        return max(pos, float(np.max(np.abs(ang)))) if ang.size else pos


def select_independent_rows(J: FloatArray, rtol: float) -> tuple[NDArray[np.intp], int]:
    """Indices (ascending) of a maximal independent subset of the rows of ``J`` and its rank.

    The rank is numerical: singular values above ``rtol · σ_max``. The rows
    are the first ``rank`` pivots of a column-pivoted QR of ``Jᵀ`` (each pivot
    the row with the largest norm left after removing the chosen ones); the
    chosen subset is checked to have that rank.
    """
    import scipy.linalg

    if J.shape[0] == 0:
        return np.zeros(0, dtype=np.intp), 0
    s = np.linalg.svd(J, compute_uv=False)
    rank = int(np.sum(s > rtol * max(float(s[0]), 1e-300))) if s.size else 0
    if rank == 0:
        return np.zeros(0, dtype=np.intp), 0
    _, _, piv = scipy.linalg.qr(J.T, mode="economic", pivoting=True)
    rows = np.sort(piv[:rank]).astype(np.intp)
    s_sel = np.linalg.svd(J[rows], compute_uv=False)
    if (
        int(np.sum(s_sel > rtol * max(float(s[0]), 1e-300))) != rank
    ):  # pragma: no cover - QR is rank revealing here
        raise np.linalg.LinAlgError("pivoted QR did not find an independent row subset")
    return rows, rank


__all__ = [
    "CUT_ROWS",
    "CUT_ROW_UNITS",
    "CutSet",
    "LoopCut",
    "axis_complement",
    "select_independent_rows",
]
