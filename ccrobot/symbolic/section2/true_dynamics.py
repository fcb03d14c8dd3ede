"""The true coupled robot-environment dynamics (1), (5), (6), (9), solved exactly."""

from __future__ import annotations

import functools
from collections.abc import Mapping

import casadi as ca
import numpy as np

from ccrobot.symbolic.section2.symbols import (
    DEFAULT_RCOND,
    Convention,
    Section2SingularError,
    sign_of,
    symbols_of,
)
from ccrobot.types import FloatArray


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
    s = symbols_of(n)
    sign = sign_of(convention)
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
