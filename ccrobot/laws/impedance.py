"""The impedance filter of paper eqs. (22)–(24): one sample of the commanded trajectory, written once.

Every task axis ``i`` follows

.. math::

    M_d \\ddot x_c + B_d \\dot x_c + K_d x_c
        = M_d \\ddot x_r + B_d \\dot x_r + K_d x_r + w

with, on a *position* axis, ``x_r = x_d`` and ``w = −F`` (paper eq. 23,
``F`` the wrench the end-effector exerts on the environment) and, on a
*force* axis, ``x_r = x_env + F_d / K̂_e`` (``ẋ_r = ẋ_env``, ``ẍ_r = ẍ_env``)
and ``w = g (F_d − F)`` (paper eq. 24 with the paper's stiffness-estimate
reference). The reference is split into a smooth part ``x_s`` (passed with
its exact derivatives) and a held part ``x_h`` (sampled, zero-order hold);
the deviation ``e = x_c − x_s``, state ``z = [e; ė]``, obeys

.. math::

    z_{k+1} = \\Phi z_k + \\Gamma w'_k, \\qquad
    w' = M_d \\ddot x_h + B_d \\dot x_h + K_d x_h + w,

    x_c = x_s + e, \\quad \\dot x_c = \\dot x_s + \\dot e, \\quad
    \\ddot x_c = \\ddot x_s + M_d^{-1}(w' - B_d \\dot e - K_d e),

with ``Φ, Γ`` the exact ZOH matrices (computed once by
:meth:`ImpedanceParams.build`). Held axes: the force axes (``"deviation"``
discretization) or all axes (``hold_all``, the textbook ``"zoh"``). When an
axis changes between held and smooth, ``e`` is re-based so that ``x_c`` and
``ẋ_c`` stay continuous. The full discussion (equilibria, departures from
the paper) is in :mod:`ccrobot.control.impedance`, the validated wrapper.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg

from ccrobot.errors import ConfigError
from ccrobot.laws.params import runtime, structural


@dataclass(frozen=True)
class ImpedanceParams:
    """Target impedance and its exact discretization for one sample time.

    Attributes:
        Md, Bd, Kd: Desired inertia, damping, stiffness, each (n, n).
        Minv: ``M_d⁻¹`` (n, n).
        MinvB: ``M_d⁻¹ B_d`` (n, n).
        MinvK: ``M_d⁻¹ K_d`` (n, n).
        Phi: ``Φ`` (2n, 2n) of ``z_{k+1} = Φ z_k + Γ w'_k``.
        Gamma: ``Γ`` (2n, n).
        force_error_gain: ``g ≥ 0`` on the force error of force axes [-].
        hold_all: Hold the whole reference (``"zoh"``), not only the force axes'.
    """

    Md: Any = runtime()
    Bd: Any = runtime()
    Kd: Any = runtime()
    Minv: Any = runtime()
    MinvB: Any = runtime()
    MinvK: Any = runtime()
    Phi: Any = runtime()
    Gamma: Any = runtime()
    force_error_gain: Any = runtime()
    hold_all: bool = structural(default=False)

    @staticmethod
    def build(
        Md: Any, Bd: Any, Kd: Any, force_error_gain: float, dt: float, hold_all: bool = False
    ) -> ImpedanceParams:
        """``M_d⁻¹`` products and ``Φ, Γ`` (one :func:`scipy.linalg.expm`) for the sample time ``dt``.

        .. math::

            \\exp\\left(\\begin{bmatrix} A & B \\\\ 0 & 0 \\end{bmatrix} \\Delta t\\right)
            = \\begin{bmatrix} \\Phi & \\Gamma \\\\ 0 & I \\end{bmatrix}, \\quad
            A = \\begin{bmatrix} 0 & I \\\\ -M_d^{-1}K_d & -M_d^{-1}B_d \\end{bmatrix},
            \\quad B = \\begin{bmatrix} 0 \\\\ M_d^{-1} \\end{bmatrix}.

        Raises:
            ConfigError: the filter is not asymptotically stable.
        """
        Md, Bd, Kd = (np.array(m, dtype=float) for m in (Md, Bd, Kd))
        n = Md.shape[0]
        Minv = np.linalg.inv(Md)
        MinvB = Minv @ Bd
        MinvK = Minv @ Kd
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -MinvK
        A[n:, n:] = -MinvB
        eig = np.linalg.eigvals(A)
        if np.max(eig.real) >= -1e-9 * max(1.0, float(np.max(np.abs(eig)))):
            raise ConfigError(
                "ImpedanceConfig: the filter Md ẍ + Bd ẋ + Kd x = u is not asymptotically "
                f"stable (eigenvalue real parts up to {np.max(eig.real):.3g}); give Bd "
                "enough damping (e.g. Bd positive definite)"
            )
        aug = np.zeros((3 * n, 3 * n))
        aug[: 2 * n, : 2 * n] = A
        aug[n : 2 * n, 2 * n :] = Minv
        E = scipy.linalg.expm(aug * float(dt))
        Phi = np.ascontiguousarray(E[: 2 * n, : 2 * n])
        Gamma = np.ascontiguousarray(E[: 2 * n, 2 * n :])
        return ImpedanceParams(
            Md, Bd, Kd, Minv, MinvB, MinvK, Phi, Gamma, float(force_error_gain), bool(hold_all)
        )

    @staticmethod
    def template(n: int, hold_all: bool = False) -> ImpedanceParams:
        """Zeros of the right shapes for a task of dimension ``n`` (slot layout)."""
        m = np.zeros((n, n))
        return ImpedanceParams(
            m, m, m, m, m, m, np.zeros((2 * n, 2 * n)), np.zeros((2 * n, n)), 0.0, hold_all
        )


class ImpedanceState(NamedTuple):
    """The filter state between two samples.

    Attributes:
        z: ``[e; ė]`` (2n,): deviation of ``x_c`` from the smooth reference.
        held: (n,) 1.0 where the axis' reference was held at the last sample, else 0.0.
    """

    z: Any
    held: Any


def impedance_initial_state(xp: Any, xc0: Any, xc0_dot: Any) -> ImpedanceState:
    """The state whose next sample returns ``x_c = xc0``, ``ẋ_c = xc0_dot`` (all axes held)."""
    return ImpedanceState(xp.concat([xc0, xc0_dot]), xp.full(xp.size(xc0), 1.0))


def impedance_step(
    xp: Any,
    p: ImpedanceParams,
    state: ImpedanceState,
    xd: Any,
    xd_dot: Any,
    xd_ddot: Any,
    F: Any,
    force_axes: Sequence[int] = (),
    Fd: Any = None,
    x_env: Any = None,
    stiffness: Any = None,
    x_env_dot: Any = None,
    x_env_ddot: Any = None,
) -> tuple[Any, Any, Any, ImpedanceState]:
    """``(x_c, ẋ_c, ẍ_c)`` at ``t_k`` and the state at ``t_k + Δt``.

    Args:
        state: State at ``t_k``.
        xd, xd_dot, xd_ddot: Desired pose, velocity, acceleration at ``t_k``, (n,).
        F: Measured wrench the end-effector exerts on the environment, (n,).
        force_axes: Indices of the force-controlled axes (structural).
        Fd: Desired force (n,) (read on the force axes) [N].
        x_env: Environment pose (n,) (read on the force axes).
        stiffness: ``K̂_e > 0`` (n,) (read on the force axes) [N/m].
        x_env_dot, x_env_ddot: Environment velocity, acceleration (n,) (``None``: zero).
    """
    n = xp.size(xd)
    force = sorted({int(i) for i in force_axes})
    held = [p.hold_all or i in force for i in range(n)]
    xd_el, xd_dot_el = xp.elements(xd), xp.elements(xd_dot)
    xs, xs_dot, xs_ddot = list(xd_el), list(xd_dot_el), xp.elements(xd_ddot)
    Fe = xp.elements(F)
    w = [-f for f in Fe]  # position axes: paper eq. (23) with F_e = -F
    xh: list[Any] = [0.0] * n
    xh_dot: list[Any] = [0.0] * n
    xh_ddot: list[Any] = [0.0] * n
    if force:
        fd, xe, ke = xp.elements(Fd), xp.elements(x_env), xp.elements(stiffness)
        xe_dot = None if x_env_dot is None else xp.elements(x_env_dot)
        xe_ddot = None if x_env_ddot is None else xp.elements(x_env_ddot)
        for i in force:
            # Paper Sec. 3: desired force / estimated stiffness gives the desired position;
            # its derivatives are those of x_env (d/dt of Fd/K̂e taken as zero, as the paper).
            xh[i] = xe[i] + fd[i] / ke[i]
            xh_dot[i] = 0.0 if xe_dot is None else xe_dot[i]
            xh_ddot[i] = 0.0 if xe_ddot is None else xe_ddot[i]
            w[i] = p.force_error_gain * (fd[i] - Fe[i])
    for i in range(n):
        if held[i]:  # the held input carries this axis' reference; x_s = 0 there
            if i not in force:
                xh[i], xh_dot[i], xh_ddot[i] = xs[i], xs_dot[i], xs_ddot[i]
            xs[i] = xs_dot[i] = xs_ddot[i] = 0.0
    wv = xp.stack(w)
    if any(held):
        # w' = Md ẍ_h + Bd ẋ_h + Kd x_h + w (held over the sample)
        wv = wv + xp.mv(p.Md, xp.stack(xh_ddot))
        wv = wv + xp.mv(p.Bd, xp.stack(xh_dot))
        wv = wv + xp.mv(p.Kd, xp.stack(xh))
    # Re-base e so that x_c = x_s + e stays continuous when an axis changes mode:
    # the old smooth reference was x_d where the axis was not held, else 0.
    z = xp.elements(state.z)
    e, e_dot = z[:n], z[n:]
    was = xp.elements(state.held)
    for i in range(n):
        was_held = was[i] > 0.5
        if held[i]:
            e[i] = xp.where(was_held, e[i], e[i] + xd_el[i])
            e_dot[i] = xp.where(was_held, e_dot[i], e_dot[i] + xd_dot_el[i])
        else:
            e[i] = xp.where(was_held, e[i] - xs[i], e[i])
            e_dot[i] = xp.where(was_held, e_dot[i] - xs_dot[i], e_dot[i])
    ev, edv = xp.stack(e), xp.stack(e_dot)
    xc = xp.stack(xs) + ev
    xc_dot = xp.stack(xs_dot) + edv
    # ẍ_c = ẍ_s + M_d^{-1} (w' - B_d ė - K_d e), the ODE at t_k with the held input.
    xc_ddot = xp.mv(p.Minv, wv) - xp.mv(p.MinvB, edv) - xp.mv(p.MinvK, ev) + xp.stack(xs_ddot)
    # Exact ZOH propagation of the deviation: z_{k+1} = Φ z_k + Γ w'_k.
    z_next = xp.mv(p.Phi, xp.concat([ev, edv])) + xp.mv(p.Gamma, wv)
    held_next = xp.stack([1.0 if h else 0.0 for h in held])
    return xc, xc_dot, xc_ddot, ImpedanceState(z_next, held_next)


__all__ = ["ImpedanceParams", "ImpedanceState", "impedance_initial_state", "impedance_step"]
