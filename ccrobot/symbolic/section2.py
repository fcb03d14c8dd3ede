"""The paper's Section 2 (eqs. 1-21) as a CasADi derivation, checked numerically.

The paper (Mesbah-Nejad & Moallem, IFAC 2005) couples a rigid robot to a
mass-spring-damper environment and derives, by hand, a closed form for the
contact force (12)/(15), the task acceleration under the linearising torque
(13)/(14), a PD law (16) and the resulting force and position error relations
(17)-(21). This module states every one of those equations with CasADi ``SX``
symbols for *general* square matrices (``n = l = m``) and checks each of them
against the **true** coupled dynamics,

.. math::

    F = M_e \\ddot\\delta + B_e \\dot\\delta + K_e \\delta            \\quad (1)

    M \\ddot q + N = \\tau + \\tau_f,\\qquad \\tau_f = \\sigma J_h^\\top F  \\quad (5, 6)

    J_h \\ddot q + \\dot J_h \\dot q = J_i \\ddot\\delta + \\dot J_i \\dot\\delta  \\quad (9)

solved exactly (one linear solve for :math:`\\ddot q, \\ddot\\delta, F`), with
:math:`\\tau` from (13) and :math:`v` from (16). Two sign conventions for the
contact force are supported:

* ``"paper"``: :math:`\\sigma = +1`, eq. (6) as printed;
* ``"reaction"``: :math:`\\sigma = -1`, ``F`` is the wrench the end-effector
  exerts on the environment, so the robot feels :math:`-J_h^\\top F` (the
  convention of the rest of ccrobot).

Notation: :math:`A = J_h M^{-1} J_h^\\top`, :math:`B = J_i M_e^{-1}`,
:math:`c = B(B_e\\dot\\delta + K_e\\delta) - \\dot J_i\\dot\\delta`. The
paper's :math:`\\dot J_\\delta \\dot\\delta` is :math:`\\dot J_i \\dot\\delta`
and its :math:`\\dot\\theta` in (8)-(9) is :math:`\\dot q`. The products
:math:`\\dot J_h \\dot q` and :math:`\\dot J_i \\dot\\delta` enter only as
vectors and are symbols of their own.

Findings (reproduced by :func:`verify_section2`): (12), (15), (17) and (20)
are consistent with the paper convention and (14), (18) with the reaction
convention, so no single convention makes the section consistent; (21) is
wrong in both (it drops :math:`\\Delta`), and the PD law (16) with
:math:`e = X_d - X` has destabilising feedback signs.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Literal

import casadi as ca
import numpy as np

from ccrobot.errors import CcrobotError, ConfigError, ModelProblem
from ccrobot.types import FloatArray

Convention = Literal["paper", "reaction"]

CONVENTIONS: tuple[str, ...] = ("paper", "reaction")
"""Valid contact-force sign conventions."""

EQUATIONS: tuple[str, ...] = ("12", "14", "15", "17", "18", "20", "21")
"""The derived equations judged by :func:`verify_section2`."""

HOLD_TOLERANCE = 1e-8
"""An equation holds as printed when its relative residual is at most this on every instance."""

CORRECTED_TOLERANCE = 1e-9
"""Every corrected (convention-consistent) form must meet this relative residual."""

DEFAULT_RCOND = 1e-12
"""Reciprocal condition number below which a matrix counts as singular."""

_MATRIX_NAMES = ("Jh", "Ji", "M", "Me", "Be", "Ke", "Kp", "Kv")
_VECTOR_NAMES = (
    "N",
    "vn",
    "Fd",
    "Xd",
    "Xd_dot",
    "Xd_ddot",
    "X",
    "X_dot",
    "q_dot",
    "delta",
    "delta_dot",
    "Jh_dot_q_dot",
    "Ji_dot_delta_dot",
    "F",
    "X_ddot",
)


class Section2SingularError(CcrobotError, ValueError):
    """A matrix the Section 2 formulas invert is singular or undefined.

    Raised for :math:`M_e^{-1}` with a singular (e.g. zero) environment mass,
    for :math:`\\Omega` when :math:`J_i M_e^{-1} \\mp J_h M^{-1} J_h^\\top` is
    singular, and for the fixed-point system of :func:`fixed_point_vn`.
    """


def _sign(convention: str) -> float:
    """Sign :math:`\\sigma` of :math:`\\tau_f = \\sigma J_h^\\top F` for ``convention``."""
    if convention == "paper":
        return 1.0
    if convention == "reaction":
        return -1.0
    raise ConfigError(
        f"convention must be one of {', '.join(repr(c) for c in CONVENTIONS)}; got {convention!r}"
    )


# ---------------------------------------------------------------------------
# Symbols and expressions
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Section2Symbols:
    """The CasADi symbols of Section 2 (all dense, dimension ``n``).

    Matrices, shape (n, n): ``Jh`` robot Jacobian, ``Ji`` environment Jacobian,
    ``M`` robot mass matrix, ``Me``/``Be``/``Ke`` environment mass, damping and
    stiffness, ``Kp``/``Kv`` PD gains.

    Vectors, shape (n,): ``N`` robot nonlinear terms, ``vn`` auxiliary input,
    ``Fd`` desired force, ``Xd``/``Xd_dot``/``Xd_ddot`` desired task
    trajectory, ``X``/``X_dot`` task state, ``q_dot`` joint rates, ``delta``/
    ``delta_dot`` environment coordinates, ``Jh_dot_q_dot`` (:math:`\\dot J_h
    \\dot q`), ``Ji_dot_delta_dot`` (:math:`\\dot J_i \\dot\\delta`), and the
    two outcomes of the true dynamics that the stated equations relate:
    ``F`` (contact force) and ``X_ddot`` (task acceleration).

    Every symbol's CasADi name equals its field name, so the
    :class:`casadi.Function` objects of this module take keyword inputs with
    these names.
    """

    n: int
    Jh: ca.SX
    Ji: ca.SX
    M: ca.SX
    Me: ca.SX
    Be: ca.SX
    Ke: ca.SX
    Kp: ca.SX
    Kv: ca.SX
    N: ca.SX
    vn: ca.SX
    Fd: ca.SX
    Xd: ca.SX
    Xd_dot: ca.SX
    Xd_ddot: ca.SX
    X: ca.SX
    X_dot: ca.SX
    q_dot: ca.SX
    delta: ca.SX
    delta_dot: ca.SX
    Jh_dot_q_dot: ca.SX
    Ji_dot_delta_dot: ca.SX
    F: ca.SX
    X_ddot: ca.SX

    @classmethod
    def create(cls, n: int = 3) -> Section2Symbols:
        """Fresh symbols of dimension ``n`` (``n >= 1``)."""
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise ConfigError(f"n must be an integer >= 1; got {n!r}")
        mats = {name: ca.SX.sym(name, n, n) for name in _MATRIX_NAMES}
        vecs = {name: ca.SX.sym(name, n, 1) for name in _VECTOR_NAMES}
        return cls(n=n, **mats, **vecs)

    @property
    def names(self) -> tuple[str, ...]:
        """Names of all symbols, in :meth:`inputs` order."""
        return _MATRIX_NAMES + _VECTOR_NAMES

    def inputs(self, names: Iterable[str] | None = None) -> list[ca.SX]:
        """The symbols called ``names`` (default: all), for a :class:`casadi.Function`."""
        return [getattr(self, name) for name in (self.names if names is None else names)]

    # -- building blocks ----------------------------------------------------

    @property
    def A(self) -> ca.SX:
        """:math:`A = J_h M^{-1} J_h^\\top`, the robot's task-space inverse inertia."""
        return self.Jh @ ca.inv(self.M) @ self.Jh.T

    @property
    def B(self) -> ca.SX:
        """:math:`B = J_i M_e^{-1}`."""
        return self.Ji @ ca.inv(self.Me)

    @property
    def c(self) -> ca.SX:
        """:math:`c = J_i M_e^{-1}(B_e\\dot\\delta + K_e\\delta) - \\dot J_i\\dot\\delta`."""
        return self.B @ (self.Be @ self.delta_dot + self.Ke @ self.delta) - self.Ji_dot_delta_dot

    @property
    def e(self) -> ca.SX:
        """Position error :math:`e = X_d - X` (as printed)."""
        return self.Xd - self.X

    @property
    def e_dot(self) -> ca.SX:
        """Velocity error :math:`\\dot e = \\dot X_d - \\dot X` (as printed)."""
        return self.Xd_dot - self.X_dot

    def v_printed(self) -> ca.SX:
        """Pseudo control input (16) as printed.

        .. math:: v = J_h M^{-1} J_h^\\top (F_d - v_n) - K_v \\dot e - K_p e
        """
        return self.A @ (self.Fd - self.vn) - self.Kv @ self.e_dot - self.Kp @ self.e

    def v_stable(self) -> ca.SX:
        """The PD law with stabilising signs and feed-forward.

        .. math:: v = \\ddot X_d + K_v \\dot e + K_p e + J_h M^{-1} J_h^\\top (F_d - v_n)
        """
        return self.Xd_ddot + self.Kv @ self.e_dot + self.Kp @ self.e + self.A @ (self.Fd - self.vn)

    def tau(self, v: ca.SX) -> ca.SX:
        """Linearising torque (13) for pseudo input ``v``.

        .. math:: \\tau = N + M J_h^{-1}(v - \\dot J_h \\dot q)
        """
        return self.N + self.M @ ca.solve(self.Jh, v - self.Jh_dot_q_dot)

    def omega(self, sign: float) -> ca.SX:
        """:math:`\\Omega = (J_i M_e^{-1} - \\sigma J_h M^{-1} J_h^\\top)^{-1}` (19 for :math:`\\sigma = 1`)."""
        return ca.inv(self.B - sign * self.A)

    def delta_of(self, omega: ca.SX) -> ca.SX:
        """:math:`\\Delta` of (20) built with the given :math:`\\Omega`.

        .. math::

            \\Delta = [\\Omega A - I](F_d - v_n) - \\Omega[K_v \\dot e + K_p e]
                      + \\Omega[J_i M_e^{-1}(B_e\\dot\\delta + K_e\\delta) - \\dot J_i \\dot\\delta]
        """
        eye = ca.SX.eye(self.n)
        return (
            (omega @ self.A - eye) @ (self.Fd - self.vn)
            - omega @ (self.Kv @ self.e_dot + self.Kp @ self.e)
            + omega @ self.c
        )


SYMBOLS = Section2Symbols.create(3)
"""The module's symbols for the planar case ``n = 3``."""

Omega: ca.SX = SYMBOLS.omega(1.0)
"""Eq. (19) as printed: :math:`\\Omega = (J_i M_e^{-1} - J_h M^{-1} J_h^\\top)^{-1}` (``SX``, 3x3)."""

Delta: ca.SX = SYMBOLS.delta_of(Omega)
"""Eq. (20) as printed, with the printed :math:`\\Omega` (``SX``, 3x1)."""


def Omega_corrected(convention: Convention = "reaction") -> ca.SX:  # noqa: N802 - paper symbol
    """:math:`\\Omega` consistent with the true dynamics under ``convention``.

    .. math::

        \\Omega_\\sigma = (J_i M_e^{-1} - \\sigma J_h M^{-1} J_h^\\top)^{-1},\\qquad
        \\sigma = +1\\ (\\text{paper}),\\ -1\\ (\\text{reaction})

    Under ``"paper"`` this is the printed (19). Under ``"reaction"`` it is
    :math:`(J_i M_e^{-1} + J_h M^{-1} J_h^\\top)^{-1}`; it is positive definite
    when :math:`J_i M_e^{-1}` has a positive definite symmetric part (e.g.
    :math:`J_i = I`), but for a general :math:`J_i` it can still be singular.
    """
    return SYMBOLS.omega(_sign(convention))


def Delta_corrected(convention: Convention = "reaction") -> ca.SX:  # noqa: N802 - paper symbol
    """:math:`\\Delta` such that :math:`F_d - F = v_n - \\Delta` holds under ``convention``.

    It is (20) with :math:`\\Omega` replaced by :func:`Omega_corrected`.
    """
    return SYMBOLS.delta_of(Omega_corrected(convention))


_OMEGA_INPUTS = ("Jh", "Ji", "M", "Me")
_DELTA_INPUTS = (
    "Jh",
    "Ji",
    "M",
    "Me",
    "Be",
    "Ke",
    "Kp",
    "Kv",
    "vn",
    "Fd",
    "Xd",
    "Xd_dot",
    "X",
    "X_dot",
    "delta",
    "delta_dot",
    "Ji_dot_delta_dot",
)


@functools.cache
def _symbols(n: int) -> Section2Symbols:
    return SYMBOLS if n == 3 else Section2Symbols.create(n)


@functools.cache
def omega_function(convention: Convention = "reaction", n: int = 3) -> ca.Function:
    """``casadi.Function`` ``(Jh, Ji, M, Me) -> Omega`` under ``convention``.

    ``convention="paper"`` gives the printed (19). No singularity check is
    done here; use :func:`omega_numeric` for a checked evaluation.
    """
    s = _symbols(n)
    sign = _sign(convention)
    return ca.Function(
        f"Omega_{convention}",
        s.inputs(_OMEGA_INPUTS),
        [s.omega(sign)],
        list(_OMEGA_INPUTS),
        ["Omega"],
    )


@functools.cache
def delta_function(convention: Convention = "reaction", n: int = 3) -> ca.Function:
    """``casadi.Function`` evaluating :math:`\\Delta` (20) with :math:`\\Omega` of ``convention``.

    Inputs (by name): ``Jh, Ji, M, Me, Be, Ke, Kp, Kv, vn, Fd, Xd, Xd_dot, X,
    X_dot, delta, delta_dot, Ji_dot_delta_dot``; output ``Delta``.
    """
    s = _symbols(n)
    expr = s.delta_of(s.omega(_sign(convention)))
    return ca.Function(
        f"Delta_{convention}", s.inputs(_DELTA_INPUTS), [expr], list(_DELTA_INPUTS), ["Delta"]
    )


@functools.cache
def true_dynamics_function(convention: Convention = "reaction", n: int = 3) -> ca.Function:
    """``casadi.Function`` returning the linear system ``K z = b`` of the true dynamics.

    The unknowns are :math:`z = [\\ddot q; \\ddot\\delta; F]`; rows are (5), (1)
    and (9), with :math:`\\tau` from (13) and :math:`v` from (16) as printed:

    .. math::

        \\begin{bmatrix} M & 0 & -\\sigma J_h^\\top \\\\ 0 & M_e & -I \\\\ J_h & -J_i & 0 \\end{bmatrix}
        \\begin{bmatrix} \\ddot q \\\\ \\ddot\\delta \\\\ F \\end{bmatrix} =
        \\begin{bmatrix} \\tau - N \\\\ -B_e\\dot\\delta - K_e\\delta \\\\
        \\dot J_i\\dot\\delta - \\dot J_h\\dot q \\end{bmatrix}

    Inputs are all symbols except ``F`` and ``X_ddot``; outputs ``K`` (3n, 3n)
    and ``b`` (3n, 1).
    """
    s = _symbols(n)
    sign = _sign(convention)
    zero = ca.SX.zeros(n, n)
    eye = ca.SX.eye(n)
    K = ca.vertcat(
        ca.horzcat(s.M, zero, -sign * s.Jh.T),
        ca.horzcat(zero, s.Me, -eye),
        ca.horzcat(s.Jh, -s.Ji, zero),
    )
    b = ca.vertcat(
        s.tau(s.v_printed()) - s.N,
        -s.Be @ s.delta_dot - s.Ke @ s.delta,
        s.Ji_dot_delta_dot - s.Jh_dot_q_dot,
    )
    names = [name for name in s.names if name not in ("F", "X_ddot")]
    return ca.Function(f"true_dynamics_{convention}", s.inputs(names), [K, b], names, ["K", "b"])


def solve_true_dynamics(
    values: Mapping[str, FloatArray], convention: Convention = "reaction"
) -> dict[str, FloatArray]:
    """Solve the true coupled dynamics (1), (5), (6), (9) for one numeric instance.

    Args:
        values: Numeric value of every symbol of :class:`Section2Symbols`
            except ``F`` and ``X_ddot`` (matrices (n, n), vectors (n,)).
        convention: ``"paper"`` or ``"reaction"``.

    Returns:
        ``{"q_ddot", "delta_ddot", "F", "X_ddot"}``, each shape (n,), with
        :math:`\\ddot X = J_h \\ddot q + \\dot J_h \\dot q` (derivative of (3)).

    Raises:
        Section2SingularError: The coupled system is singular (for the paper
            convention this happens exactly when :math:`\\Omega` is undefined).
    """
    n = int(np.asarray(values["Jh"]).shape[0])
    fun = true_dynamics_function(convention, n)
    out = fun.call({name: values[name] for name in fun.name_in()})
    K = np.asarray(out["K"], dtype=float)
    b = np.asarray(out["b"], dtype=float).ravel()
    if 1.0 / np.linalg.cond(K) < DEFAULT_RCOND:
        raise Section2SingularError(
            f"the coupled dynamics system is singular (cond = {np.linalg.cond(K):.3g}) under "
            f"the {convention!r} convention; Omega is undefined for this instance"
        )
    z = np.linalg.solve(K, b)
    q_ddot, delta_ddot, force = z[:n], z[n : 2 * n], z[2 * n :]
    jh = np.asarray(values["Jh"], dtype=float)
    x_ddot = jh @ q_ddot + np.asarray(values["Jh_dot_q_dot"], dtype=float).ravel()
    return {"q_ddot": q_ddot, "delta_ddot": delta_ddot, "F": force, "X_ddot": x_ddot}


# ---------------------------------------------------------------------------
# The equations: printed and convention-consistent forms
# ---------------------------------------------------------------------------


def equation_sides(
    equation: str, convention: Convention, *, printed: bool, symbols: Section2Symbols = SYMBOLS
) -> tuple[ca.SX, ca.SX]:
    """``(lhs, rhs)`` of ``equation`` as printed or in its corrected form.

    ``F`` and ``X_ddot`` are the symbols of the true contact force and task
    acceleration, so the pair is an identity exactly when the equation is
    right. (20) is stated as :math:`\\Delta = v_n - (F_d - F)`, i.e. it is
    judged through (17) as the paper defines nothing else with it. The
    corrected form under a convention whose sign the printed equation already
    matches is the printed equation itself.

    Raises:
        ConfigError: Unknown ``equation`` or ``convention``.
    """
    s = symbols
    sign = 1.0 if printed else _sign(convention)
    if printed:
        _sign(convention)  # validate the name even though the printed form ignores it
    A = s.A
    omega = s.omega(sign)
    v = s.v_printed()
    lhs_err = s.X_ddot + s.Kv @ s.e_dot + s.Kp @ s.e
    if equation == "12":
        bracket = (
            s.Jh @ ca.inv(s.M) @ (s.tau(v) - s.N) + s.B @ (s.Be @ s.delta_dot + s.Ke @ s.delta)
        ) + (s.Jh_dot_q_dot - s.Ji_dot_delta_dot)
        return s.F, omega @ bracket
    if equation == "14":
        return s.X_ddot, v + (-1.0 if printed else sign) * A @ s.F
    if equation == "15":
        return s.F, omega @ (v + s.c)
    if equation == "17":
        return s.Fd - s.F, s.vn - s.delta_of(omega)
    if equation == "20":
        return s.delta_of(omega), s.vn - (s.Fd - s.F)
    if equation == "18":
        return lhs_err, A @ (s.Fd + (-1.0 if printed else sign) * s.F - s.vn)
    if equation == "21":
        if printed:
            return lhs_err, -A @ s.vn
        # (18) corrected is A (Fd - vn + sigma F); eliminate F with (17): F = Fd - vn + Delta.
        return lhs_err, A @ ((1.0 + sign) * (s.Fd - s.vn) + sign * s.delta_of(omega))
    raise ConfigError(f"equation must be one of {', '.join(EQUATIONS)}; got {equation!r}")


_A_TXT = "Jh M⁻¹ Jhᵀ"
_A_TEX = r"J_h M^{-1} J_h^{\top}"
_BRACKET12_TXT = "Jh M⁻¹ (τ − N) + Ji Me⁻¹ (Be δ̇ + Ke δ) + J̇h q̇ − J̇i δ̇"
_BRACKET12_TEX = (
    r"J_h M^{-1}(\tau - N) + J_i M_e^{-1}(B_e\dot\delta + K_e\delta)"
    r" + \dot J_h \dot q - \dot J_i \dot\delta"
)
_BRACKET15_TXT = "v + Ji Me⁻¹ (Be δ̇ + Ke δ) − J̇i δ̇"
_BRACKET15_TEX = r"v + J_i M_e^{-1}(B_e\dot\delta + K_e\delta) - \dot J_i \dot\delta"


def _omega_txt(sign: float) -> str:
    return f"(Ji Me⁻¹ {'−' if sign > 0 else '+'} {_A_TXT})⁻¹"


def _omega_tex(sign: float) -> str:
    return rf"\left(J_i M_e^{{-1}} {'-' if sign > 0 else '+'} {_A_TEX}\right)^{{-1}}"


def _delta_txt(sign: float) -> str:
    return (
        f"Δ = [Ω {_A_TXT} − I](Fd − vn) − Ω[Kv ė + Kp e] + Ω[Ji Me⁻¹ (Be δ̇ + Ke δ) − J̇i δ̇], "
        f"Ω = {_omega_txt(sign)}"
    )


def _delta_tex(sign: float) -> str:
    return (
        rf"\Delta = \left[\Omega {_A_TEX} - I\right](F_d - v_n)"
        r" - \Omega\left[K_v \dot e + K_p e\right]"
        r" + \Omega\left[J_i M_e^{-1}(B_e\dot\delta + K_e\delta) - \dot J_i\dot\delta\right],\ "
        rf"\Omega = {_omega_tex(sign)}"
    )


def equation_text(equation: str, convention: Convention, *, printed: bool) -> tuple[str, str]:
    """``(unicode, LaTeX)`` statement of ``equation``, printed or corrected for ``convention``."""
    sign = 1.0 if printed else _sign(convention)
    err = "Ẍ + Kv ė + Kp e"
    err_tex = r"\ddot X + K_v \dot e + K_p e"
    pm, pm_tex = ("−", "-") if (printed or sign < 0) else ("+", "+")
    if equation == "12":
        return (
            f"F = {_omega_txt(sign)} [{_BRACKET12_TXT}]",
            rf"F = {_omega_tex(sign)}\left[{_BRACKET12_TEX}\right]",
        )
    if equation == "14":
        return f"Ẍ = v {pm} {_A_TXT} F", rf"\ddot X = v {pm_tex} {_A_TEX} F"
    if equation == "15":
        return (
            f"F = {_omega_txt(sign)} [{_BRACKET15_TXT}]",
            rf"F = {_omega_tex(sign)}\left[{_BRACKET15_TEX}\right]",
        )
    if equation == "17":
        if printed:
            return "Fd − F = vn − Δ", r"F_d - F = v_n - \Delta"
        return (
            f"Fd − F = vn − Δ with Δ of (20) using Ω = {_omega_txt(sign)}",
            rf"F_d - F = v_n - \Delta\ \text{{with (20) using}}\ \Omega = {_omega_tex(sign)}",
        )
    if equation == "20":
        return _delta_txt(sign), _delta_tex(sign)
    if equation == "18":
        return (
            f"{err} = {_A_TXT} (Fd {pm} F − vn)",
            rf"{err_tex} = {_A_TEX}(F_d {pm_tex} F - v_n)",
        )
    if equation == "21":
        if printed:
            return f"{err} = −{_A_TXT} vn", rf"{err_tex} = -{_A_TEX} v_n"
        if sign < 0:
            return (
                f"{err} = −{_A_TXT} Δ (Δ of corrected (20); equals −{_A_TXT} vn only when vn = Δ)",
                rf"{err_tex} = -{_A_TEX} \Delta",
            )
        return (
            f"{err} = {_A_TXT} (2 (Fd − vn) + Δ)",
            rf"{err_tex} = {_A_TEX}\left(2(F_d - v_n) + \Delta\right)",
        )
    raise ConfigError(f"equation must be one of {', '.join(EQUATIONS)}; got {equation!r}")


@functools.cache
def _check_function(convention: str, n: int) -> ca.Function:
    """One Function giving (lhs, rhs) of every equation, printed then corrected."""
    s = _symbols(n)
    outs: list[ca.SX] = []
    out_names: list[str] = []
    for eq in EQUATIONS:
        for printed in (True, False):
            lhs, rhs = equation_sides(eq, convention, printed=printed, symbols=s)  # type: ignore[arg-type]
            tag = "printed" if printed else "corrected"
            outs += [lhs, rhs]
            out_names += [f"lhs_{eq}_{tag}", f"rhs_{eq}_{tag}"]
    return ca.Function(f"section2_checks_{convention}", s.inputs(), outs, list(s.names), out_names)


@functools.cache
def pd_closed_loop_function(n: int = 3) -> ca.Function:
    """Closed-loop error matrices of the PD law in free motion (F = 0).

    With :math:`\\tau` from (13), the free robot :math:`M\\ddot q + N = \\tau`
    gives :math:`\\ddot X = J_h\\ddot q + \\dot J_h \\dot q`. For the state
    :math:`z = [e; \\dot e]` the error dynamics :math:`\\dot z = A_{cl} z +
    \\text{inputs}` have

    .. math:: A_{cl} = \\begin{bmatrix} 0 & I \\\\ \\partial\\ddot e/\\partial e &
              \\partial\\ddot e/\\partial\\dot e \\end{bmatrix}

    obtained by differentiating :math:`\\ddot e = \\ddot X_d - \\ddot X`
    (:math:`\\partial/\\partial e = -\\partial/\\partial X`). Outputs
    ``A_printed`` (law (16)) and ``A_stable`` (:meth:`Section2Symbols.v_stable`).
    """
    s = _symbols(n)
    mats = []
    for v in (s.v_printed(), s.v_stable()):
        q_ddot = ca.solve(s.M, s.tau(v) - s.N)
        e_ddot = s.Xd_ddot - (s.Jh @ q_ddot + s.Jh_dot_q_dot)
        d_e = -ca.jacobian(e_ddot, s.X)
        d_edot = -ca.jacobian(e_ddot, s.X_dot)
        mats.append(
            ca.vertcat(ca.horzcat(ca.SX.zeros(n, n), ca.SX.eye(n)), ca.horzcat(d_e, d_edot))
        )
    names = [name for name in s.names if name not in ("F", "X_ddot")]
    return ca.Function("pd_closed_loop", s.inputs(names), mats, names, ["A_printed", "A_stable"])


# ---------------------------------------------------------------------------
# Random instances and residuals
# ---------------------------------------------------------------------------


def relative_residual(lhs: FloatArray, rhs: FloatArray) -> float:
    """Relative residual of ``lhs = rhs``.

    .. math:: r = \\frac{\\lVert \\mathrm{lhs} - \\mathrm{rhs}\\rVert_2}
              {\\max(\\lVert \\mathrm{lhs}\\rVert_2, \\lVert \\mathrm{rhs}\\rVert_2, 10^{-300})}

    It is 0 for an exact identity, about machine precision times the
    conditioning for a right equation evaluated in floating point, and
    :math:`O(1)` for a wrong one.
    """
    lhs = np.asarray(lhs, dtype=float).ravel()
    rhs = np.asarray(rhs, dtype=float).ravel()
    den = max(float(np.linalg.norm(lhs)), float(np.linalg.norm(rhs)), 1e-300)
    return float(np.linalg.norm(lhs - rhs)) / den


def _orthogonal(rng: np.random.Generator, n: int) -> FloatArray:
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    return q * np.sign(np.diag(r))


def _well_conditioned(rng: np.random.Generator, n: int, lo: float, hi: float) -> FloatArray:
    return _orthogonal(rng, n) @ np.diag(rng.uniform(lo, hi, n)) @ _orthogonal(rng, n)


def random_spd(rng: np.random.Generator, n: int, lo: float = 0.5, hi: float = 2.0) -> FloatArray:
    """Random symmetric positive definite (n, n) matrix with eigenvalues in ``[lo, hi]``."""
    q = _orthogonal(rng, n)
    return (q * rng.uniform(lo, hi, n)) @ q.T


def random_instances(
    n_instances: int, seed: int, *, n: int = 3, max_condition: float = 1e3
) -> list[dict[str, FloatArray]]:
    """Well-conditioned random numeric instances of all symbols but ``F``, ``X_ddot``.

    ``Jh``, ``Ji`` have singular values in [0.5, 2]; ``M``, ``Me`` are SPD with
    eigenvalues in [0.5, 2]; ``Be``, ``Ke``, ``Kp``, ``Kv`` and the vectors are
    standard normal (the identities hold for any gains); velocities satisfy
    (8): :math:`\\dot X = J_h\\dot q = J_i\\dot\\delta`. Instances where
    :math:`J_i M_e^{-1} \\mp J_h M^{-1} J_h^\\top` has condition number above
    ``max_condition`` (either sign) are redrawn, so both conventions are judged
    on the same, well-posed instances.

    Raises:
        ConfigError: ``n_instances < 1`` or ``max_condition <= 1``.
    """
    if not isinstance(n_instances, int) or isinstance(n_instances, bool) or n_instances < 1:
        raise ConfigError(f"n_instances must be an integer >= 1; got {n_instances!r}")
    if not max_condition > 1.0:
        raise ConfigError(f"max_condition must be > 1; got {max_condition!r}")
    rng = np.random.default_rng(seed)
    out: list[dict[str, FloatArray]] = []
    attempts = 0
    while len(out) < n_instances:
        attempts += 1
        if attempts > 100 * n_instances:
            raise ModelProblem(
                f"could only draw {len(out)} of {n_instances} instances with condition "
                f"<= {max_condition:g}; raise max_condition"
            )
        jh = _well_conditioned(rng, n, 0.5, 2.0)
        ji = _well_conditioned(rng, n, 0.5, 2.0)
        m = random_spd(rng, n)
        me = random_spd(rng, n)
        a = jh @ np.linalg.solve(m, jh.T)
        b = ji @ np.linalg.inv(me)
        if max(np.linalg.cond(b - a), np.linalg.cond(b + a)) > max_condition:
            continue
        inst: dict[str, FloatArray] = {"Jh": jh, "Ji": ji, "M": m, "Me": me}
        for name in ("Be", "Ke", "Kp", "Kv"):
            inst[name] = rng.standard_normal((n, n))
        for name in _VECTOR_NAMES:
            if name not in ("F", "X_ddot", "X_dot", "delta_dot"):
                inst[name] = rng.standard_normal(n)
        inst["X_dot"] = jh @ inst["q_dot"]
        inst["delta_dot"] = np.linalg.solve(ji, inst["X_dot"])
        out.append(inst)
    return out


# ---------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class EquationVerdict:
    """How one equation fares under one convention.

    Attributes:
        equation: Paper equation number, e.g. ``"14"``.
        convention: ``"paper"`` or ``"reaction"``.
        holds_as_printed: Max relative residual of the printed form <= :data:`HOLD_TOLERANCE`.
        max_residual: Max relative residual of the printed form over all instances.
        corrected: Corrected form (unicode), ``None`` when it holds as printed.
        corrected_latex: LaTeX of ``corrected`` (``None`` likewise).
        corrected_max_residual: Max relative residual of the convention-consistent
            form (the printed one when it holds); always <= :data:`CORRECTED_TOLERANCE`.
        printed: The printed form (unicode).
        printed_latex: The printed form (LaTeX).
    """

    equation: str
    convention: str
    holds_as_printed: bool
    max_residual: float
    corrected: str | None
    corrected_latex: str | None
    corrected_max_residual: float
    printed: str
    printed_latex: str

    def __post_init__(self) -> None:
        if not self.corrected_max_residual <= CORRECTED_TOLERANCE:
            raise ModelProblem(
                f"corrected form of ({self.equation}) under {self.convention!r} has residual "
                f"{self.corrected_max_residual:.3g} > {CORRECTED_TOLERANCE:g}; the derivation is wrong"
            )
        if self.holds_as_printed != (self.max_residual <= HOLD_TOLERANCE):
            raise ModelProblem(f"inconsistent verdict for ({self.equation}) {self.convention!r}")

    def to_json_dict(self) -> dict[str, object]:
        """``{"equation", "holds_as_printed", "max_residual", "corrected"}``."""
        return {
            "equation": self.equation,
            "holds_as_printed": self.holds_as_printed,
            "max_residual": self.max_residual,
            "corrected": self.corrected,
        }


@dataclass(frozen=True)
class PdLawVerdict:
    """Stability of the PD law (16) in free motion.

    Attributes:
        stable_as_printed: Every closed loop of the printed law is Hurwitz.
        stable_form: The stabilising law (unicode).
        stable_form_latex: The stabilising law (LaTeX).
        max_real_eig_printed: Largest real part of a closed-loop eigenvalue,
            printed law, over all instances (positive gains) [1/s].
        max_real_eig_stable: The same for ``stable_form`` (negative) [1/s].
    """

    stable_as_printed: bool
    stable_form: str
    stable_form_latex: str
    max_real_eig_printed: float
    max_real_eig_stable: float

    def to_json_dict(self) -> dict[str, object]:
        """``{"stable_as_printed", "stable_form"}``."""
        return {"stable_as_printed": self.stable_as_printed, "stable_form": self.stable_form}


STABLE_FORM = (
    "v = Ẍd + Kv ė + Kp e + Jh M⁻¹ Jhᵀ (Fd − vn)  "
    "(free motion, F = 0: ë + Kv ė + Kp e = −Jh M⁻¹ Jhᵀ (Fd − vn), Hurwitz for SPD Kp, Kv)"
)
STABLE_FORM_LATEX = (
    r"v = \ddot X_d + K_v \dot e + K_p e + J_h M^{-1} J_h^{\top}(F_d - v_n)"
    r"\ \Rightarrow\ \ddot e + K_v \dot e + K_p e = -J_h M^{-1} J_h^{\top}(F_d - v_n)\ (F = 0)"
)

_OMEGA_NOTES = (
    "Me⁻¹ is undefined when Me is singular (e.g. Me = 0, a massless environment).",
    "Paper convention: Ω = (Ji Me⁻¹ − Jh M⁻¹ Jhᵀ)⁻¹ is undefined when the difference is singular; "
    "with Jh = Ji = I it equals M (M − Me)⁻¹ Me, singular whenever M − Me is, e.g. when M⁻¹ and "
    "Me⁻¹ share an eigenpair (M = Me in particular).",
    "Reaction convention: Ω = (Ji Me⁻¹ + Jh M⁻¹ Jhᵀ)⁻¹; with Ji = I it is symmetric positive "
    "definite for SPD M, Me (in reduced task coordinates (Me⁻¹ + M̄⁻¹)⁻¹ = M̄ (M̄ + Me)⁻¹ Me); "
    "for a general Ji it can still be singular.",
)


@dataclass(frozen=True)
class Section2Report:
    """Verdicts on (12)-(21) for both conventions and on the PD law (16).

    Attributes:
        n_instances: Random instances per convention.
        seed: Seed of :func:`random_instances`.
        verdicts: One :class:`EquationVerdict` per (convention, equation).
        pd_law_16: Stability verdict of (16).
    """

    n_instances: int
    seed: int
    verdicts: tuple[EquationVerdict, ...]
    pd_law_16: PdLawVerdict
    omega_notes: tuple[str, ...] = field(default=_OMEGA_NOTES)

    def verdict(self, equation: str, convention: str) -> EquationVerdict:
        """The verdict on ``equation`` under ``convention``."""
        for v in self.verdicts:
            if v.equation == equation and v.convention == convention:
                return v
        raise ConfigError(
            f"no verdict for equation {equation!r} under {convention!r}; equations are "
            f"{', '.join(EQUATIONS)} and conventions {', '.join(CONVENTIONS)}"
        )

    def to_json_dict(self) -> dict[str, object]:
        """The machine-readable report (schema in the module docs)."""
        return {
            "conventions": {
                conv: [self.verdict(eq, conv).to_json_dict() for eq in EQUATIONS]
                for conv in CONVENTIONS
            },
            "pd_law_16": self.pd_law_16.to_json_dict(),
        }

    def to_text(self) -> str:
        """Human-readable table of verdicts, with Ω and Δ spelled out."""
        lines = [
            f"Paper Section 2, eqs. (12)-(21): {self.n_instances} random instances (seed {self.seed}),",
            f"relative residual ||lhs - rhs|| / max(||lhs||, ||rhs||); holds if <= {HOLD_TOLERANCE:g}.",
            "",
        ]
        for conv in CONVENTIONS:
            tf = "τf = +Jhᵀ F (as printed)" if conv == "paper" else "τf = −Jhᵀ F (F acts on env.)"
            lines.append(f"Convention {conv!r}: {tf}")
            lines.append(
                f"  {'eq':<5}{'as printed':<12}{'max resid':<12}{'corr. resid':<13}corrected"
            )
            for eq in EQUATIONS:
                v = self.verdict(eq, conv)
                lines.append(
                    f"  ({eq}) {'holds' if v.holds_as_printed else 'FAILS':<12}"
                    f"{v.max_residual:<12.2e}{v.corrected_max_residual:<13.2e}"
                    f"{v.corrected if v.corrected is not None else '-'}"
                )
            lines.append("")
        lines += [
            "Printed:",
            f"  (19) Ω = {_omega_txt(1.0)}",
            f"  (20) {_delta_txt(1.0)}",
            "Corrected for the reaction convention:",
            f"  Ω = {_omega_txt(-1.0)}",
            f"  {_delta_txt(-1.0)}",
            "Where Ω is singular or undefined:",
            *(f"  - {note}" for note in self.omega_notes),
            "",
            "PD law (16), e = Xd − X, free motion (F = 0), SPD gains:",
            f"  stable as printed: {self.pd_law_16.stable_as_printed} "
            f"(max Re λ = {self.pd_law_16.max_real_eig_printed:.3g}; closed loop ë = Kv ė + Kp e + …)",
            f"  stable form: {self.pd_law_16.stable_form}",
            f"  (max Re λ = {self.pd_law_16.max_real_eig_stable:.3g})",
        ]
        return "\n".join(lines) + "\n"

    def to_markdown(self) -> str:
        """The report as Markdown with LaTeX math."""
        out = [
            "# Paper Section 2: verification of eqs. (12)-(21)",
            "",
            f"{self.n_instances} random well-conditioned instances (seed {self.seed}), "
            r"relative residual $\lVert l - r\rVert_2 / \max(\lVert l\rVert_2, \lVert r\rVert_2)$; "
            f"an equation holds as printed if the residual is at most {HOLD_TOLERANCE:g} on every "
            f"instance; every corrected form is verified to {CORRECTED_TOLERANCE:g}.",
            "",
        ]
        for conv in CONVENTIONS:
            tf = r"\tau_f = +J_h^\top F" if conv == "paper" else r"\tau_f = -J_h^\top F"
            out += [
                f"## Convention `{conv}` (${tf}$)",
                "",
                "| eq. | printed | holds as printed | max residual | corrected | corrected residual |",
                "|---|---|---|---|---|---|",
            ]
            for eq in EQUATIONS:
                v = self.verdict(eq, conv)
                corr = f"${v.corrected_latex}$" if v.corrected_latex is not None else "—"
                out.append(
                    f"| ({eq}) | ${v.printed_latex}$ | {'yes' if v.holds_as_printed else '**no**'} "
                    f"| {v.max_residual:.2e} | {corr} | {v.corrected_max_residual:.2e} |"
                )
            out.append("")
        out += [
            r"## $\Omega$ and $\Delta$",
            "",
            "Printed (19), (20):",
            "",
            f"$$\\Omega = {_omega_tex(1.0)}$$",
            "",
            f"$${_delta_tex(1.0)}$$",
            "",
            "Corrected for the reaction convention:",
            "",
            f"$$\\Omega = {_omega_tex(-1.0)}$$",
            "",
            f"$${_delta_tex(-1.0)}$$",
            "",
            r"Where $\Omega$ is singular or undefined:",
            "",
            *(f"- {note}" for note in self.omega_notes),
            "",
            "## PD law (16)",
            "",
            f"With $e = X_d - X$ and positive gains the printed law gives "
            r"$\ddot e = K_v \dot e + K_p e + \dots$ in free motion: "
            f"stable as printed: **{self.pd_law_16.stable_as_printed}** "
            rf"(max $\mathrm{{Re}}\,\lambda$ = {self.pd_law_16.max_real_eig_printed:.3g}).",
            "",
            f"Stable form: ${self.pd_law_16.stable_form_latex}$ "
            rf"(max $\mathrm{{Re}}\,\lambda$ = {self.pd_law_16.max_real_eig_stable:.3g}).",
            "",
        ]
        return "\n".join(out)


def _pd_verdict(n_instances: int, seed: int, n: int) -> PdLawVerdict:
    fun = pd_closed_loop_function(n)
    rng = np.random.default_rng([seed, 16])
    worst_printed = -np.inf
    worst_stable = -np.inf
    for inst in random_instances(n_instances, seed + 1, n=n):
        # Positive gains: SPD Kp, Kv (the identities above use general ones).
        inst = dict(inst, Kp=random_spd(rng, n, 1.0, 100.0), Kv=random_spd(rng, n, 1.0, 30.0))
        out = fun.call({name: inst[name] for name in fun.name_in()})
        worst_printed = max(
            worst_printed, float(np.linalg.eigvals(np.asarray(out["A_printed"])).real.max())
        )
        worst_stable = max(
            worst_stable, float(np.linalg.eigvals(np.asarray(out["A_stable"])).real.max())
        )
    return PdLawVerdict(
        stable_as_printed=bool(worst_printed < 0.0),
        stable_form=STABLE_FORM,
        stable_form_latex=STABLE_FORM_LATEX,
        max_real_eig_printed=worst_printed,
        max_real_eig_stable=worst_stable,
    )


def verify_section2(n_instances: int = 200, seed: int = 0) -> Section2Report:
    """Check (12), (14), (15), (17), (18), (20), (21) against the true dynamics.

    For each convention and each of ``n_instances`` random instances
    (:func:`random_instances`), the true dynamics are solved
    (:func:`solve_true_dynamics`) and the true ``F`` and ``X_ddot`` plugged
    into both the printed and the corrected form of every equation
    (:func:`equation_sides`). The PD law (16) is judged by the eigenvalues of
    its free-motion closed loop (:func:`pd_closed_loop_function`) with SPD
    gains.

    Raises:
        ConfigError: ``n_instances < 1``.
        ModelProblem: A corrected form fails its tolerance (a derivation bug).
    """
    n = 3
    instances = random_instances(n_instances, seed, n=n)
    verdicts: list[EquationVerdict] = []
    for conv in CONVENTIONS:
        fun = _check_function(conv, n)
        worst = {(eq, tag): 0.0 for eq in EQUATIONS for tag in ("printed", "corrected")}
        for inst in instances:
            truth = solve_true_dynamics(inst, conv)  # type: ignore[arg-type]
            out = fun.call(dict(inst, F=truth["F"], X_ddot=truth["X_ddot"]))
            for eq, tag in worst:
                r = relative_residual(
                    np.asarray(out[f"lhs_{eq}_{tag}"]), np.asarray(out[f"rhs_{eq}_{tag}"])
                )
                worst[eq, tag] = max(worst[eq, tag], r)
        for eq in EQUATIONS:
            holds = worst[eq, "printed"] <= HOLD_TOLERANCE
            printed_txt, printed_tex = equation_text(eq, conv, printed=True)  # type: ignore[arg-type]
            corr_txt, corr_tex = equation_text(eq, conv, printed=False)  # type: ignore[arg-type]
            verdicts.append(
                EquationVerdict(
                    equation=eq,
                    convention=conv,
                    holds_as_printed=holds,
                    max_residual=worst[eq, "printed"],
                    corrected=None if holds else corr_txt,
                    corrected_latex=None if holds else corr_tex,
                    corrected_max_residual=worst[eq, "corrected"],
                    printed=printed_txt,
                    printed_latex=printed_tex,
                )
            )
    return Section2Report(
        n_instances=n_instances,
        seed=seed,
        verdicts=tuple(verdicts),
        pd_law_16=_pd_verdict(n_instances, seed, n),
    )


# ---------------------------------------------------------------------------
# Numeric helpers: reduced task coordinates (Jh = Ji = I, M = Mbar, J̇ terms 0)
# ---------------------------------------------------------------------------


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
    sign = _sign(convention)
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


__all__ = [
    "CONVENTIONS",
    "CORRECTED_TOLERANCE",
    "Convention",
    "DEFAULT_RCOND",
    "Delta",
    "Delta_corrected",
    "EQUATIONS",
    "EquationVerdict",
    "HOLD_TOLERANCE",
    "Omega",
    "Omega_corrected",
    "PdLawVerdict",
    "STABLE_FORM",
    "SYMBOLS",
    "Section2Report",
    "Section2SingularError",
    "Section2Symbols",
    "delta_function",
    "delta_numeric",
    "equation_sides",
    "equation_text",
    "fixed_point_vn",
    "omega_function",
    "omega_numeric",
    "pd_closed_loop_function",
    "random_instances",
    "random_spd",
    "relative_residual",
    "solve_true_dynamics",
    "true_dynamics_function",
    "verify_section2",
]
