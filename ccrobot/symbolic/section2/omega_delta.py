"""Ω (19) and Δ (20) of Section 2, as printed and corrected for a sign convention."""

from __future__ import annotations

import functools

import casadi as ca

from ccrobot.symbolic.section2.symbols import SYMBOLS, Convention, sign_of, symbols_of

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
    return SYMBOLS.omega(sign_of(convention))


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
def omega_function(convention: Convention = "reaction", n: int = 3) -> ca.Function:
    """``casadi.Function`` ``(Jh, Ji, M, Me) -> Omega`` under ``convention``.

    ``convention="paper"`` gives the printed (19). No singularity check is
    done here; use :func:`omega_numeric` for a checked evaluation.
    """
    s = symbols_of(n)
    sign = sign_of(convention)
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
    s = symbols_of(n)
    expr = s.delta_of(s.omega(sign_of(convention)))
    return ca.Function(
        f"Delta_{convention}", s.inputs(_DELTA_INPUTS), [expr], list(_DELTA_INPUTS), ["Delta"]
    )
