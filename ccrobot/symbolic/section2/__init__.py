"""The paper's Section 2 (eqs. 1-21) as a CasADi derivation, checked numerically.

The paper (Mesbah-Nejad & Moallem, IFAC 2005) couples a rigid robot to a
mass-spring-damper environment and derives, by hand, a closed form for the
contact force (12)/(15), the task acceleration under the linearising torque
(13)/(14), a PD law (16) and the resulting force and position error relations
(17)-(21). This package states every one of those equations with CasADi ``SX``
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

Modules, one concept each:

* :mod:`~ccrobot.symbolic.section2.symbols`: :class:`Section2Symbols`, the sign
  conventions, :class:`Section2SingularError`;
* :mod:`~ccrobot.symbolic.section2.omega_delta`: :math:`\\Omega` (19) and
  :math:`\\Delta` (20), printed and corrected, as ``SX`` and ``casadi.Function``;
* :mod:`~ccrobot.symbolic.section2.true_dynamics`: the exact coupled dynamics;
* :mod:`~ccrobot.symbolic.section2.equations`: (12)-(21) printed and corrected,
  as ``SX`` pairs and as text;
* :mod:`~ccrobot.symbolic.section2.instances`: random instances, relative residual;
* :mod:`~ccrobot.symbolic.section2.verdicts`: :class:`EquationVerdict`,
  :class:`PdLawVerdict`, :class:`Section2Report` (JSON and text);
* :mod:`~ccrobot.symbolic.section2.verify`: :func:`verify_section2`;
* :mod:`~ccrobot.symbolic.section2.numeric`: :func:`omega_numeric`,
  :func:`delta_numeric`, :func:`fixed_point_vn` in reduced task coordinates.

The Markdown rendering of a :class:`Section2Report` is
:func:`ccrobot.report.section2_markdown.section2_markdown`.
"""

from ccrobot.symbolic.section2.equations import EQUATIONS, equation_sides, equation_text
from ccrobot.symbolic.section2.instances import random_instances, random_spd, relative_residual
from ccrobot.symbolic.section2.numeric import delta_numeric, fixed_point_vn, omega_numeric
from ccrobot.symbolic.section2.omega_delta import (
    Delta,
    Delta_corrected,
    Omega,
    Omega_corrected,
    delta_function,
    omega_function,
)
from ccrobot.symbolic.section2.symbols import (
    CONVENTIONS,
    DEFAULT_RCOND,
    SYMBOLS,
    Convention,
    Section2SingularError,
    Section2Symbols,
)
from ccrobot.symbolic.section2.true_dynamics import solve_true_dynamics, true_dynamics_function
from ccrobot.symbolic.section2.verdicts import (
    CORRECTED_TOLERANCE,
    HOLD_TOLERANCE,
    STABLE_FORM,
    STABLE_FORM_LATEX,
    EquationVerdict,
    PdLawVerdict,
    Section2Report,
)
from ccrobot.symbolic.section2.verify import pd_closed_loop_function, verify_section2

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
    "STABLE_FORM_LATEX",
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
