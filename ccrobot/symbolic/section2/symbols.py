"""Section 2's CasADi symbols and the two contact-force sign conventions.

:class:`Section2Symbols` holds every quantity of the paper's Section 2 as a
dense ``SX`` symbol of dimension ``n`` and builds the shared sub-expressions
(:math:`A`, :math:`B`, :math:`c`, the PD laws, the torque (13), :math:`\\Omega`
and :math:`\\Delta`). :func:`sign_of` maps a convention name to the sign
:math:`\\sigma` of :math:`\\tau_f = \\sigma J_h^\\top F`.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal

import casadi as ca

from ccrobot.errors import CcrobotError, ConfigError

Convention = Literal["paper", "reaction"]

CONVENTIONS: tuple[str, ...] = ("paper", "reaction")
"""Valid contact-force sign conventions."""

DEFAULT_RCOND = 1e-12
"""Reciprocal condition number below which a matrix counts as singular."""

MATRIX_NAMES = ("Jh", "Ji", "M", "Me", "Be", "Ke", "Kp", "Kv")
"""Names of the (n, n) symbols of :class:`Section2Symbols`, in input order."""

VECTOR_NAMES = (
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
"""Names of the (n, 1) symbols of :class:`Section2Symbols`, after :data:`MATRIX_NAMES`."""


class Section2SingularError(CcrobotError, ValueError):
    """A matrix the Section 2 formulas invert is singular or undefined.

    Raised for :math:`M_e^{-1}` with a singular (e.g. zero) environment mass,
    for :math:`\\Omega` when :math:`J_i M_e^{-1} \\mp J_h M^{-1} J_h^\\top` is
    singular, and for the fixed-point system of :func:`fixed_point_vn`.
    """


def sign_of(convention: str) -> float:
    """Sign :math:`\\sigma` of :math:`\\tau_f = \\sigma J_h^\\top F` for ``convention``."""
    if convention == "paper":
        return 1.0
    if convention == "reaction":
        return -1.0
    raise ConfigError(
        f"convention must be one of {', '.join(repr(c) for c in CONVENTIONS)}; got {convention!r}"
    )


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
        mats = {name: ca.SX.sym(name, n, n) for name in MATRIX_NAMES}
        vecs = {name: ca.SX.sym(name, n, 1) for name in VECTOR_NAMES}
        return cls(n=n, **mats, **vecs)

    @property
    def names(self) -> tuple[str, ...]:
        """Names of all symbols, in :meth:`inputs` order."""
        return MATRIX_NAMES + VECTOR_NAMES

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


@functools.cache
def symbols_of(n: int) -> Section2Symbols:
    """The symbols of dimension ``n``, created once per ``n`` (:data:`SYMBOLS` for ``n = 3``)."""
    return SYMBOLS if n == 3 else Section2Symbols.create(n)
