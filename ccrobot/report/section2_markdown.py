"""The paper's Section 2 verification (:func:`ccrobot.symbolic.section2.verify_section2`) as Markdown.

Used by ``scripts/derive_section2.py``; the console text and JSON forms are
:meth:`Section2Report.to_text` and :meth:`Section2Report.to_json_dict`.
"""

from __future__ import annotations

from ccrobot.symbolic.section2 import (
    CONVENTIONS,
    CORRECTED_TOLERANCE,
    EQUATIONS,
    HOLD_TOLERANCE,
    Section2Report,
)
from ccrobot.symbolic.section2.equations import delta_tex, omega_tex


def section2_markdown(report: Section2Report) -> str:
    """``report`` as Markdown with LaTeX math: one verdict table per convention, Ω, Δ, the PD law."""
    out = [
        "# Paper Section 2: verification of eqs. (12)-(21)",
        "",
        f"{report.n_instances} random well-conditioned instances (seed {report.seed}), "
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
            v = report.verdict(eq, conv)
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
        f"$$\\Omega = {omega_tex(1.0)}$$",
        "",
        f"$${delta_tex(1.0)}$$",
        "",
        "Corrected for the reaction convention:",
        "",
        f"$$\\Omega = {omega_tex(-1.0)}$$",
        "",
        f"$${delta_tex(-1.0)}$$",
        "",
        r"Where $\Omega$ is singular or undefined:",
        "",
        *(f"- {note}" for note in report.omega_notes),
        "",
        "## PD law (16)",
        "",
        f"With $e = X_d - X$ and positive gains the printed law gives "
        r"$\ddot e = K_v \dot e + K_p e + \dots$ in free motion: "
        f"stable as printed: **{report.pd_law_16.stable_as_printed}** "
        rf"(max $\mathrm{{Re}}\,\lambda$ = {report.pd_law_16.max_real_eig_printed:.3g}).",
        "",
        f"Stable form: ${report.pd_law_16.stable_form_latex}$ "
        rf"(max $\mathrm{{Re}}\,\lambda$ = {report.pd_law_16.max_real_eig_stable:.3g}).",
        "",
    ]
    return "\n".join(out)


__all__ = ["section2_markdown"]
