"""The Section 2 check: every equation against the true dynamics, the PD law's eigenvalues."""

from __future__ import annotations

import functools
from typing import Any

import casadi as ca
import numpy as np

from ccrobot.symbolic.section2.equations import EQUATIONS, equation_sides, equation_text
from ccrobot.symbolic.section2.instances import (
    random_instances,
    random_spd,
    relative_residual,
    robot_instances,
)
from ccrobot.symbolic.section2.symbols import CONVENTIONS, symbols_of
from ccrobot.symbolic.section2.true_dynamics import solve_true_dynamics
from ccrobot.symbolic.section2.verdicts import (
    HOLD_TOLERANCE,
    STABLE_FORM,
    STABLE_FORM_LATEX,
    EquationVerdict,
    PdLawVerdict,
    Section2Report,
)


@functools.cache
def _check_function(convention: str, n: int) -> ca.Function:
    """One Function giving (lhs, rhs) of every equation, printed then corrected."""
    s = symbols_of(n)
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
    s = symbols_of(n)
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


def verify_section2(n_instances: int = 200, seed: int = 0, robot: Any = None) -> Section2Report:
    """Check (12), (14), (15), (17), (18), (20), (21) against the true dynamics.

    For each convention and each of ``n_instances`` random instances
    (:func:`random_instances`), the true dynamics are solved
    (:func:`solve_true_dynamics`) and the true ``F`` and ``X_ddot`` plugged
    into both the printed and the corrected form of every equation
    (:func:`equation_sides`). The PD law (16) is judged by the eigenvalues of
    its free-motion closed loop (:func:`pd_closed_loop_function`) with SPD
    gains.

    ``robot``: a :class:`~ccrobot.model.RobotModel` whose own ``J_h`` and ``M``
    (at random closed configurations, :func:`robot_instances`) replace the
    random ones; ``n`` is its number of task coordinates.

    Raises:
        ConfigError: ``n_instances < 1``.
        ModelProblem: A corrected form fails its tolerance (a derivation bug).
    """
    if robot is None:
        n = 3
        instances = random_instances(n_instances, seed, n=n)
    else:  # the robot part from the robot's own model at random closed states
        n = robot.n_task
        instances = robot_instances(robot, n_instances, seed)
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
        robot=None if robot is None else robot.name,
    )
