"""Ω, Δ and the fixed-point v_n in reduced task coordinates (J_h = J_i = I, M = M̄, J̇ terms 0)."""

from __future__ import annotations

import numpy as np

from ccrobot.errors import ConfigError
from ccrobot.symbolic.section2.omega_delta import delta_function
from ccrobot.symbolic.section2.symbols import (
    DEFAULT_RCOND,
    Convention,
    Section2SingularError,
    sign_of,
)
from ccrobot.types import FloatArray


def _square(name: str, value: object, n: int | None = None) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or (n is not None and arr.shape[0] != n):
        want = "a square matrix" if n is None else f"shape ({n}, {n})"
        raise ConfigError(f"{name} must be {want}; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} must be finite; got {arr!r}")
    return arr


def _vector(name: str, value: object, n: int) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.shape not in ((n,), (n, 1)):
        raise ConfigError(f"{name} must have shape ({n},); got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name} must be finite; got {arr!r}")
    return arr.ravel()


def _spd(name: str, value: object, rcond: float, n: int | None = None) -> FloatArray:
    """Validate a symmetric positive definite mass; singular ones raise Section2SingularError."""
    arr = _square(name, value, n)
    scale = max(float(np.abs(arr).max()), 1e-300)
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-12 * scale):
        raise ConfigError(f"{name} must be symmetric positive definite; got non-symmetric {arr!r}")
    eig = np.linalg.eigvalsh(arr)
    if eig[0] < -rcond * max(abs(eig[-1]), 1e-300):
        raise ConfigError(f"{name} must be symmetric positive definite; got eigenvalues {eig!r}")
    if eig[0] <= rcond * max(abs(eig[-1]), 0.0) or eig[-1] <= 0.0:
        raise Section2SingularError(
            f"{name}⁻¹ is undefined: {name} is singular (eigenvalues {eig!r}); "
            f"{name} = 0 (e.g. a massless environment) has no inverse. "
            f"A symmetric positive definite {name} is required"
        )
    return arr


def omega_numeric(
    Mbar: FloatArray,  # noqa: N803 - paper symbol
    Me: FloatArray,  # noqa: N803
    convention: Convention = "reaction",
    *,
    rcond: float = DEFAULT_RCOND,
) -> FloatArray:
    """:math:`\\Omega` in reduced task coordinates (:math:`J_h = J_i = I`, :math:`M = \\bar M`).

    .. math::

        \\Omega_{\\text{paper}} = (M_e^{-1} - \\bar M^{-1})^{-1} = \\bar M(\\bar M - M_e)^{-1} M_e,
        \\qquad
        \\Omega_{\\text{reaction}} = (M_e^{-1} + \\bar M^{-1})^{-1} = \\bar M(\\bar M + M_e)^{-1} M_e

    Args:
        Mbar: Task-space robot inertia, SPD, shape (n, n) [kg, kg m²].
        Me: Environment mass, SPD, shape (n, n) [kg, kg m²].
        convention: ``"reaction"`` (ccrobot, :math:`\\tau_f = -J_h^\\top F`) or
            ``"paper"`` (as printed, :math:`\\tau_f = +J_h^\\top F`).
        rcond: Reciprocal condition number below which a matrix is singular.

    Returns:
        :math:`\\Omega`, shape (n, n) [kg].

    Raises:
        ConfigError: Bad shapes, non-finite, non-symmetric or indefinite input.
        Section2SingularError: ``Me`` or ``Mbar`` singular (e.g. ``Me = 0``), or,
            under ``"paper"``, :math:`\\bar M - M_e` singular.
    """
    sign = sign_of(convention)
    mbar = _spd("Mbar", Mbar, rcond)
    me = _spd("Me", Me, rcond, mbar.shape[0])
    s = np.linalg.inv(me) - sign * np.linalg.inv(mbar)
    cond = float(np.linalg.cond(s))
    if not cond * rcond < 1.0:
        raise Section2SingularError(
            f"Omega is undefined under the {convention!r} convention: Me⁻¹ "
            f"{'−' if sign > 0 else '+'} Mbar⁻¹ is singular (cond = {cond:.3g}). "
            + (
                "This happens whenever Mbar − Me is singular, e.g. when Mbar⁻¹ and Me⁻¹ share "
                "an eigenpair (Mbar = Me in particular); the 'reaction' convention has no such "
                "singularity"
                if sign > 0
                else "Mbar and Me must be symmetric positive definite"
            )
        )
    return np.linalg.inv(s)


def delta_numeric(
    Mbar: FloatArray,  # noqa: N803 - paper symbols
    Me: FloatArray,  # noqa: N803
    Be: FloatArray,  # noqa: N803
    Ke: FloatArray,  # noqa: N803
    Kp: FloatArray,  # noqa: N803
    Kv: FloatArray,  # noqa: N803
    *,
    Fd: FloatArray,  # noqa: N803
    vn: FloatArray,
    e: FloatArray,
    e_dot: FloatArray,
    delta: FloatArray,
    delta_dot: FloatArray,
    convention: Convention = "reaction",
    rcond: float = DEFAULT_RCOND,
) -> FloatArray:
    """:math:`\\Delta` of (20) in reduced task coordinates, Ω of ``convention``.

    .. math::

        \\Delta = [\\Omega \\bar M^{-1} - I](F_d - v_n) - \\Omega[K_v \\dot e + K_p e]
                  + \\Omega M_e^{-1}(B_e \\dot\\delta + K_e \\delta)

    Evaluated with :func:`delta_function` at :math:`J_h = J_i = I`,
    :math:`M = \\bar M`, :math:`\\dot J_i \\dot\\delta = 0`.

    Args:
        Mbar: Task-space robot inertia, SPD, (n, n) [kg].
        Me: Environment mass, SPD, (n, n) [kg].
        Be: Environment damping, (n, n) [N s/m].
        Ke: Environment stiffness, (n, n) [N/m].
        Kp: Proportional gain, (n, n) [1/s²].
        Kv: Derivative gain, (n, n) [1/s].
        Fd: Desired contact force, (n,) [N].
        vn: Auxiliary input of (16), (n,) [N].
        e: Position error :math:`X_d - X`, (n,) [m].
        e_dot: Velocity error :math:`\\dot X_d - \\dot X`, (n,) [m/s].
        delta: Environment deflection, (n,) [m].
        delta_dot: Environment deflection rate, (n,) [m/s].
        convention: ``"reaction"`` (default) or ``"paper"``.
        rcond: Singularity threshold, see :func:`omega_numeric`.

    Returns:
        :math:`\\Delta`, shape (n,) [N].

    Raises:
        ConfigError: Bad shapes or values.
        Section2SingularError: :math:`\\Omega` undefined (see :func:`omega_numeric`).
    """
    omega_numeric(Mbar, Me, convention, rcond=rcond)  # validates and checks singularity
    mbar = np.asarray(Mbar, dtype=float)
    n = mbar.shape[0]
    mats = {
        name: _square(name, val, n)
        for name, val in (("Be", Be), ("Ke", Ke), ("Kp", Kp), ("Kv", Kv))
    }
    vecs = {
        name: _vector(name, val, n)
        for name, val in (
            ("Fd", Fd),
            ("vn", vn),
            ("e", e),
            ("e_dot", e_dot),
            ("delta", delta),
            ("delta_dot", delta_dot),
        )
    }
    fun = delta_function(convention, n)
    zero = np.zeros(n)
    out = fun(
        Jh=np.eye(n),
        Ji=np.eye(n),
        M=mbar,
        Me=np.asarray(Me, dtype=float),
        **mats,
        vn=vecs["vn"],
        Fd=vecs["Fd"],
        Xd=vecs["e"],
        X=zero,
        Xd_dot=vecs["e_dot"],
        X_dot=zero,
        delta=vecs["delta"],
        delta_dot=vecs["delta_dot"],
        Ji_dot_delta_dot=zero,
    )
    return np.asarray(out["Delta"], dtype=float).ravel()


def fixed_point_vn(
    Mbar: FloatArray,  # noqa: N803 - paper symbols
    Me: FloatArray,  # noqa: N803
    Be: FloatArray,  # noqa: N803
    Ke: FloatArray,  # noqa: N803
    Kp: FloatArray,  # noqa: N803
    Kv: FloatArray,  # noqa: N803
    *,
    Fd: FloatArray,  # noqa: N803
    e: FloatArray,
    e_dot: FloatArray,
    delta: FloatArray,
    delta_dot: FloatArray,
    convention: Convention = "reaction",
    rcond: float = DEFAULT_RCOND,
) -> FloatArray:
    """The :math:`v_n` with :math:`v_n = \\Delta(v_n)`, i.e. exact force tracking :math:`F = F_d`.

    "vn approaches Δ" is a fixed-point condition because Δ depends on vn.
    Δ is affine in vn, :math:`\\Delta(v_n) = \\Delta(0) - (\\Omega\\bar M^{-1} - I) v_n`,
    so the fixed point solves

    .. math:: \\Omega \\bar M^{-1} v_n = \\Delta(0)

    whose solution in closed form is
    :math:`v_n = (1 + \\sigma) F_d + \\bar M[M_e^{-1}(B_e\\dot\\delta + K_e\\delta - F_d)
    - K_v\\dot e - K_p e]`. With it, (17) gives :math:`F = F_d`.

    Arguments are those of :func:`delta_numeric` without ``vn``.

    Returns:
        :math:`v_n`, shape (n,) [N].

    Raises:
        ConfigError: Bad shapes or values.
        Section2SingularError: :math:`\\Omega` undefined, or
            :math:`\\Omega\\bar M^{-1}` singular to ``rcond``.
    """
    omega = omega_numeric(Mbar, Me, convention, rcond=rcond)
    n = omega.shape[0]
    d0 = delta_numeric(
        Mbar,
        Me,
        Be,
        Ke,
        Kp,
        Kv,
        Fd=Fd,
        vn=np.zeros(n),
        e=e,
        e_dot=e_dot,
        delta=delta,
        delta_dot=delta_dot,
        convention=convention,
        rcond=rcond,
    )
    g = omega @ np.linalg.inv(np.asarray(Mbar, dtype=float))
    cond = float(np.linalg.cond(g))
    if not cond * rcond < 1.0:
        raise Section2SingularError(
            f"the fixed-point system Omega Mbar⁻¹ vn = Delta(0) is singular (cond = {cond:.3g}); "
            "no unique vn tracks the desired force"
        )
    return np.linalg.solve(g, d0)
